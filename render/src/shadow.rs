//! Soft blob shadows on the floor (y = 0) under avatars and gift objects: one instanced quad
//! each, with a radial falloff, drawn before the models with depth test and no depth write.
//! They fade and widen as the caster rises, and over a chroma key they fall below the
//! coverage threshold, so the key stays exact.

use glam::Vec3;

use crate::mtoon::MtoonLayouts;
use crate::pipeline::SimplePipeline;
use crate::scene_target::SCENE_FORMAT;
use crate::shader::ShaderKind;

/// One blob (`BlobInstance` in shadow.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct Blob {
    center: [f32; 3],
    radius: f32,
    opacity: f32,
}

/// Darkness of a blob touching the floor.
const CONTACT_OPACITY: f32 = 0.45;
/// Height (metres) above which a caster's shadow has faded out.
const FADE_HEIGHT: f32 = 2.5;

impl Blob {
    /// The shadow of something of horizontal `radius` whose lowest point is `height` above
    /// the floor at `position` (x, z used); `None` once faded out.
    pub(crate) fn under(position: Vec3, radius: f32, height: f32) -> Option<Self> {
        let height = height.max(0.0);
        let fade = 1.0 - (height / FADE_HEIGHT).min(1.0);
        if fade <= 0.0 || !position.is_finite() || !radius.is_finite() {
            return None;
        }
        Some(Self {
            // A hair above the floor so it does not fight an opaque floor prop.
            center: [position.x, 0.002, position.z],
            radius: radius.max(0.01) * (1.25 + 0.5 * height),
            opacity: CONTACT_OPACITY * fade * fade,
        })
    }
}

const MAX_BLOBS: usize = 256;

pub(crate) struct ShadowPass {
    pipeline: wgpu::RenderPipeline,
    instances: wgpu::Buffer,
    count: u32,
}

impl ShadowPass {
    pub(crate) fn new(device: &wgpu::Device, layouts: &MtoonLayouts) -> Self {
        let module = ShaderKind::Shadow.create_module(device);
        let pipeline = SimplePipeline {
            label: "blob shadow pipeline",
            layout: &layouts.frame,
            module: &module,
            vertex_buffer: Some(wgpu::VertexBufferLayout {
                array_stride: std::mem::size_of::<Blob>() as u64,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: &wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32, 2 => Float32],
            }),
            topology: wgpu::PrimitiveTopology::TriangleList,
            // Hidden under a body or object: the floor quad is depth-tested.
            scene_depth_test: Some(wgpu::CompareFunction::LessEqual),
            format: SCENE_FORMAT,
            blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
        }
        .build(device);
        let instances = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("blob shadows"),
            size: (MAX_BLOBS * std::mem::size_of::<Blob>()) as u64,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            pipeline,
            instances,
            count: 0,
        }
    }

    pub(crate) fn prepare(&mut self, queue: &wgpu::Queue, blobs: &[Blob]) {
        let blobs = &blobs[..blobs.len().min(MAX_BLOBS)];
        self.count = blobs.len() as u32;
        if !blobs.is_empty() {
            queue.write_buffer(&self.instances, 0, bytemuck::cast_slice(blobs));
        }
    }

    /// Records the blobs; group 0 (frame) must be bound.
    pub(crate) fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_vertex_buffer(0, self.instances.slice(..));
        pass.draw(0..6, 0..self.count);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shadows_fade_and_widen_with_height() {
        let low = Blob::under(Vec3::new(1.0, 0.0, 2.0), 0.3, 0.0).unwrap();
        let high = Blob::under(Vec3::new(1.0, 1.0, 2.0), 0.3, 1.0).unwrap();
        assert!(high.opacity < low.opacity && high.radius > low.radius);
        assert_eq!((low.center[0], low.center[2]), (1.0, 2.0));
        assert!(Blob::under(Vec3::ZERO, 0.3, 3.0).is_none());
        // Even a touching shadow stays below the chroma threshold.
        assert!(low.opacity < crate::background::CHROMA_COVERAGE_THRESHOLD);
    }
}
