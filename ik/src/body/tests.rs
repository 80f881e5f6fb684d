//! Behaviour tests of the body solver on the scripted motions and hand-made situations.

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone as B, Pose, RigidTransform, Skeleton, mannequin};

use super::*;
use crate::geometry::rotation_angle;
use crate::motions::{self, Motion};
use crate::velocity;

fn world_of(skeleton: &Skeleton, pose: &Pose, bone: B) -> RigidTransform {
    skeleton.world_transforms(pose)[bone.index()]
}

#[test]
fn rest_targets_give_the_rest_pose() {
    let skeleton = mannequin::skeleton();
    let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
    let solved = solver.solve(0.0, &ThreePointTargets::rest(&skeleton));
    let world = skeleton.world_transforms(&solved.pose);
    let at = |bone: B| world[bone.index()].translation;
    let rest = |bone: B| skeleton.rest_position(bone).unwrap();
    // Head, hips and spine exactly at rest: the spine is straight.
    for bone in [B::Head, B::Neck, B::UpperChest, B::Chest, B::Spine, B::Hips] {
        assert!((at(bone) - rest(bone)).length() < 1e-4, "{bone}");
    }
    // The arms are at full reach: soft IK falls 1 cm short at most.
    for bone in [B::LeftHand, B::RightHand] {
        assert!((at(bone) - rest(bone)).length() < 0.01, "{bone}");
    }
    // So do the legs (by 3 mm), which bends the knees slightly forward.
    for (hip, knee, foot) in [
        (B::LeftUpperLeg, B::LeftLowerLeg, B::LeftFoot),
        (B::RightUpperLeg, B::RightLowerLeg, B::RightFoot),
    ] {
        assert!((at(foot) - rest(foot)).length() < 0.005, "{foot}");
        let forward = at(knee).z - 0.5 * (at(hip).z + at(foot).z);
        assert!((0.0..0.05).contains(&forward), "{knee} {forward}");
    }
}

#[test]
fn heading_follows_the_head_only_past_the_dead_zone() {
    let skeleton = mannequin::skeleton();
    let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
    let mut targets = motions::neutral_targets(&skeleton);
    solver.solve(0.0, &targets);
    assert_eq!(solver.heading(), Some(0.0));
    targets.head.rotation = Quat::from_rotation_y(20f32.to_radians());
    solver.solve(0.1, &targets);
    assert!(solver.heading().unwrap().abs() < 1e-6);
    targets.head.rotation = Quat::from_rotation_y(40f32.to_radians());
    solver.solve(0.2, &targets);
    assert!((solver.heading().unwrap() - 15f32.to_radians()).abs() < 1e-4);
    let solved = solver.solve(0.3, &targets);
    let hips_yaw = crate::geometry::yaw_of(solved.pose.rotation(B::Hips)).unwrap();
    assert!((hips_yaw - 15f32.to_radians()).abs() < 0.02, "{hips_yaw}");
}

#[test]
fn crouching_bends_the_knees_with_the_feet_planted() {
    let skeleton = mannequin::skeleton();
    let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
    let standing = solver.solve(0.0, &Motion::Crouch.targets(&skeleton, 0.0));
    let feet_before =
        [B::LeftFoot, B::RightFoot].map(|f| world_of(&skeleton, &standing.pose, f).translation);
    let mut low = standing;
    for frame in 1..=180 {
        let t = frame as f64 / 90.0;
        low = solver.solve(t, &Motion::Crouch.targets(&skeleton, t));
    }
    let world = skeleton.world_transforms(&low.pose);
    for (i, foot) in [B::LeftFoot, B::RightFoot].iter().enumerate() {
        assert!(
            (world[foot.index()].translation - feet_before[i]).length() < 0.005,
            "{foot} slid"
        );
    }
    for (knee, hip, ankle) in [
        (B::LeftLowerLeg, B::LeftUpperLeg, B::LeftFoot),
        (B::RightLowerLeg, B::RightUpperLeg, B::RightFoot),
    ] {
        let bend = rotation_angle(low.pose.rotation(knee)).to_degrees();
        assert!(bend > 40.0, "{knee} bent only {bend}°");
        // The knee goes forward, over the toes.
        let k = world[knee.index()].translation;
        let mid = (world[hip.index()].translation + world[ankle.index()].translation) * 0.5;
        assert!(k.z > mid.z + 0.05, "{knee} at {k:?}");
    }
    assert!(world[B::Hips.index()].translation.y < 0.7);
}

