//! pliant's VMC output as a receiver gets it, through pliant's own receiver over loopback:
//! every bone in the file's own rest (a VRM 1.0 with rotated rest frames) or the normalized
//! rig, the root, the expressions as VRM 0.x blendshapes followed by one Apply, and every
//! datagram within the 1400-byte budget.

use std::net::{SocketAddr, UdpSocket};
use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::{EulerRot, Quat, Vec3};
use pliant_avatar::mannequin::{self, Variant};
use pliant_avatar::{Avatar, HumanoidBone, Pose, RigidTransform};
use pliant_input::vmc::{
    BoneSpace, DEFAULT_MAX_DATAGRAM, VmcMessage, VmcReceiver, VmcReceiverConfig, VmcSender,
    decode_datagram,
};

fn rotated_vrm1() -> Arc<Avatar> {
    let bytes = mannequin::generate_vrm(&Variant::default_avatar().with_rotated_rest(true));
    Arc::new(Avatar::from_slice(&bytes).expect("the rotated mannequin loads"))
}

fn bent_pose(avatar: &Avatar) -> Pose {
    let mut pose = avatar.skeleton.rest_pose();
    pose.hips_position = Vec3::new(0.12, 0.87, -0.31);
    for (i, bone) in avatar.skeleton.bones().enumerate() {
        let k = i as f32;
        pose.set_rotation(
            bone,
            Quat::from_euler(EulerRot::YXZ, 0.3 * k.sin(), 0.2 * k.cos(), -0.1 * k),
        );
    }
    pose
}

fn same_rotation(a: Quat, b: Quat) -> bool {
    // q and −q are the same rotation.
    (a - b).length().min((a + b).length()) < 1e-5
}

/// Sends one frame through a relay socket (to see the datagrams on the wire) into a real
/// receiver; returns the datagrams.
fn relay_one_frame(
    sender: &mut VmcSender,
    receiver: &VmcReceiver,
    relay: &UdpSocket,
    pose: &Pose,
    weights: &[(String, f32)],
) -> Vec<Vec<u8>> {
    let sent = sender.send_frame(pose, weights, 3.25).expect("sends");
    let mut datagrams = Vec::new();
    let mut buffer = [0_u8; 65_536];
    for _ in 0..sent {
        let (len, _) = relay.recv_from(&mut buffer).expect("a datagram in time");
        let datagram = buffer.get(..len).expect("in the buffer").to_vec();
        relay
            .send_to(&datagram, receiver.local_addr())
            .expect("forwards");
        datagrams.push(datagram);
    }
    let deadline = Instant::now() + Duration::from_secs(5);
    while receiver.counters().packets < sent as u64 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(5));
    }
    assert_eq!(
        receiver.counters().packets,
        sent as u64,
        "every datagram arrived"
    );
    assert_eq!(receiver.counters().malformed, 0);
    datagrams
}

fn loopback_receiver() -> VmcReceiver {
    VmcReceiver::start(VmcReceiverConfig {
        bind: SocketAddr::from(([127, 0, 0, 1], 0)),
        ..VmcReceiverConfig::default()
    })
    .expect("binds loopback")
}

fn relay_socket() -> UdpSocket {
    let relay = UdpSocket::bind("127.0.0.1:0").expect("relay binds");
    relay
        .set_read_timeout(Some(Duration::from_secs(5)))
        .expect("timeout");
    relay
}

