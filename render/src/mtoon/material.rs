//! MToon material parameters as the shaders read them (`Material` in
//! shaders/common/mtoon_material.wgsl), converted from the avatar crate's glTF + MToon
//! material, and the material's alpha class (which decides draw order and pipeline).

use glam::{Vec3, Vec4};
use pliant_avatar::material::{AlphaMode, Material, TextureTransform};
use pliant_avatar::mtoon::{Mtoon, OutlineWidthMode};

/// Draw classes in the order MToon draws them.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum AlphaClass {
    /// Alpha ignored.
    Opaque,
    /// Alpha tested against the cutoff.
    Mask,
    /// Blended, writing depth (`transparentWithZWrite`).
    BlendZWrite,
    /// Blended, depth read only.
    Blend,
}

impl AlphaClass {
    /// Whether the class blends.
    pub fn blends(self) -> bool {
        matches!(self, AlphaClass::BlendZWrite | AlphaClass::Blend)
    }

    /// Whether the class writes depth.
    pub fn writes_depth(self) -> bool {
        !matches!(self, AlphaClass::Blend)
    }
}

/// The uniform block of one material, field for field the `Material` struct of
/// shaders/common/mtoon_material.wgsl (WGSL storage layout: each `[f32; 3]` followed by one
/// scalar fills a 16-byte `vec3` slot, every group of four scalars fills another).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MaterialUniforms {
    base_color: [f32; 4],
    /// rgb: shade colour; a unused.
    shade_color: [f32; 4],
    /// rgb: emissive colour; a unused.
    emissive: [f32; 4],
    /// rgb: matcap factor; a unused.
    matcap_factor: [f32; 4],
    rim_color: [f32; 3],
    rim_lighting_mix: f32,
    outline_color: [f32; 3],
    outline_lighting_mix: f32,
    /// KHR_texture_transform as two rows of a 2×3 matrix (w unused).
    uv_row0: [f32; 4],
    uv_row1: [f32; 4],
    shading_shift: f32,
    shading_toony: f32,
    gi_equalization: f32,
    shading_shift_texture_scale: f32,
    rim_fresnel_power: f32,
    rim_lift: f32,
    alpha_cutoff: f32,
    normal_scale: f32,
    outline_width: f32,
    /// 0 none, 1 world coordinates, 2 screen coordinates (`OUTLINE_*` in the shader).
    outline_mode: u32,
    /// 0 opaque, 1 mask, 2 blend (`ALPHA_*` in the shader).
    alpha_mode: u32,
    /// 1: unlit fallback.
    unlit: u32,
    uv_scroll: [f32; 2],
    uv_rotation_speed: f32,
    /// 1: the normal texture is used.
    has_normal_texture: u32,
}

/// Everything the renderer needs from a material besides its textures.
#[derive(Clone, Debug, PartialEq)]
pub struct MtoonParams {
    /// Linear base colour × alpha.
    pub base_color: Vec4,
    /// Linear shade colour.
    pub shade_color: Vec3,
    /// Linear emissive colour (strength included).
    pub emissive: Vec3,
    /// MToon shading shift.
    pub shading_shift: f32,
    /// Shading-shift texture scale.
    pub shading_shift_texture_scale: f32,
    /// MToon shading toony.
    pub shading_toony: f32,
    /// GI equalization.
    pub gi_equalization: f32,
    /// Matcap factor.
    pub matcap_factor: Vec3,
    /// Parametric rim colour.
    pub rim_color: Vec3,
    /// Rim lighting mix.
    pub rim_lighting_mix: f32,
    /// Rim fresnel power.
    pub rim_fresnel_power: f32,
    /// Rim lift.
    pub rim_lift: f32,
    /// Outline width mode.
    pub outline_mode: OutlineWidthMode,
    /// Outline width (metres or fraction of the screen height).
    pub outline_width: f32,
    /// Outline colour.
    pub outline_color: Vec3,
    /// Outline lighting mix.
    pub outline_lighting_mix: f32,
    /// Alpha mode.
    pub alpha_mode: AlphaMode,
    /// Alpha cutoff (MASK).
    pub alpha_cutoff: f32,
    /// BLEND with depth writes.
    pub transparent_with_z_write: bool,
    /// Sort offset within the class.
    pub render_queue_offset: i32,
    /// Back faces drawn.
    pub double_sided: bool,
    /// Unlit fallback (`KHR_materials_unlit` without MToon).
    pub unlit: bool,
    /// Base colour texture transform.
    pub uv_transform: Option<TextureTransform>,
    /// UV scroll (UV/s) and rotation (rad/s).
    pub uv_animation: Vec3,
    /// Normal map scale, `None` without a normal map.
    pub normal_scale: Option<f32>,
}

