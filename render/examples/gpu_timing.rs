//! Times the 1920×1080 stream view on the GPU: renders N frames of the default avatar with
//! gift objects and prints one JSON line with the median GPU time (timestamp queries, when
//! the adapter has them), the median wall time per frame (submit + wait) and the median CPU
//! time to prepare and encode a frame.
//!
//! `cargo run --release -p pliant-render --example gpu_timing -- [frames] [WIDTHxHEIGHT]`
#![expect(clippy::print_stdout, reason = "the example's output is its JSON line")]

use std::time::Instant;

mod common;

use glam::{Quat, Vec3, Vec4};
use pliant_avatar::{Avatar, HumanoidBone};
use pliant_render::offscreen::{OffscreenRenderer, RenderRequest};
use pliant_render::{GiftMesh, GiftObject};

fn median(mut v: Vec<f64>) -> Option<f64> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    Some(v[v.len() / 2])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let frames: usize = args.next().and_then(|a| a.parse().ok()).unwrap_or(200);
    let (width, height) = common::stream_size(args.next());
    let avatar = Avatar::builtin_default()?;
    let mut offscreen = OffscreenRenderer::new(width, height)?;
    let model = offscreen.add_model(&avatar);
    // The stream frame's floor gifts plus a box falling onto the head.
    let mut objects = common::floor_gifts();
    objects.push(GiftObject::new(
        GiftMesh::Box,
        Vec3::new(0.0, 1.8, 0.2),
        Vec3::splat(0.3),
        Vec4::new(0.3, 0.6, 0.9, 1.0),
    ));
    let request = RenderRequest {
        width,
        height,
        objects,
        ..RenderRequest::default()
    };
    let (mut gpu_ms, mut wall_ms, mut cpu_ms) = (Vec::new(), Vec::new(), Vec::new());
    for i in 0..frames + 10 {
        // Move the arms so every frame uploads new joint matrices.
        let mut pose = avatar.skeleton.rest_pose();
        let t = i as f32 * 0.05;
        pose.set_rotation(HumanoidBone::LeftUpperArm, Quat::from_rotation_z(t.sin()));
        pose.set_rotation(HumanoidBone::RightUpperArm, Quat::from_rotation_z(t.cos()));
        let frame = offscreen.frame_for(
            model,
            &avatar,
            &RenderRequest {
                node_world: Some(avatar.node_world_matrices(&pose)),
                ..request.clone()
            },
        );
        let start = Instant::now();
        offscreen.renderer.prepare(&offscreen.gpu.queue, &frame);
        let mut encoder = offscreen
            .gpu
            .device
            .create_command_encoder(&Default::default());
        offscreen.renderer.encode(&mut encoder);
        let commands = encoder.finish();
        let encoded = start.elapsed();
        offscreen.gpu.queue.submit(Some(commands));
        offscreen
            .gpu
            .device
            .poll(wgpu::PollType::wait_indefinitely())?;
        let done = start.elapsed();
        let gpu = offscreen
            .renderer
            .gpu_timer()
            .and_then(|t| t.last_frame_ms(&offscreen.gpu.device, &offscreen.gpu.queue));
        // The first frames warm caches and pipelines up.
        if i >= 10 {
            cpu_ms.push(encoded.as_secs_f64() * 1e3);
            wall_ms.push(done.as_secs_f64() * 1e3);
            gpu_ms.extend(gpu);
        }
    }
    let json = |v: Option<f64>| v.map_or("null".to_owned(), |x| format!("{x:.3}"));
    println!(
        "{{\"adapter\":\"{}\",\"width\":{width},\"height\":{height},\"frames\":{frames},\"timestamps\":{},\"gpu_ms_median\":{},\"wall_ms_median\":{},\"cpu_encode_ms_median\":{}}}",
        offscreen.gpu.describe().replace('"', "'"),
        offscreen.gpu.has_timestamps(),
        json(median(gpu_ms)),
        json(median(wall_ms)),
        json(median(cpu_ms)),
    );
    Ok(())
}
