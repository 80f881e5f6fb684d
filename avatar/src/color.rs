//! Colour transfer functions.

/// sRGB transfer function (gamma → linear), as three-vrm's `gammaEOTF`.
pub(crate) fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}
