//! The frame state's rules: role assignment, bounds under floods, explicit roles,
//! analog values and liveness, and the composed body pose.

use super::*;
use crate::vmc::args::pose_args;
use rosc::{OscMessage, OscPacket, OscType};

fn datagram(addr: &str, args: Vec<OscType>) -> Vec<u8> {
    rosc::encoder::encode(&OscPacket::Message(OscMessage {
        addr: addr.into(),
        args,
    }))
    .expect("encodes")
}

#[test]
fn controllers_are_assigned_by_side_and_stick() {
    let mut s = VmcState::new();
    let at = |x: f32| pose_args("x", Vec3::new(x, 1.2, 0.3), Quat::IDENTITY);
    let mut a = at(-0.5);
    a[0] = "LHR-AAAA".into();
    let mut b = at(0.5);
    b[0] = "LHR-BBBB".into();
    s.apply_datagram(&datagram("/VMC/Ext/Con/Pos", a), 0.0);
    assert!(
        s.frame().expect("frame").left_hand.is_none(),
        "one controller: wait"
    );
    s.apply_datagram(&datagram("/VMC/Ext/Con/Pos", b), 0.0);
    let f = s.frame().expect("frame");
    // Unity x = −0.5 is the performer's left: our +X.
    assert_eq!(
        f.left_hand.expect("left").translation,
        Vec3::new(0.5, 1.2, 0.3)
    );
    assert_eq!(
        f.right_hand.expect("right").translation,
        Vec3::new(-0.5, 1.2, 0.3)
    );
    // Crossing the hands keeps the assignment.
    let mut crossed = at(0.7);
    crossed[0] = "LHR-AAAA".into();
    s.apply_datagram(&datagram("/VMC/Ext/Con/Pos", crossed), 0.1);
    assert_eq!(
        s.frame()
            .expect("frame")
            .left_hand
            .expect("left")
            .translation
            .x,
        -0.7
    );
}

#[test]
fn a_flood_of_serials_stays_bounded_and_fast() {
    let mut s = VmcState::new();
    let started = std::time::Instant::now();
    for i in 0..12_000 {
        let serial = format!("LHR-{i:08}");
        let kind = if i % 2 == 0 {
            "/VMC/Ext/Tra/Pos"
        } else {
            "/VMC/Ext/Con/Pos"
        };
        let t = i as f64 * (8.0 / 12_000.0);
        s.apply_datagram(
            &datagram(kind, pose_args(&serial, Vec3::Y, Quat::IDENTITY)),
            t,
        );
        let blend = format!("shape{i}");
        s.apply_datagram(
            &datagram("/VMC/Ext/Blend/Val", vec![blend.into(), 0.5f32.into()]),
            t,
        );
        s.apply_datagram(&datagram("/VMC/Ext/Blend/Apply", vec![]), t);
    }
    let took = started.elapsed();
    assert!(s.devices.len() <= MAX_DEVICES);
    assert!(s.blendshapes.len() <= MAX_NAMED_VALUES);
    assert!(s.pending_blend.len() <= MAX_NAMED_VALUES);
    let frame = s.frame().expect("frame");
    assert!(frame.trackers.len() <= MAX_DEVICES);
    // The two first controllers became the hands and stay.
    assert!(frame.left_hand.is_some() && frame.right_hand.is_some());
    assert!(took.as_secs_f32() < 5.0, "{took:?}");
    // Ten seconds of silence forget every device and blendshape.
    s.apply_datagram(&datagram("/VMC/Ext/T", vec![1.0f32.into()]), 30.0);
    assert!(s.devices.is_empty() && s.blendshapes.is_empty());
}

#[test]
fn explicit_roles_win() {
    let roles = DeviceRoles {
        right_hand: Some("C1".into()),
        ..DeviceRoles::default()
    };
    let mut s = VmcState::with_roles(roles);
    s.apply_datagram(
        &datagram("/VMC/Ext/Con/Pos", pose_args("C1", Vec3::X, Quat::IDENTITY)),
        0.0,
    );
    assert!(s.frame().expect("frame").right_hand.is_some());
}

#[test]
fn analog_buttons_blendshapes_and_liveness() {
    let mut s = VmcState::new();
    let con = |active: i32, name: &str, left: i32, axis: i32, x: f32| {
        datagram(
            "/VMC/Ext/Con",
            vec![
                active.into(),
                name.into(),
                left.into(),
                0.into(),
                axis.into(),
                x.into(),
                0.0f32.into(),
                0.0f32.into(),
            ],
        )
    };
    s.apply_datagram(&con(2, "PullTrigger", 1, 1, 0.75), 1.0);
    s.apply_datagram(&con(2, "PullGrip", 0, 1, 0.4), 1.0);
    s.apply_datagram(&con(1, "ClickTrigger", 0, 0, 0.0), 1.0);
    s.apply_datagram(
        &datagram("/VMC/Ext/Blend/Val", vec!["Joy".into(), 0.5f32.into()]),
        1.0,
    );
    let f = s.frame().expect("frame");
    assert_eq!(f.left.trigger, Some(0.75));
    assert_eq!(f.right.grip, Some(0.4));
    assert_eq!(f.buttons.get("right:ClickTrigger"), Some(&true));
    assert!(f.blendshapes.is_empty(), "values wait for Apply");
    s.apply_datagram(&datagram("/VMC/Ext/Blend/Apply", vec![]), 1.1);
    assert_eq!(s.frame().expect("frame").blendshapes.get("Joy"), Some(&0.5));
    assert!(s.liveness(1.5, 0.5).is_live());
    assert!(matches!(s.liveness(1.7, 0.5), Liveness::Lost { .. }));
    // Garbage does not refresh liveness and the last frame is held.
    s.apply_datagram(b"garbage", 1.8);
    assert!(!s.liveness(1.8, 0.5).is_live());
    assert_eq!(s.frame().expect("held").left.trigger, Some(0.75));
    assert_eq!(s.counters().malformed, 1);
}

#[test]
fn body_pose_composes_root_and_hips_and_mirrors_rotations() {
    let mut s = VmcState::new();
    s.apply_datagram(
        &datagram(
            "/VMC/Ext/Root/Pos",
            pose_args("root", Vec3::new(1.0, 0.0, 0.0), Quat::IDENTITY),
        ),
        0.0,
    );
    s.apply_datagram(
        &datagram(
            "/VMC/Ext/Bone/Pos",
            pose_args("Hips", Vec3::new(0.0, 0.9, 0.0), Quat::IDENTITY),
        ),
        0.0,
    );
    // Unity: turn the left upper arm (pointing −X) about +Y by 90° so it points +Z.
    let unity_q = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    s.apply_datagram(
        &datagram(
            "/VMC/Ext/Bone/Pos",
            pose_args("LeftUpperArm", Vec3::ZERO, unity_q),
        ),
        0.0,
    );
    let pose = s.body_pose().expect("pose");
    assert!(
        pose.hips_position
            .abs_diff_eq(Vec3::new(-1.0, 0.9, 0.0), 1e-6)
    );
    // Ours: the left arm points +X; the mirrored rotation must turn it forward (+Z) too.
    let arm = pose.rotation(HumanoidBone::LeftUpperArm) * Vec3::X;
    assert!(arm.abs_diff_eq(Vec3::Z, 1e-6), "{arm}");
    assert_eq!(s.bones_seen(), 2);
}
