//! Item pictures: simple icons drawn in code for the built-in gifts (no downloaded art), and
//! user PNGs fitted into the 256×256 square that T.I.T.S. clients expect.

use std::io::Cursor;

use image::{ImageFormat, Rgba, RgbaImage, imageops};

use super::gift_shape::GiftShape;

/// Side of every item picture, in pixels (T.I.T.S.'s `encodedImage` is 256×256).
pub const ICON_SIZE: u32 = 256;

const CLEAR: Rgba<u8> = Rgba([0, 0, 0, 0]);

/// Draws the built-in icon for `shape` in `colour` and encodes it as PNG.
pub fn builtin_icon_png(shape: GiftShape, colour: [u8; 3]) -> Result<Vec<u8>, image::ImageError> {
    let image = match shape {
        GiftShape::Box | GiftShape::PngBox => draw_box(colour),
        GiftShape::Ball => draw_ball(colour),
        GiftShape::Weight => draw_weight(colour),
        GiftShape::Plushie => draw_plushie(colour),
    };
    encode_png(&image)
}

/// Decodes a user picture (PNG or JPEG), scales it to fit a 256×256 square keeping its
/// aspect ratio, centres it on a transparent background and re-encodes it as PNG.
pub fn fit_user_picture(bytes: &[u8]) -> Result<Vec<u8>, image::ImageError> {
    let decoded = image::load_from_memory(bytes)?;
    let fitted = decoded
        .resize(ICON_SIZE, ICON_SIZE, imageops::FilterType::Triangle)
        .to_rgba8();
    let mut square = RgbaImage::from_pixel(ICON_SIZE, ICON_SIZE, CLEAR);
    let x = i64::from((ICON_SIZE - fitted.width()) / 2);
    let y = i64::from((ICON_SIZE - fitted.height()) / 2);
    imageops::overlay(&mut square, &fitted, x, y);
    encode_png(&square)
}

fn encode_png(image: &RgbaImage) -> Result<Vec<u8>, image::ImageError> {
    let mut bytes = Cursor::new(Vec::new());
    image.write_to(&mut bytes, ImageFormat::Png)?;
    Ok(bytes.into_inner())
}

fn rgba(colour: [u8; 3]) -> Rgba<u8> {
    Rgba([colour[0], colour[1], colour[2], 255])
}

fn shade(colour: [u8; 3], factor: f32) -> Rgba<u8> {
    let scale = |c: u8| (f32::from(c) * factor).clamp(0.0, 255.0) as u8;
    Rgba([scale(colour[0]), scale(colour[1]), scale(colour[2]), 255])
}

/// Fills every pixel whose centre satisfies `inside(x, y)` (coordinates in pixels).
fn fill(image: &mut RgbaImage, colour: Rgba<u8>, inside: impl Fn(f32, f32) -> bool) {
    for (x, y, pixel) in image.enumerate_pixels_mut() {
        if inside(x as f32 + 0.5, y as f32 + 0.5) {
            *pixel = colour;
        }
    }
}

fn in_circle(cx: f32, cy: f32, r: f32) -> impl Fn(f32, f32) -> bool {
    move |x, y| (x - cx).powi(2) + (y - cy).powi(2) <= r * r
}

fn in_rect(x0: f32, y0: f32, x1: f32, y1: f32) -> impl Fn(f32, f32) -> bool {
    move |x, y| x >= x0 && x < x1 && y >= y0 && y < y1
}

/// A cardboard-style crate: border, face, and a strip of tape.
fn draw_box(colour: [u8; 3]) -> RgbaImage {
    let mut image = RgbaImage::from_pixel(ICON_SIZE, ICON_SIZE, CLEAR);
    fill(
        &mut image,
        shade(colour, 0.6),
        in_rect(28.0, 28.0, 228.0, 228.0),
    );
    fill(&mut image, rgba(colour), in_rect(40.0, 40.0, 216.0, 216.0));
    fill(
        &mut image,
        shade(colour, 1.3),
        in_rect(112.0, 40.0, 144.0, 216.0),
    );
    image
}

/// A ball with an outline and a highlight.
fn draw_ball(colour: [u8; 3]) -> RgbaImage {
    let mut image = RgbaImage::from_pixel(ICON_SIZE, ICON_SIZE, CLEAR);
    fill(
        &mut image,
        shade(colour, 0.6),
        in_circle(128.0, 128.0, 104.0),
    );
    fill(&mut image, rgba(colour), in_circle(128.0, 128.0, 94.0));
    fill(&mut image, shade(colour, 1.6), in_circle(96.0, 92.0, 22.0));
    image
}

/// A cartoon weight: a trapezoid with a handle and "10 t" on it.
fn draw_weight(colour: [u8; 3]) -> RgbaImage {
    let mut image = RgbaImage::from_pixel(ICON_SIZE, ICON_SIZE, CLEAR);
    // Handle: a ring above the body.
    let outer = in_circle(128.0, 70.0, 40.0);
    let inner = in_circle(128.0, 70.0, 22.0);
    fill(&mut image, shade(colour, 0.7), |x, y| {
        outer(x, y) && !inner(x, y)
    });
    // Body: narrower at the top (y = 90) than at the bottom (y = 230).
    fill(&mut image, rgba(colour), |x, y| {
        if !(90.0..230.0).contains(&y) {
            return false;
        }
        let half_width = 60.0 + (y - 90.0) / 140.0 * 50.0;
        (x - 128.0).abs() <= half_width
    });
    draw_text(&mut image, "10 t", 59, 145, 6, Rgba([255, 255, 255, 255]));
    image
}