#[test]
fn vrm1_bones_go_out_in_the_files_rest_with_blendshapes_and_apply() {
    let avatar = rotated_vrm1();
    let pose = bent_pose(&avatar);
    let (receiver, relay) = (loopback_receiver(), relay_socket());
    let target = relay.local_addr().expect("relay address");
    let mut sender =
        VmcSender::for_avatar(target, Arc::clone(&avatar), BoneSpace::FileRest).expect("sender");
    assert_eq!(sender.bone_space(), BoneSpace::FileRest);
    sender.root = RigidTransform::new(Vec3::new(0.5, 0.0, -1.0), Quat::from_rotation_y(0.4));
    let weights = vec![
        ("happy".to_owned(), 0.75),
        ("aa".to_owned(), 0.5),
        ("blinkLeft".to_owned(), 1.0),
        ("MyWink".to_owned(), 0.25),
    ];
    let datagrams = relay_one_frame(&mut sender, &receiver, &relay, &pose, &weights);

    // Sizes: every datagram within budget, and the frame needed more than one.
    assert!(datagrams.len() >= 2, "{} datagrams", datagrams.len());
    for d in &datagrams {
        assert!(d.len() <= DEFAULT_MAX_DATAGRAM, "{} bytes", d.len());
    }

    // Bones: the file's raw local rotations and its own rest translations.
    let raw = avatar.raw_from_normalized(&pose);
    let mut differs_from_normalized = 0;
    for bone in avatar.skeleton.bones() {
        let got = receiver
            .with_state(|s| s.bone_local(bone))
            .unwrap_or_else(|| panic!("{bone} not received"));
        let want = raw[bone.index()];
        assert!(
            same_rotation(got.rotation, want),
            "{bone}: {} vs {want}",
            got.rotation
        );
        if !same_rotation(want, pose.rotation(bone)) {
            differs_from_normalized += 1;
        }
        let node = avatar.humanoid.node(bone).expect("humanoid node");
        if bone != HumanoidBone::Hips {
            let rest = avatar.nodes[node].translation;
            assert!(got.translation.abs_diff_eq(rest, 1e-5), "{bone} position");
        }
    }
    assert!(
        differs_from_normalized > 10,
        "rotated rest frames change what is sent ({differs_from_normalized} bones)"
    );
    // A receiver with the same model shows the same pose: undo the file's rest.
    let received: Vec<Quat> = HumanoidBone::ALL
        .iter()
        .map(|&b| {
            receiver
                .with_state(|s| s.bone_local(b))
                .map_or(Quat::IDENTITY, |t| t.rotation)
        })
        .collect();
    let back = avatar.normalized_from_raw(&received, pose.hips_position);
    for bone in avatar.skeleton.bones() {
        assert!(
            same_rotation(back.rotation(bone), pose.rotation(bone)),
            "{bone}"
        );
    }

    // Root: the receiver's body is root ∘ hips.
    let body = receiver.frame().and_then(|f| f.body).expect("a body");
    let hips = receiver
        .with_state(|s| s.bone_local(HumanoidBone::Hips))
        .expect("hips");
    let expected = sender.root.mul(&hips);
    assert!(body.hips_position.abs_diff_eq(expected.translation, 1e-5));

    // Blendshapes: VRM 0.x names, applied (the receiver only takes them on Apply).
    let frame = receiver.frame().expect("a frame");
    let blend = |name: &str| frame.blendshapes.get(name).copied();
    assert_eq!(blend("Joy"), Some(0.75));
    assert_eq!(blend("A"), Some(0.5));
    assert_eq!(blend("Blink_L"), Some(1.0));
    assert_eq!(blend("MyWink"), Some(0.25));
    assert_eq!(blend("Sorrow"), Some(0.0), "presets not showing are 0");
    assert_eq!(blend("happy"), None, "no VRM 1.0 names");

    // Order on the wire: every Blend/Val, then exactly one Apply, then OK and T.
    let messages: Vec<VmcMessage> = datagrams
        .iter()
        .flat_map(|d| decode_datagram(d).expect("decodes").messages)
        .collect();
    let applies: Vec<usize> = positions(&messages, |m| matches!(m, VmcMessage::BlendApply));
    let values = positions(&messages, |m| matches!(m, VmcMessage::BlendValue { .. }));
    assert_eq!(applies.len(), 1);
    assert!(values.iter().all(|&v| v < applies[0]));
    assert!(matches!(messages.last(), Some(VmcMessage::Time(t)) if *t == 3.25));
    receiver.stop();
}

fn positions(messages: &[VmcMessage], wanted: impl Fn(&VmcMessage) -> bool) -> Vec<usize> {
    messages
        .iter()
        .enumerate()
        .filter(|(_, m)| wanted(m))
        .map(|(i, _)| i)
        .collect()
}

#[test]
fn the_normalized_option_sends_the_rigs_rotations() {
    let avatar = rotated_vrm1();
    let pose = bent_pose(&avatar);
    let (receiver, relay) = (loopback_receiver(), relay_socket());
    let target = relay.local_addr().expect("relay address");
    let mut sender =
        VmcSender::for_avatar(target, Arc::clone(&avatar), BoneSpace::Normalized).expect("sender");
    assert_eq!(sender.bone_space(), BoneSpace::Normalized);
    relay_one_frame(&mut sender, &receiver, &relay, &pose, &[]);
    let body = receiver.frame().and_then(|f| f.body).expect("a body");
    assert!(body.hips_position.abs_diff_eq(pose.hips_position, 1e-5));
    for bone in avatar.skeleton.bones() {
        assert!(
            same_rotation(body.rotation(bone), pose.rotation(bone)),
            "{bone}"
        );
    }
    receiver.stop();
}

#[test]
fn many_long_custom_expressions_still_fit_the_budget() {
    let bytes = mannequin::generate_default_vrm();
    let avatar = Arc::new(Avatar::from_slice(&bytes).expect("the default loads"));
    let pose = bent_pose(&avatar);
    let mut sender =
        VmcSender::for_avatar("127.0.0.1:9", avatar, BoneSpace::FileRest).expect("sender");
    let weights: Vec<(String, f32)> = (0..200)
        .map(|i| (format!("{i:03}{}", "w".repeat(200)), 0.5))
        .collect();
    let datagrams = sender.encode(&pose, &weights, 0.0).expect("encodes");
    assert!(datagrams.iter().all(|d| d.len() <= DEFAULT_MAX_DATAGRAM));
    let values: usize = datagrams
        .iter()
        .flat_map(|d| decode_datagram(d).expect("decodes").messages)
        .filter(|m| matches!(m, VmcMessage::BlendValue { .. }))
        .count();
    // 18 presets and at most 64 custom names.
    assert_eq!(values, 18 + 64);
}
