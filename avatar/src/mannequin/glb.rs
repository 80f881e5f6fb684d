//! The binary glTF container: a 12-byte header, a JSON chunk padded with spaces and a
//! binary chunk padded with zeros, each chunk 4-byte aligned (glTF 2.0 §4.4).

/// `glTF` in little-endian.
const MAGIC: u32 = 0x4654_6C67;
/// Chunk type of the JSON chunk (`JSON`).
const CHUNK_JSON: u32 = 0x4E4F_534A;
/// Chunk type of the binary chunk (`BIN\0`).
const CHUNK_BIN: u32 = 0x004E_4942;

fn padded(bytes: &[u8], pad: u8) -> Vec<u8> {
    let mut out = bytes.to_vec();
    while !out.len().is_multiple_of(4) {
        out.push(pad);
    }
    out
}

/// Wraps a JSON document and its binary buffer into GLB bytes.
pub(crate) fn write(json: &[u8], bin: &[u8]) -> Vec<u8> {
    let json = padded(json, b' ');
    let bin = padded(bin, 0);
    let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(&MAGIC.to_le_bytes());
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(&CHUNK_JSON.to_le_bytes());
    out.extend_from_slice(&json);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(&CHUNK_BIN.to_le_bytes());
        out.extend_from_slice(&bin);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunks_are_padded_and_lengths_add_up() {
        let glb = write(b"{\"a\":1}", &[1, 2, 3, 4, 5]);
        assert_eq!(&glb[0..4], b"glTF");
        assert_eq!(
            u32::from_le_bytes([glb[8], glb[9], glb[10], glb[11]]) as usize,
            glb.len()
        );
        assert_eq!(&glb[12..20], &[8, 0, 0, 0, b'J', b'S', b'O', b'N']);
        assert_eq!(&glb[20..28], b"{\"a\":1} ");
        assert_eq!(&glb[28..36], &[8, 0, 0, 0, b'B', b'I', b'N', 0]);
        assert_eq!(&glb[36..44], &[1, 2, 3, 4, 5, 0, 0, 0]);
    }
}