/// A teddy-like plushie: head, two ears, eyes and a snout.
fn draw_plushie(colour: [u8; 3]) -> RgbaImage {
    let mut image = RgbaImage::from_pixel(ICON_SIZE, ICON_SIZE, CLEAR);
    let body = rgba(colour);
    let dark = shade(colour, 0.55);
    fill(&mut image, body, in_circle(64.0, 64.0, 40.0));
    fill(&mut image, body, in_circle(192.0, 64.0, 40.0));
    fill(&mut image, dark, in_circle(64.0, 64.0, 20.0));
    fill(&mut image, dark, in_circle(192.0, 64.0, 20.0));
    fill(&mut image, body, in_circle(128.0, 140.0, 96.0));
    fill(
        &mut image,
        shade(colour, 1.35),
        in_circle(128.0, 172.0, 36.0),
    );
    fill(
        &mut image,
        Rgba([30, 20, 20, 255]),
        in_circle(92.0, 120.0, 11.0),
    );
    fill(
        &mut image,
        Rgba([30, 20, 20, 255]),
        in_circle(164.0, 120.0, 11.0),
    );
    fill(
        &mut image,
        Rgba([30, 20, 20, 255]),
        in_circle(128.0, 160.0, 12.0),
    );
    image
}

/// 5×7 bitmap glyphs for the few characters the icons print; a set bit is a lit pixel,
/// most significant of the low five bits on the left.
fn glyph(c: char) -> Option<[u8; 7]> {
    match c {
        '0' => Some([
            0b01110, 0b10001, 0b10011, 0b10101, 0b11001, 0b10001, 0b01110,
        ]),
        '1' => Some([
            0b00100, 0b01100, 0b00100, 0b00100, 0b00100, 0b00100, 0b01110,
        ]),
        't' => Some([
            0b01000, 0b01000, 0b11110, 0b01000, 0b01000, 0b01001, 0b00110,
        ]),
        _ => None,
    }
}

/// Prints `text` with its top-left corner at (`x`, `y`), each glyph pixel `scale` pixels
/// wide; characters without a glyph (space) just advance.
fn draw_text(image: &mut RgbaImage, text: &str, x: u32, y: u32, scale: u32, colour: Rgba<u8>) {
    let mut left = x;
    for c in text.chars() {
        if let Some(rows) = glyph(c) {
            for (row, bits) in rows.iter().enumerate() {
                for col in 0..5u32 {
                    if bits & (0b10000 >> col) == 0 {
                        continue;
                    }
                    let px = left + col * scale;
                    let py = y + row as u32 * scale;
                    for dy in 0..scale {
                        for dx in 0..scale {
                            if let Some(p) = image.get_pixel_mut_checked(px + dx, py + dy) {
                                *p = colour;
                            }
                        }
                    }
                }
            }
        }
        left += 6 * scale;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decode(png: &[u8]) -> RgbaImage {
        image::load_from_memory_with_format(png, ImageFormat::Png)
            .expect("valid PNG")
            .to_rgba8()
    }

    #[test]
    fn builtin_icons_are_256_square_and_not_blank() {
        for shape in [
            GiftShape::Box,
            GiftShape::Ball,
            GiftShape::Weight,
            GiftShape::Plushie,
        ] {
            let image = decode(&builtin_icon_png(shape, [200, 80, 40]).expect("encodes"));
            assert_eq!(image.dimensions(), (ICON_SIZE, ICON_SIZE), "{shape:?}");
            let opaque = image.pixels().filter(|p| p[3] == 255).count();
            let total = (ICON_SIZE * ICON_SIZE) as usize;
            assert!(
                opaque > total / 5 && opaque < total,
                "{shape:?}: {opaque} opaque"
            );
            // The corner stays transparent so the picture sits on any background.
            assert_eq!(image.get_pixel(0, 0)[3], 0, "{shape:?}");
        }
    }

    #[test]
    fn weight_icon_prints_white_text() {
        let image = decode(&builtin_icon_png(GiftShape::Weight, [60, 60, 70]).expect("encodes"));
        let white = image
            .pixels()
            .filter(|p| p.0 == [255, 255, 255, 255])
            .count();
        // "10 t" has 10 + 19 + 12 lit glyph cells of 6×6 pixels.
        assert_eq!(white, (10 + 19 + 12) * 36);
    }

    #[test]
    fn user_picture_is_fitted_and_centred() {
        let wide = RgbaImage::from_pixel(100, 50, Rgba([10, 200, 10, 255]));
        let png = encode_png(&wide).expect("encodes");
        let fitted = decode(&fit_user_picture(&png).expect("fits"));
        assert_eq!(fitted.dimensions(), (256, 256));
        assert_eq!(fitted.get_pixel(128, 128).0, [10, 200, 10, 255]);
        assert_eq!(fitted.get_pixel(128, 10)[3], 0, "letterboxed above");
        assert_eq!(fitted.get_pixel(128, 245)[3], 0, "letterboxed below");
    }

    #[test]
    fn garbage_is_an_error_not_a_panic() {
        assert!(fit_user_picture(b"definitely not a png").is_err());
        assert!(fit_user_picture(&[]).is_err());
    }
}
