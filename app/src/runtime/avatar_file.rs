//! Loading the avatar a slot shows: a VRM / glTF file, or the built-in one.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use pliant_avatar::{Avatar, LoadError};

/// Why an avatar could not be loaded, as a sentence for the status line.
#[derive(Debug, thiserror::Error)]
pub enum AvatarLoadError {
    /// The avatar built into pliant failed (a broken build).
    #[error("the built-in avatar failed to load: {0}")]
    Builtin(LoadError),
    /// A file could not be read or is no usable avatar.
    #[error("cannot load {}: {source}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// The loader's reason.
        source: LoadError,
    },
}

/// Loads an avatar file, or the built-in one for `None`.
pub fn load_avatar(path: Option<&Path>) -> Result<Arc<Avatar>, AvatarLoadError> {
    match path {
        None => Avatar::builtin_default()
            .map(Arc::new)
            .map_err(AvatarLoadError::Builtin),
        Some(path) => Avatar::load(path)
            .map(Arc::new)
            .map_err(|source| AvatarLoadError::File {
                path: path.to_owned(),
                source,
            }),
    }
}

/// The file name part of a path, for messages.
pub fn file_label(path: &Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}
