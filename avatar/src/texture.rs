//! Textures as materials use them: the reference a material slot holds ([`TextureRef`], with
//! its `KHR_texture_transform`), the texture (image plus [`Sampler`]) and the decoded
//! [`Image`] with the colour space its slots decide.

use glam::Vec2;
use gltf::json::{self, validation::Checked};

use crate::gltf_io::{LoadError, check_index};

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

impl Sampler {
    /// What a glTF texture without a sampler uses: linear filtering with mip-maps, repeating
    /// in both directions.
    pub const GLTF_DEFAULT: Sampler = Sampler {
        mag_filter: Filter::Linear,
        min_filter: Filter::Linear,
        mipmaps: true,
        wrap_u: Wrap::Repeat,
        wrap_v: Wrap::Repeat,
    };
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

pub(crate) fn transform_of(
    ext: Option<&json::extensions::texture::Info>,
) -> Option<TextureTransform> {
    let t = ext?.texture_transform.as_ref()?;
    Some(TextureTransform {
        offset: Vec2::from(t.offset.0),
        rotation: t.rotation.0,
        scale: Vec2::from(t.scale.0),
        tex_coord: t.tex_coord,
    })
}

fn sampler_of(json: Option<&json::texture::Sampler>) -> Sampler {
    use json::texture::{MagFilter, MinFilter, WrappingMode};
    let Some(s) = json else {
        return Sampler::GLTF_DEFAULT;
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
