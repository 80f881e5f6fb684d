//! Materials (glTF PBR base, alpha, unlit, texture transforms, plus MToon), textures,
//! samplers and decoded images.

use glam::{Vec3, Vec4};
use gltf::json::{self, validation::Checked};

use crate::gltf_io::{LoadError, check_index};
use crate::mtoon::Mtoon;
use crate::texture::transform_of;
pub use crate::texture::{
    ColorSpace, Filter, Image, Sampler, Texture, TextureRef, TextureTransform, Wrap,
};
use crate::warning::LoadWarning;

/// How a material's alpha is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AlphaMode {
    /// Alpha ignored.
    #[default]
    Opaque,
    /// Discard below [`Material::alpha_cutoff`].
    Mask,
    /// Alpha blending.
    Blend,
}

/// One material.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Material {
    /// The material's name.
    pub name: String,
    /// Linear RGBA base colour factor.
    pub base_color_factor: Vec4,
    /// Base colour texture (sRGB).
    pub base_color_texture: Option<TextureRef>,
    /// PBR metallic factor.
    pub metallic_factor: f32,
    /// PBR roughness factor.
    pub roughness_factor: f32,
    /// Tangent-space normal map (linear); `scale` is the normal scale.
    pub normal_texture: Option<TextureRef>,
    /// Linear RGB emissive factor (already multiplied by `KHR_materials_emissive_strength`).
    pub emissive_factor: Vec3,
    /// Emissive texture (sRGB).
    pub emissive_texture: Option<TextureRef>,
    /// Alpha mode.
    pub alpha_mode: AlphaMode,
    /// Alpha cutoff for [`AlphaMode::Mask`].
    pub alpha_cutoff: f32,
    /// Whether back faces are drawn.
    pub double_sided: bool,
    /// `KHR_materials_unlit`.
    pub unlit: bool,
    /// MToon parameters (VRM 1.0 extension, or converted from VRM 0.x material properties).
    pub mtoon: Option<Mtoon>,
}

fn texture_ref(
    root: &json::Root,
    index: json::Index<json::Texture>,
    tex_coord: u32,
    scale: f32,
    ext: Option<&json::extensions::texture::Info>,
    what: impl FnOnce() -> String,
) -> Result<TextureRef, LoadError> {
    Ok(TextureRef {
        texture: check_index(index.value(), root.textures.len(), what, "texture")?,
        tex_coord,
        scale,
        transform: transform_of(ext),
    })
}

/// Reads the glTF part of every material (MToon is filled in afterwards).
pub(crate) fn read_materials(root: &json::Root) -> Result<Vec<Material>, LoadError> {
    root.materials
        .iter()
        .enumerate()
        .map(|(i, m)| {
            let pbr = &m.pbr_metallic_roughness;
            // A colour slot: no scale, maybe a KHR_texture_transform.
            let color_slot = |t: &Option<json::texture::Info>, slot: &str| {
                t.as_ref()
                    .map(|t| {
                        texture_ref(
                            root,
                            t.index,
                            t.tex_coord,
                            1.0,
                            t.extensions.as_ref(),
                            || format!("material {i} {slot}"),
                        )
                    })
                    .transpose()
            };
            let base_color_texture = color_slot(&pbr.base_color_texture, "baseColorTexture")?;
            let normal_texture = m
                .normal_texture
                .as_ref()
                .map(|t| {
                    texture_ref(root, t.index, t.tex_coord, t.scale, None, || {
                        format!("material {i} normalTexture")
                    })
                })
                .transpose()?;
            let emissive_texture = color_slot(&m.emissive_texture, "emissiveTexture")?;
            let ext = m.extensions.as_ref();
            let strength = ext
                .and_then(|e| e.emissive_strength.as_ref())
                .map_or(1.0, |s| s.emissive_strength.0);
            let alpha_mode = match m.alpha_mode {
                Checked::Valid(json::material::AlphaMode::Mask) => AlphaMode::Mask,
                Checked::Valid(json::material::AlphaMode::Blend) => AlphaMode::Blend,
                _ => AlphaMode::Opaque,
            };
            Ok(Material {
                name: m.name.clone().unwrap_or_default(),
                base_color_factor: Vec4::from(pbr.base_color_factor.0),
                base_color_texture,
                metallic_factor: pbr.metallic_factor.0,
                roughness_factor: pbr.roughness_factor.0,
                normal_texture,
                emissive_factor: Vec3::from(m.emissive_factor.0) * strength,
                emissive_texture,
                alpha_mode,
                alpha_cutoff: m.alpha_cutoff.map_or(0.5, |c| c.0),
                double_sided: m.double_sided,
                unlit: ext.is_some_and(|e| e.unlit.is_some()),
                mtoon: None,
            })
        })
        .collect()
}

/// Marks each image sRGB or linear from the slots that use it.
pub(crate) fn assign_color_spaces(
    materials: &[Material],
    textures: &[Texture],
    images: &mut [Image],
    warnings: &mut Vec<LoadWarning>,
) {
    let mut srgb = vec![false; images.len()];
    let mut linear = vec![false; images.len()];
    let mut mark = |r: &Option<TextureRef>, is_srgb: bool| {
        let used = if is_srgb { &mut srgb } else { &mut linear };
        if let Some(slot) = r
            .and_then(|r| textures.get(r.texture))
            .and_then(|t| used.get_mut(t.image))
        {
            *slot = true;
        }
    };
    for m in materials {
        mark(&m.base_color_texture, true);
        mark(&m.emissive_texture, true);
        mark(&m.normal_texture, false);
        if let Some(t) = &m.mtoon {
            for r in t.srgb_textures() {
                mark(r, true);
            }
            for r in t.linear_textures() {
                mark(r, false);
            }
        }
    }
    for (i, image) in images.iter_mut().enumerate() {
        image.color_space = if linear[i] && !srgb[i] {
            ColorSpace::Linear
        } else {
            ColorSpace::Srgb
        };
        if linear[i] && srgb[i] {
            warnings.push(LoadWarning::ImageColorAndData { image: i });
        }
    }
}

#[cfg(test)]
pub(crate) mod tests_support {
    use super::*;

    /// A white opaque material with nothing set.
    pub(crate) fn blank_material() -> Material {
        Material {
            name: String::new(),
            base_color_factor: Vec4::ONE,
            base_color_texture: None,
            metallic_factor: 1.0,
            roughness_factor: 1.0,
            normal_texture: None,
            emissive_factor: Vec3::ZERO,
            emissive_texture: None,
            alpha_mode: AlphaMode::Opaque,
            alpha_cutoff: 0.5,
            double_sided: false,
            unlit: false,
            mtoon: None,
        }
    }
}
