//! Where the matrix's avatars come from: generated mannequin variants, and every humanoid
//! model in a folder (a file that is not a humanoid avatar is listed as skipped, with why).

use std::path::Path;

use pliant_avatar::Avatar;
use pliant_avatar::mannequin::{self, Variant};
use serde::Serialize;

use super::MatrixAvatar;
use crate::error::EvalError;

/// A file the matrix did not run, and why.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Skipped {
    /// The file.
    pub file: String,
    /// Why (the loader's message).
    pub why: String,
}

/// Every member of the mannequin family ([`Variant::family`]), generated and loaded
/// through the same loader as a user's file.
pub fn mannequin_family() -> Result<Vec<MatrixAvatar>, EvalError> {
    Variant::family()
        .iter()
        .map(|variant| {
            let bytes = mannequin::generate_vrm(variant);
            let avatar = Avatar::from_slice(&bytes).map_err(|e| {
                EvalError::InvalidOption(format!("mannequin {}: {e}", variant.name()))
            })?;
            Ok(MatrixAvatar {
                name: format!("mannequin-{}", variant.name()),
                avatar,
            })
        })
        .collect()
}

/// Every `.vrm`, `.glb` and `.gltf` in `dir` (sorted by name) that loads as a humanoid.
pub fn from_folder(dir: &Path) -> Result<(Vec<MatrixAvatar>, Vec<Skipped>), EvalError> {
    let entries = std::fs::read_dir(dir).map_err(|source| EvalError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut paths: Vec<_> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.extension().and_then(|e| e.to_str()).is_some_and(|e| {
                ["vrm", "glb", "gltf"]
                    .iter()
                    .any(|x| e.eq_ignore_ascii_case(x))
            })
        })
        .collect();
    paths.sort();
    let (mut avatars, mut skipped) = (Vec::new(), Vec::new());
    for path in paths {
        let file = path.file_name().map_or_else(
            || path.display().to_string(),
            |n| n.to_string_lossy().into(),
        );
        match Avatar::load(&path) {
            Ok(avatar) => avatars.push(MatrixAvatar { name: file, avatar }),
            Err(e) => skipped.push(Skipped {
                file,
                why: e.to_string(),
            }),
        }
    }
    Ok((avatars, skipped))
}
