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
//! # Variants
//! [`generate_vrm`] makes the same mannequin changed by a [`Variant`]: another height, a
//! larger head, an A-pose bind pose, non-identity rest rotations on every joint, or only
//! the bones VRM 1.0 requires, in any combination. [`Variant::family`] is the standard set
//! evaluations run on; [`write_family`] writes it to a folder to look at.
//!
//! # Example
//! ```
//! use pliant_avatar::mannequin;
//! assert_eq!(&mannequin::DEFAULT_VRM[0..4], b"glTF");
//! ```

mod bind_pose;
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
mod variant;
mod vrm_extensions;

use std::path::{Path, PathBuf};

pub use proportions::{REST_POSITIONS, skeleton};
pub use variant::{DEFAULT_HEIGHT_M, RestStyle, Variant};

/// The built-in default avatar as VRM 1.0 GLB bytes (the committed output of
/// [`generate_default_vrm`]).
pub const DEFAULT_VRM: &[u8] = include_bytes!("../../../assets/default_avatar.vrm");

/// Builds the default avatar's VRM 1.0 GLB bytes: `generate_vrm(&Variant::default_avatar())`.
pub fn generate_default_vrm() -> Vec<u8> {
    generate_vrm(&Variant::default_avatar())
}

/// Builds a mannequin variant's VRM 1.0 GLB bytes. Deterministic: the same bytes every run
/// (geometry in `f64`, JSON maps with sorted keys, shortest round-trip float formatting).
///
/// # Example
/// ```
/// use pliant_avatar::{Avatar, mannequin::{self, Variant}};
/// let tall = mannequin::generate_vrm(&Variant::default_avatar().with_height(2.0));
/// let tall = Avatar::from_slice(&tall).expect("a variant loads");
/// let ratio = tall.skeleton.height() / mannequin::skeleton().height();
/// assert!((ratio - 1.25).abs() < 1e-3);
/// ```
pub fn generate_vrm(variant: &Variant) -> Vec<u8> {
    let (root, bin) = document::build(variant);
    // Serializing plain data with string keys cannot fail; fall back to an empty document
    // rather than panic (the asset tests would catch it).
    let json = serde_json::to_vec(&root).unwrap_or_default();
    glb::write(&json, &bin)
}

/// Writes every member of [`Variant::family`] into `dir` (created if missing) as
/// `mannequin-<name>.vrm`, and returns the paths written, in family order.
///
/// `cargo run -p pliant-avatar --example mannequin_family -- OUT_DIR` does this from the
/// command line.
pub fn write_family(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir)?;
    Variant::family()
        .iter()
        .map(|variant| {
            let path = dir.join(format!("mannequin-{}.vrm", variant.name()));
            std::fs::write(&path, generate_vrm(variant))?;
            Ok(path)
        })
        .collect()
}
