//! Every member of the mannequin's variant family goes through the normal loader and comes
//! out as the body it claims to be: height, head size, arm angle, bones, a skin whose rest
//! pose is the mesh as written, and — for rotated rest frames — exactly the default's
//! normalized rig and posed mesh.

use std::sync::OnceLock;

use glam::{Quat, Vec3};
use pliant_avatar::mannequin::{self, DEFAULT_VRM, RestStyle, Variant};
use pliant_avatar::spring_bone::ColliderShape;
use pliant_avatar::spring_bone_sim::SpringBoneSim;
use pliant_avatar::{Avatar, AvatarFormat, HumanoidBone as B, Pose, Skeleton};

/// The family, generated and loaded once for all tests.
fn family() -> &'static [(Variant, Avatar)] {
    static FAMILY: OnceLock<Vec<(Variant, Avatar)>> = OnceLock::new();
    FAMILY.get_or_init(|| {
        Variant::family()
            .into_iter()
            .map(|v| (v.clone(), load(&v)))
            .collect()
    })
}

fn load(variant: &Variant) -> Avatar {
    Avatar::from_slice(&mannequin::generate_vrm(variant))
        .unwrap_or_else(|e| panic!("{} does not load: {e}", variant.name()))
}

fn member(name: &str) -> &'static Avatar {
    family()
        .iter()
        .find(|(v, _)| v.name() == name)
        .map(|(_, a)| a)
        .unwrap_or_else(|| panic!("no family member {name}"))
}

/// Skinned vertex positions of every primitive, in order, for a normalized pose.
fn skinned(avatar: &Avatar, pose: &Pose) -> Vec<Vec3> {
    let node_world = avatar.node_world_matrices(pose);
    let mut out = Vec::new();
    for instance in &avatar.mesh_instances {
        let joint_matrices = avatar.joint_matrices(instance.skin.unwrap_or(0), &node_world);
        for primitive in &avatar.meshes[instance.mesh].primitives {
            for ((p, joints), weights) in primitive
                .positions
                .iter()
                .zip(&primitive.joints)
                .zip(&primitive.weights)
            {
                let mut v = Vec3::ZERO;
                for (&j, &w) in joints.iter().zip(weights) {
                    v += w * joint_matrices[j as usize].transform_point3(*p);
                }
                out.push(v);
            }
        }
    }
    out
}

/// Every written vertex position, in the same order as [`skinned`].
fn written(avatar: &Avatar) -> Vec<Vec3> {
    avatar
        .mesh_instances
        .iter()
        .flat_map(|i| &avatar.meshes[i.mesh].primitives)
        .flat_map(|p| p.positions.iter().copied())
        .collect()
}

/// The largest distance between corresponding points of two equally long lists.
fn farthest(a: &[Vec3], b: &[Vec3]) -> f32 {
    assert_eq!(a.len(), b.len(), "point counts");
    a.iter()
        .zip(b)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f32::max)
}

/// Bounds `(min, max)` of the rest vertices a bone dominates.
fn bone_bounds(avatar: &Avatar, bone: B) -> (Vec3, Vec3) {
    let by_bone = avatar.rest_vertices_by_bone();
    let vertices = &by_bone[bone.index()];
    assert!(!vertices.is_empty(), "no vertices for {bone}");
    vertices.iter().fold(
        (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN)),
        |(lo, hi), &p| (lo.min(p), hi.max(p)),
    )
}

fn rest(avatar: &Avatar, bone: B) -> Vec3 {
    avatar
        .skeleton
        .rest_position(bone)
        .unwrap_or_else(|| panic!("no {bone}"))
}

#[test]
fn default_variant_is_the_committed_asset() {
    assert!(mannequin::generate_vrm(&Variant::default_avatar()) == DEFAULT_VRM);
    assert_eq!(Variant::family()[0], Variant::default_avatar());
    assert_eq!(Variant::default(), Variant::default_avatar());
}

