//! The outer container: sniffing what a file is, and splitting a GLB into its JSON and BIN
//! chunks with checked lengths (the `gltf` crate's own GLB reader reports less precisely).

use super::LoadError;

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// The JSON text and optional binary chunk of a glTF file.
pub(crate) struct Container<'a> {
    /// The glTF JSON.
    pub json: &'a [u8],
    /// The GLB `BIN` chunk, if any.
    pub bin: Option<&'a [u8]>,
}

/// Splits the file into JSON and BIN, or says what the bytes look like if they are not glTF.
pub(crate) fn split(bytes: &[u8]) -> Result<Container<'_>, LoadError> {
    if bytes.starts_with(GLB_MAGIC) {
        return split_glb(bytes);
    }
    let text_start = skip_bom_and_space(bytes);
    if bytes.get(text_start) == Some(&b'{') {
        return Ok(Container {
            json: &bytes[text_start..],
            bin: None,
        });
    }
    Err(LoadError::NotGltf(describe_foreign(bytes)))
}

fn split_glb(bytes: &[u8]) -> Result<Container<'_>, LoadError> {
    let header = |i: usize| read_u32(bytes, i);
    let (Some(version), Some(length)) = (header(4), header(8)) else {
        return Err(LoadError::Glb(format!(
            "file is {} bytes, shorter than the 12-byte header",
            bytes.len()
        )));
    };
    if version != 2 {
        return Err(LoadError::Glb(format!(
            "version {version}; only glTF 2.0 is supported"
        )));
    }
    let length = length as usize;
    if length > bytes.len() {
        return Err(LoadError::Glb(format!(
            "header says {length} bytes but the file has {} (truncated?)",
            bytes.len()
        )));
    }
    let body = &bytes[..length];
    let mut offset = 12;
    let mut json = None;
    let mut bin = None;
    while offset < body.len() {
        let (Some(chunk_length), Some(chunk_type)) =
            (read_u32(body, offset), read_u32(body, offset + 4))
        else {
            return Err(LoadError::Glb(format!(
                "chunk header at byte {offset} is cut off"
            )));
        };
        let start = offset + 8;
        let end = start
            .checked_add(chunk_length as usize)
            .filter(|&end| end <= body.len())
            .ok_or_else(|| {
                LoadError::Glb(format!(
                    "chunk at byte {offset} claims {chunk_length} bytes but only {} remain (truncated?)",
                    body.len() - start.min(body.len())
                ))
            })?;
        let data = &body[start..end];
        match chunk_type {
            CHUNK_JSON if json.is_none() => json = Some(data),
            CHUNK_BIN if bin.is_none() && json.is_some() => bin = Some(data),
            _ => {} // unknown chunks must be ignored
        }
        // Chunks are 4-byte aligned; a writer that forgot the padding still ends exactly.
        offset = end.next_multiple_of(4);
    }
    let json = json.ok_or_else(|| LoadError::Glb("no JSON chunk".into()))?;
    Ok(Container { json, bin })
}

fn read_u32(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

fn skip_bom_and_space(bytes: &[u8]) -> usize {
    let mut i = if bytes.starts_with(&[0xEF, 0xBB, 0xBF]) {
        3
    } else {
        0
    };
    while bytes.get(i).is_some_and(|b| b.is_ascii_whitespace()) {
        i += 1;
    }
    i
}

/// A short description of bytes that are not glTF: what they start with and what they look
/// like (HTML pages saved as `.vrm` are common).
fn describe_foreign(bytes: &[u8]) -> String {
    if bytes.is_empty() {
        return "the file is empty".into();
    }
    let start = skip_bom_and_space(bytes);
    let head = &bytes[start..bytes.len().min(start + 64)];
    let lower: Vec<u8> = head.iter().map(u8::to_ascii_lowercase).collect();
    let looks_like = if lower.starts_with(b"<!doctype html") || lower.starts_with(b"<html") {
        Some("looks like an HTML page")
    } else if lower.starts_with(b"<") {
        Some("looks like XML or HTML")
    } else if bytes.starts_with(b"\x89PNG") {
        Some("looks like a PNG image")
    } else if bytes.starts_with(&[0xFF, 0xD8, 0xFF]) {
        Some("looks like a JPEG image")
    } else if bytes.starts_with(b"PK\x03\x04") {
        Some("looks like a ZIP archive")
    } else if bytes.starts_with(b"Kayd") || bytes.starts_with(b"FBX") {
        Some("looks like an FBX file")
    } else if lower.starts_with(b"version https://git-lfs") {
        Some("looks like a Git LFS pointer, not the file itself")
    } else {
        None
    };
    let shown: String = String::from_utf8_lossy(&head[..head.len().min(5)])
        .chars()
        .map(|c| if c.is_control() { '·' } else { c })
        .collect();
    let start_text = format!("starts with '{shown}…'");
    match looks_like {
        Some(kind) => format!("{start_text}, {kind}"),
        None => format!("{start_text}, no 'glTF' magic and no JSON object"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn html_is_named() {
        let Err(err) = split(b"<!DOCTYPE html><html><body>404</body></html>") else {
            panic!("HTML accepted");
        };
        let message = err.to_string();
        assert_eq!(
            message,
            "not a glTF/VRM file (starts with '<!DOC…', looks like an HTML page)"
        );
    }

    #[test]
    fn truncated_header_and_chunks_are_reported() {
        let Err(err) = split(b"glTF\x02\x00") else {
            panic!("short header accepted");
        };
        assert!(
            err.to_string().contains("shorter than the 12-byte header"),
            "{err}"
        );
        let mut glb = b"glTF".to_vec();
        glb.extend(2u32.to_le_bytes());
        glb.extend(40u32.to_le_bytes());
        glb.extend(100u32.to_le_bytes());
        glb.extend(CHUNK_JSON.to_le_bytes());
        glb.resize(40, b' ');
        let Err(err) = split(&glb) else {
            panic!("overlong chunk accepted");
        };
        assert!(err.to_string().contains("claims 100 bytes"), "{err}");
    }

    #[test]
    fn json_text_is_passed_through() {
        let container = split(b"\xEF\xBB\xBF  {\"asset\":{}}").expect("JSON glTF");
        assert_eq!(container.json, b"{\"asset\":{}}");
        assert!(container.bin.is_none());
    }
}
