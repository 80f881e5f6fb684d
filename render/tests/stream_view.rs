//! Stream-view invariants on real pixels: transparent and chroma backgrounds, the meter,
//! gift objects (rendered headless; skipped without an adapter unless PLIANT_REQUIRE_ALL=1).

mod support;

use glam::{Mat4, Quat, Vec3, Vec4};
use image::RgbaImage;
use pliant_render::meter::{MeterLayout, TRACK_COLOR};
use pliant_render::{
    AvatarFrame, Background, Camera, FrameData, GiftMesh, GiftObject, MeterConfig,
};

const W: u32 = 320;
const H: u32 = 180;
const KEY: [u8; 3] = [0, 255, 0];

fn objects_camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 0.9, 3.2),
        target: Vec3::new(0.0, 0.45, 0.0),
        ..Camera::default()
    }
}

fn gift_objects() -> Vec<GiftObject> {
    let mut tilted = GiftObject::new(
        GiftMesh::Box,
        Vec3::new(-0.75, 0.25, 0.0),
        Vec3::splat(0.4),
        Vec4::new(0.9, 0.25, 0.3, 1.0),
    );
    tilted.world_from_object = Mat4::from_rotation_translation(
        Quat::from_rotation_y(0.6) * Quat::from_rotation_x(0.3),
        Vec3::new(-0.75, 0.3, 0.0),
    );
    vec![
        tilted,
        GiftObject::new(
            GiftMesh::Ball,
            Vec3::new(0.0, 0.6, 0.0),
            Vec3::splat(0.4),
            Vec4::new(0.25, 0.55, 0.95, 1.0),
        ),
        GiftObject::new(
            GiftMesh::TenTonWeight,
            Vec3::new(0.75, 0.3, 0.0),
            Vec3::new(0.6, 0.6, 0.4),
            Vec4::new(0.5, 0.5, 0.53, 1.0),
        ),
    ]
}

fn objects_frame(background: Background, shadows: bool) -> FrameData {
    let mut objects = gift_objects();
    for o in &mut objects {
        o.shadow = shadows;
    }
    FrameData {
        camera: objects_camera(),
        background,
        objects,
        ..FrameData::default()
    }
}

/// Pixels within `radius` of any pixel with alpha > 0.
fn dilated_silhouette(transparent: &RgbaImage, radius: i32) -> Vec<bool> {
    let (w, h) = (transparent.width() as i32, transparent.height() as i32);
    let mut mask = vec![false; (w * h) as usize];
    for (x, y, p) in transparent.enumerate_pixels() {
        if p[3] == 0 {
            continue;
        }
        for dy in -radius..=radius {
            for dx in -radius..=radius {
                let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                if nx >= 0 && ny >= 0 && nx < w && ny < h {
                    mask[(ny * w + nx) as usize] = true;
                }
            }
        }
    }
    mask
}

/// Every pixel outside the silhouette (grown by its 2-pixel border) is exactly the key, and
/// inside it the objects really are drawn (not the key).
fn assert_chroma_exact(chroma: &RgbaImage, transparent: &RgbaImage) {
    let mask = dilated_silhouette(transparent, 2);
    let mut inside_not_key = 0;
    for (i, p) in chroma.pixels().enumerate() {
        if !mask[i] {
            assert_eq!(
                p.0,
                [KEY[0], KEY[1], KEY[2], 255],
                "pixel {} {} is not the exact key",
                i as u32 % chroma.width(),
                i as u32 / chroma.width()
            );
        } else if transparent.as_raw()[i * 4 + 3] == 255 && p.0[..3] != KEY {
            inside_not_key += 1;
        }
    }
    assert!(
        inside_not_key > 500,
        "only {inside_not_key} silhouette pixels drawn"
    );
}

#[test]
fn transparent_background_is_clear_around_opaque_objects() {
    let Some(mut r) = support::offscreen(
        "transparent_background_is_clear_around_opaque_objects",
        W,
        H,
    ) else {
        return;
    };
    let image = r
        .render(&objects_frame(Background::Transparent, true))
        .expect("render");
    for (x, y) in [(0, 0), (W - 1, 0), (0, H - 1), (W - 1, H - 1)] {
        assert_eq!(image.get_pixel(x, y)[3], 0, "corner {x},{y}");
    }
    // The ball's centre projects to an opaque pixel.
    let (bx, by) = objects_camera()
        .project_to_pixel(Vec3::new(0.0, 0.6, 0.0), W, H)
        .unwrap();
    assert_eq!(image.get_pixel(bx as u32, by as u32)[3], 255);
    // Blob shadows under the objects are partly transparent black.
    let (sx, sy) = objects_camera()
        .project_to_pixel(Vec3::new(0.0, 0.0, 0.0), W, H)
        .unwrap();
    let shadow = image.get_pixel(sx as u32, sy as u32);
    assert!(
        shadow[3] > 10 && shadow[3] < 200 && shadow[0] == 0,
        "shadow pixel {shadow:?}"
    );
    support::golden::assert_golden("objects_transparent", &image);
}

