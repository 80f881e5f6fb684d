//! The default avatar and a real skinned VRM rendered headless: golden images (rest and
//! posed; transparent and chroma), pixel invariants, and skinning correctness.

mod support;

use glam::{Quat, Vec3};
use image::RgbaImage;
use pliant_avatar::{Avatar, HumanoidBone, Pose};
use pliant_render::offscreen::{OffscreenRenderer, RenderRequest};
use pliant_render::{Background, Camera, CameraFraming, FrameData};

const W: u32 = 320;
const H: u32 = 180;
const KEY: [u8; 3] = [0, 255, 0];

/// A waving pose: left arm raised, right arm down, head tilted, a step forward.
fn demo_pose(avatar: &Avatar) -> Pose {
    let mut pose = avatar.skeleton.rest_pose();
    pose.set_rotation(HumanoidBone::LeftUpperArm, Quat::from_rotation_z(0.9));
    pose.set_rotation(HumanoidBone::LeftLowerArm, Quat::from_rotation_z(0.6));
    pose.set_rotation(HumanoidBone::RightUpperArm, Quat::from_rotation_z(1.2));
    pose.set_rotation(HumanoidBone::Head, Quat::from_rotation_z(-0.2));
    pose.set_rotation(HumanoidBone::LeftUpperLeg, Quat::from_rotation_x(-0.35));
    pose.set_rotation(HumanoidBone::LeftLowerLeg, Quat::from_rotation_x(0.3));
    pose
}

fn render(
    r: &mut OffscreenRenderer,
    avatar: &Avatar,
    model: pliant_render::ModelId,
    request: &RenderRequest,
) -> (RgbaImage, Camera) {
    let frame: FrameData = r.frame_for(model, avatar, request);
    let camera = frame.camera;
    (r.render(&frame).expect("render"), camera)
}

fn silhouette_border_check(chroma: &RgbaImage, transparent: &RgbaImage) {
    let (w, h) = (chroma.width() as i32, chroma.height() as i32);
    let covered = |x: i32, y: i32| {
        x >= 0 && y >= 0 && x < w && y < h && transparent.get_pixel(x as u32, y as u32)[3] > 0
    };
    let mut drawn = 0;
    for (x, y, p) in chroma.enumerate_pixels() {
        let near = (-2..=2).any(|dy| (-2..=2).any(|dx| covered(x as i32 + dx, y as i32 + dy)));
        if !near {
            assert_eq!(
                p.0,
                [KEY[0], KEY[1], KEY[2], 255],
                "pixel {x},{y} outside the silhouette is not the exact key"
            );
        } else if p.0[..3] != KEY {
            drawn += 1;
        }
    }
    assert!(drawn > 1000, "only {drawn} avatar pixels");
}

#[test]
fn default_avatar_rest_pose_transparent() {
    let Some(mut r) = support::offscreen("default_avatar_rest_pose_transparent", W, H) else {
        return;
    };
    let avatar = support::default_avatar();
    let model = r.add_model(&avatar);
    let request = RenderRequest {
        width: W,
        height: H,
        meter_k: Some(5.0),
        ..RenderRequest::default()
    };
    let (image, camera) = render(&mut r, &avatar, model, &request);
    for (x, y) in [(0, 0), (W - 1, 0), (0, H - 1), (W - 1, H - 1)] {
        assert_eq!(image.get_pixel(x, y)[3], 0, "corner {x},{y}");
    }
    let chest = avatar
        .skeleton
        .rest_position(HumanoidBone::Chest)
        .expect("chest");
    let (cx, cy) = camera.project_to_pixel(chest, W, H).expect("in front");
    for dy in -2..=2 {
        for dx in -2..=2 {
            assert_eq!(
                image.get_pixel((cx as i32 + dx) as u32, (cy as i32 + dy) as u32)[3],
                255,
                "avatar centre opaque"
            );
        }
    }
    support::golden::assert_golden("default_rest_transparent", &image);
}

#[test]
fn default_avatar_posed_chroma_is_exact_outside_the_silhouette() {
    let Some(mut r) = support::offscreen(
        "default_avatar_posed_chroma_is_exact_outside_the_silhouette",
        W,
        H,
    ) else {
        return;
    };
    let avatar = support::default_avatar();
    let model = r.add_model(&avatar);
    let node_world = avatar.node_world_matrices(&demo_pose(&avatar));
    let posed = |background| RenderRequest {
        width: W,
        height: H,
        background,
        meter_k: None,
        node_world: Some(node_world.clone()),
        expressions: vec![("happy".into(), 1.0)],
        ..RenderRequest::default()
    };
    let (chroma, _) = render(&mut r, &avatar, model, &posed(Background::Chroma(KEY)));
    let (transparent, _) = render(
        &mut r,
        &avatar,
        model,
        &RenderRequest {
            debug: Default::default(),
            ..posed(Background::Transparent)
        },
    );
    // Blob shadows are part of the transparent image but must not show over the key: compare
    // against the silhouette without them by checking only coverage >= 50 %.
    let solid = RgbaImage::from_fn(W, H, |x, y| {
        let p = transparent.get_pixel(x, y);
        if p[3] >= 128 {
            *p
        } else {
            image::Rgba([0, 0, 0, 0])
        }
    });
    silhouette_border_check(&chroma, &solid);
    support::golden::assert_golden("default_posed_chroma", &chroma);
    support::golden::assert_golden("default_posed_transparent", &transparent);
}

