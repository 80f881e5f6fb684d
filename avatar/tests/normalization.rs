//! The normalized rig against the files' raw nodes: round trips, facing, posed world matrices.

use glam::{Mat4, Quat, Vec3};
use pliant_avatar::{Avatar, AvatarFormat, HumanoidBone as B};
use pliant_testkit::shared_file;

const SAMPLES: [&str; 4] = [
    "Cool_Loops_100AvatarsR2_vrm0.vrm",
    "VRMC_materials_mtoon_UV_Animation_Test.vrm",
    "VRMC_vrm_expressions_isBinary_Overridden.vrm",
    "debug_robot_vrm1.vrm",
];

fn samples(test: &str) -> Vec<(&'static str, Avatar)> {
    SAMPLES
        .iter()
        .filter_map(|name| {
            let path = shared_file(test, &format!("models/{name}"))?;
            Some((
                *name,
                Avatar::load(&path).unwrap_or_else(|e| panic!("{name}: {e}")),
            ))
        })
        .collect()
}

fn same_rotation(a: Quat, b: Quat, tolerance: f32) -> bool {
    a.dot(b).abs() > 1.0 - tolerance
}

/// World positions of the humanoid nodes straight from the file's TRS chain, turned 180°
/// about Y for VRM 0.x: an independent computation of what the loader should produce.
fn file_world(avatar: &Avatar) -> Vec<Mat4> {
    let turn = if avatar.format == AvatarFormat::Vrm0 {
        Mat4::from_rotation_y(std::f32::consts::PI)
    } else {
        Mat4::IDENTITY
    };
    (0..avatar.nodes.len())
        .map(|mut n| {
            let mut m = avatar.nodes[n].local_matrix();
            while let Some(p) = avatar.nodes[n].parent {
                m = avatar.nodes[p].local_matrix() * m;
                n = p;
            }
            turn * m
        })
        .collect()
}

#[test]
fn rest_pose_round_trips_raw_to_normalized_to_raw() {
    for (name, avatar) in samples("round_trip") {
        let raw = avatar.rest_raw_rotations();
        let hips = avatar.skeleton.rest_position(B::Hips).expect("hips");
        let pose = avatar.normalized_from_raw(&raw, hips);
        for bone in avatar.skeleton.bones() {
            assert!(
                same_rotation(pose.rotation(bone), Quat::IDENTITY, 1e-6),
                "{name}: rest pose is not the normalized identity at {bone}"
            );
        }
        let back = avatar.raw_from_normalized(&pose);
        for (bone, node) in avatar.humanoid.bones() {
            let file = avatar.nodes[node].rotation;
            assert!(
                same_rotation(back[bone.index()], file, 1e-5),
                "{name}: {bone} came back as {:?}, file has {file:?}",
                back[bone.index()]
            );
        }
    }
}

#[test]
fn arbitrary_pose_round_trips_normalized_to_raw_to_normalized() {
    for (name, avatar) in samples("pose_round_trip") {
        let mut pose = avatar.skeleton.rest_pose();
        for (i, bone) in avatar.skeleton.bones().enumerate() {
            let axis = Vec3::new(1.0, (i as f32 * 0.7).sin(), (i as f32 * 1.3).cos())
                .normalize_or(Vec3::X);
            pose.set_rotation(bone, Quat::from_axis_angle(axis, 0.1 + 0.05 * i as f32));
        }
        pose.hips_position += Vec3::new(0.1, -0.2, 0.3);
        let raw = avatar.raw_from_normalized(&pose);
        let back = avatar.normalized_from_raw(&raw, pose.hips_position);
        for bone in avatar.skeleton.bones() {
            assert!(
                same_rotation(back.rotation(bone), pose.rotation(bone), 1e-5),
                "{name}: {bone}"
            );
        }
    }
}

#[test]
fn every_avatar_faces_plus_z() {
    for (name, avatar) in samples("facing") {
        let s = &avatar.skeleton;
        let at = |b| s.rest_position(b).expect("required bone");
        assert!(
            at(B::LeftHand).x > 0.3,
            "{name}: left hand at {}",
            at(B::LeftHand)
        );
        assert!(
            at(B::RightHand).x < -0.3,
            "{name}: right hand at {}",
            at(B::RightHand)
        );
        assert!(at(B::Head).y > at(B::Hips).y, "{name}: head below hips");
        assert!(
            at(B::LeftUpperLeg).x > at(B::RightUpperLeg).x,
            "{name}: legs crossed"
        );
        for (toes, foot) in [(B::LeftToes, B::LeftFoot), (B::RightToes, B::RightFoot)] {
            if let Some(t) = s.rest_position(toes) {
                assert!(
                    t.z > at(foot).z,
                    "{name}: {toes} at {t}, behind its foot {}",
                    at(foot)
                );
            }
        }
    }
}

#[test]
fn vrm0_sample_has_its_hand_turned_from_minus_x() {
    let avatars = samples("vrm0_turn");
    let Some((_, avatar)) = avatars.iter().find(|(n, _)| n.starts_with("Cool_Loops")) else {
        return;
    };
    let hand = avatar.skeleton.rest_position(B::LeftHand).expect("hand");
    // The file has the left hand at x = -0.81 (faces -Z); ours has it at +0.81.
    assert!((hand.x - 0.81).abs() < 0.01, "{hand}");
}

