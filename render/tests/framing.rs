//! The camera presets frame what is drawn, for any proportions: the mannequin variants with
//! a 2.4× head (like a chibi or voxel-style avatar), 0.5 m tall and 2.4 m tall. Without a GPU the projected head box is checked; with one
//! (lavapipe counts) each framing is rendered, its top rows must be background, and the
//! big-head shots are compared with golden images.

mod support;

use image::RgbaImage;
use pliant_avatar::Avatar;
use pliant_avatar::mannequin::{self, Variant};
use pliant_render::offscreen::RenderRequest;
use pliant_render::{Background, BodyBounds, Camera, CameraFraming};

const W: u32 = 480;
const H: u32 = 270;
const KEY: [u8; 3] = [0, 255, 0];
const FRAMINGS: [(CameraFraming, &str); 3] = [
    (CameraFraming::FullBody, "full"),
    (CameraFraming::UpperBody, "upper"),
    (CameraFraming::Face, "face"),
];

/// A mannequin variant (`pliant_avatar::mannequin::Variant`), loaded.
fn variant(variant: &Variant) -> Avatar {
    Avatar::from_slice(&mannequin::generate_vrm(variant)).expect("a variant loads")
}

/// The big-headed mannequin: a 2.4× head (a chibi or voxel-style avatar).
fn big_head() -> Avatar {
    variant(&Variant::default_avatar().with_head_scale(2.4))
}

/// Every corner of the posed head box projects inside the picture, below the top edge.
fn head_in_frame(avatar: &Avatar, framing: CameraFraming) -> Result<(), String> {
    let node_world = avatar.rest_node_world_matrices();
    let camera = Camera::frame_avatar(framing, avatar, &node_world, W as f32 / H as f32);
    let head = BodyBounds::new(avatar)
        .posed(&node_world)
        .and_then(|b| b.head)
        .ok_or("no head box")?;
    for corner in head.corners() {
        // The box's front face is what the camera sees; its back corners project smaller.
        let (x, y) = camera
            .project_to_pixel(corner, W, H)
            .ok_or("behind the camera")?;
        if !(0.0..W as f32).contains(&x) || !(1.0..H as f32).contains(&y) {
            return Err(format!(
                "{framing:?}: head corner {corner} at ({x:.1}, {y:.1})"
            ));
        }
    }
    Ok(())
}

#[test]
fn the_whole_head_is_in_every_framing_for_big_tiny_and_tall_avatars() {
    let avatars = [
        ("big head", big_head()),
        ("tiny", variant(&Variant::default_avatar().with_height(0.5))),
        ("tall", variant(&Variant::default_avatar().with_height(2.4))),
        ("default", support::default_avatar()),
    ];
    for (name, avatar) in &avatars {
        for (framing, _) in FRAMINGS {
            if let Err(e) = head_in_frame(avatar, framing) {
                panic!("{name}: {e}");
            }
        }
    }
    // The big head really is big: its box is over twice the default's height.
    let height = |a: &Avatar| {
        BodyBounds::new(a)
            .posed(&a.rest_node_world_matrices())
            .and_then(|b| b.head)
            .map(|h| h.size().y)
            .unwrap_or(0.0)
    };
    assert!(height(&avatars[0].1) > 2.0 * height(&avatars[3].1));
}

fn is_key(p: &image::Rgba<u8>) -> bool {
    p[0] < 40 && p[1] > 215 && p[2] < 40
}

/// The first row (from the top) with a non-background pixel.
fn first_drawn_row(image: &RgbaImage) -> Option<u32> {
    (0..image.height()).find(|&y| (0..image.width()).any(|x| !is_key(image.get_pixel(x, y))))
}

#[test]
fn big_head_renders_keep_the_top_rows_background_and_match_their_goldens() {
    let Some(mut r) = support::offscreen("big_head_framings", W, H) else {
        return;
    };
    let avatar = big_head();
    let model = r.add_model(&avatar);
    for (framing, name) in FRAMINGS {
        let request = RenderRequest {
            width: W,
            height: H,
            framing,
            background: Background::Chroma(KEY),
            meter_k: None,
            ..RenderRequest::default()
        };
        let frame = r.frame_for(model, &avatar, &request);
        let image = r.render(&frame).expect("render");
        let top = first_drawn_row(&image).expect("the avatar is drawn");
        assert!(top >= 3, "{name}: drawn from row {top}, the head is cut");
        let bottom_drawn = (0..W).any(|x| !is_key(image.get_pixel(x, H - 1)));
        if framing != CameraFraming::FullBody {
            assert!(bottom_drawn, "{name}: the body continues below the shot");
        }
        support::golden::assert_golden(&format!("big_head_{name}"), &image);
    }
}
