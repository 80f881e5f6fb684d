//! Vertex, index and morph-delta buffers of one primitive, uploaded once.

use wgpu::util::DeviceExt;

use super::MeshData;

/// One morph target's offsets for one vertex (`MorphDelta` in skinning.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct MorphDelta {
    pub(crate) position: [f32; 4],
    pub(crate) normal: [f32; 4],
}

/// A primitive on the GPU.
pub(crate) struct GpuMesh {
    pub(crate) vertices: wgpu::Buffer,
    pub(crate) indices: wgpu::Buffer,
    pub(crate) index_count: u32,
    /// `[target][vertex]` deltas; a one-entry dummy when the mesh has no targets.
    pub(crate) morph_deltas: wgpu::Buffer,
    /// `MorphInfo` (the vertex count, the stride between targets).
    pub(crate) morph_info: wgpu::Buffer,
}

impl GpuMesh {
    /// Uploads `mesh`; `morph_deltas` is empty or `target_count * vertex_count` long.
    pub(crate) fn upload(
        device: &wgpu::Device,
        label: &str,
        mesh: &MeshData,
        morph_deltas: &[MorphDelta],
    ) -> Self {
        let vertex_count = mesh.vertices.len() as u32;
        let dummy = [MorphDelta::default()];
        let deltas: &[MorphDelta] = if morph_deltas.is_empty() {
            &dummy
        } else {
            morph_deltas
        };
        Self {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&mesh.vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&mesh.indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: mesh.indices.len() as u32,
            morph_deltas: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(deltas),
                usage: wgpu::BufferUsages::STORAGE,
            }),
            morph_info: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents: bytemuck::cast_slice(&[vertex_count, 0, 0, 0]),
                usage: wgpu::BufferUsages::UNIFORM,
            }),
        }
    }
}
