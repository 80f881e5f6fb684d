//! The MToon surface pass: pipelines for every (alpha class, double-sided) pair, the
//! material bind group layouts, and one material's GPU side ([`GpuMaterial`]).

pub mod material;
pub(crate) mod pipelines;

pub use material::{AlphaClass, MaterialUniforms, MtoonParams};
pub(crate) use pipelines::{MtoonLayouts, MtoonPipelines};

use wgpu::util::DeviceExt;

/// The nine texture slots of an MToon material, in binding order.
pub(crate) struct MaterialTextures<'a> {
    pub(crate) base_color: &'a wgpu::TextureView,
    pub(crate) shade_multiply: &'a wgpu::TextureView,
    pub(crate) shading_shift: &'a wgpu::TextureView,
    pub(crate) normal: &'a wgpu::TextureView,
    pub(crate) emissive: &'a wgpu::TextureView,
    pub(crate) matcap: &'a wgpu::TextureView,
    pub(crate) rim_multiply: &'a wgpu::TextureView,
    pub(crate) outline_width: &'a wgpu::TextureView,
    pub(crate) uv_animation_mask: &'a wgpu::TextureView,
}

/// A material on the GPU: its uniform block and texture set, plus what sorting needs.
pub(crate) struct GpuMaterial {
    pub(crate) params: MtoonParams,
    pub(crate) uniform_bind_group: wgpu::BindGroup,
    pub(crate) texture_bind_group: wgpu::BindGroup,
}

impl GpuMaterial {
    pub(crate) fn new(
        device: &wgpu::Device,
        layouts: &MtoonLayouts,
        label: &str,
        params: MtoonParams,
        textures: &MaterialTextures<'_>,
        sampler: &wgpu::Sampler,
    ) -> Self {
        let uniforms = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(label),
            contents: bytemuck::bytes_of(&params.uniforms()),
            usage: crate::pipeline::BRANCH_PARAMS_USAGE,
        });
        let uniform_bind_group = layouts.uniform_bind_group(device, label, &uniforms);
        let texture_bind_group = layouts.texture_bind_group(device, label, textures, sampler);
        Self {
            params,
            uniform_bind_group,
            texture_bind_group,
        }
    }
}
