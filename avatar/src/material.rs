//! Materials (glTF PBR base, alpha, unlit, texture transforms, plus MToon), textures,
//! samplers and decoded images.

use glam::{Vec2, Vec3, Vec4};
use gltf::json::{self, validation::Checked};

use crate::load::{LoadError, check_index};
use crate::mtoon::Mtoon;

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

/// `KHR_texture_transform` (or the VRM 0.x `_MainTex` tiling converted to it).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TextureTransform {
    /// UV offset.
    pub offset: Vec2,
    /// Rotation in radians (counter-clockwise in UV space).
    pub rotation: f32,
    /// UV scale.
    pub scale: Vec2,
    /// Overrides the texture reference's UV set.
    pub tex_coord: Option<u32>,
}

impl Default for TextureTransform {
    fn default() -> Self {
        Self {
            offset: Vec2::ZERO,
            rotation: 0.0,
            scale: Vec2::ONE,
            tex_coord: None,
        }
    }
}

/// A material's reference to a texture.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct TextureRef {
    /// Index into [`crate::Avatar::textures`].
    pub texture: usize,
    /// UV set.
    pub tex_coord: u32,
    /// Normal-map scale, occlusion strength or MToon shading-shift scale (1 otherwise).
    pub scale: f32,
    /// UV transform, if any.
    pub transform: Option<TextureTransform>,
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

/// Texture filtering.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Filter {
    /// Nearest texel.
    Nearest,
    /// Linear interpolation.
    #[default]
    Linear,
}

/// Texture wrapping.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Wrap {
    /// Repeat.
    #[default]
    Repeat,
    /// Mirrored repeat.
    MirroredRepeat,
    /// Clamp to edge.
    ClampToEdge,
}

/// Sampler settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
pub struct Sampler {
    /// Magnification filter.
    pub mag_filter: Filter,
    /// Minification filter.
    pub min_filter: Filter,
    /// Whether the minification filter uses mip-maps.
    pub mipmaps: bool,
    /// U wrapping.
    pub wrap_u: Wrap,
    /// V wrapping.
    pub wrap_v: Wrap,
}

/// A texture: an image plus sampler settings.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Texture {
    /// Index into [`crate::Avatar::images`].
    pub image: usize,
    /// Sampler settings.
    pub sampler: Sampler,
}

/// How an image's texels are to be sampled, decided by the material slots that use it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum ColorSpace {
    /// Colour data (base colour, emissive, MToon shade/matcap/rim): sample as sRGB.
    #[default]
    Srgb,
    /// Non-colour data (normal maps, MToon shading shift, outline width, UV mask).
    Linear,
}

/// A decoded image.
#[derive(Clone, PartialEq)]
pub struct Image {
    /// The image's name.
    pub name: String,
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// RGBA8 pixels, row-major, `width * height * 4` bytes.
    pub rgba8: Vec<u8>,
    /// Sample as sRGB or linear (if the image is used both ways, sRGB wins and a warning is
    /// recorded).
    pub color_space: ColorSpace,
}

impl std::fmt::Debug for Image {
    // The pixels would flood any debug print of an avatar.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Image")
            .field("name", &self.name)
            .field("width", &self.width)
            .field("height", &self.height)
            .field("rgba8", &format_args!("[{} bytes]", self.rgba8.len()))
            .field("color_space", &self.color_space)
            .finish()
    }
}

fn transform_of(ext: Option<&json::extensions::texture::Info>) -> Option<TextureTransform> {
    let t = ext?.texture_transform.as_ref()?;
    Some(TextureTransform {
        offset: Vec2::from(t.offset.0),
        rotation: t.rotation.0,
        scale: Vec2::from(t.scale.0),
        tex_coord: t.tex_coord,
    })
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
            let base_color_texture = pbr
                .base_color_texture
                .as_ref()
                .map(|t| {
                    texture_ref(
                        root,
                        t.index,
                        t.tex_coord,
                        1.0,
                        t.extensions.as_ref(),
                        || format!("material {i} baseColorTexture"),
                    )
                })
                .transpose()?;
            let normal_texture = m
                .normal_texture
                .as_ref()
                .map(|t| {
                    texture_ref(root, t.index, t.tex_coord, t.scale, None, || {
                        format!("material {i} normalTexture")
                    })
                })
                .transpose()?;
            let emissive_texture = m
                .emissive_texture
                .as_ref()
                .map(|t| {
                    texture_ref(
                        root,
                        t.index,
                        t.tex_coord,
                        1.0,
                        t.extensions.as_ref(),
                        || format!("material {i} emissiveTexture"),
                    )
                })
                .transpose()?;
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

fn sampler_of(json: Option<&json::texture::Sampler>) -> Sampler {
    use json::texture::{MagFilter, MinFilter, WrappingMode};
    let Some(s) = json else {
        return Sampler {
            mipmaps: true,
            ..Sampler::default()
        };
    };
    let wrap = |w: &Checked<WrappingMode>| match w {
        Checked::Valid(WrappingMode::ClampToEdge) => Wrap::ClampToEdge,
        Checked::Valid(WrappingMode::MirroredRepeat) => Wrap::MirroredRepeat,
        _ => Wrap::Repeat,
    };
    let mag_filter = match s.mag_filter {
        Some(Checked::Valid(MagFilter::Nearest)) => Filter::Nearest,
        _ => Filter::Linear,
    };
    let (min_filter, mipmaps) = match s.min_filter {
        Some(Checked::Valid(MinFilter::Nearest)) => (Filter::Nearest, false),
        Some(Checked::Valid(MinFilter::Linear)) => (Filter::Linear, false),
        Some(Checked::Valid(MinFilter::NearestMipmapNearest | MinFilter::NearestMipmapLinear)) => {
            (Filter::Nearest, true)
        }
        _ => (Filter::Linear, true),
    };
    Sampler {
        mag_filter,
        min_filter,
        mipmaps,
        wrap_u: wrap(&s.wrap_s),
        wrap_v: wrap(&s.wrap_t),
    }
}

/// Reads every texture's image index and sampler.
pub(crate) fn read_textures(root: &json::Root) -> Result<Vec<Texture>, LoadError> {
    root.textures
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let image = check_index(
                t.source.value(),
                root.images.len(),
                || format!("texture {i} source"),
                "image",
            )?;
            let sampler = t
                .sampler
                .map(|s| {
                    check_index(
                        s.value(),
                        root.samplers.len(),
                        || format!("texture {i} sampler"),
                        "sampler",
                    )
                })
                .transpose()?
                .map(|s| &root.samplers[s]);
            Ok(Texture {
                image,
                sampler: sampler_of(sampler),
            })
        })
        .collect()
}

/// Marks each image sRGB or linear from the slots that use it.
pub(crate) fn assign_color_spaces(
    materials: &[Material],
    textures: &[Texture],
    images: &mut [Image],
    warnings: &mut Vec<String>,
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
            warnings.push(format!(
                "image {i} is used as both colour and data; sampled as sRGB"
            ));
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