#[test]
fn elbows_hang_down_and_out_and_follow_the_palm() {
    let skeleton = mannequin::skeleton();
    let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
    let mut targets = motions::neutral_targets(&skeleton);
    let solved = solver.solve(0.0, &targets);
    let world = skeleton.world_transforms(&solved.pose);
    let elbow = |world: &[RigidTransform], upper: B, lower: B, hand: B| {
        let s = world[upper.index()].translation;
        let h = world[hand.index()].translation;
        let e = world[lower.index()].translation;
        let axis = (h - s).normalize_or_zero();
        let offset = (e - s) - axis * (e - s).dot(axis);
        offset.normalize_or_zero()
    };
    let left = elbow(&world, B::LeftUpperArm, B::LeftLowerArm, B::LeftHand);
    let right = elbow(&world, B::RightUpperArm, B::RightLowerArm, B::RightHand);
    assert!(left.y < -0.5 && left.x > 0.1, "left elbow {left:?}");
    assert!(right.y < -0.5 && right.x < -0.1, "right elbow {right:?}");
    // Turning the left palm up (thumb out) tucks the elbow in toward the body.
    targets.left_hand.rotation = Quat::from_rotation_z(std::f32::consts::PI * 0.9)
        * Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2);
    let palm_up = solver.solve(1.0, &targets);
    let turned = elbow(
        &skeleton.world_transforms(&palm_up.pose),
        B::LeftUpperArm,
        B::LeftLowerArm,
        B::LeftHand,
    );
    assert!(
        turned.x < left.x - 0.2,
        "palm up {turned:?} vs palm down {left:?}"
    );
}

#[test]
fn elbow_does_not_flip_when_the_hand_passes_under_the_shoulder() {
    let skeleton = mannequin::skeleton();
    let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
    let shoulder = skeleton.rest_position(B::RightUpperArm).unwrap();
    let mut previous: Option<Vec3> = None;
    for frame in 0..=200 {
        // The hand circles through the region below, in front of and behind the shoulder.
        let a = frame as f32 / 200.0 * std::f32::consts::TAU;
        let mut targets = motions::neutral_targets(&skeleton);
        targets.right_hand.translation =
            shoulder + Vec3::new(-0.05 + 0.1 * a.cos(), -0.36, 0.2 * a.sin());
        let solved = solver.solve(frame as f64 / 90.0, &targets);
        let world = skeleton.world_transforms(&solved.pose);
        let s = world[B::RightUpperArm.index()].translation;
        let h = world[B::RightHand.index()].translation;
        let e = world[B::RightLowerArm.index()].translation;
        assert!((h - targets.right_hand.translation).length() < 0.005);
        let axis = (h - s).normalize_or_zero();
        let bend = ((e - s) - axis * (e - s).dot(axis)).normalize_or_zero();
        if let Some(p) = previous {
            assert!(bend.dot(p) > 0.5, "elbow jumped at frame {frame}");
        }
        previous = Some(bend);
    }
}

