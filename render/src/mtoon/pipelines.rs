//! Bind group layouts shared by the MToon and outline passes, and the surface pipelines.

use crate::mesh::vertex_buffer_layout;
use crate::mtoon::{AlphaClass, MaterialTextures};
use crate::pipeline::{branch_params_entry, sampler_entry, texture_entry, uniform_entry};
use crate::scene_target::{DEPTH_FORMAT, SAMPLE_COUNT, SCENE_FORMAT};
use crate::shader::ShaderKind;

/// Layouts of bind groups 0 (frame), 1 (skinning), 2 (material uniforms), 3 (textures).
pub(crate) struct MtoonLayouts {
    pub(crate) frame: wgpu::BindGroupLayout,
    pub(crate) skinning: wgpu::BindGroupLayout,
    pub(crate) material: wgpu::BindGroupLayout,
    pub(crate) textures: wgpu::BindGroupLayout,
    pub(crate) pipeline_layout: wgpu::PipelineLayout,
}

impl MtoonLayouts {
    pub(crate) fn new(device: &wgpu::Device) -> Self {
        let both = wgpu::ShaderStages::VERTEX_FRAGMENT;
        let frame = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("frame layout"),
            entries: &[uniform_entry(0, both)],
        });
        let skinning = crate::skinning::bind_group_layout(device);
        let material = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("material layout"),
            entries: &[branch_params_entry(0, both)],
        });
        let mut entries: Vec<wgpu::BindGroupLayoutEntry> = (0..9)
            .map(|binding| texture_entry(binding, both, true))
            .collect();
        entries.push(sampler_entry(9, both));
        let textures = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("material textures layout"),
            entries: &entries,
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("mtoon pipeline layout"),
            bind_group_layouts: &[
                Some(&frame),
                Some(&skinning),
                Some(&material),
                Some(&textures),
            ],
            immediate_size: 0,
        });
        Self {
            frame,
            skinning,
            material,
            textures,
            pipeline_layout,
        }
    }

    pub(crate) fn uniform_bind_group(
        &self,
        device: &wgpu::Device,
        label: &str,
        buffer: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout: &self.material,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: buffer.as_entire_binding(),
            }],
        })
    }

    pub(crate) fn texture_bind_group(
        &self,
        device: &wgpu::Device,
        label: &str,
        t: &MaterialTextures<'_>,
        sampler: &wgpu::Sampler,
    ) -> wgpu::BindGroup {
        let views = [
            t.base_color,
            t.shade_multiply,
            t.shading_shift,
            t.normal,
            t.emissive,
            t.matcap,
            t.rim_multiply,
            t.outline_width,
            t.uv_animation_mask,
        ];
        let mut entries: Vec<wgpu::BindGroupEntry> = views
            .iter()
            .enumerate()
            .map(|(i, view)| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: wgpu::BindingResource::TextureView(view),
            })
            .collect();
        entries.push(wgpu::BindGroupEntry {
            binding: 9,
            resource: wgpu::BindingResource::Sampler(sampler),
        });
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(label),
            layout: &self.textures,
            entries: &entries,
        })
    }
}

/// Surface pipelines per (alpha class, double-sided).
pub(crate) struct MtoonPipelines {
    surface: Vec<wgpu::RenderPipeline>,
}

const CLASSES: [AlphaClass; 4] = [
    AlphaClass::Opaque,
    AlphaClass::Mask,
    AlphaClass::BlendZWrite,
    AlphaClass::Blend,
];

fn class_index(class: AlphaClass) -> usize {
    match class {
        AlphaClass::Opaque => 0,
        AlphaClass::Mask => 1,
        AlphaClass::BlendZWrite => 2,
        AlphaClass::Blend => 3,
    }
}

impl MtoonPipelines {
    pub(crate) fn new(device: &wgpu::Device, layouts: &MtoonLayouts) -> Self {
        let surface_module = ShaderKind::Mtoon.create_module(device);
        let mut surface = Vec::new();
        for class in CLASSES {
            for double_sided in [false, true] {
                let cull = if double_sided {
                    None
                } else {
                    Some(wgpu::Face::Back)
                };
                surface.push(pipeline(
                    device,
                    layouts,
                    &surface_module,
                    "mtoon surface",
                    class,
                    cull,
                ));
            }
        }
        Self { surface }
    }

    pub(crate) fn surface(&self, class: AlphaClass, double_sided: bool) -> &wgpu::RenderPipeline {
        &self.surface[class_index(class) * 2 + usize::from(double_sided)]
    }
}

/// A pipeline of the MToon family (surface or outline) for one class and cull mode.
pub(crate) fn pipeline(
    device: &wgpu::Device,
    layouts: &MtoonLayouts,
    module: &wgpu::ShaderModule,
    label: &str,
    class: AlphaClass,
    cull_mode: Option<wgpu::Face>,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(&layouts.pipeline_layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(vertex_buffer_layout())],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face: wgpu::FrontFace::Ccw,
            cull_mode,
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(class.writes_depth()),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
        multisample: wgpu::MultisampleState {
            count: SAMPLE_COUNT,
            mask: !0,
            alpha_to_coverage_enabled: false,
        },
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: SCENE_FORMAT,
                blend: class
                    .blends()
                    .then_some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}