impl MtoonParams {
    /// The parameters of an avatar material. MToon wins over `KHR_materials_unlit`; a plain
    /// PBR material (no MToon) is drawn as a soft toon with a shade of half its colour, so
    /// glTF props and non-VRM avatars still sit well beside MToon avatars.
    pub fn from_material(material: &Material) -> Self {
        let base = material.base_color_factor;
        let fallback_mtoon = Mtoon {
            shade_color_factor: base.truncate() * 0.55,
            shading_toony_factor: 0.5,
            ..Mtoon::default()
        };
        let unlit = material.unlit && material.mtoon.is_none();
        let m = material.mtoon.as_ref().unwrap_or(&fallback_mtoon);
        Self {
            base_color: base,
            shade_color: m.shade_color_factor,
            emissive: material.emissive_factor,
            shading_shift: m.shading_shift_factor,
            shading_shift_texture_scale: m.shading_shift_texture.map_or(0.0, |t| t.scale),
            shading_toony: m.shading_toony_factor,
            gi_equalization: m.gi_equalization_factor,
            matcap_factor: m.matcap_factor,
            rim_color: m.parametric_rim_color_factor,
            rim_lighting_mix: m.rim_lighting_mix_factor,
            rim_fresnel_power: m.parametric_rim_fresnel_power_factor,
            rim_lift: m.parametric_rim_lift_factor,
            outline_mode: m.outline_width_mode,
            outline_width: m.outline_width_factor,
            outline_color: m.outline_color_factor,
            outline_lighting_mix: m.outline_lighting_mix_factor,
            alpha_mode: material.alpha_mode,
            alpha_cutoff: material.alpha_cutoff,
            transparent_with_z_write: m.transparent_with_z_write,
            render_queue_offset: m.render_queue_offset_number,
            double_sided: material.double_sided,
            unlit,
            uv_transform: material.base_color_texture.and_then(|t| t.transform),
            uv_animation: Vec3::new(
                m.uv_animation_scroll_x_speed_factor,
                m.uv_animation_scroll_y_speed_factor,
                m.uv_animation_rotation_speed_factor,
            ),
            normal_scale: material.normal_texture.map(|t| t.scale),
        }
    }

    /// A lit toon material of one colour (gift objects).
    pub fn toon(color: Vec4) -> Self {
        Self {
            base_color: color,
            shade_color: color.truncate() * 0.6,
            emissive: Vec3::ZERO,
            shading_shift: 0.0,
            shading_shift_texture_scale: 0.0,
            shading_toony: 0.75,
            gi_equalization: 0.9,
            matcap_factor: Vec3::ONE,
            rim_color: Vec3::splat(0.12),
            rim_lighting_mix: 1.0,
            rim_fresnel_power: 4.0,
            rim_lift: 0.0,
            outline_mode: OutlineWidthMode::None,
            outline_width: 0.0,
            outline_color: Vec3::ZERO,
            outline_lighting_mix: 1.0,
            alpha_mode: if color.w < 1.0 {
                AlphaMode::Blend
            } else {
                AlphaMode::Opaque
            },
            alpha_cutoff: 0.5,
            transparent_with_z_write: false,
            render_queue_offset: 0,
            double_sided: false,
            unlit: false,
            uv_transform: None,
            uv_animation: Vec3::ZERO,
            normal_scale: None,
        }
    }

    /// The draw class.
    pub fn alpha_class(&self) -> AlphaClass {
        match (self.alpha_mode, self.transparent_with_z_write) {
            (AlphaMode::Opaque, _) => AlphaClass::Opaque,
            (AlphaMode::Mask, _) => AlphaClass::Mask,
            (AlphaMode::Blend, true) => AlphaClass::BlendZWrite,
            (AlphaMode::Blend, false) => AlphaClass::Blend,
        }
    }

    /// Whether an outline hull is drawn.
    pub fn has_outline(&self) -> bool {
        self.outline_mode != OutlineWidthMode::None && self.outline_width > 0.0
    }

    /// The uniform block.
    pub fn uniforms(&self) -> MaterialUniforms {
        let [row0, row1] = uv_rows(self.uv_transform.unwrap_or_default());
        let v4 = |v: Vec3, w: f32| v.extend(w).to_array();
        MaterialUniforms {
            base_color: self.base_color.to_array(),
            shade_color: v4(self.shade_color, 1.0),
            emissive: v4(self.emissive, 1.0),
            matcap_factor: v4(self.matcap_factor, 1.0),
            rim_color: self.rim_color.to_array(),
            rim_lighting_mix: self.rim_lighting_mix,
            outline_color: self.outline_color.to_array(),
            outline_lighting_mix: self.outline_lighting_mix,
            uv_row0: row0,
            uv_row1: row1,
            shading_shift: self.shading_shift,
            shading_toony: self.shading_toony,
            gi_equalization: self.gi_equalization,
            shading_shift_texture_scale: self.shading_shift_texture_scale,
            rim_fresnel_power: self.rim_fresnel_power,
            rim_lift: self.rim_lift,
            alpha_cutoff: self.alpha_cutoff,
            normal_scale: self.normal_scale.unwrap_or(1.0),
            outline_width: self.outline_width,
            outline_mode: match self.outline_mode {
                OutlineWidthMode::None => 0,
                OutlineWidthMode::WorldCoordinates => 1,
                OutlineWidthMode::ScreenCoordinates => 2,
            },
            alpha_mode: match self.alpha_mode {
                AlphaMode::Opaque => 0,
                AlphaMode::Mask => 1,
                AlphaMode::Blend => 2,
            },
            unlit: u32::from(self.unlit),
            uv_scroll: self.uv_animation.truncate().to_array(),
            uv_rotation_speed: self.uv_animation.z,
            has_normal_texture: u32::from(self.normal_scale.is_some()),
        }
    }
}