#[test]
fn shoulder_lifts_when_the_hand_goes_overhead() {
    let skeleton = mannequin::skeleton();
    let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
    let mut targets = motions::neutral_targets(&skeleton);
    let low = solver.solve(0.0, &targets);
    targets.left_hand.translation =
        skeleton.rest_position(B::LeftUpperArm).unwrap() + Vec3::new(0.05, 0.44, 0.05);
    let high = solver.solve(0.5, &targets);
    let lift = |pose: &Pose| (pose.rotation(B::LeftShoulder) * Vec3::X).y;
    assert!(
        lift(&high.pose) > lift(&low.pose) + 0.2,
        "{} vs {}",
        lift(&high.pose),
        lift(&low.pose)
    );
}

#[test]
fn extra_targets_are_followed() {
    let skeleton = mannequin::skeleton();
    let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
    let mut targets = motions::neutral_targets(&skeleton);
    let hips = RigidTransform::new(
        Vec3::new(0.05, 0.86, -0.03),
        Quat::from_rotation_y(0.2) * Quat::from_rotation_x(0.1),
    );
    let left_foot = RigidTransform::new(Vec3::new(0.25, 0.15, 0.2), Quat::from_rotation_y(0.4));
    targets.extras = ExtraTargets {
        hips: Some(hips),
        left_foot: Some(left_foot),
        right_elbow_hint: Some(Vec3::new(-0.6, 1.2, 0.0)),
        left_knee_hint: Some(Vec3::new(0.6, 0.5, 0.3)),
        ..Default::default()
    };
    let solved = solver.solve(0.0, &targets);
    let world = skeleton.world_transforms(&solved.pose);
    let h = world[B::Hips.index()];
    assert!((h.translation - hips.translation).length() < 1e-4);
    assert!(rotation_angle(h.rotation * hips.rotation.inverse()) < 1e-3);
    let f = world[B::LeftFoot.index()];
    assert!((f.translation - left_foot.translation).length() < 0.005);
    assert!(rotation_angle(f.rotation * left_foot.rotation.inverse()) < 1e-3);
    // Elbow and knee point toward their hints (outward, where they would not go by themselves).
    assert!(world[B::RightLowerArm.index()].translation.x < -0.35);
    let knee = world[B::LeftLowerLeg.index()].translation;
    let no_hint = {
        let mut t = targets;
        t.extras.left_knee_hint = None;
        let mut s = BodySolver::new(&skeleton, SolverConfig::default());
        skeleton.world_transforms(&s.solve(0.0, &t).pose)[B::LeftLowerLeg.index()].translation
    };
    assert!(
        knee.x > no_hint.x + 0.03,
        "hinted knee {knee:?}, free knee {no_hint:?}"
    );
    // The hands are still reached with a hips tracker.
    assert!(
        (world[B::LeftHand.index()].translation - targets.left_hand.translation).length() < 0.005
    );
}

#[test]
fn walking_away_makes_the_feet_step_or_stay_as_configured() {
    let skeleton = mannequin::skeleton();
    for stepping in [true, false] {
        let config = SolverConfig {
            stepping: stepping.then(SteppingConfig::default),
            ..SolverConfig::default()
        };
        let mut solver = BodySolver::new(&skeleton, config);
        let mut last = None;
        for frame in 0..=270 {
            let t = frame as f64 / 90.0;
            let mut targets = motions::neutral_targets(&skeleton);
            let forward = Vec3::Z * (0.4 * t.min(2.0) as f32);
            targets.head.translation += forward;
            targets.left_hand.translation += forward;
            targets.right_hand.translation += forward;
            let solved = solver.solve(t, &targets);
            let world = skeleton.world_transforms(&solved.pose);
            assert!(
                (world[B::Head.index()].translation - targets.head.translation).length() < 0.005
            );
            last = Some(world);
        }
        let world = last.unwrap();
        let feet_z = [B::LeftFoot, B::RightFoot].map(|f| world[f.index()].translation.z);
        if stepping {
            // The head moved 0.8 m; each foot ends within a step threshold of its place
            // under the head.
            let threshold = SteppingConfig::default().distance_threshold;
            assert!(
                feet_z.iter().all(|z| (*z - 0.8).abs() <= threshold),
                "feet did not follow: {feet_z:?}"
            );
            let hips = world[B::Hips.index()].translation;
            assert!(
                (hips.z - 0.8).abs() < 0.15 && hips.y < 0.905,
                "not standing over the feet: {hips:?}"
            );
        } else {
            // Without stepping the feet stay behind; the legs, unable to reach them from
            // hips 0.8 m ahead, point at them.
            assert!(feet_z.iter().all(|z| *z < 0.3), "feet moved: {feet_z:?}");
        }
    }
}

