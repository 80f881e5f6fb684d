//! Why a file could not be loaded as an avatar.

use std::path::PathBuf;

use crate::HumanoidBone;

/// Why a file could not be loaded as an [`crate::Avatar`].
///
/// Every message names the part of the file that is wrong (accessor, node, bone ...), so the
/// app can show it to the user as one line.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    Io {
        /// The file or external buffer that failed.
        path: PathBuf,
        /// The operating-system error.
        source: std::io::Error,
    },
    /// The file is not one pliant may open as an avatar (a device, FIFO or folder, or too
    /// large).
    #[error("cannot use {} as an avatar: it {reason}", path.display())]
    File {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The bytes are not glTF at all (neither a GLB container nor glTF JSON).
    #[error("not a glTF/VRM file ({0})")]
    NotGltf(String),
    /// The GLB container (header or chunks) is broken.
    #[error("broken GLB container: {0}")]
    Glb(String),
    /// The glTF JSON does not parse.
    #[error("invalid glTF JSON: {0}")]
    Json(String),
    /// A buffer is missing, short, or cannot be read.
    #[error("buffer {index}: {reason}")]
    Buffer {
        /// Index in `buffers`.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// An image refers to a file it may not read, or is too large to decode.
    #[error("image {index}: {reason}")]
    Image {
        /// Index in `images`.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// A buffer view is out of range of its buffer.
    #[error("buffer view {index}: {reason}")]
    BufferView {
        /// Index in `bufferViews`.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// An accessor is malformed, out of range, or of the wrong type for its use.
    #[error("accessor {index}: {reason}")]
    Accessor {
        /// Index in `accessors`.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// A node has a bad transform or a bad place in the hierarchy.
    #[error("node {index}: {reason}")]
    Node {
        /// Index in `nodes`.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// A mesh primitive is unusable.
    #[error("mesh {mesh} primitive {primitive}: {reason}")]
    Primitive {
        /// Index in `meshes`.
        mesh: usize,
        /// Index in the mesh's `primitives`.
        primitive: usize,
        /// What is wrong.
        reason: String,
    },
    /// A skin is unusable.
    #[error("skin {index}: {reason}")]
    Skin {
        /// Index in `skins`.
        index: usize,
        /// What is wrong.
        reason: String,
    },
    /// An index into some glTF array is out of range.
    #[error("{what} refers to {target} {index}, but the file has only {len}")]
    OutOfRange {
        /// Where the reference is (`"node 3 mesh"`, `"texture 2 source"`).
        what: String,
        /// What kind of thing it refers to (`"mesh"`).
        target: &'static str,
        /// The index found.
        index: usize,
        /// How many there are.
        len: usize,
    },
    /// A plain glTF file without a VRM extension: no humanoid, so no avatar.
    #[error(
        "this is a plain glTF file with no humanoid bone map (no VRM or VRMC_vrm extension), so it cannot be used as an avatar"
    )]
    NoHumanoid,
    /// The VRM humanoid map is malformed (points at a missing node, maps one node twice ...).
    #[error("humanoid: {0}")]
    Humanoid(String),
    /// The humanoid lacks bones that pliant needs (VRM 1.0's required set).
    #[error("the humanoid lacks required bones: {}", bone_names(.0))]
    MissingRequiredBones(Vec<HumanoidBone>),
    /// The file parses but is not a plausible body (absurd height, bone length, vertex
    /// position or inverse bind matrix), which IK and physics cannot work with.
    #[error("not a plausible avatar: {0}")]
    Implausible(String),
    /// A VRM extension (`VRM`, `VRMC_vrm`, `VRMC_springBone`, ...) is malformed.
    #[error("{extension} extension: {reason}")]
    Extension {
        /// The extension name.
        extension: &'static str,
        /// What is wrong.
        reason: String,
    },
}

fn bone_names(bones: &[HumanoidBone]) -> String {
    bones
        .iter()
        .map(|b| b.vrm1_name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Checks an index into an array of `len` elements.
pub(crate) fn check_index(
    index: usize,
    len: usize,
    what: impl FnOnce() -> String,
    target: &'static str,
) -> Result<usize, LoadError> {
    if index < len {
        Ok(index)
    } else {
        Err(LoadError::OutOfRange {
            what: what(),
            target,
            index,
            len,
        })
    }
}