#[test]
fn rest_node_world_matrices_match_the_file() {
    for (name, avatar) in samples("rest_world") {
        let expected = file_world(&avatar);
        let posed = avatar.node_world_matrices(&avatar.skeleton.rest_pose());
        let rest = avatar.rest_node_world_matrices();
        for n in 0..avatar.nodes.len() {
            for got in [posed[n], rest[n]] {
                assert!(
                    got.abs_diff_eq(expected[n], 1e-4),
                    "{name}: node {n} ({}) world {got:?} != {:?}",
                    avatar.nodes[n].name,
                    expected[n]
                );
            }
        }
        for (bone, node) in avatar.humanoid.bones() {
            let p = posed[node].w_axis.truncate();
            let r = avatar.skeleton.rest_position(bone).expect("present");
            assert!((p - r).length() < 1e-4, "{name}: {bone}");
        }
    }
}

#[test]
fn lowering_the_left_upper_arm_brings_the_hand_below_the_shoulder() {
    for (name, avatar) in samples("posed") {
        let mut pose = avatar.skeleton.rest_pose();
        pose.set_rotation(
            B::LeftUpperArm,
            Quat::from_rotation_z(-std::f32::consts::FRAC_PI_2),
        );
        let world = avatar.node_world_matrices(&pose);
        let node = |b| avatar.humanoid.node(b).expect("required bone");
        let shoulder = world[node(B::LeftUpperArm)].w_axis.truncate();
        let hand = world[node(B::LeftHand)].w_axis.truncate();
        let arm = avatar.skeleton.rest_position(B::LeftHand).expect("hand")
            - avatar.skeleton.rest_position(B::LeftUpperArm).expect("arm");
        assert!(
            hand.y < shoulder.y - 0.8 * arm.length(),
            "{name}: hand {hand}, shoulder {shoulder}"
        );
        assert!(
            (hand.x - shoulder.x).abs() < 0.2 * arm.length(),
            "{name}: hand {hand}, shoulder {shoulder}"
        );
        // The raw skeleton agrees with the normalized FK.
        let fk = avatar.skeleton.world_transforms(&pose);
        for (bone, n) in avatar.humanoid.bones() {
            let d = (world[n].w_axis.truncate() - fk[bone.index()].translation).length();
            assert!(d < 1e-4, "{name}: {bone} is {d} m from the normalized FK");
        }
        // The right arm did not move.
        let rest = avatar.rest_node_world_matrices();
        let right = node(B::RightHand);
        assert!(world[right].abs_diff_eq(rest[right], 1e-5), "{name}");
    }
}

#[test]
fn moving_the_hips_moves_the_whole_avatar() {
    for (name, avatar) in samples("hips") {
        let mut pose = avatar.skeleton.rest_pose();
        let shift = Vec3::new(0.5, 0.1, -0.25);
        pose.hips_position += shift;
        let world = avatar.node_world_matrices(&pose);
        let rest = avatar.rest_node_world_matrices();
        let head = avatar.humanoid.node(B::Head).expect("head");
        let moved = world[head].w_axis.truncate() - rest[head].w_axis.truncate();
        assert!(
            (moved - shift).length() < 1e-4,
            "{name}: head moved by {moved}"
        );
    }
}

#[test]
fn skinned_rest_vertices_sit_on_their_bones() {
    let avatars = samples("rest_vertices");
    let Some((_, avatar)) = avatars.iter().find(|(n, _)| n.starts_with("Cool_Loops")) else {
        return;
    };
    let by_bone = avatar.rest_vertices_by_bone();
    let total: usize = by_bone.iter().map(Vec::len).sum();
    let vertices: usize = avatar.meshes[0]
        .primitives
        .iter()
        .map(|p| p.positions.len())
        .sum();
    assert!(
        total > vertices * 9 / 10,
        "{total} of {vertices} vertices assigned"
    );
    let head: &Vec<Vec3> = &by_bone[B::Head.index()];
    assert!(!head.is_empty());
    let head_joint = avatar.skeleton.rest_position(B::Head).expect("head");
    let mean = head.iter().copied().sum::<Vec3>() / head.len() as f32;
    assert!(
        mean.y > head_joint.y - 0.05,
        "head vertices centred at {mean}, head joint {head_joint}"
    );
    let left_hand = &by_bone[B::LeftHand.index()];
    assert!(
        !left_hand.is_empty() && left_hand.iter().all(|v| v.x > 0.4),
        "left hand vertices must be at +X"
    );
    // Skinned at rest = the joint matrices at rest reproduce the mesh in our world: the
    // mesh's bounding box has the head at the top.
    let max_y = by_bone
        .iter()
        .flatten()
        .map(|v| v.y)
        .fold(f32::MIN, f32::max);
    assert!(
        max_y > head_joint.y && max_y < head_joint.y + 0.5,
        "{max_y}"
    );
}