#[test]
fn feet_stay_planted_while_the_legs_reach_them() {
    let skeleton = mannequin::skeleton();
    let config = SolverConfig {
        stepping: None,
        ..SolverConfig::default()
    };
    let mut solver = BodySolver::new(&skeleton, config);
    let rest_feet = [B::LeftFoot, B::RightFoot].map(|f| skeleton.rest_position(f).unwrap());
    for frame in 0..=180 {
        let t = frame as f64 / 90.0;
        let mut targets = motions::neutral_targets(&skeleton);
        // Sway: the head moves 8 cm sideways and back while dipping 10 cm.
        let a = (t * std::f64::consts::PI).sin() as f32;
        targets.head.translation += Vec3::new(0.08 * a, -0.10 * a.abs(), -0.03 * a);
        let solved = solver.solve(t, &targets);
        let world = skeleton.world_transforms(&solved.pose);
        for (foot, rest) in [B::LeftFoot, B::RightFoot].iter().zip(rest_feet) {
            let off = (world[foot.index()].translation - rest).length();
            assert!(off < 0.005, "{foot} moved {off} m at {t} s");
        }
        assert!((world[B::Head.index()].translation - targets.head.translation).length() < 0.005);
    }
}

#[test]
fn velocities_match_finite_differences_of_the_poses() {
    let skeleton = mannequin::skeleton();
    // Unfiltered: exactly the finite difference of consecutive solved poses.
    let config = SolverConfig {
        velocity_filter_time: 0.0,
        ..SolverConfig::default()
    };
    let mut solver = BodySolver::new(&skeleton, config);
    // A VR headset's 90 Hz.
    let dt = 1.0 / 90.0;
    let mut previous: Option<Pose> = None;
    for frame in 0..270 {
        let t = frame as f64 * dt;
        let solved = solver.solve(t, &Motion::Sweep5MetresPerSecond.targets(&skeleton, t));
        if let Some(before) = &previous {
            let expected = velocity::finite_difference(before, &solved.pose, dt as f32);
            for bone in skeleton.bones() {
                let (a, b) = (
                    solved.velocity.angular[bone.index()],
                    expected.angular[bone.index()],
                );
                assert!(
                    (a - b).length() < 1e-3 * (1.0 + b.length()),
                    "{bone}: {a:?} vs {b:?}"
                );
            }
            // Integrating ω over dt takes the previous pose to this one (dq/dt = ½ ω q).
            let i = B::RightUpperArm.index();
            let integrated = Quat::from_scaled_axis(solved.velocity.angular[i] * dt as f32)
                * before.rotations[i];
            assert!(integrated.dot(solved.pose.rotations[i]).abs() > 1.0 - 1e-5);
        }
        previous = Some(solved.pose);
    }
    // Filtered: the output is the exponential average of those differences.
    let mut filtered = BodySolver::new(&skeleton, SolverConfig::default());
    let mut raw = BodySolver::new(&skeleton, config);
    let alpha = 1.0 - (-(dt as f32) / SolverConfig::default().velocity_filter_time).exp();
    let mut expected = pliant_avatar::PoseVelocity::default();
    for frame in 0..270 {
        let t = frame as f64 * dt;
        let targets = Motion::Sweep5MetresPerSecond.targets(&skeleton, t);
        let f = filtered.solve(t, &targets);
        let r = raw.solve(t, &targets);
        if frame > 0 {
            for i in 0..B::COUNT {
                expected.angular[i] += (r.velocity.angular[i] - expected.angular[i]) * alpha;
            }
        }
        for i in 0..B::COUNT {
            assert!(
                (f.velocity.angular[i] - expected.angular[i]).length()
                    < 1e-3 * (1.0 + expected.angular[i].length())
            );
        }
    }
}

