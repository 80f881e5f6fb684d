//! Reading the glTF container every avatar format shares, with every offset checked: split a
//! `.glb`/`.vrm` into JSON and binary chunk ([`glb`]), import buffers ([`buffers`]), read
//! accessors ([`accessor`]), and the error every loading step returns ([`LoadError`]). A leaf:
//! the loader and the per-concept readers (nodes, meshes, materials, humanoid, expressions)
//! import it, it imports none of them.

pub(crate) mod accessor;
pub(crate) mod buffers;
mod error;
pub(crate) mod glb;

pub use error::LoadError;
pub(crate) use error::check_index;