#[test]
fn every_member_loads_cleanly_with_its_bones() {
    assert!(family().len() >= 9);
    for (variant, avatar) in family() {
        let name = variant.name();
        assert_eq!(avatar.format, AvatarFormat::Vrm1, "{name}");
        assert!(avatar.warnings.is_empty(), "{name}: {:?}", avatar.warnings);
        let bones: Vec<B> = avatar.skeleton.bones().collect();
        if variant.optional_bones {
            assert_eq!(bones.len(), 22, "{name}");
        } else {
            assert_eq!(bones, B::required().collect::<Vec<_>>(), "{name}");
            let optional = mannequin::skeleton()
                .bones()
                .filter(|b| !b.is_required())
                .count();
            assert_eq!(optional, 7, "chest, upperChest, neck, shoulders, toes");
            assert_eq!(avatar.humanoid.len(), 15, "{name}");
            assert_eq!(avatar.skeleton.parent(B::Head), Some(B::Spine), "{name}");
            assert_eq!(avatar.skeleton.parent(B::LeftUpperArm), Some(B::Spine));
        }
        let joint_count = avatar.skins[0].joints.len();
        assert_eq!(joint_count, bones.len() + 4, "{name}: bones + ponytail");
        assert_eq!(avatar.spring_chains.len(), 1, "{name}");
        assert_eq!(avatar.spring_colliders.len(), 2, "{name}");
        for primitive in avatar.meshes.iter().flat_map(|m| &m.primitives) {
            for (joints, weights) in primitive.joints.iter().zip(&primitive.weights) {
                assert!(joints.iter().all(|&j| (j as usize) < joint_count), "{name}");
                assert!((weights.iter().sum::<f32>() - 1.0).abs() < 1e-4, "{name}");
            }
        }
    }
}

#[test]
fn heights_scale_the_whole_body() {
    let default = member("default");
    let neck_y = rest(default, B::Neck).y;
    let default_height = default.height();
    assert!((1.6..1.7).contains(&default_height), "{default_height}");
    for (variant, avatar) in family() {
        let k = variant.height_m / mannequin::DEFAULT_HEIGHT_M;
        let s = variant.head_scale;
        // The head grows about the neck; the top of the hair is all head.
        let expected = k * (neck_y + s * (default_height - neck_y));
        let height = avatar.height();
        assert!(
            (height / expected - 1.0).abs() < 0.02,
            "{}: {height} m, expected {expected} m",
            variant.name()
        );
        let skeleton_height = avatar.skeleton.height();
        // The skeleton's estimate needs a neck to size the head.
        if s == 1.0 && variant.optional_bones {
            let want = k * default.skeleton.height();
            assert!(
                (skeleton_height / want - 1.0).abs() < 0.02,
                "{}",
                variant.name()
            );
        }
        let feet = rest(avatar, B::LeftFoot).y;
        assert!((feet / rest(default, B::LeftFoot).y - k).abs() < 1e-3);
    }
    let short = member("h090");
    let tall = member("h200");
    for bone in default.skeleton.bones() {
        let p = rest(default, bone);
        assert!((rest(short, bone) - p * 0.5625).length() < 1e-5, "{bone}");
        assert!((rest(tall, bone) - p * 1.25).length() < 1e-5, "{bone}");
    }
}

#[test]
fn rest_skin_is_the_written_mesh_and_sane() {
    for (variant, avatar) in family() {
        let name = variant.name();
        let height = avatar.height();
        let rest_pose = avatar.skeleton.rest_pose();
        let at_rest = skinned(avatar, &rest_pose);
        let mesh = written(avatar);
        let worst = farthest(&at_rest, &mesh);
        assert!(worst < 1e-4 * height, "{name}: bind pose off by {worst} m");
        let by_bone = avatar.rest_vertices_by_bone();
        for bone in avatar.skeleton.bones() {
            let vertices = &by_bone[bone.index()];
            assert!(!vertices.is_empty(), "{name}: no vertices for {bone}");
            for p in vertices {
                assert!(p.is_finite(), "{name}");
                assert!(
                    p.x.abs() < height && p.z.abs() < 0.5 * height,
                    "{name}: {p}"
                );
                assert!((-1e-4..height + 1e-4).contains(&p.y), "{name}: {p}");
            }
        }
        for bone in B::ALL.iter().filter(|&&b| !avatar.skeleton.has(b)) {
            assert!(by_bone[bone.index()].is_empty(), "{name}: {bone}");
        }
    }
}

