//! Importing buffer bytes: the GLB `BIN` chunk, `data:` URIs, and external files next to a
//! `.gltf` file.

use std::path::Path;

use base64::Engine as _;
use gltf::json::Root;

use super::{LoadError, accessor::BufferData};

/// Where external files (buffers, images) are looked up.
#[derive(Clone, Copy)]
pub(crate) enum Base<'a> {
    /// Loaded from memory: external references are an error.
    None,
    /// Loaded from a file in this folder.
    Folder(&'a Path),
}

/// Reads a URI's bytes: a base64 `data:` URI, or a file relative to `base`.
pub(crate) fn read_uri(uri: &str, base: Base<'_>) -> Result<Vec<u8>, String> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (_, payload) = rest
            .split_once(";base64,")
            .ok_or_else(|| "data URI is not base64".to_string())?;
        return base64::engine::general_purpose::STANDARD
            .decode(payload.trim())
            .map_err(|e| format!("bad base64 in data URI: {e}"));
    }
    if uri.contains("://") {
        return Err(format!("URI '{uri}' is not a local file"));
    }
    match base {
        Base::None => Err(format!(
            "refers to an external file '{uri}', which needs the file's folder (load it from a path)"
        )),
        Base::Folder(folder) => {
            let path = folder.join(percent_decode(uri));
            std::fs::read(&path).map_err(|e| format!("cannot read {}: {e}", path.display()))
        }
    }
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
            Some(uri) => {
                read_uri(uri, base).map_err(|reason| LoadError::Buffer { index, reason })?
            }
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
        assert!(err.contains("model.bin"), "{err}");
    }
}
