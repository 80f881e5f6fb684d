//! The built-in default avatar: a stylized 1.6 m mannequin made by the project, so the app
//! runs with no files at all.
//!
//! [`generate_default_vrm`] builds it as a VRM 1.0 GLB from code: the 22-bone humanoid of
//! [`skeleton`] in T-pose (identity rest rotations, facing +Z, left at +X) plus a four-node
//! ponytail with a `VRMC_springBone` chain; one skinned body mesh of smooth swept parts
//! (weights blended a few centimetres across each joint); a face mesh with morph targets
//! for the `blink`, `blinkLeft`, `blinkRight`, `aa` and `happy` expressions; one MToon
//! material per colour. [`DEFAULT_VRM`] is the committed copy of those bytes
//! (`assets/default_avatar.vrm`); a test regenerates it and fails if they differ.
//!
//! # Example
//! ```
//! use pliant_avatar::mannequin;
//! assert_eq!(&mannequin::DEFAULT_VRM[0..4], b"glTF");
//! ```

mod body;
mod document;
mod face;
mod glb;
mod head_shape;
mod materials;
mod proportions;
mod rig;
mod skin_weights;
mod surface;
mod vrm_extensions;

pub use proportions::{REST_POSITIONS, skeleton};

/// The built-in default avatar as VRM 1.0 GLB bytes (the committed output of
/// [`generate_default_vrm`]).
pub const DEFAULT_VRM: &[u8] = include_bytes!("../../../assets/default_avatar.vrm");

/// Builds the default avatar's VRM 1.0 GLB bytes. Deterministic: the same bytes every run
/// (geometry in `f64`, JSON maps with sorted keys, shortest round-trip float formatting).
pub fn generate_default_vrm() -> Vec<u8> {
    let (root, bin) = document::build();
    // Serializing plain data with string keys cannot fail; fall back to an empty document
    // rather than panic (the asset test would catch it).
    let json = serde_json::to_vec(&root).unwrap_or_default();
    glb::write(&json, &bin)
}
