//! Headless rendering: a [`Renderer`] on its own device, frames read back to RGBA images,
//! and [`render_png`], the one-call entry the CLI (`pliant render`) uses.

use glam::Mat4;
use image::RgbaImage;
use pliant_avatar::Avatar;

use crate::RenderError;
use crate::background::Background;
use crate::camera::{Camera, CameraFraming};
use crate::debug_overlay::DebugOverlay;
use crate::device::GpuContext;
use crate::frame_data::{AvatarFrame, FrameData, GiftObject, ModelId};
use crate::meter::MeterConfig;
use crate::renderer::Renderer;
use crate::stream_view::{DEFAULT_STREAM_SIZE, STREAM_FORMAT};

/// One frame to render with [`render_png`].
#[derive(Clone, Debug)]
pub struct RenderRequest {
    /// Output width in pixels.
    pub width: u32,
    /// Output height in pixels.
    pub height: u32,
    /// Background.
    pub background: Background,
    /// k_stiff shown by the meter; `None` hides it.
    pub meter_k: Option<f32>,
    /// Camera framing.
    pub framing: CameraFraming,
    /// Node world matrices of the pose (`Avatar::node_world_matrices`); `None` = rest pose.
    pub node_world: Option<Vec<Mat4>>,
    /// Expression weights by VRM 1.0 name.
    pub expressions: Vec<(String, f32)>,
    /// Gift objects in the scene.
    pub objects: Vec<GiftObject>,
    /// Debug overlay (empty = off).
    pub debug: DebugOverlay,
}

impl Default for RenderRequest {
    /// 1920×1080, transparent, meter at K = 5, full body, rest pose.
    fn default() -> Self {
        Self {
            width: DEFAULT_STREAM_SIZE.0,
            height: DEFAULT_STREAM_SIZE.1,
            background: Background::Transparent,
            meter_k: Some(5.0),
            framing: CameraFraming::FullBody,
            node_world: None,
            expressions: Vec::new(),
            objects: Vec::new(),
            debug: DebugOverlay::default(),
        }
    }
}

/// A renderer with its own headless device.
pub struct OffscreenRenderer {
    /// The device it runs on.
    pub gpu: GpuContext,
    /// The renderer.
    pub renderer: Renderer,
    readback: Option<(wgpu::Buffer, u32, u32)>,
}

impl OffscreenRenderer {
    /// Opens a headless device and a renderer for `width`×`height` frames.
    pub fn new(width: u32, height: u32) -> Result<Self, RenderError> {
        let gpu = GpuContext::headless()?;
        let renderer = Renderer::new(&gpu.device, &gpu.queue, STREAM_FORMAT, width, height)?;
        Ok(Self {
            gpu,
            renderer,
            readback: None,
        })
    }

    /// Uploads a model.
    pub fn add_model(&mut self, avatar: &Avatar) -> ModelId {
        self.renderer
            .add_model(&self.gpu.device, &self.gpu.queue, avatar)
    }

    /// Renders `frame` and submits it without reading it back (benchmarks).
    pub fn submit(&mut self, frame: &FrameData) -> wgpu::SubmissionIndex {
        self.renderer.prepare(&self.gpu.queue, frame);
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("offscreen frame"),
            });
        self.renderer.encode(&mut encoder);
        self.gpu.queue.submit(Some(encoder.finish()))
    }

    /// Renders `frame` and reads the stream texture back: sRGB bytes with premultiplied
    /// alpha, exactly what a capture of the stream view gets.
    pub fn render(&mut self, frame: &FrameData) -> Result<RgbaImage, RenderError> {
        let (width, height) = self.renderer.stream_size();
        let padded_row = (width * 4).div_ceil(wgpu::COPY_BYTES_PER_ROW_ALIGNMENT)
            * wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let needs_buffer =
            !matches!(&self.readback, Some((_, w, h)) if (*w, *h) == (width, height));
        if needs_buffer {
            let buffer = self.gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("stream readback"),
                size: padded_row as u64 * height as u64,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.readback = Some((buffer, width, height));
        }
        let Some((buffer, _, _)) = &self.readback else {
            return Err(RenderError::Readback("no readback buffer".into()));
        };
        let scope = self
            .gpu
            .device
            .push_error_scope(wgpu::ErrorFilter::Validation);
        self.renderer.prepare(&self.gpu.queue, frame);
        let mut encoder = self
            .gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("offscreen frame"),
            });
        self.renderer.encode(&mut encoder);
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: self.renderer.stream_texture(),
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(height),
                },
            },
            wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
        );
        self.gpu.queue.submit(Some(encoder.finish()));
        if let Some(error) = pollster::block_on(scope.pop()) {
            return Err(RenderError::Gpu(error.to_string()));
        }
        let slice = buffer.slice(..);
        let (sender, receiver) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = sender.send(r);
        });
        self.gpu
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        receiver
            .recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let mut pixels = Vec::with_capacity((width * height * 4) as usize);
        {
            let view = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for row in view.chunks(padded_row as usize).take(height as usize) {
                pixels.extend_from_slice(&row[..(width * 4) as usize]);
            }
        }
        buffer.unmap();
        RgbaImage::from_raw(width, height, pixels)
            .ok_or_else(|| RenderError::Readback("short readback".into()))
    }

    /// The [`FrameData`] of a [`RenderRequest`] for a model uploaded from `avatar`.
    pub fn frame_for(&self, model: ModelId, avatar: &Avatar, request: &RenderRequest) -> FrameData {
        let node_world = request
            .node_world
            .clone()
            .unwrap_or_else(|| avatar.rest_node_world_matrices());
        let camera = Camera::frame_avatar(
            request.framing,
            avatar,
            &node_world,
            request.width as f32 / request.height.max(1) as f32,
        );
        let mut avatar_frame = AvatarFrame::new(model, node_world);
        avatar_frame.expressions = request.expressions.clone();
        avatar_frame.k_stiff = request.meter_k.unwrap_or(5.0);
        avatar_frame.meter = MeterConfig {
            visible: request.meter_k.is_some(),
            ..MeterConfig::default()
        };
        FrameData {
            camera,
            background: request.background,
            avatars: vec![avatar_frame],
            objects: request.objects.clone(),
            debug: request.debug.clone(),
            ..FrameData::default()
        }
    }
}

/// Renders one frame of `avatar` headlessly and returns it with straight (PNG) alpha.
/// [`RenderError::NoAdapter`] when the machine has no GPU driver.
pub fn render_png(avatar: &Avatar, request: &RenderRequest) -> Result<RgbaImage, RenderError> {
    let mut offscreen = OffscreenRenderer::new(request.width, request.height)?;
    let model = offscreen.add_model(avatar);
    let frame = offscreen.frame_for(model, avatar, request);
    Ok(to_straight_alpha(offscreen.render(&frame)?))
}

/// Converts premultiplied RGBA (the stream texture) to straight alpha (what PNG stores).
pub fn to_straight_alpha(mut image: RgbaImage) -> RgbaImage {
    for p in image.pixels_mut() {
        let a = p[3];
        if a == 0 {
            p.0 = [0, 0, 0, 0];
        } else if a < 255 {
            for c in 0..3 {
                p[c] = ((p[c] as u32 * 255 + a as u32 / 2) / a as u32).min(255) as u8;
            }
        }
    }
    image
}
