//! What the stream shows behind the scene, and the composite pass that puts the resolved
//! scene over it: transparent (premultiplied alpha, for capture that keeps alpha), an exact
//! chroma-key colour (hard coverage threshold, so no anti-aliased pixel ever mixes with the
//! key), or an image (aspect-filled).

use crate::fullscreen_pass::FullscreenPass;
use crate::pipeline::{sampler_entry, texture_entry};
use crate::shader::ShaderKind;
use crate::texture::{self, GpuTexture, TextureSource};

/// The stream background.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Background {
    /// Alpha 0 around the avatar; colours premultiplied.
    #[default]
    Transparent,
    /// A key colour, sRGB bytes, reproduced exactly outside the silhouette.
    Chroma([u8; 3]),
    /// The image set with [`crate::Renderer::set_background_image`] (black until one is set).
    Image,
}

impl Background {
    /// Parses `transparent`, `image` or `#RRGGBB`.
    pub fn parse(text: &str) -> Option<Self> {
        let t = text.trim();
        if t.eq_ignore_ascii_case("transparent") {
            return Some(Self::Transparent);
        }
        if t.eq_ignore_ascii_case("image") {
            return Some(Self::Image);
        }
        let hex = t.strip_prefix('#')?;
        if hex.len() != 6 || !hex.is_ascii() {
            return None;
        }
        let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
        Some(Self::Chroma([byte(0)?, byte(2)?, byte(4)?]))
    }
}

/// Scene coverage below this becomes the key colour; at or above it, the avatar's colour.
pub const CHROMA_COVERAGE_THRESHOLD: f32 = 0.5;

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct CompositeUniforms {
    mode: [f32; 4],
    key_color: [f32; 4],
    image_fit: [f32; 4],
}

/// The composite pipeline and its inputs.
pub(crate) struct CompositePass {
    pass: FullscreenPass,
    sampler: wgpu::Sampler,
    image: GpuTexture,
    image_size: (u32, u32),
}

impl CompositePass {
    pub(crate) fn new(
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target_format: wgpu::TextureFormat,
    ) -> Self {
        let fragment = wgpu::ShaderStages::FRAGMENT;
        let pass = FullscreenPass::new(
            device,
            "composite",
            ShaderKind::Background,
            &[
                // The resolved scene is read texel by texel; the background image is filtered.
                texture_entry(1, fragment, false),
                texture_entry(2, fragment, true),
                sampler_entry(3, fragment),
            ],
            std::mem::size_of::<CompositeUniforms>(),
            target_format,
            None,
        );
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("background sampler"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let image = texture::upload(
            device,
            queue,
            "background image",
            TextureSource {
                width: 1,
                height: 1,
                rgba: &[0, 0, 0, 255],
                srgb: true,
            },
        );
        Self {
            pass,
            sampler,
            image,
            image_size: (1, 1),
        }
    }

    /// Replaces the background image (call [`CompositePass::bind_scene`] after).
    pub(crate) fn set_image(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        image: &image::RgbaImage,
    ) {
        self.image = texture::upload(
            device,
            queue,
            "background image",
            TextureSource {
                width: image.width(),
                height: image.height(),
                rgba: image.as_raw(),
                srgb: true,
            },
        );
        self.image_size = image.dimensions();
    }

    /// Binds the resolved scene texture (after a resize or a new image).
    pub(crate) fn bind_scene(&mut self, device: &wgpu::Device, scene: &wgpu::TextureView) {
        self.pass.bind(
            device,
            &[
                wgpu::BindingResource::TextureView(scene),
                wgpu::BindingResource::TextureView(&self.image.view),
                wgpu::BindingResource::Sampler(&self.sampler),
            ],
        );
    }

    pub(crate) fn prepare(
        &self,
        queue: &wgpu::Queue,
        background: Background,
        width: u32,
        height: u32,
    ) {
        let (mode, key) = match background {
            Background::Transparent => (0.0, [0u8; 3]),
            Background::Chroma(key) => (1.0, key),
            Background::Image => (2.0, [0u8; 3]),
        };
        let uniforms = CompositeUniforms {
            mode: [mode, CHROMA_COVERAGE_THRESHOLD, 0.0, 0.0],
            key_color: [
                key[0] as f32 / 255.0,
                key[1] as f32 / 255.0,
                key[2] as f32 / 255.0,
                1.0,
            ],
            image_fit: aspect_fill(self.image_size, (width, height)),
        };
        self.pass.write_params(queue, bytemuck::bytes_of(&uniforms));
    }

    pub(crate) fn paint(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.pass.paint(pass);
    }
}

/// uv scale and offset that crop the image to the output's aspect, centred.
fn aspect_fill(image: (u32, u32), output: (u32, u32)) -> [f32; 4] {
    let image_aspect = image.0.max(1) as f32 / image.1.max(1) as f32;
    let output_aspect = output.0.max(1) as f32 / output.1.max(1) as f32;
    if image_aspect > output_aspect {
        let s = output_aspect / image_aspect;
        [s, 1.0, 0.5 - 0.5 * s, 0.0]
    } else {
        let s = image_aspect / output_aspect;
        [1.0, s, 0.0, 0.5 - 0.5 * s]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backgrounds_parse() {
        assert_eq!(
            Background::parse("transparent"),
            Some(Background::Transparent)
        );
        assert_eq!(
            Background::parse("#00FF00"),
            Some(Background::Chroma([0, 255, 0]))
        );
        assert_eq!(
            Background::parse("#0000fe"),
            Some(Background::Chroma([0, 0, 254]))
        );
        assert_eq!(Background::parse("00FF00"), None);
        assert_eq!(Background::parse("#00FF0"), None);
        assert_eq!(Background::parse("#zzzzzz"), None);
    }

    #[test]
    fn aspect_fill_crops_the_longer_side() {
        // A square image on a 16:9 output keeps its full width and crops top and bottom.
        let [sx, sy, ox, oy] = aspect_fill((100, 100), (1600, 900));
        assert_eq!((sx, ox), (1.0, 0.0));
        assert!((sy - 0.5625).abs() < 1e-6 && (oy - 0.21875).abs() < 1e-6);
    }
}