#[test]
fn non_finite_targets_keep_the_last_good_ones() {
    let skeleton = mannequin::skeleton();
    let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
    let good = motions::neutral_targets(&skeleton);
    let before = solver.solve(0.0, &good);
    let mut bad = good;
    bad.head.translation = Vec3::NAN;
    bad.left_hand.rotation = Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
    bad.right_hand.translation.x = f32::INFINITY;
    bad.extras.left_elbow_hint = Some(Vec3::NAN);
    let after = solver.solve(1.0 / 90.0, &bad);
    assert!(after.pose.is_finite());
    let diff = after
        .pose
        .rotations
        .iter()
        .zip(before.pose.rotations.iter())
        .map(|(a, b)| rotation_angle(*a * b.inverse()))
        .fold(0.0, f32::max);
    assert!(diff < 1e-4, "{diff}");
    let nan_time = solver.solve(f64::NAN, &good);
    assert!(nan_time.pose.is_finite() && nan_time.velocity.angular.iter().all(|w| w.is_finite()));
}

#[test]
fn far_and_degenerate_targets_stay_finite() {
    let skeleton = mannequin::skeleton();
    let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
    let mut targets = motions::neutral_targets(&skeleton);
    let cases = [
        Vec3::new(0.0, 10.0, 0.0),
        Vec3::new(0.0, -5.0, 3.0),
        skeleton.rest_position(B::RightUpperArm).unwrap(),
        skeleton.rest_position(B::Head).unwrap(),
    ];
    for (i, p) in cases.iter().enumerate() {
        targets.right_hand.translation = *p;
        targets.head.rotation = Quat::from_rotation_x(std::f32::consts::PI);
        let solved = solver.solve(i as f64 * 0.1, &targets);
        assert!(solved.pose.is_finite(), "case {i}");
    }
}

#[test]
fn spine_respects_its_cone_and_twist_limits() {
    let skeleton = mannequin::skeleton();
    let config = SolverConfig::default();
    let mut solver = BodySolver::new(&skeleton, config);
    for motion in [Motion::HeadTurn, Motion::Crouch, Motion::ReachAcross] {
        solver.reset();
        for frame in 0..=(motion.duration_s() * 90.0) as u32 {
            let t = f64::from(frame) / 90.0;
            let solved = solver.solve(t, &motion.targets(&skeleton, t));
            for bone in [B::Spine, B::Chest, B::UpperChest, B::Neck] {
                let local = solved.pose.rotation(bone);
                let axis = skeleton
                    .offset_from_parent(skeleton.chain_child(bone).unwrap())
                    .normalize_or_zero();
                let twist = crate::geometry::twist_angle(local, axis).abs();
                let (twist_limit, cone) = if bone == B::Neck {
                    (config.neck_twist_limit, config.neck_cone_limit)
                } else {
                    (config.spine_twist_limit, config.spine_cone_limit)
                };
                assert!(
                    twist <= twist_limit + 1e-3,
                    "{} {bone}: twist {twist}",
                    motion.name()
                );
                let bend = (local * axis).dot(axis).clamp(-1.0, 1.0).acos();
                assert!(bend <= cone + 1e-3, "{} {bone}: bend {bend}", motion.name());
            }
            let tilt = (solved.pose.rotation(B::Hips) * Vec3::Y)
                .dot(Vec3::Y)
                .clamp(-1.0, 1.0)
                .acos();
            assert!(
                tilt <= config.pelvis_tilt_limit + 1e-3,
                "{}: pelvis tilt {tilt}",
                motion.name()
            );
        }
    }
}