/// KHR_texture_transform as two rows of `T · R · S` (the extension's order).
fn uv_rows(t: TextureTransform) -> [[f32; 4]; 2] {
    let (s, c) = t.rotation.sin_cos();
    // Rotation matrix of the extension: [[c, s], [-s, c]] applied to scaled uv.
    [
        [c * t.scale.x, s * t.scale.y, t.offset.x, 0.0],
        [-s * t.scale.x, c * t.scale.y, t.offset.y, 0.0],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec2;

    #[test]
    fn texture_transform_matches_the_extension() {
        // KHR_texture_transform's example: offset then rotation then scale.
        let t = TextureTransform {
            offset: Vec2::new(0.5, 0.25),
            rotation: std::f32::consts::FRAC_PI_2,
            scale: Vec2::new(2.0, 3.0),
            tex_coord: None,
        };
        let [r0, r1] = uv_rows(t);
        let uv = Vec2::new(0.1, 0.2);
        let out = Vec2::new(
            r0[0] * uv.x + r0[1] * uv.y + r0[2],
            r1[0] * uv.x + r1[1] * uv.y + r1[2],
        );
        // Reference: translation * rotation * scale with the spec's rotation matrix
        // [[cos, sin], [-sin, cos]] (column-major in the spec's GLSL).
        let scaled = uv * t.scale;
        let (s, c) = t.rotation.sin_cos();
        let rotated = Vec2::new(c * scaled.x + s * scaled.y, -s * scaled.x + c * scaled.y);
        assert!((out - (rotated + t.offset)).length() < 1e-6);
    }

    /// The Rust block and the shader's `Material` agree field for field: names, offsets, size.
    #[test]
    fn uniforms_match_the_shader_struct() {
        use std::mem::offset_of;
        use wgpu::naga;
        macro_rules! offsets {
            ($($field:ident),* $(,)?) => {
                vec![$((stringify!($field), offset_of!(MaterialUniforms, $field) as u32)),*]
            };
        }
        let rust = offsets![
            base_color,
            shade_color,
            emissive,
            matcap_factor,
            rim_color,
            rim_lighting_mix,
            outline_color,
            outline_lighting_mix,
            uv_row0,
            uv_row1,
            shading_shift,
            shading_toony,
            gi_equalization,
            shading_shift_texture_scale,
            rim_fresnel_power,
            rim_lift,
            alpha_cutoff,
            normal_scale,
            outline_width,
            outline_mode,
            alpha_mode,
            unlit,
            uv_scroll,
            uv_rotation_speed,
            has_normal_texture,
        ];
        let source = crate::shader::ShaderKind::Mtoon.source();
        let module = naga::front::wgsl::parse_str(&source).expect("the MToon shader parses");
        let (members, span) = module
            .types
            .iter()
            .find_map(|(_, ty)| match &ty.inner {
                naga::TypeInner::Struct { members, span }
                    if ty.name.as_deref() == Some("Material") =>
                {
                    Some((members.clone(), *span))
                }
                _ => None,
            })
            .expect("the shader declares Material");
        let shader: Vec<(String, u32)> = members
            .iter()
            .map(|m| (m.name.clone().unwrap_or_default(), m.offset))
            .collect();
        let rust: Vec<(String, u32)> = rust.into_iter().map(|(n, o)| (n.to_string(), o)).collect();
        assert_eq!(shader, rust);
        assert_eq!(span as usize, std::mem::size_of::<MaterialUniforms>());
    }

    #[test]
    fn classes_follow_the_spec_order() {
        let mut p = MtoonParams::toon(Vec4::ONE);
        assert_eq!(p.alpha_class(), AlphaClass::Opaque);
        p.alpha_mode = AlphaMode::Blend;
        assert_eq!(p.alpha_class(), AlphaClass::Blend);
        p.transparent_with_z_write = true;
        assert_eq!(p.alpha_class(), AlphaClass::BlendZWrite);
        assert!(
            AlphaClass::Opaque < AlphaClass::Mask
                && AlphaClass::Mask < AlphaClass::BlendZWrite
                && AlphaClass::BlendZWrite < AlphaClass::Blend
        );
    }
}
