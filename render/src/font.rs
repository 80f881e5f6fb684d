//! A tiny built-in 5×7 bitmap font for the meter's label and the weight's "10 t": enough
//! glyphs for numbers and a few capitals, no font files or text shaping needed.

/// Glyph width and height in font pixels, and the gap between glyphs.
pub(crate) const GLYPH_WIDTH: u32 = 5;
pub(crate) const GLYPH_HEIGHT: u32 = 7;
pub(crate) const GLYPH_GAP: u32 = 1;

/// Rows top to bottom; bit 4 is the leftmost pixel.
fn glyph(c: char) -> [u8; 7] {
    match c {
        '0' => [0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E],
        '1' => [0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E],
        '2' => [0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F],
        '3' => [0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E],
        '4' => [0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02],
        '5' => [0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E],
        '6' => [0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E],
        '7' => [0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08],
        '8' => [0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E],
        '9' => [0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C],
        '.' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C],
        '_' => [0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F],
        '/' => [0x01, 0x02, 0x02, 0x04, 0x08, 0x08, 0x10],
        'K' => [0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11],
        'k' => [0x10, 0x10, 0x12, 0x14, 0x18, 0x14, 0x12],
        'S' => [0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E],
        'T' => [0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04],
        't' => [0x08, 0x08, 0x1C, 0x08, 0x08, 0x08, 0x06],
        'I' => [0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E],
        'F' => [0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10],
        // Space and anything the font lacks draw as a blank cell.
        _ => [0; 7],
    }
}

/// Width of `text` in font pixels (before scaling).
pub(crate) fn text_width(text: &str) -> u32 {
    let n = text.chars().count() as u32;
    if n == 0 {
        0
    } else {
        n * (GLYPH_WIDTH + GLYPH_GAP) - GLYPH_GAP
    }
}

/// Calls `set(x, y)` for every lit font pixel of `text`, with (0, 0) its top-left.
pub(crate) fn for_each_lit_pixel(text: &str, mut set: impl FnMut(u32, u32)) {
    for (i, c) in text.chars().enumerate() {
        let origin = i as u32 * (GLYPH_WIDTH + GLYPH_GAP);
        for (row, bits) in glyph(c).iter().enumerate() {
            for col in 0..GLYPH_WIDTH {
                if bits & (0x10 >> col) != 0 {
                    set(origin + col, row as u32);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn digits_are_distinct_and_lit() {
        let digits: Vec<[u8; 7]> = ('0'..='9').map(glyph).collect();
        for (i, a) in digits.iter().enumerate() {
            assert!(a.iter().any(|&r| r != 0), "digit {i} is blank");
            for b in &digits[i + 1..] {
                assert_ne!(a, b);
            }
        }
    }

    #[test]
    fn pixels_stay_inside_the_text_box() {
        let text = "K 9.5";
        let (mut max_x, mut max_y, mut count) = (0, 0, 0);
        for_each_lit_pixel(text, |x, y| {
            max_x = max_x.max(x);
            max_y = max_y.max(y);
            count += 1;
        });
        assert!(max_x < text_width(text) && max_y < GLYPH_HEIGHT && count > 20);
    }
}
