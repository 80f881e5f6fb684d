//! Importing buffer bytes: the GLB `BIN` chunk, `data:` URIs, and external files next to a
//! `.gltf` file.
//!
//! A downloaded avatar must not read the user's other files. So a `.vrm`/`.glb` reads only
//! its own bytes (the `BIN` chunk and `data:` URIs); a `.gltf` may also read regular files
//! in or below its own folder: no absolute paths, no `..`, no devices, FIFOs or symlinks that
//! lead out, each file at most [`MAX_EXTERNAL_BYTES`]. The rules follow the glTF 2.0
//! specification's "URIs" section (relative paths resolve against the file) and the
//! path-traversal advice of the OWASP "Path Traversal" page.

use std::fs::File;
use std::io::Read as _;
use std::path::{Component, Path, PathBuf};

use base64::Engine as _;
use gltf::json::Root;

use super::{LoadError, accessor::BufferData};

/// Largest external file (buffer or image) a `.gltf` may refer to.
pub(crate) const MAX_EXTERNAL_BYTES: u64 = 512 << 20;

/// Where external files (buffers, images) may be looked up.
#[derive(Clone, Copy)]
pub(crate) enum Base<'a> {
    /// Loaded from memory or from a `.vrm`/`.glb`: only the file's own bytes and `data:`
    /// URIs.
    None,
    /// A `.gltf` file in this folder: regular files in or below it.
    Folder(&'a Path),
}

/// Why a URI gave no bytes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(crate) enum UriError {
    /// Reading it is against the rules above (outside file, device, too large): the whole
    /// avatar is refused.
    Refused(String),
    /// Allowed but missing or undecodable (a textures can fall back to white).
    Unreadable(String),
}

impl UriError {
    /// The reason, for messages.
    pub(crate) fn into_reason(self) -> String {
        match self {
            UriError::Refused(r) | UriError::Unreadable(r) => r,
        }
    }
}

/// At most 80 characters of `text`, so a hostile URI cannot flood a message.
pub(crate) fn shorten(text: &str) -> String {
    const MAX: usize = 80;
    if text.chars().count() <= MAX {
        return text.to_string();
    }
    let head: String = text.chars().take(MAX).collect();
    format!("{head}…")
}

/// Reads a URI's bytes: a base64 `data:` URI, or (for a `.gltf`) a file beside it.
pub(crate) fn read_uri(uri: &str, base: Base<'_>) -> Result<Vec<u8>, UriError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, payload) = rest
            .split_once(";base64,")
            .ok_or_else(|| UriError::Unreadable("data URI is not base64".into()))?;
        return base64::engine::general_purpose::STANDARD
            .decode(payload.trim())
            .map_err(|e| UriError::Unreadable(format!("bad base64 in data URI: {e}")));
    }
    let shown = shorten(uri);
    if uri.contains("://") {
        return Err(UriError::Refused(format!(
            "URI '{shown}' is not a local file"
        )));
    }
    match base {
        Base::None => Err(UriError::Refused(format!(
            "refers to an outside file '{shown}'; a .vrm/.glb may use only its own bytes and data: URIs"
        ))),
        Base::Folder(folder) => read_beside(folder, &percent_decode(uri), &shown),
    }
}

/// Reads `relative` from `folder` under the rules in the module doc.
fn read_beside(folder: &Path, relative: &str, shown: &str) -> Result<Vec<u8>, UriError> {
    let refuse = |why: &str| Err(UriError::Refused(format!("'{shown}' {why}")));
    let relative_path = Path::new(relative);
    // Backslashes and drive letters are path syntax on Windows; refuse them everywhere so
    // a file behaves the same on every machine.
    if relative.is_empty()
        || relative.contains(['\\', '\0'])
        || relative.contains(':')
        || relative_path.is_absolute()
    {
        return refuse("is not a plain relative path");
    }
    if relative_path
        .components()
        .any(|c| !matches!(c, Component::Normal(_) | Component::CurDir))
    {
        return refuse("leaves the file's folder ('..')");
    }
    let path = folder.join(relative_path);
    let unreadable =
        |e: std::io::Error| UriError::Unreadable(format!("cannot read '{shown}': {e}"));
    // Resolving symlinks (of the file and of any folder on the way) and comparing with the
    // resolved folder catches links that lead out.
    let resolved = path.canonicalize().map_err(unreadable)?;
    let resolved_folder = folder.canonicalize().map_err(unreadable)?;
    if !resolved.starts_with(&resolved_folder) {
        return refuse("is a link that leads out of the file's folder");
    }
    let metadata = std::fs::metadata(&resolved).map_err(unreadable)?;
    if !metadata.is_file() {
        return refuse("is not a regular file (a device, FIFO or folder)");
    }
    if metadata.len() > MAX_EXTERNAL_BYTES {
        return refuse(&format!(
            "is {} MiB; external files may be at most {} MiB",
            metadata.len() >> 20,
            MAX_EXTERNAL_BYTES >> 20
        ));
    }
    read_capped(&resolved, MAX_EXTERNAL_BYTES).map_err(|e| match e {
        CappedReadError::Io(e) => unreadable(e),
        CappedReadError::TooLarge => UriError::Refused(format!(
            "'{shown}' grew past {} MiB while being read",
            MAX_EXTERNAL_BYTES >> 20
        )),
    })
}

