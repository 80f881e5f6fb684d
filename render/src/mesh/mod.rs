//! Meshes on the GPU: the one vertex layout every surface uses ([`Vertex`]), built-in shapes
//! for gift objects ([`shapes`]), and uploaded vertex/index/morph buffers ([`gpu`]).

pub(crate) mod gpu;
pub mod shapes;
mod vertex;

pub use vertex::Vertex;
pub(crate) use vertex::vertex_buffer_layout;

/// A triangle mesh on the CPU in the renderer's vertex layout.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeshData {
    /// Vertices.
    pub vertices: Vec<Vertex>,
    /// Triangle list, three indices per triangle.
    pub indices: Vec<u32>,
}
