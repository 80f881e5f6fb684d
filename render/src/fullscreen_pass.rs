//! A full-screen pass over one bind group, the shape both the composite (scene over the
//! background, [`crate::background`]) and the present pass (stream texture into a host pass,
//! [`crate::stream_view`]) have: a parameter block the fragment shader branches on at
//! binding 0, then the pass's textures and sampler, drawn as one generated triangle.

use crate::pipeline::{BRANCH_PARAMS_USAGE, SimplePipeline, branch_params_entry};
use crate::shader::ShaderKind;

/// The pipeline, its bind group layout and parameter buffer, and the current bind group.
pub(crate) struct FullscreenPass {
    label: &'static str,
    pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    params: wgpu::Buffer,
    bind_group: Option<wgpu::BindGroup>,
}

impl FullscreenPass {
    /// A pass named `label` drawing `shader` into `format`. `inputs` are the layout entries
    /// after the parameter block (bindings 1, 2, …, fragment stage); `params_size` is the
    /// block's size in bytes.
    pub(crate) fn new(
        device: &wgpu::Device,
        label: &'static str,
        shader: ShaderKind,
        inputs: &[wgpu::BindGroupLayoutEntry],
        params_size: usize,
        format: wgpu::TextureFormat,
        blend: Option<wgpu::BlendState>,
    ) -> Self {
        let module = shader.create_module(device);
        let mut entries = vec![branch_params_entry(0, wgpu::ShaderStages::FRAGMENT)];
        entries.extend_from_slice(inputs);
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(&format!("{label} layout")),
            entries: &entries,
        });
        let pipeline_label = format!("{label} pipeline");
        let pipeline = SimplePipeline::fullscreen(&pipeline_label, &layout, &module, format, blend)
            .build(device);
        let params = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(&format!("{label} uniforms")),
            size: params_size as u64,
            usage: BRANCH_PARAMS_USAGE,
            mapped_at_creation: false,
        });
        Self {
            label,
            pipeline,
            layout,
            params,
            bind_group: None,
        }
    }

    /// Writes the parameter block.
    pub(crate) fn write_params(&self, queue: &wgpu::Queue, params: &[u8]) {
        queue.write_buffer(&self.params, 0, params);
    }

    /// Binds the pass's inputs, in the order (and at the bindings) `new` declared them.
    pub(crate) fn bind(&mut self, device: &wgpu::Device, inputs: &[wgpu::BindingResource<'_>]) {
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: 0,
            resource: self.params.as_entire_binding(),
        }];
        entries.extend(
            inputs
                .iter()
                .zip(1..)
                .map(|(resource, binding)| wgpu::BindGroupEntry {
                    binding,
                    resource: resource.clone(),
                }),
        );
        self.bind_group = Some(device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(self.label),
            layout: &self.layout,
            entries: &entries,
        }));
    }

    /// Draws the pass, once it has been bound.
    pub(crate) fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        if let Some(bind_group) = &self.bind_group {
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
    }
}
