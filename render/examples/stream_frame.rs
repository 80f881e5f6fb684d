//! Renders one 1920×1080 stream frame of the default avatar (with a few gift objects) to a
//! PNG: `cargo run -p pliant-render --example stream_frame -- out.png [#RRGGBB|transparent] [WxH]`.

mod common;

use glam::Quat;
use pliant_avatar::{Avatar, HumanoidBone};
use pliant_render::Background;
use pliant_render::offscreen::{RenderRequest, render_png};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let out = args.next().unwrap_or_else(|| "stream_frame.png".into());
    let background = args
        .next()
        .and_then(|b| Background::parse(&b))
        .unwrap_or(Background::Transparent);
    let (width, height) = common::stream_size(args.next());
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
        objects: common::floor_gifts(),
        ..RenderRequest::default()
    };
    render_png(&avatar, &request)?.save(&out)?;
    Ok(())
}