#[test]
fn chibi_head_is_twice_as_large_and_sits_on_the_neck() {
    for (plain, chibi) in [("default", "head2x"), ("h090", "h090-head2x")] {
        let (plain, chibi) = (member(plain), member(chibi));
        let (lo, hi) = bone_bounds(plain, B::Head);
        let (chibi_lo, chibi_hi) = bone_bounds(chibi, B::Head);
        let ratio = (chibi_hi - chibi_lo) / (hi - lo);
        for r in ratio.to_array() {
            assert!((r - 2.0).abs() < 0.1, "head size ratio {ratio}");
        }
        // Head bone twice as far from the neck, the head's underside between the two joints.
        let neck = rest(chibi, B::Neck);
        let head = rest(chibi, B::Head);
        let plain_offset = rest(plain, B::Head) - rest(plain, B::Neck);
        assert!(((head - neck) - plain_offset * 2.0).length() < 1e-5);
        assert!(((chibi_lo.x + chibi_hi.x) / 2.0).abs() < 1e-3);
        // The chin (the ponytail behind also counts as head) hangs between the two joints.
        let chin = chibi.rest_vertices_by_bone()[B::Head.index()]
            .iter()
            .filter(|p| p.z > 0.0)
            .map(|p| p.y)
            .fold(f32::MAX, f32::min);
        assert!(neck.y < chin && chin < head.y, "chin {chin}, {neck} {head}");
        // Below the neck nothing changed.
        assert!((rest(chibi, B::LeftHand) - rest(plain, B::LeftHand)).length() < 1e-5);
        let head_node = chibi.humanoid.node(B::Head).expect("head");
        let sphere = chibi.spring_colliders.iter().find(|c| c.node == head_node);
        let plain_head = plain.humanoid.node(B::Head).expect("head");
        let plain_sphere = plain.spring_colliders.iter().find(|c| c.node == plain_head);
        match (sphere.map(|c| &c.shape), plain_sphere.map(|c| &c.shape)) {
            (
                Some(ColliderShape::Sphere { radius, .. }),
                Some(ColliderShape::Sphere { radius: plain, .. }),
            ) => assert!((*radius / *plain - 2.0).abs() < 1e-4),
            other => panic!("head colliders {other:?}"),
        }
    }
}

#[test]
fn a_pose_lowers_the_arms_45_degrees() {
    for name in ["apose", "apose-rotated-required-bones"] {
        let avatar = member(name);
        for (upper, lower, hand) in [
            (B::LeftUpperArm, B::LeftLowerArm, B::LeftHand),
            (B::RightUpperArm, B::RightLowerArm, B::RightHand),
        ] {
            let arm = rest(avatar, hand) - rest(avatar, upper);
            let down = (-arm.y).atan2(arm.x.abs()).to_degrees();
            assert!((down - 45.0).abs() < 1.0, "{name} {hand}: {down}°");
            assert!(arm.z.abs() < 1e-5);
            let forearm = rest(avatar, hand) - rest(avatar, lower);
            assert!(
                arm.normalize_or_zero().dot(forearm.normalize_or_zero()) > 0.9999,
                "{name}"
            );
            // The hand's mesh went down with it.
            let (lo, hi) = bone_bounds(avatar, hand);
            let centre = (lo + hi) / 2.0;
            assert!(
                (centre - rest(avatar, hand)).length() < 0.1,
                "{name} {hand}"
            );
        }
        let upper = avatar.humanoid.node(B::LeftUpperArm).expect("upper arm");
        assert!(avatar.nodes[upper].rotation.angle_between(Quat::IDENTITY) > 0.5);
    }
    let t_pose = member("default");
    let a_pose = member("apose");
    assert!(
        (rest(a_pose, B::LeftUpperArm) - rest(t_pose, B::LeftUpperArm)).length() < 1e-6,
        "the shoulder joint stays"
    );
    assert_eq!(Variant::family()[4].rest, RestStyle::APose);
}

/// A pose that moves every chain: hips shifted, spine bent, head turned, arms raised and
/// bent, a knee bent, toes curled.
fn test_pose(avatar: &Avatar) -> Pose {
    let mut pose = avatar.skeleton.rest_pose();
    pose.hips_position += Vec3::new(0.05, -0.1, 0.02);
    let turns = [
        (B::Hips, Quat::from_rotation_y(0.3)),
        (B::Spine, Quat::from_rotation_x(0.25)),
        (B::Chest, Quat::from_rotation_z(0.1)),
        (B::Neck, Quat::from_rotation_x(-0.2)),
        (B::Head, Quat::from_rotation_y(0.6)),
        (B::LeftShoulder, Quat::from_rotation_z(0.2)),
        (B::LeftUpperArm, Quat::from_rotation_z(0.9)),
        (B::LeftLowerArm, Quat::from_rotation_y(1.1)),
        (B::RightUpperArm, Quat::from_rotation_x(-0.7)),
        (B::RightHand, Quat::from_rotation_z(0.5)),
        (B::LeftUpperLeg, Quat::from_rotation_x(-0.8)),
        (B::LeftLowerLeg, Quat::from_rotation_x(1.2)),
        (B::RightToes, Quat::from_rotation_x(0.4)),
    ];
    for (bone, turn) in turns {
        pose.set_rotation(bone, turn);
    }
    pose
}

/// The same bones, parents and rest positions (those times `scale`), to float rounding.
fn assert_same_rig(got: &Skeleton, want: &Skeleton, scale: f32) {
    assert_eq!(
        got.bones().collect::<Vec<_>>(),
        want.bones().collect::<Vec<_>>()
    );
    for bone in want.bones() {
        assert_eq!(got.parent(bone), want.parent(bone), "{bone}");
        let (g, w) = (got.rest_position(bone), want.rest_position(bone));
        let d = g.zip(w).map_or(f32::MAX, |(g, w)| (g - w * scale).length());
        assert!(d < 1e-5, "{bone}: {g:?} vs {w:?} x {scale}");
    }
}