/// Why [`read_capped`] failed.
#[derive(Debug)]
pub(crate) enum CappedReadError {
    /// The operating-system error.
    Io(std::io::Error),
    /// More than the cap.
    TooLarge,
}

/// Reads a file, refusing more than `cap` bytes even if the file grows while being read.
pub(crate) fn read_capped(path: &Path, cap: u64) -> Result<Vec<u8>, CappedReadError> {
    let file = File::open(path).map_err(CappedReadError::Io)?;
    let mut bytes = Vec::new();
    file.take(cap.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(CappedReadError::Io)?;
    if bytes.len() as u64 > cap {
        return Err(CappedReadError::TooLarge);
    }
    Ok(bytes)
}

/// Why `path` may not be opened as an avatar (not a regular file, or too large), if so.
pub(crate) fn check_avatar_file(path: &Path, cap: u64) -> Result<(), LoadError> {
    let refuse = |reason: String| LoadError::File {
        path: PathBuf::from(path),
        reason,
    };
    let metadata = std::fs::metadata(path).map_err(|source| LoadError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    if !metadata.is_file() {
        return Err(refuse(
            "is not a regular file (a device, FIFO or folder)".into(),
        ));
    }
    if metadata.len() > cap {
        return Err(refuse(format!(
            "is {} MiB; avatars may be at most {} MiB",
            metadata.len() >> 20,
            cap >> 20
        )));
    }
    Ok(())
}

fn percent_decode(uri: &str) -> String {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        if bytes[i] == b'%'
            && i + 2 < bytes.len()
            && let (Some(h), Some(l)) = (hex(bytes[i + 1]), hex(bytes[i + 2]))
        {
            out.push((h * 16 + l) as u8);
            i += 3;
            continue;
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Imports every buffer of the document and checks its declared length.
pub(crate) fn import(
    root: &Root,
    blob: Option<&[u8]>,
    base: Base<'_>,
) -> Result<BufferData, LoadError> {
    let mut blob = blob;
    let mut out = Vec::with_capacity(root.buffers.len());
    for (index, buffer) in root.buffers.iter().enumerate() {
        let data = match &buffer.uri {
            Some(uri) => read_uri(uri, base).map_err(|e| LoadError::Buffer {
                index,
                reason: e.into_reason(),
            })?,
            None => blob
                .take()
                .ok_or_else(|| LoadError::Buffer {
                    index,
                    reason: "has no URI and the file has no GLB BIN chunk".into(),
                })?
                .to_vec(),
        };
        let declared = buffer.byte_length.0;
        if (data.len() as u64) < declared {
            return Err(LoadError::Buffer {
                index,
                reason: format!(
                    "declares {declared} bytes but only {} are present (truncated?)",
                    data.len()
                ),
            });
        }
        out.push(data);
    }
    Ok(BufferData(out))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_uris_decode_and_percent_escapes_resolve() {
        assert_eq!(
            read_uri("data:application/octet-stream;base64,AAEC", Base::None),
            Ok(vec![0, 1, 2])
        );
        assert_eq!(percent_decode("my%20file.bin"), "my file.bin");
        assert_eq!(percent_decode("odd%2"), "odd%2");
        let err = read_uri("model.bin", Base::None).expect_err("no folder");
        assert!(
            matches!(&err, UriError::Refused(r) if r.contains("model.bin")),
            "{err:?}"
        );
    }

    #[test]
    fn folder_reads_stay_inside_and_refuse_special_files() {
        let folder = std::env::temp_dir().join(format!("pliant-uri-{}", std::process::id()));
        std::fs::create_dir_all(folder.join("sub")).expect("temp folder");
        std::fs::write(folder.join("sub/ok.bin"), [1, 2, 3]).expect("write");
        let base = Base::Folder(&folder);
        assert_eq!(read_uri("sub/ok.bin", base), Ok(vec![1, 2, 3]));
        assert_eq!(read_uri("./sub/ok%2Ebin", base), Ok(vec![1, 2, 3]));
        for bad in [
            "/etc/passwd",
            "../etc/passwd",
            "sub/../../x",
            "%2Fetc%2Fpasswd",
            "..%2F..%2Fx",
            "C:\\x",
            "sub\\ok.bin",
            "",
            "file:///etc/passwd",
        ] {
            assert!(
                matches!(read_uri(bad, base), Err(UriError::Refused(_))),
                "{bad:?} must be refused"
            );
        }
        #[cfg(unix)]
        {
            std::os::unix::fs::symlink("/etc/passwd", folder.join("link")).ok();
            std::os::unix::fs::symlink("/dev/zero", folder.join("zero")).ok();
            assert!(matches!(read_uri("link", base), Err(UriError::Refused(_))));
            assert!(matches!(read_uri("zero", base), Err(UriError::Refused(_))));
            std::fs::create_dir_all(folder.join("dir")).expect("dir");
            assert!(matches!(read_uri("dir", base), Err(UriError::Refused(_))));
        }
        assert!(matches!(
            read_uri("missing.bin", base),
            Err(UriError::Unreadable(_))
        ));
        let _ = std::fs::remove_dir_all(&folder);
        assert!(shorten(&"x".repeat(5000)).chars().count() <= 81);
    }
}
