//! The stream view: size-bound render targets at a fixed output resolution (independent of
//! any window), and the pass that shows the finished stream texture inside a host's render
//! pass (an egui panel via egui-wgpu's paint callback, or a window).
//!
//! Targets: a 4× MSAA linear scene colour + depth, its single-sample resolve, and the
//! stream texture (`Rgba8Unorm`, holding sRGB-encoded premultiplied colour, so a chroma key
//! is stored byte-exact). The stream texture can also be registered as an egui texture or
//! read back.

use crate::fullscreen_pass::FullscreenPass;
use crate::pipeline::{sampler_entry, texture_entry};
use crate::scene_target::{DEPTH_FORMAT, SAMPLE_COUNT, SCENE_FORMAT};
use crate::shader::ShaderKind;

/// The stream texture's format (bytes are sRGB-encoded by the composite shader).
pub const STREAM_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// The default output resolution.
pub const DEFAULT_STREAM_SIZE: (u32, u32) = (1920, 1080);

pub(crate) struct StreamTargets {
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) msaa_color: wgpu::TextureView,
    pub(crate) depth: wgpu::TextureView,
    pub(crate) resolved: wgpu::TextureView,
    pub(crate) stream: wgpu::Texture,
    pub(crate) stream_view: wgpu::TextureView,
}

impl StreamTargets {
    pub(crate) fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let size = wgpu::Extent3d {
            width,
            height,
            depth_or_array_layers: 1,
        };
        let make = |label: &str, format, samples, usage| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size,
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let msaa = make("scene colour (MSAA)", SCENE_FORMAT, SAMPLE_COUNT, attach);
        let depth = make("scene depth (MSAA)", DEPTH_FORMAT, SAMPLE_COUNT, attach);
        let resolved = make(
            "scene colour (resolved)",
            SCENE_FORMAT,
            1,
            attach | wgpu::TextureUsages::TEXTURE_BINDING,
        );
        let stream = make(
            "stream texture",
            STREAM_FORMAT,
            1,
            attach | wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_SRC,
        );
        let view = |t: &wgpu::Texture| t.create_view(&wgpu::TextureViewDescriptor::default());
        Self {
            width,
            height,
            msaa_color: view(&msaa),
            depth: view(&depth),
            resolved: view(&resolved),
            stream_view: view(&stream),
            stream,
        }
    }
}

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct PresentUniforms {
    target_is_srgb: [f32; 4],
}

/// Draws the stream texture into a host pass of `host_format`.
pub(crate) struct PresentPass {
    pass: FullscreenPass,
    sampler: wgpu::Sampler,
}

impl PresentPass {
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        host_format: wgpu::TextureFormat,
    ) -> Self {
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let pass = FullscreenPass::new(
            device,
            "present",
            ShaderKind::StreamView,
            &[texture_entry(1, fragment, true), sampler_entry(2, fragment)],
            std::mem::size_of::<PresentUniforms>(),
            host_format,
            Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
        );
        let srgb = if host_format.is_srgb() { 1.0 } else { 0.0 };
        pass.write_params(
            queue,
            bytemuck::bytes_of(&PresentUniforms {
                target_is_srgb: [srgb, 0.0, 0.0, 0.0],
            }),
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("present sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            ..Default::default()
        });
        Self { pass, sampler }
    }

    pub(crate) fn bind_stream(&mut self, device: &wgpu::Device, stream: &wgpu::TextureView) {
        self.pass.bind(
            device,
            &[
                wgpu::BindingResource::TextureView(stream),
                wgpu::BindingResource::Sampler(&self.sampler),
            ],
        );
    }

    pub(crate) fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.pass.paint(pass);
    }
}
