//! One builder for the renderer's simple passes: full-screen composite and present, blob
//! shadows, debug lines and the k_stiff meter. Each has `vs_main`/`fs_main` in one module,
//! one bind group, at most one vertex buffer, and draws into one colour target without
//! writing depth; they differ only in the fields of [`SimplePipeline`]. (The MToon surface
//! and outline pipelines, with their per-class depth writes and culling, have their own.)
//! Also the bind-group layout entries every pass is made of.

use crate::scene_target::{DEPTH_FORMAT, SAMPLE_COUNT};

/// How a simple pass draws.
pub(crate) struct SimplePipeline<'a> {
    /// The pipeline's label (its layout is labelled "`{label}` layout").
    pub label: &'a str,
    /// The one bind group's layout (group 0).
    pub layout: &'a wgpu::BindGroupLayout,
    /// The module with `vs_main` and `fs_main`.
    pub module: &'a wgpu::ShaderModule,
    /// The vertex (or instance) buffer, if the pass has one.
    pub vertex_buffer: Option<wgpu::VertexBufferLayout<'a>>,
    /// What the vertices make.
    pub topology: wgpu::PrimitiveTopology,
    /// Inside the scene pass: test against its depth with this function (never writing it),
    /// at its MSAA sample count. `None`: no depth, one sample (post-scene passes).
    pub scene_depth_test: Option<wgpu::CompareFunction>,
    /// The colour target's format.
    pub format: wgpu::TextureFormat,
    /// The colour target's blending.
    pub blend: Option<wgpu::BlendState>,
}

impl SimplePipeline<'_> {
    /// A full-screen pass (a generated triangle, no vertex buffer) into `format`.
    pub(crate) fn fullscreen<'a>(
        label: &'a str,
        layout: &'a wgpu::BindGroupLayout,
        module: &'a wgpu::ShaderModule,
        format: wgpu::TextureFormat,
        blend: Option<wgpu::BlendState>,
    ) -> SimplePipeline<'a> {
        SimplePipeline {
            label,
            layout,
            module,
            vertex_buffer: None,
            topology: wgpu::PrimitiveTopology::TriangleList,
            scene_depth_test: None,
            format,
            blend,
        }
    }

    /// Creates the pipeline on `device`.
    pub(crate) fn build(&self, device: &wgpu::Device) -> wgpu::RenderPipeline {
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(&format!("{} layout", self.label)),
            bind_group_layouts: &[Some(self.layout)],
            immediate_size: 0,
        });
        let (depth_stencil, multisample) = match self.scene_depth_test {
            Some(compare) => (
                Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    depth_write_enabled: Some(false),
                    depth_compare: Some(compare),
                    stencil: wgpu::StencilState::default(),
                    bias: wgpu::DepthBiasState::default(),
                }),
                wgpu::MultisampleState {
                    count: SAMPLE_COUNT,
                    mask: !0,
                    alpha_to_coverage_enabled: false,
                },
            ),
            None => (None, wgpu::MultisampleState::default()),
        };
        let buffers = [self.vertex_buffer.clone()];
        device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some(self.label),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: self.module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: if self.vertex_buffer.is_some() {
                    &buffers
                } else {
                    &[]
                },
            },
            primitive: wgpu::PrimitiveState {
                topology: self.topology,
                ..Default::default()
            },
            depth_stencil,
            multisample,
            fragment: Some(wgpu::FragmentState {
                module: self.module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: self.format,
                    blend: self.blend,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        })
    }
}

/// How a buffer of parameters that a shader branches on is created (see
/// [`branch_params_entry`]).
pub(crate) const BRANCH_PARAMS_USAGE: wgpu::BufferUsages =
    wgpu::BufferUsages::STORAGE.union(wgpu::BufferUsages::COPY_DST);

/// Parameters that a shader's `if` conditions read (material modes, composite mode, ...) at
/// `binding`: a read-only storage buffer, never a uniform buffer. Lavapipe (Mesa 22.x, the
/// software Vulkan of CI machines and GPU-less PCs) "inlines" a uniform buffer's values into
/// any branch that depends only on them: it compiles a new copy of the shader each time such
/// a buffer is bound with other values (every draw with another material) and never frees
/// it, about 1 MB per draw, so the app grew by ~60 MB/s. Storage-buffer loads are never
/// inlined; everywhere else the two read the same.
pub(crate) fn branch_params_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    storage_entry(binding, visibility)
}

/// A uniform buffer at `binding` (for values no shader branches on; see
/// [`branch_params_entry`]).
pub(crate) fn uniform_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    buffer_entry(binding, visibility, wgpu::BufferBindingType::Uniform)
}

/// A read-only storage buffer at `binding`.
pub(crate) fn storage_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    buffer_entry(
        binding,
        visibility,
        wgpu::BufferBindingType::Storage { read_only: true },
    )
}

fn buffer_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    ty: wgpu::BufferBindingType,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    }
}

/// A single-sampled 2-D float texture at `binding` (`filterable`: may be sampled linearly).
pub(crate) fn texture_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
    filterable: bool,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Texture {
            sample_type: wgpu::TextureSampleType::Float { filterable },
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    }
}

/// A filtering sampler at `binding`.
pub(crate) fn sampler_entry(
    binding: u32,
    visibility: wgpu::ShaderStages,
) -> wgpu::BindGroupLayoutEntry {
    wgpu::BindGroupLayoutEntry {
        binding,
        visibility,
        ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
        count: None,
    }
}
