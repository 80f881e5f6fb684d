//! Renders one 1920×1080 stream frame of the default avatar (with a few gift objects) to a
//! PNG: `cargo run -p pliant-render --example stream_frame -- out.png [#RRGGBB|transparent] [WxH]`.

use glam::{Quat, Vec3, Vec4};
use pliant_avatar::{Avatar, HumanoidBone};
use pliant_render::offscreen::{RenderRequest, render_png};
use pliant_render::{Background, GiftMesh, GiftObject};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "stream_frame.png".into());
    let background = args
        .next()
        .and_then(|b| Background::parse(&b))
        .unwrap_or(Background::Transparent);
    let (width, height) = args
        .next()
        .and_then(|s| {
            let (w, h) = s.split_once('x')?;
            Some((w.parse().ok()?, h.parse().ok()?))
        })
        .unwrap_or((1920u32, 1080u32));
    let avatar = Avatar::builtin_default()?;
    let mut pose = avatar.skeleton.rest_pose();
    pose.set_rotation(HumanoidBone::LeftUpperArm, Quat::from_rotation_z(-1.1));
    pose.set_rotation(HumanoidBone::RightUpperArm, Quat::from_rotation_z(1.1));
    pose.set_rotation(HumanoidBone::RightLowerArm, Quat::from_rotation_y(-1.2));
    pose.set_rotation(HumanoidBone::Head, Quat::from_rotation_z(0.12));
    let request = RenderRequest {
        width,
        height,
        background,
        node_world: Some(avatar.node_world_matrices(&pose)),
        expressions: vec![("happy".into(), 1.0)],
        objects: vec![
            GiftObject::new(
                GiftMesh::TenTonWeight,
                Vec3::new(0.55, 0.2, 0.25),
                Vec3::new(0.4, 0.4, 0.27),
                Vec4::new(0.5, 0.5, 0.53, 1.0),
            ),
            GiftObject::new(
                GiftMesh::Ball,
                Vec3::new(-0.5, 0.12, 0.3),
                Vec3::splat(0.24),
                Vec4::new(0.95, 0.75, 0.2, 1.0),
            ),
        ],
        ..RenderRequest::default()
    };
    render_png(&avatar, &request)?.save(&out)?;
    Ok(())
}