#[test]
fn default_avatar_upper_and_face_framings() {
    let Some(mut r) = support::offscreen("default_avatar_upper_and_face_framings", W, H) else {
        return;
    };
    let avatar = support::default_avatar();
    let model = r.add_model(&avatar);
    let mut coverage = Vec::new();
    for framing in [
        CameraFraming::FullBody,
        CameraFraming::UpperBody,
        CameraFraming::Face,
    ] {
        let request = RenderRequest {
            width: W,
            height: H,
            framing,
            meter_k: None,
            ..RenderRequest::default()
        };
        let (image, _) = render(&mut r, &avatar, model, &request);
        coverage.push(image.pixels().filter(|p| p[3] == 255).count());
        if framing == CameraFraming::Face {
            support::golden::assert_golden("default_face", &image);
        }
    }
    // Closer framings fill more of the frame.
    assert!(
        coverage[0] < coverage[1] && coverage[1] < coverage[2],
        "{coverage:?}"
    );
}

#[test]
fn skinned_vrm_hands_are_where_the_skeleton_says() {
    let test = "skinned_vrm_hands_are_where_the_skeleton_says";
    let Some(path) = pliant_testkit::shared_file(test, "models/Cool_Loops_100AvatarsR2_vrm0.vrm")
    else {
        return;
    };
    let Some(mut r) = support::offscreen(test, W, H) else {
        return;
    };
    let avatar = Avatar::load(&path).expect("load VRM");
    let model = r.add_model(&avatar);
    // Left arm raised 60°, right arm lowered 60°.
    let mut pose = avatar.skeleton.rest_pose();
    pose.set_rotation(HumanoidBone::LeftUpperArm, Quat::from_rotation_z(1.05));
    pose.set_rotation(HumanoidBone::RightUpperArm, Quat::from_rotation_z(1.05));
    let node_world = avatar.node_world_matrices(&pose);
    let request = RenderRequest {
        width: W,
        height: H,
        meter_k: None,
        node_world: Some(node_world.clone()),
        ..RenderRequest::default()
    };
    let (image, camera) = render(&mut r, &avatar, model, &request);
    let covered_near = |p: Vec3| {
        let (x, y) = camera.project_to_pixel(p, W, H).expect("in front");
        (-1..=1).any(|dy| {
            (-1..=1).any(|dx| {
                let (px, py) = (x as i32 + dx, y as i32 + dy);
                px >= 0
                    && py >= 0
                    && (px as u32) < W
                    && (py as u32) < H
                    && image.get_pixel(px as u32, py as u32)[3] > 0
            })
        })
    };
    for hand in [HumanoidBone::LeftHand, HumanoidBone::RightHand] {
        let node = avatar.humanoid.node(hand).expect("hand node");
        let posed = node_world[node].w_axis.truncate();
        let rest = avatar.rest_node_world_matrices()[node].w_axis.truncate();
        assert!((posed - rest).length() > 0.2, "{hand:?} moved by the pose");
        assert!(
            covered_near(posed),
            "{hand:?} at its posed position is drawn"
        );
        assert!(
            !covered_near(rest),
            "{hand:?}'s rest position is empty once the arm moved"
        );
    }
    support::golden::assert_golden("cool_loops_posed", &image);
}

#[test]
fn expressions_morph_the_face() {
    let Some(mut r) = support::offscreen("expressions_morph_the_face", W, H) else {
        return;
    };
    let avatar = support::default_avatar();
    assert!(
        avatar.expression("blink").is_some(),
        "the default avatar has a blink expression"
    );
    let model = r.add_model(&avatar);
    let face = |expressions: Vec<(String, f32)>| RenderRequest {
        width: W,
        height: H,
        framing: CameraFraming::Face,
        meter_k: None,
        expressions,
        ..RenderRequest::default()
    };
    let (neutral, _) = render(&mut r, &avatar, model, &face(Vec::new()));
    let (blink, _) = render(&mut r, &avatar, model, &face(vec![("blink".into(), 1.0)]));
    let (unknown, _) = render(
        &mut r,
        &avatar,
        model,
        &face(vec![("no-such-expression".into(), 1.0)]),
    );
    let differing = |a: &RgbaImage, b: &RgbaImage| {
        a.pixels()
            .zip(b.pixels())
            .filter(|(p, q)| p.0 != q.0)
            .count()
    };
    // Closing the eyes changes the eye region, a few hundred pixels at this size; an unknown
    // name changes nothing.
    assert!(
        differing(&neutral, &blink) > 100,
        "blink changed {} pixels",
        differing(&neutral, &blink)
    );
    assert_eq!(differing(&neutral, &unknown), 0);
}
