//! MToon parameters in VRM 1.0 terms (`VRMC_materials_mtoon`): [`Mtoon`] and its defaults.
//! Read from a VRM 1.0 material extension (`vrm1`) or converted from VRM 0.x
//! `materialProperties` the way three-vrm's v0-compat plugin does (`vrm0`).

pub(crate) mod vrm0;
pub(crate) mod vrm1;

use glam::Vec3;
use serde::Deserialize;

use crate::texture::TextureRef;

/// Outline width mode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, Deserialize)]
#[serde(rename_all = "camelCase")]
pub enum OutlineWidthMode {
    /// No outline.
    #[default]
    None,
    /// Width in metres.
    WorldCoordinates,
    /// Width as a ratio of the screen height.
    ScreenCoordinates,
}

/// MToon 1.0 parameters of one material. Colour factors are linear. Texture references index
/// [`crate::Avatar::textures`].
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Mtoon {
    /// With `BLEND`, whether depth is written.
    pub transparent_with_z_write: bool,
    /// Sort offset within the material's alpha class.
    pub render_queue_offset_number: i32,
    /// Shade colour (linear RGB).
    pub shade_color_factor: Vec3,
    /// Shade colour texture (sRGB).
    pub shade_multiply_texture: Option<TextureRef>,
    /// Shading shift.
    pub shading_shift_factor: f32,
    /// Shading-shift texture (linear, R), `scale` is its scale.
    pub shading_shift_texture: Option<TextureRef>,
    /// Shading toony factor.
    pub shading_toony_factor: f32,
    /// GI equalization factor.
    pub gi_equalization_factor: f32,
    /// Matcap colour (linear RGB).
    pub matcap_factor: Vec3,
    /// Matcap texture (sRGB).
    pub matcap_texture: Option<TextureRef>,
    /// Parametric rim colour (linear RGB).
    pub parametric_rim_color_factor: Vec3,
    /// Rim multiply texture (sRGB).
    pub rim_multiply_texture: Option<TextureRef>,
    /// Rim lighting mix.
    pub rim_lighting_mix_factor: f32,
    /// Parametric rim fresnel power.
    pub parametric_rim_fresnel_power_factor: f32,
    /// Parametric rim lift.
    pub parametric_rim_lift_factor: f32,
    /// Outline width mode.
    pub outline_width_mode: OutlineWidthMode,
    /// Outline width (metres or screen ratio by mode).
    pub outline_width_factor: f32,
    /// Outline width multiply texture (linear, G).
    pub outline_width_multiply_texture: Option<TextureRef>,
    /// Outline colour (linear RGB).
    pub outline_color_factor: Vec3,
    /// Outline lighting mix (0 = flat colour).
    pub outline_lighting_mix_factor: f32,
    /// UV animation mask (linear, B).
    pub uv_animation_mask_texture: Option<TextureRef>,
    /// UV scroll speed in X, UV/s.
    pub uv_animation_scroll_x_speed_factor: f32,
    /// UV scroll speed in Y, UV/s.
    pub uv_animation_scroll_y_speed_factor: f32,
    /// UV rotation speed, rad/s.
    pub uv_animation_rotation_speed_factor: f32,
}

impl Default for Mtoon {
    fn default() -> Self {
        Self {
            transparent_with_z_write: false,
            render_queue_offset_number: 0,
            shade_color_factor: Vec3::ZERO,
            shade_multiply_texture: None,
            shading_shift_factor: 0.0,
            shading_shift_texture: None,
            shading_toony_factor: 0.9,
            gi_equalization_factor: 0.9,
            matcap_factor: Vec3::ONE,
            matcap_texture: None,
            parametric_rim_color_factor: Vec3::ZERO,
            rim_multiply_texture: None,
            rim_lighting_mix_factor: 1.0,
            parametric_rim_fresnel_power_factor: 5.0,
            parametric_rim_lift_factor: 0.0,
            outline_width_mode: OutlineWidthMode::None,
            outline_width_factor: 0.0,
            outline_width_multiply_texture: None,
            outline_color_factor: Vec3::ZERO,
            outline_lighting_mix_factor: 1.0,
            uv_animation_mask_texture: None,
            uv_animation_scroll_x_speed_factor: 0.0,
            uv_animation_scroll_y_speed_factor: 0.0,
            uv_animation_rotation_speed_factor: 0.0,
        }
    }
}

impl Mtoon {
    /// Texture slots that hold colour (sampled as sRGB).
    pub fn srgb_textures(&self) -> [&Option<TextureRef>; 3] {
        [
            &self.shade_multiply_texture,
            &self.matcap_texture,
            &self.rim_multiply_texture,
        ]
    }

    /// Texture slots that hold data (sampled linear).
    pub fn linear_textures(&self) -> [&Option<TextureRef>; 3] {
        [
            &self.shading_shift_texture,
            &self.outline_width_multiply_texture,
            &self.uv_animation_mask_texture,
        ]
    }
}
