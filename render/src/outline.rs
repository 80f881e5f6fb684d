//! The MToon outline pass: an inverted hull of the same skinned, morphed mesh pushed out
//! along its normals (shaders/outline.wgsl), in world or screen units, always drawn with
//! front faces culled whatever the material's `doubleSided` says. Opaque and masked
//! outlines follow all opaque surfaces; a blended surface's outline follows the surface.

use crate::mtoon::AlphaClass;
use crate::mtoon::MtoonLayouts;
use crate::mtoon::pipelines::pipeline;
use crate::shader::ShaderKind;

/// Outline pipelines: one depth-writing, one blending.
pub(crate) struct OutlinePipelines {
    opaque: wgpu::RenderPipeline,
    blended: wgpu::RenderPipeline,
}

impl OutlinePipelines {
    pub(crate) fn new(device: &wgpu::Device, layouts: &MtoonLayouts) -> Self {
        let module = ShaderKind::Outline.create_module(device);
        let make = |class| {
            pipeline(
                device,
                layouts,
                &module,
                "mtoon outline",
                class,
                Some(wgpu::Face::Front),
            )
        };
        Self {
            opaque: make(AlphaClass::Opaque),
            blended: make(AlphaClass::Blend),
        }
    }

    /// The pipeline for a material of `class`.
    pub(crate) fn get(&self, class: AlphaClass) -> &wgpu::RenderPipeline {
        if class.blends() {
            &self.blended
        } else {
            &self.opaque
        }
    }
}
