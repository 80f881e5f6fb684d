//! VRM 0.x `materialProperties` converted into the glTF material and its MToon parameters,
//! as three-vrm's `VRMMaterialsV0CompatPlugin` does.

use std::collections::BTreeMap;

use glam::{Vec2, Vec3, Vec4};
use serde::Deserialize;

use crate::color::srgb_to_linear;
use crate::material::{AlphaMode, Material};
use crate::mtoon::{Mtoon, OutlineWidthMode};
use crate::texture::{TextureRef, TextureTransform};
use crate::warning::LoadWarning;

/// One entry of VRM 0.x `VRM.materialProperties`.
#[derive(Deserialize, Default, Clone)]
#[serde(default, rename_all = "camelCase")]
pub(crate) struct Vrm0MaterialProperties {
    pub name: Option<String>,
    pub shader: Option<String>,
    pub render_queue: Option<i64>,
    pub float_properties: BTreeMap<String, f32>,
    pub vector_properties: BTreeMap<String, Vec<f32>>,
    pub texture_properties: BTreeMap<String, usize>,
    pub keyword_map: BTreeMap<String, bool>,
}

impl Vrm0MaterialProperties {
    fn float(&self, key: &str, default: f32) -> f32 {
        self.float_properties.get(key).copied().unwrap_or(default)
    }

    /// A gamma-encoded colour property converted to linear RGBA (alpha stays linear).
    fn color(&self, key: &str, default: Vec4) -> Vec4 {
        match self.vector_properties.get(key) {
            Some(v) if v.len() >= 3 => Vec4::new(
                srgb_to_linear(v[0]),
                srgb_to_linear(v[1]),
                srgb_to_linear(v[2]),
                v.get(3).copied().unwrap_or(1.0),
            ),
            _ => default,
        }
    }

    fn is_transparent(&self) -> bool {
        self.keyword_map
            .get("_ALPHABLEND_ON")
            .copied()
            .unwrap_or(false)
            || matches!(
                self.shader.as_deref(),
                Some("VRM/UnlitTransparent" | "VRM/UnlitTransparentZWrite")
            )
    }

    fn z_write(&self) -> bool {
        self.float("_ZWrite", 0.0) == 1.0
            || self.shader.as_deref() == Some("VRM/UnlitTransparentZWrite")
    }

    /// Unity's `_MainTex` tiling/offset as a glTF texture transform (V flipped).
    fn main_transform(&self) -> Option<TextureTransform> {
        let st = self.vector_properties.get("_MainTex")?;
        let offset_x = st.first().copied().unwrap_or(0.0);
        let offset_y = st.get(1).copied().unwrap_or(0.0);
        let scale = Vec2::new(
            st.get(2).copied().unwrap_or(1.0),
            st.get(3).copied().unwrap_or(1.0),
        );
        let transform = TextureTransform {
            offset: Vec2::new(offset_x, 1.0 - scale.y - offset_y),
            rotation: 0.0,
            scale,
            tex_coord: None,
        };
        (transform != TextureTransform::default()).then_some(transform)
    }

    fn texture(
        &self,
        key: &str,
        texture_count: usize,
        warnings: &mut Vec<LoadWarning>,
    ) -> Option<TextureRef> {
        let &index = self.texture_properties.get(key)?;
        if index >= texture_count {
            warnings.push(LoadWarning::Vrm0TextureMissing {
                material: self.name.clone().unwrap_or_default(),
                property: key.to_string(),
                texture: index,
                count: texture_count,
            });
            return None;
        }
        Some(TextureRef {
            texture: index,
            tex_coord: 0,
            scale: 1.0,
            transform: self.main_transform(),
        })
    }
}

/// Assigns each transparent VRM 0.x render queue an offset in VRM 1.0's range, keeping the
/// order: ZWrite queues 0..=9 ascending, plain transparent −9..=0 with the highest at 0.
pub(crate) fn render_queue_offsets(all: &[Vrm0MaterialProperties]) -> Vec<i32> {
    let queues = |zwrite: bool| {
        let mut q: Vec<i64> = all
            .iter()
            .filter(|p| p.is_transparent() && p.z_write() == zwrite)
            .filter_map(|p| p.render_queue)
            .collect();
        q.sort_unstable();
        q.dedup();
        q
    };
    let (with_z, without_z) = (queues(true), queues(false));
    all.iter()
        .map(|p| {
            let Some(queue) = p.render_queue.filter(|_| p.is_transparent()) else {
                return 0;
            };
            if p.z_write() {
                with_z
                    .iter()
                    .position(|&q| q == queue)
                    .map_or(0, |i| i.min(9) as i32)
            } else {
                without_z
                    .iter()
                    .position(|&q| q == queue)
                    .map_or(0, |i| (i as i32 - without_z.len() as i32 + 1).max(-9))
            }
        })
        .collect()
}