#[test]
fn chroma_key_is_exact_outside_the_object_silhouettes() {
    let Some(mut r) =
        support::offscreen("chroma_key_is_exact_outside_the_object_silhouettes", W, H)
    else {
        return;
    };
    // Shadows stay on: over a key they must vanish entirely.
    let chroma = r
        .render(&objects_frame(Background::Chroma(KEY), true))
        .expect("render");
    let silhouette = r
        .render(&objects_frame(Background::Transparent, false))
        .expect("render");
    assert_chroma_exact(&chroma, &silhouette);
    support::golden::assert_golden("objects_chroma", &chroma);
}

#[test]
fn image_background_fills_the_frame() {
    let Some(mut r) = support::offscreen("image_background_fills_the_frame", W, H) else {
        return;
    };
    let backdrop = RgbaImage::from_fn(64, 64, |x, _| {
        image::Rgba([if x < 32 { 200 } else { 20 }, 40, 90, 255])
    });
    r.renderer
        .set_background_image(&r.gpu.device, &r.gpu.queue, &backdrop);
    let image = r
        .render(&FrameData {
            background: Background::Image,
            ..FrameData::default()
        })
        .expect("render");
    let left = image.get_pixel(5, H / 2);
    let right = image.get_pixel(W - 5, H / 2);
    assert!(left[3] == 255 && right[3] == 255);
    assert!(
        (left[0] as i32 - 200).abs() <= 2 && (right[0] as i32 - 20).abs() <= 2,
        "{left:?} {right:?}"
    );
}

#[test]
fn billboard_shows_the_item_image_facing_the_camera() {
    let Some(mut r) = support::offscreen("billboard_shows_the_item_image_facing_the_camera", W, H)
    else {
        return;
    };
    // A red-over-blue item image.
    let item = RgbaImage::from_fn(32, 32, |_, y| {
        if y < 16 {
            image::Rgba([255, 0, 0, 255])
        } else {
            image::Rgba([0, 0, 255, 255])
        }
    });
    let id = r
        .renderer
        .add_item_texture(&r.gpu.device, &r.gpu.queue, &item);
    let camera = Camera {
        eye: Vec3::new(2.0, 1.0, 2.5),
        target: Vec3::new(0.0, 1.0, 0.0),
        ..Camera::default()
    };
    // Its own transform faces +X; the billboard must turn to the camera anyway.
    let mut billboard = GiftObject::new(
        GiftMesh::Billboard(id),
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.8, 0.8, 0.0),
        Vec4::ONE,
    );
    billboard.world_from_object =
        Mat4::from_rotation_translation(Quat::from_rotation_y(1.57), Vec3::new(0.0, 1.0, 0.0));
    let frame = FrameData {
        camera,
        objects: vec![billboard],
        ..FrameData::default()
    };
    let image = r.render(&frame).expect("render");
    let (ux, uy) = camera
        .project_to_pixel(Vec3::new(0.0, 1.2, 0.0), W, H)
        .unwrap();
    let (lx, ly) = camera
        .project_to_pixel(Vec3::new(0.0, 0.8, 0.0), W, H)
        .unwrap();
    let upper = image.get_pixel(ux as u32, uy as u32);
    let lower = image.get_pixel(lx as u32, ly as u32);
    assert!(upper[0] > 200 && upper[2] < 40, "upper half red: {upper:?}");
    assert!(
        lower[2] > 200 && lower[0] < 40,
        "lower half blue: {lower:?}"
    );
}

#[test]
fn meter_bar_length_follows_k() {
    let Some(mut r) = support::offscreen("meter_bar_length_follows_k", W, H) else {
        return;
    };
    let avatar = support::default_avatar();
    let model = r.add_model(&avatar);
    let config = MeterConfig::default();
    let mut lengths = Vec::new();
    for k in [1.0, 3.0, 5.0, 7.0, 9.0] {
        let mut frame = AvatarFrame::new(model, avatar.rest_node_world_matrices());
        frame.k_stiff = k;
        frame.meter = config.clone();
        let image = r
            .render(&FrameData {
                avatars: vec![frame],
                ..FrameData::default()
            })
            .expect("render");
        let layout = MeterLayout::new(&config, k, W, H).expect("meter fits");
        let y = layout.track.y + layout.track.height / 2;
        // Measure the bar on the pixels: the run of non-track colour from the track's start.
        let mut filled = 0;
        for x in layout.track.x..layout.track.x + layout.track.width {
            if image.get_pixel(x, y).0 == TRACK_COLOR {
                break;
            }
            filled += 1;
        }
        let expected = k / 9.0 * layout.track.width as f32;
        assert!(
            (filled as f32 - expected).abs() <= 1.0,
            "K {k}: bar {filled} px, expected {expected}"
        );
        lengths.push(filled);
    }
    assert!(lengths.windows(2).all(|w| w[0] < w[1]), "{lengths:?}");
    // Hidden meters draw nothing.
    let mut hidden = AvatarFrame::new(model, avatar.rest_node_world_matrices());
    hidden.meter.visible = false;
    let image = r
        .render(&FrameData {
            avatars: vec![hidden],
            ..FrameData::default()
        })
        .expect("render");
    let layout = MeterLayout::new(&config, 5.0, W, H).expect("meter fits");
    assert_eq!(
        image.get_pixel(layout.track.x + 1, layout.track.y + 1)[3],
        0
    );
}
