//! CPU time to prepare and encode one 1920×1080 stream frame (default avatar, three gift
//! objects, meter): buffer writes, draw sorting and command recording, without waiting for
//! the GPU. Skips (with a message) on a machine without a GPU adapter.
#![expect(clippy::print_stderr, reason = "reports why the bench is skipped")]

use criterion::{Criterion, criterion_group, criterion_main};
use glam::{Vec3, Vec4};
use pliant_avatar::Avatar;
use pliant_render::offscreen::{OffscreenRenderer, RenderRequest};
use pliant_render::{GiftMesh, GiftObject};

fn encode_stream_frame(c: &mut Criterion) {
    let mut offscreen = match OffscreenRenderer::new(1920, 1080) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("SKIPPED: encode_frame bench needs a GPU adapter: {e}");
            return;
        }
    };
    let Ok(avatar) = Avatar::builtin_default() else {
        eprintln!("SKIPPED: the default avatar does not load");
        return;
    };
    let model = offscreen.add_model(&avatar);
    let request = RenderRequest {
        objects: vec![
            GiftObject::new(
                GiftMesh::TenTonWeight,
                Vec3::new(0.5, 0.2, 0.2),
                Vec3::new(0.4, 0.4, 0.27),
                Vec4::ONE,
            ),
            GiftObject::new(
                GiftMesh::Ball,
                Vec3::new(-0.5, 0.15, 0.3),
                Vec3::splat(0.3),
                Vec4::ONE,
            ),
            GiftObject::new(
                GiftMesh::Box,
                Vec3::new(0.0, 1.8, 0.2),
                Vec3::splat(0.3),
                Vec4::ONE,
            ),
        ],
        ..RenderRequest::default()
    };
    let frame = offscreen.frame_for(model, &avatar, &request);
    c.bench_function("stream_frame_prepare_encode_1080p", |b| {
        b.iter(|| {
            offscreen.renderer.prepare(&offscreen.gpu.queue, &frame);
            let mut encoder = offscreen
                .gpu
                .device
                .create_command_encoder(&Default::default());
            offscreen.renderer.encode(&mut encoder);
            encoder.finish()
        });
    });
    // Drain the queued buffer writes.
    let _ = offscreen
        .gpu
        .device
        .poll(wgpu::PollType::wait_indefinitely());
}

/// The group lives in a private module: `criterion_group!` makes an undocumented `pub fn`.
mod harness {
    use super::*;
    criterion_group!(benches, encode_stream_frame);
}
criterion_main!(harness::benches);