/// Converts VRM 0.x material properties into the material (glTF part and MToon), as
/// three-vrm's `VRMMaterialsV0CompatPlugin` does. `VRM_USE_GLTFSHADER` keeps the glTF
/// material; unknown shaders keep it too, with a warning.
pub(crate) fn apply_vrm0(
    props: &Vrm0MaterialProperties,
    queue_offset: i32,
    material: &mut Material,
    texture_count: usize,
    warnings: &mut Vec<LoadWarning>,
) {
    let shader = props.shader.as_deref().unwrap_or("");
    let transparent = props.is_transparent();
    if shader == "VRM/MToon" {
        let cutoff = props
            .keyword_map
            .get("_ALPHATEST_ON")
            .copied()
            .unwrap_or(false);
        material.alpha_mode = if transparent {
            AlphaMode::Blend
        } else if cutoff {
            AlphaMode::Mask
        } else {
            AlphaMode::Opaque
        };
        material.alpha_cutoff = props.float("_Cutoff", 0.5);
        material.double_sided = props.float("_CullMode", 2.0) == 0.0;
        material.base_color_factor = props.color("_Color", Vec4::ONE);
        material.base_color_texture = props.texture("_MainTex", texture_count, warnings);
        material.normal_texture =
            props
                .texture("_BumpMap", texture_count, warnings)
                .map(|mut t| {
                    t.scale = props.float("_BumpScale", 1.0);
                    t
                });
        material.emissive_factor = props.color("_EmissionColor", Vec4::ZERO).truncate();
        material.emissive_texture = props.texture("_EmissionMap", texture_count, warnings);
        let shade_shift = props.float("_ShadeShift", 0.0);
        let shade_toony = props.float("_ShadeToony", 0.9);
        let toony = shade_toony + (1.0 - shade_toony) * (0.5 + 0.5 * shade_shift);
        let gi_intensity = props.float("_IndirectLightIntensity", 0.1);
        let matcap_texture = props.texture("_SphereAdd", texture_count, warnings);
        let outline_width_mode = match props.float("_OutlineWidthMode", 0.0) as i32 {
            1 => OutlineWidthMode::WorldCoordinates,
            2 => OutlineWidthMode::ScreenCoordinates,
            _ => OutlineWidthMode::None,
        };
        let outline_lighting_mix = if props.float("_OutlineColorMode", 0.0) == 1.0 {
            props.float("_OutlineLightingMix", 1.0)
        } else {
            0.0
        };
        material.mtoon = Some(Mtoon {
            transparent_with_z_write: transparent && props.z_write(),
            render_queue_offset_number: queue_offset,
            shade_color_factor: props
                .color(
                    "_ShadeColor",
                    Vec4::new(0.97, 0.81, 0.86, 1.0).map(srgb_to_linear),
                )
                .truncate(),
            shade_multiply_texture: props.texture("_ShadeTexture", texture_count, warnings),
            shading_shift_factor: -shade_shift - (1.0 - toony),
            shading_shift_texture: None,
            shading_toony_factor: toony,
            gi_equalization_factor: if gi_intensity != 0.0 {
                1.0 - gi_intensity
            } else {
                0.9
            },
            matcap_factor: if matcap_texture.is_some() {
                Vec3::ONE
            } else {
                Mtoon::default().matcap_factor
            },
            matcap_texture,
            parametric_rim_color_factor: props.color("_RimColor", Vec4::ZERO).truncate(),
            rim_multiply_texture: props.texture("_RimTexture", texture_count, warnings),
            rim_lighting_mix_factor: props.float("_RimLightingMix", 0.0),
            parametric_rim_fresnel_power_factor: props.float("_RimFresnelPower", 1.0),
            parametric_rim_lift_factor: props.float("_RimLift", 0.0),
            outline_width_mode,
            outline_width_factor: 0.01 * props.float("_OutlineWidth", 0.0),
            outline_width_multiply_texture: props.texture(
                "_OutlineWidthTexture",
                texture_count,
                warnings,
            ),
            outline_color_factor: props.color("_OutlineColor", Vec4::ZERO).truncate(),
            outline_lighting_mix_factor: outline_lighting_mix,
            uv_animation_mask_texture: props.texture("_UvAnimMaskTexture", texture_count, warnings),
            uv_animation_scroll_x_speed_factor: props.float("_UvAnimScrollX", 0.0),
            // Unity's V axis points the other way.
            uv_animation_scroll_y_speed_factor: -props.float("_UvAnimScrollY", 0.0),
            uv_animation_rotation_speed_factor: props.float("_UvAnimRotation", 0.0),
        });
    } else if shader.starts_with("VRM/Unlit") {
        let z_write = shader == "VRM/UnlitTransparentZWrite";
        material.alpha_mode = if transparent {
            AlphaMode::Blend
        } else if shader == "VRM/UnlitCutout" {
            AlphaMode::Mask
        } else {
            AlphaMode::Opaque
        };
        material.alpha_cutoff = props.float("_Cutoff", 0.5);
        // three-vrm converts all four channels of the unlit colour.
        let c = props.color("_Color", Vec4::ONE);
        material.base_color_factor = Vec4::new(c.x, c.y, c.z, srgb_to_linear(c.w));
        material.base_color_texture = props.texture("_MainTex", texture_count, warnings);
        // Unlit is MToon with shade = lit colour.
        material.mtoon = Some(Mtoon {
            transparent_with_z_write: z_write,
            render_queue_offset_number: queue_offset,
            shade_color_factor: material.base_color_factor.truncate(),
            shade_multiply_texture: material.base_color_texture,
            ..Mtoon::default()
        });
    } else if shader != "VRM_USE_GLTFSHADER" {
        warnings.push(LoadWarning::UnknownShader {
            material: props.name.clone().unwrap_or_default(),
            shader: shader.to_string(),
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vrm0_default_shading_converts_like_univrm() {
        // UniVRM's migration test: 0.x defaults (toony 0.9, shift 0) → toony 0.95, shift -0.05.
        let props = Vrm0MaterialProperties {
            shader: Some("VRM/MToon".into()),
            ..Default::default()
        };
        let mut material = crate::material::tests_support::blank_material();
        apply_vrm0(&props, 0, &mut material, 0, &mut Vec::new());
        let m = material.mtoon.expect("MToon");
        assert!((m.shading_toony_factor - 0.95).abs() < 1e-6);
        assert!((m.shading_shift_factor + 0.05).abs() < 1e-6);
        assert_eq!(m.outline_width_mode, OutlineWidthMode::None);
    }

    #[test]
    fn vrm0_colours_are_gamma_decoded_and_outline_is_in_cm() {
        let mut props = Vrm0MaterialProperties {
            shader: Some("VRM/MToon".into()),
            ..Default::default()
        };
        props
            .vector_properties
            .insert("_ShadeColor".into(), vec![0.5, 1.0, 0.0, 0.25]);
        props.float_properties.insert("_OutlineWidth".into(), 0.5);
        props
            .float_properties
            .insert("_OutlineWidthMode".into(), 1.0);
        props.float_properties.insert("_UvAnimScrollY".into(), 2.0);
        let mut material = crate::material::tests_support::blank_material();
        apply_vrm0(&props, 0, &mut material, 0, &mut Vec::new());
        let m = material.mtoon.expect("MToon");
        assert!((m.shade_color_factor.x - 0.21404).abs() < 1e-4);
        assert_eq!(m.shade_color_factor.y, 1.0);
        assert!((m.outline_width_factor - 0.005).abs() < 1e-7);
        assert_eq!(m.outline_width_mode, OutlineWidthMode::WorldCoordinates);
        assert_eq!(m.uv_animation_scroll_y_speed_factor, -2.0);
    }

    #[test]
    fn transparent_queues_keep_their_order() {
        let transparent = |queue, zwrite: f32| {
            let mut p = Vrm0MaterialProperties {
                shader: Some("VRM/MToon".into()),
                render_queue: Some(queue),
                ..Default::default()
            };
            p.keyword_map.insert("_ALPHABLEND_ON".into(), true);
            p.float_properties.insert("_ZWrite".into(), zwrite);
            p
        };
        let all = [
            transparent(3000, 0.0),
            transparent(3005, 0.0),
            transparent(2501, 1.0),
            transparent(2510, 1.0),
        ];
        assert_eq!(render_queue_offsets(&all), vec![-1, 0, 0, 1]);
    }
}
