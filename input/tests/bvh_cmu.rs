//! The shared CMU walk (subject 131, trial 01) parsed and retargeted onto the default avatar.

use pliant_avatar::{HumanoidBone, mannequin};
use pliant_input::TrackingSource;
use pliant_input::bvh::{Bvh, BvhPlayer, RetargetOptions, retarget};
use pliant_testkit::shared_file;

const FILE: &str = "mocap/cmu_131_01_start_walk_stop.bvh";

#[test]
fn cmu_walk_parses_with_the_documented_shape() {
    let Some(path) = shared_file("cmu_walk_parses_with_the_documented_shape", FILE) else {
        return;
    };
    let bvh = Bvh::parse(&std::fs::read_to_string(&path).expect("readable")).expect("parses");
    assert_eq!(bvh.frame_count(), 994);
    assert!((bvh.fps() - 120.0).abs() < 0.01, "{}", bvh.fps());
    assert_eq!(bvh.joints.len(), 31);
    assert_eq!(bvh.channel_count, 96);
    // Root travel in the source, CMU units → metres: the documented 2.59 m.
    let hips = bvh.joint_index("Hips").expect("hips");
    let scale = pliant_input::bvh::detect_unit_scale(&bvh);
    assert!((scale - 0.056_444).abs() < 1e-6, "detected {scale}");
    let first = bvh.world_transforms(Some(0), scale)[hips].translation;
    let last = bvh.world_transforms(Some(993), scale)[hips].translation;
    let travel = (last - first).length();
    assert!((travel - 2.59).abs() < 0.05, "{travel}");
}

#[test]
fn cmu_walk_retargets_forward_on_the_floor() {
    let Some(path) = shared_file("cmu_walk_retargets_forward_on_the_floor", FILE) else {
        return;
    };
    let bvh = Bvh::parse(&std::fs::read_to_string(&path).expect("readable")).expect("parses");
    let skeleton = mannequin::skeleton();
    let clip = retarget(&bvh, &skeleton, RetargetOptions::default()).expect("retargets");
    assert_eq!(clip.frames.len(), 994);
    assert!(clip.frames.iter().all(|p| p.is_finite()), "no NaN");
    let ratio = clip.height_ratio;
    assert!((0.8..1.3).contains(&ratio), "hips height ratio {ratio}");
    // Forward is +Z for our avatar: the hips travel ≈ 2.6 m × ratio along it.
    let start = clip.frames[0].hips_position;
    let end = clip.frames[993].hips_position;
    let forward = end.z - start.z;
    let expected = 2.59 * ratio;
    assert!(
        (forward - expected).abs() < 0.1 * expected,
        "forward {forward}, expected {expected}"
    );
    assert!(
        (end.x - start.x).abs() < 0.3 * forward,
        "mostly straight: {start} → {end}"
    );
    // Feet stay near the floor: per frame the lower foot joint is within a few cm of the
    // rest ankle height, and neither foot sinks below the floor.
    let rest_ankle = skeleton
        .rest_position(HumanoidBone::LeftFoot)
        .expect("foot")
        .y;
    let mut worst_low = f32::INFINITY;
    let mut worst_high = f32::NEG_INFINITY;
    for pose in &clip.frames {
        let world = skeleton.world_transforms(pose);
        let y = |b: HumanoidBone| world[b.index()].translation.y;
        let lower = y(HumanoidBone::LeftFoot).min(y(HumanoidBone::RightFoot));
        worst_low = worst_low.min(lower);
        worst_high = worst_high.max(lower);
        let toes = y(HumanoidBone::LeftToes).min(y(HumanoidBone::RightToes));
        assert!(toes > -0.06, "toes {toes} below the floor");
    }
    assert!(worst_low > rest_ankle - 0.06, "a foot sank to {worst_low}");
    assert!(
        worst_high < rest_ankle + 0.08,
        "both feet off the floor: {worst_high}"
    );
    // The limbs and spine are mapped.
    for bone in [
        HumanoidBone::Hips,
        HumanoidBone::Spine,
        HumanoidBone::Chest,
        HumanoidBone::Neck,
        HumanoidBone::Head,
        HumanoidBone::LeftUpperArm,
        HumanoidBone::RightLowerArm,
        HumanoidBone::LeftHand,
        HumanoidBone::LeftUpperLeg,
        HumanoidBone::RightLowerLeg,
        HumanoidBone::LeftFoot,
        HumanoidBone::RightToes,
    ] {
        assert!(clip.mapping.joint(bone).is_some(), "{bone} unmapped");
    }
    // Playback: the player shows the file's frames at 120 fps.
    let mut player = BvhPlayer::new(clip.clone(), skeleton, "cmu");
    player.frame_at(0.0);
    let frame = player.frame_at(1.0).expect("frame");
    assert_eq!(player.frame_index(), 120);
    assert_eq!(frame.body.as_ref(), Some(&clip.frames[120]));
}

#[test]
fn damaged_copies_of_the_cmu_walk_fail_clearly() {
    use pliant_input::bvh::BvhErrorKind;
    let Some(path) = shared_file("damaged_copies_of_the_cmu_walk_fail_clearly", FILE) else {
        return;
    };
    let text = std::fs::read_to_string(&path).expect("readable");
    // Truncated mid-file: a frame line is cut short.
    let truncated = &text[..text.len() / 2];
    let e = Bvh::parse(truncated).expect_err("truncated");
    assert!(
        matches!(
            e.kind,
            BvhErrorKind::FrameLength { .. } | BvhErrorKind::MissingFrames { .. }
        ),
        "{e}"
    );
    // A CHANNELS count that does not match the names listed.
    let fewer = text.replacen("CHANNELS 6 Xposition", "CHANNELS 5 Xposition", 1);
    let e = Bvh::parse(&fewer).expect_err("channel count");
    assert!(e.to_string().contains("CHANNELS declares 5"), "{e}");
    // A non-numeric value in the motion block names its line.
    let line = text
        .lines()
        .position(|l| l.starts_with("Frame Time"))
        .expect("motion")
        + 2;
    let mut lines: Vec<&str> = text.lines().collect();
    let damaged_line = lines[line - 1].replacen("0.0000", "zero", 1);
    lines[line - 1] = &damaged_line;
    let e = Bvh::parse(&lines.join("\n")).expect_err("non-numeric");
    assert_eq!(e.line, line);
    assert!(matches!(e.kind, BvhErrorKind::BadNumber { .. }), "{e}");
}
