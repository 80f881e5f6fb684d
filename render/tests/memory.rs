//! Rendering stream frames must not grow the process: the desktop app renders one per
//! display frame for hours. Measured as resident memory (Linux), because the leak this
//! guards against was in the driver, not in any wgpu object we hold: on lavapipe a shader
//! that branched on a uniform buffer was recompiled for every draw with another material
//! and never freed (~1 MB per draw; see `branch_params_entry` in src/pipeline.rs). With a
//! software adapter GPU memory is process memory too, so buffers or textures created per
//! frame and kept would show up here as well. Its own test binary: no other test allocates
//! while it measures. Skipped without an adapter unless PLIANT_REQUIRE_ALL=1.

mod support;

use glam::{Mat4, Vec3, Vec4};
use pliant_render::offscreen::{OffscreenRenderer, RenderRequest};
use pliant_render::{Background, FrameData, GiftMesh, GiftObject};

/// Frames before the first measurement: pipelines, staging pools and allocator arenas settle.
const WARM_UP_FRAMES: usize = 10;
/// Frames between the two measurements.
const MEASURED_FRAMES: usize = 60;
/// Allowed growth over the measured frames. The lavapipe leak grew ~14 MB per frame of this
/// scene (16 avatar draws, 3 objects: +1031 MB), the composite pass alone ~0.7 MB per frame
/// (+42 MB); the fixed renderer grows by 0.1 MB.
const MAX_GROWTH_BYTES: u64 = 8 << 20;

/// Resident set size of this process.
fn resident_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: u64 = statm
        .split_whitespace()
        .nth(1)
        .and_then(|field| field.parse().ok())
        .expect("statm's second field is the resident page count");
    // Every Linux target this app runs on has 4 KiB pages.
    pages * 4096
}

/// The GUI's path for one frame: prepare + encode the stream passes, then draw the stream
/// texture into a host pass (egui's paint callback), submitted and waited for.
fn render_frame(offscreen: &mut OffscreenRenderer, host: &wgpu::TextureView, frame: &FrameData) {
    offscreen.renderer.prepare(&offscreen.gpu.queue, frame);
    let mut encoder =
        offscreen
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("memory test frame"),
            });
    offscreen.renderer.encode(&mut encoder);
    {
        let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("memory test host pass"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: host,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        offscreen.renderer.paint(&mut pass);
    }
    offscreen.gpu.queue.submit(Some(encoder.finish()));
    offscreen
        .gpu
        .device
        .poll(wgpu::PollType::wait_indefinitely())
        .expect("the frame finishes");
}

#[cfg(target_os = "linux")]
#[test]
fn stream_frames_do_not_grow_process_memory() {
    const TEST: &str = "stream_frames_do_not_grow_process_memory";
    let (width, height) = (320, 180);
    let Some(mut offscreen) = support::offscreen(TEST, width, height) else {
        return;
    };
    let avatar = support::default_avatar();
    let model = offscreen.add_model(&avatar);
    let request = RenderRequest {
        width,
        height,
        background: Background::Chroma([0, 255, 0]),
        objects: vec![
            GiftObject::new(
                GiftMesh::Ball,
                Vec3::new(-0.5, 0.15, 0.3),
                Vec3::splat(0.3),
                Vec4::new(0.8, 0.1, 0.1, 1.0),
            ),
            GiftObject::new(
                GiftMesh::Box,
                Vec3::new(0.0, 1.0, 0.3),
                Vec3::splat(0.3),
                Vec4::ONE,
            ),
            GiftObject::new(
                GiftMesh::TenTonWeight,
                Vec3::new(0.5, 0.2, 0.2),
                Vec3::new(0.4, 0.4, 0.27),
                Vec4::ONE,
            ),
        ],
        ..RenderRequest::default()
    };
    let mut frame = offscreen.frame_for(model, &avatar, &request);
    let rest = frame.avatars[0].node_world.clone();
    let host = offscreen
        .gpu
        .device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("memory test host target"),
            size: wgpu::Extent3d {
                width: 400,
                height: 300,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba8Unorm,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        })
        .create_view(&Default::default());

    // Every frame differs, as live ones do: the avatar sways, time runs.
    let mut frame_at = |i: usize| {
        let sway = Mat4::from_translation(Vec3::new(0.05 * (i as f32 * 0.3).sin(), 0.0, 0.0));
        frame.avatars[0].node_world = rest.iter().map(|m| sway * *m).collect();
        frame.time_s = i as f32 / 60.0;
        frame.clone()
    };
    for i in 0..WARM_UP_FRAMES {
        render_frame(&mut offscreen, &host, &frame_at(i));
    }
    let before = resident_bytes();
    for i in WARM_UP_FRAMES..WARM_UP_FRAMES + MEASURED_FRAMES {
        render_frame(&mut offscreen, &host, &frame_at(i));
    }
    let after = resident_bytes();
    let growth = after.saturating_sub(before);
    eprintln!(
        "{TEST} on {}: resident {:.1} MB -> {:.1} MB over {MEASURED_FRAMES} frames",
        offscreen.gpu.describe(),
        before as f64 / 1e6,
        after as f64 / 1e6,
    );
    assert!(
        growth <= MAX_GROWTH_BYTES,
        "rendering {MEASURED_FRAMES} frames grew the process by {:.1} MB (at most {:.1} MB \
         allowed): something is allocated per frame and never freed",
        growth as f64 / 1e6,
        MAX_GROWTH_BYTES as f64 / 1e6,
    );
}