#[test]
fn rotated_rest_frames_normalize_to_the_default() {
    let default = member("default");
    let rotated = member("rotated");
    for &n in &rotated.skins[0].joints {
        let turn = rotated.nodes[n].rotation.angle_between(Quat::IDENTITY);
        assert!(
            turn > 0.1,
            "node {} rest rotation {turn} rad",
            rotated.nodes[n].name
        );
    }
    assert_same_rig(&rotated.skeleton, &default.skeleton, 1.0);
    // The same normalized pose gives the same mesh: VRM 1.0 normalization undid the frames.
    let pose = test_pose(default);
    let want = skinned(default, &pose);
    let got = skinned(rotated, &pose);
    let worst = farthest(&want, &got);
    assert!(worst < 2e-4, "posed meshes differ by {worst} m");
    // Raw rotations round-trip through the normalized pose.
    let raw = rotated.raw_from_normalized(&pose);
    let back = rotated.normalized_from_raw(&raw, pose.hips_position);
    for bone in rotated.skeleton.bones() {
        let d = back.rotation(bone).angle_between(pose.rotation(bone));
        assert!(d < 1e-3, "{bone}: {d}");
    }
    // Colliders sit where the default's do.
    let world = |avatar: &Avatar| -> Vec<Vec3> {
        let rest = avatar.rest_node_world_matrices();
        avatar
            .spring_colliders
            .iter()
            .map(|c| match &c.shape {
                ColliderShape::Sphere { offset, .. } | ColliderShape::Capsule { offset, .. } => {
                    rest[c.node].transform_point3(*offset)
                }
            })
            .collect()
    };
    for (a, b) in world(default).iter().zip(world(rotated)) {
        assert!((*a - b).length() < 1e-5, "{a} vs {b}");
    }
}

#[test]
fn rotated_rest_matches_its_unrotated_twin_up_to_scale() {
    let twin = Variant::default_avatar()
        .with_rest(RestStyle::APose)
        .with_optional_bones(false);
    let plain = load(&twin);
    let rotated = member("apose-rotated-required-bones");
    assert_same_rig(&rotated.skeleton, &plain.skeleton, 1.0);
    let tall = load(
        &Variant::default_avatar()
            .with_height(2.0)
            .with_rotated_rest(true),
    );
    assert_same_rig(&tall.skeleton, &member("default").skeleton, 1.25);
    let pose = test_pose(&plain);
    let worst = farthest(&skinned(&plain, &pose), &skinned(rotated, &pose));
    assert!(worst < 2e-4, "{worst}");
}

#[test]
fn rotated_rest_ponytail_swings_like_the_default() {
    let tails = |avatar: &Avatar| -> Vec<Vec3> {
        let mut sim = SpringBoneSim::new(avatar);
        let mut pose = test_pose(member("default"));
        let mut tails = Vec::new();
        for frame in 0..90 {
            let t = frame as f32 / 60.0;
            pose.set_rotation(B::Head, Quat::from_rotation_y(0.8 * (4.0 * t).sin()));
            let mut world = avatar.node_world_matrices(&pose);
            sim.step(1.0 / 60.0, &mut world);
            tails.extend(sim.tails_in_world());
        }
        tails
    };
    let want = tails(member("default"));
    let got = tails(member("rotated"));
    let worst = farthest(&want, &got);
    assert!(worst < 1e-3, "ponytail tails differ by {worst} m");
}

#[test]
fn clamped_extremes_still_load() {
    for (height, head) in [(0.01, 0.01), (100.0, 100.0), (f32::NAN, f32::INFINITY)] {
        let variant = Variant::default_avatar()
            .with_height(height)
            .with_head_scale(head)
            .with_rest(RestStyle::APose)
            .with_rotated_rest(true);
        let avatar = load(&variant);
        assert!(
            avatar.warnings.is_empty(),
            "{}: {:?}",
            variant.name(),
            avatar.warnings
        );
        assert!(avatar.height().is_finite() && avatar.height() > 0.2);
    }
}

#[test]
fn family_is_written_to_a_folder() {
    let dir = std::env::temp_dir().join(format!("pliant-family-{}", std::process::id()));
    let paths = mannequin::write_family(&dir).expect("write the family");
    assert_eq!(paths.len(), Variant::family().len());
    let first = std::fs::read(&paths[0]).expect("read back");
    assert!(first == DEFAULT_VRM);
    assert!(paths[3].ends_with("mannequin-head2x.vrm"), "{:?}", paths[3]);
    let _ = std::fs::remove_dir_all(&dir);
}
