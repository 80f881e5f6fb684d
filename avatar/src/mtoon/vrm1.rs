//! Reading `materials[i].extensions.VRMC_materials_mtoon` (VRM 1.0).

use glam::{Vec2, Vec3};
use serde::Deserialize;

use crate::mtoon::{Mtoon, OutlineWidthMode};
use crate::texture::{TextureRef, TextureTransform};
use crate::warning::{LoadWarning, VrmPart, parse_or_warn};

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct TransformJson {
    offset: Option<[f32; 2]>,
    rotation: Option<f32>,
    scale: Option<[f32; 2]>,
    tex_coord: Option<u32>,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct TextureExtensions {
    #[serde(rename = "KHR_texture_transform")]
    transform: Option<TransformJson>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct TextureInfoJson {
    index: usize,
    #[serde(default)]
    tex_coord: u32,
    scale: Option<f32>,
    #[serde(default)]
    extensions: TextureExtensions,
}

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct MtoonJson {
    transparent_with_z_write: Option<bool>,
    render_queue_offset_number: Option<i32>,
    shade_color_factor: Option<[f32; 3]>,
    shade_multiply_texture: Option<TextureInfoJson>,
    shading_shift_factor: Option<f32>,
    shading_shift_texture: Option<TextureInfoJson>,
    shading_toony_factor: Option<f32>,
    gi_equalization_factor: Option<f32>,
    matcap_factor: Option<[f32; 3]>,
    matcap_texture: Option<TextureInfoJson>,
    parametric_rim_color_factor: Option<[f32; 3]>,
    rim_multiply_texture: Option<TextureInfoJson>,
    rim_lighting_mix_factor: Option<f32>,
    parametric_rim_fresnel_power_factor: Option<f32>,
    parametric_rim_lift_factor: Option<f32>,
    outline_width_mode: Option<OutlineWidthMode>,
    outline_width_factor: Option<f32>,
    outline_width_multiply_texture: Option<TextureInfoJson>,
    outline_color_factor: Option<[f32; 3]>,
    outline_lighting_mix_factor: Option<f32>,
    uv_animation_mask_texture: Option<TextureInfoJson>,
    uv_animation_scroll_x_speed_factor: Option<f32>,
    uv_animation_scroll_y_speed_factor: Option<f32>,
    uv_animation_rotation_speed_factor: Option<f32>,
}

/// Converts a texture info, dropping (with a warning) one that names a missing texture.
fn texture(
    info: Option<TextureInfoJson>,
    texture_count: usize,
    slot: &'static str,
    warnings: &mut Vec<LoadWarning>,
) -> Option<TextureRef> {
    let info = info?;
    if info.index >= texture_count {
        warnings.push(LoadWarning::MtoonTextureMissing {
            slot,
            texture: info.index,
            count: texture_count,
        });
        return None;
    }
    Some(TextureRef {
        texture: info.index,
        tex_coord: info.tex_coord,
        scale: info.scale.unwrap_or(1.0),
        transform: info.extensions.transform.map(|t| TextureTransform {
            offset: Vec2::from(t.offset.unwrap_or([0.0; 2])),
            rotation: t.rotation.unwrap_or(0.0),
            scale: Vec2::from(t.scale.unwrap_or([1.0; 2])),
            tex_coord: t.tex_coord,
        }),
    })
}

/// Parses `materials[i].extensions.VRMC_materials_mtoon`.
pub(crate) fn from_vrm1(
    value: &serde_json::Value,
    texture_count: usize,
    material: usize,
    warnings: &mut Vec<LoadWarning>,
) -> Option<Mtoon> {
    let json: MtoonJson = parse_or_warn(Some(value), VrmPart::Vrm1Mtoon { material }, warnings)?;
    let d = Mtoon::default();
    let mut tex = |info, slot| texture(info, texture_count, slot, warnings);
    Some(Mtoon {
        transparent_with_z_write: json
            .transparent_with_z_write
            .unwrap_or(d.transparent_with_z_write),
        render_queue_offset_number: json.render_queue_offset_number.unwrap_or(0),
        shade_color_factor: json
            .shade_color_factor
            .map_or(d.shade_color_factor, Vec3::from),
        shade_multiply_texture: tex(json.shade_multiply_texture, "shadeMultiplyTexture"),
        shading_shift_factor: json.shading_shift_factor.unwrap_or(d.shading_shift_factor),
        shading_shift_texture: tex(json.shading_shift_texture, "shadingShiftTexture"),
        shading_toony_factor: json.shading_toony_factor.unwrap_or(d.shading_toony_factor),
        gi_equalization_factor: json
            .gi_equalization_factor
            .unwrap_or(d.gi_equalization_factor),
        matcap_factor: json.matcap_factor.map_or(d.matcap_factor, Vec3::from),
        matcap_texture: tex(json.matcap_texture, "matcapTexture"),
        parametric_rim_color_factor: json
            .parametric_rim_color_factor
            .map_or(d.parametric_rim_color_factor, Vec3::from),
        rim_multiply_texture: tex(json.rim_multiply_texture, "rimMultiplyTexture"),
        rim_lighting_mix_factor: json
            .rim_lighting_mix_factor
            .unwrap_or(d.rim_lighting_mix_factor),
        parametric_rim_fresnel_power_factor: json
            .parametric_rim_fresnel_power_factor
            .unwrap_or(d.parametric_rim_fresnel_power_factor),
        parametric_rim_lift_factor: json
            .parametric_rim_lift_factor
            .unwrap_or(d.parametric_rim_lift_factor),
        outline_width_mode: json.outline_width_mode.unwrap_or_default(),
        outline_width_factor: json.outline_width_factor.unwrap_or(d.outline_width_factor),
        outline_width_multiply_texture: tex(
            json.outline_width_multiply_texture,
            "outlineWidthMultiplyTexture",
        ),
        outline_color_factor: json
            .outline_color_factor
            .map_or(d.outline_color_factor, Vec3::from),
        outline_lighting_mix_factor: json
            .outline_lighting_mix_factor
            .unwrap_or(d.outline_lighting_mix_factor),
        uv_animation_mask_texture: tex(json.uv_animation_mask_texture, "uvAnimationMaskTexture"),
        uv_animation_scroll_x_speed_factor: json.uv_animation_scroll_x_speed_factor.unwrap_or(0.0),
        uv_animation_scroll_y_speed_factor: json.uv_animation_scroll_y_speed_factor.unwrap_or(0.0),
        uv_animation_rotation_speed_factor: json.uv_animation_rotation_speed_factor.unwrap_or(0.0),
    })
}
