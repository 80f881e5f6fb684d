//! GPU skinning and morph inputs (bind group 1): each drawn mesh instance owns a joint
//! palette (`world_from_vertex` per joint, written every frame) and a list of its active
//! morph targets; the vertex shader (shaders/common/skinning.wgsl) blends up to four joints
//! per vertex after adding the morph deltas.

use glam::Mat4;

use crate::mesh::gpu::GpuMesh;
use crate::pipeline::{storage_entry, uniform_entry};

/// A morph target with a non-zero weight (`ActiveMorph` in skinning.wgsl).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub(crate) struct ActiveMorph {
    pub(crate) target_index: u32,
    pub(crate) weight: f32,
}

/// Weights below this are skipped (they cannot move a vertex by a visible amount).
const MORPH_EPSILON: f32 = 1e-4;

/// The non-zero entries of `weights` (one per morph target), clamped to 0..1.
pub(crate) fn active_morphs(weights: &[f32], out: &mut Vec<ActiveMorph>) {
    out.clear();
    for (i, &w) in weights.iter().enumerate() {
        if w.is_finite() && w.abs() > MORPH_EPSILON {
            out.push(ActiveMorph {
                target_index: i as u32,
                weight: w.clamp(0.0, 1.0),
            });
        }
    }
}

/// The bind group layout of skinning and morph inputs.
pub(crate) fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let vertex = wgpu::ShaderStages::VERTEX;
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("skinning layout"),
        entries: &[
            storage_entry(0, vertex),
            storage_entry(1, vertex),
            storage_entry(2, vertex),
            uniform_entry(3, vertex),
        ],
    })
}

/// The per-frame inputs of one mesh instance: its joint palette and active morphs.
pub(crate) struct Deformation {
    palette: wgpu::Buffer,
    palette_len: usize,
    morphs: wgpu::Buffer,
    morph_capacity: usize,
}

impl Deformation {
    /// Buffers for `joint_count` joints (at least one) and up to `morph_target_count` targets.
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        label: &str,
        joint_count: usize,
        morph_target_count: usize,
    ) -> Self {
        let palette_len = joint_count.max(1);
        let morph_capacity = morph_target_count.max(1);
        let identity = vec![Mat4::IDENTITY.to_cols_array(); palette_len];
        let palette = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: (palette_len * 64) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&palette, 0, bytemuck::cast_slice(&identity));
        let morphs = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: (16 + morph_capacity * 8) as u64,
            usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        queue.write_buffer(&morphs, 0, bytemuck::cast_slice(&[0u32; 4]));
        Self {
            palette,
            palette_len,
            morphs,
            morph_capacity,
        }
    }

    /// A bind group drawing `mesh` with these inputs.
    pub(crate) fn bind_group(
        &self,
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        mesh: &GpuMesh,
    ) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("skinning"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.palette.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: mesh.morph_deltas.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: self.morphs.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: mesh.morph_info.as_entire_binding(),
                },
            ],
        })
    }

    /// Writes this frame's joint matrices (extra entries are ignored, missing ones keep
    /// their previous value) and active morphs.
    pub(crate) fn write(&self, queue: &wgpu::Queue, palette: &[Mat4], morphs: &[ActiveMorph]) {
        let joints = &palette[..palette.len().min(self.palette_len)];
        if !joints.is_empty() {
            // glam is built without bytemuck here; Mat4 is column-major f32, as WGSL wants.
            let columns: Vec<[f32; 16]> = joints.iter().map(Mat4::to_cols_array).collect();
            queue.write_buffer(&self.palette, 0, bytemuck::cast_slice(&columns));
        }
        let morphs = &morphs[..morphs.len().min(self.morph_capacity)];
        queue.write_buffer(
            &self.morphs,
            0,
            bytemuck::cast_slice(&[morphs.len() as u32, 0, 0, 0]),
        );
        if !morphs.is_empty() {
            queue.write_buffer(&self.morphs, 16, bytemuck::cast_slice(morphs));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_non_zero_finite_weights_are_active() {
        let mut out = Vec::new();
        active_morphs(&[0.0, 0.5, f32::NAN, 1e-6, 2.0], &mut out);
        assert_eq!(
            out,
            vec![
                ActiveMorph {
                    target_index: 1,
                    weight: 0.5
                },
                ActiveMorph {
                    target_index: 4,
                    weight: 1.0
                }
            ]
        );
    }
}
