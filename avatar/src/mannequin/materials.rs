//! The mannequin's palette: one MToon material per colour (MToon ignores vertex colours),
//! each with a plain PBR `baseColorFactor` fallback for viewers without MToon.

use gltf_json as json;
use serde_json::{Map, Value, json};

/// One colour of the mannequin. The discriminant is the glTF material index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub(crate) enum Paint {
    Skin,
    Top,
    Trousers,
    Shoes,
    Hair,
    HairTie,
    Eyes,
    EyeHighlight,
    Mouth,
    Blush,
}

impl Paint {
    /// Every paint, in material-index order.
    pub const ALL: [Paint; 10] = [
        Paint::Skin,
        Paint::Top,
        Paint::Trousers,
        Paint::Shoes,
        Paint::Hair,
        Paint::HairTie,
        Paint::Eyes,
        Paint::EyeHighlight,
        Paint::Mouth,
        Paint::Blush,
    ];

    /// glTF material index.
    pub fn index(self) -> u32 {
        self as u32
    }

    fn name(self) -> &'static str {
        match self {
            Paint::Skin => "skin",
            Paint::Top => "top",
            Paint::Trousers => "trousers",
            Paint::Shoes => "shoes",
            Paint::Hair => "hair",
            Paint::HairTie => "hair_tie",
            Paint::Eyes => "eyes",
            Paint::EyeHighlight => "eye_highlight",
            Paint::Mouth => "mouth",
            Paint::Blush => "blush",
        }
    }

    /// Lit colour, sRGB 0..255 (converted to the linear factors glTF wants).
    fn lit_srgb(self) -> [u8; 3] {
        match self {
            Paint::Skin => [255, 219, 196],
            Paint::Top => [255, 120, 92],
            Paint::Trousers => [44, 56, 96],
            Paint::Shoes => [245, 243, 238],
            Paint::Hair => [132, 98, 214],
            Paint::HairTie => [255, 205, 64],
            Paint::Eyes => [38, 32, 52],
            Paint::EyeHighlight => [255, 255, 255],
            Paint::Mouth => [168, 62, 74],
            Paint::Blush => [255, 150, 160],
        }
    }

    /// Shade colour (what MToon blends to away from the light), sRGB.
    fn shade_srgb(self) -> [u8; 3] {
        match self {
            Paint::Skin => [232, 165, 150],
            Paint::Top => [196, 70, 78],
            Paint::Trousers => [28, 32, 64],
            Paint::Shoes => [176, 180, 200],
            Paint::Hair => [84, 56, 150],
            Paint::HairTie => [214, 140, 40],
            Paint::Eyes => [38, 32, 52],
            Paint::EyeHighlight => [255, 255, 255],
            Paint::Mouth => [130, 40, 56],
            Paint::Blush => [255, 150, 160],
        }
    }

    /// Small face features are drawn flat and without outline: a 4 mm hull would swallow a
    /// 1 cm eye highlight.
    fn is_face_feature(self) -> bool {
        matches!(
            self,
            Paint::Eyes | Paint::EyeHighlight | Paint::Mouth | Paint::Blush
        )
    }
}

/// sRGB byte to a linear factor, rounded to 4 decimals so the JSON stays readable.
fn linear(srgb: u8) -> f64 {
    let c = f64::from(srgb) / 255.0;
    let l = if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    };
    (l * 10_000.0).round() / 10_000.0
}

fn linear_rgb(srgb: [u8; 3]) -> [f64; 3] {
    srgb.map(linear)
}

/// The `VRMC_materials_mtoon` object of a paint.
fn mtoon(paint: Paint) -> Value {
    let flat = paint.is_face_feature();
    let (outline_mode, outline_width) = if flat {
        ("none", 0.0)
    } else {
        ("worldCoordinates", 0.004)
    };
    json!({
        "specVersion": "1.0",
        "transparentWithZWrite": false,
        "renderQueueOffsetNumber": 0,
        "shadeColorFactor": linear_rgb(paint.shade_srgb()),
        "shadingShiftFactor": if flat { 1.0 } else { -0.05 },
        "shadingToonyFactor": 0.9,
        "giEqualizationFactor": 0.9,
        "matcapFactor": [0.0, 0.0, 0.0],
        "parametricRimColorFactor": [0.12, 0.12, 0.14],
        "parametricRimFresnelPowerFactor": 4.0,
        "parametricRimLiftFactor": 0.0,
        "rimLightingMixFactor": 1.0,
        "outlineWidthMode": outline_mode,
        "outlineWidthFactor": outline_width,
        "outlineColorFactor": [0.045, 0.035, 0.06],
        "outlineLightingMixFactor": 0.0,
        "uvAnimationScrollXSpeedFactor": 0.0,
        "uvAnimationScrollYSpeedFactor": 0.0,
        "uvAnimationRotationSpeedFactor": 0.0
    })
}

/// The glTF material of a paint, MToon extension included.
pub(crate) fn material(paint: Paint) -> json::Material {
    let [r, g, b] = linear_rgb(paint.lit_srgb());
    let mut others = Map::new();
    others.insert("VRMC_materials_mtoon".to_owned(), mtoon(paint));
    let extensions = json::extensions::material::Material {
        others,
        ..Default::default()
    };
    json::Material {
        name: Some(paint.name().to_owned()),
        pbr_metallic_roughness: json::material::PbrMetallicRoughness {
            base_color_factor: json::material::PbrBaseColorFactor([
                r as f32, g as f32, b as f32, 1.0,
            ]),
            metallic_factor: json::material::StrengthFactor(0.0),
            roughness_factor: json::material::StrengthFactor(0.9),
            ..Default::default()
        },
        double_sided: paint == Paint::Hair,
        extensions: Some(extensions),
        ..Default::default()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn palette_is_linear_and_distinct() {
        assert_eq!(linear(0), 0.0);
        assert_eq!(linear(255), 1.0);
        assert_eq!(linear(128), 0.2159);
        for (i, a) in Paint::ALL.iter().enumerate() {
            assert_eq!(a.index() as usize, i);
            for b in &Paint::ALL[i + 1..] {
                assert_ne!(a.lit_srgb(), b.lit_srgb(), "{a:?} and {b:?} look alike");
            }
        }
    }
}
