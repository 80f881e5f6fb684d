//! The vertex layout shared by the MToon and outline passes (`VertexInput` in
//! shaders/common/skinning.wgsl).

/// One vertex: bind-pose attributes plus up to four joint influences.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    /// Position in the mesh's bind space, metres.
    pub position: [f32; 3],
    /// Unit normal.
    pub normal: [f32; 3],
    /// First UV set.
    pub uv: [f32; 2],
    /// Tangent xyz and handedness w.
    pub tangent: [f32; 4],
    /// Joint palette indices.
    pub joints: [u16; 4],
    /// Joint weights (renormalised in the shader).
    pub weights: [f32; 4],
}

impl Vertex {
    /// A rigid vertex that follows palette entry 0.
    pub fn rigid(position: [f32; 3], normal: [f32; 3], uv: [f32; 2]) -> Self {
        Self {
            position,
            normal,
            uv,
            tangent: [1.0, 0.0, 0.0, 1.0],
            joints: [0; 4],
            weights: [1.0, 0.0, 0.0, 0.0],
        }
    }
}

const ATTRIBUTES: [wgpu::VertexAttribute; 6] = wgpu::vertex_attr_array![
    0 => Float32x3,
    1 => Float32x3,
    2 => Float32x2,
    3 => Float32x4,
    4 => Uint16x4,
    5 => Float32x4,
];

/// The layout of a [`Vertex`] buffer.
pub(crate) fn vertex_buffer_layout() -> wgpu::VertexBufferLayout<'static> {
    wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<Vertex>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes: &ATTRIBUTES,
    }
}
