//! Texture upload: RGBA8 images to GPU textures with a full mip chain built on the CPU.
//! Colour textures use an sRGB format (the sampler decodes to linear) and are downsampled
//! in linear light; data textures (normals, shading shift, masks) stay linear.

/// An RGBA8 image to upload.
#[derive(Clone, Copy, Debug)]
pub struct TextureSource<'a> {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width * height * 4` bytes, rows top to bottom.
    pub rgba: &'a [u8],
    /// Whether the bytes are sRGB-encoded colour (true) or linear data (false).
    pub srgb: bool,
}

/// A sampled texture on the GPU.
pub(crate) struct GpuTexture {
    pub(crate) view: wgpu::TextureView,
    // Kept so the view's texture lives as long as it.
    _texture: wgpu::Texture,
}

/// Uploads `source` with mipmaps. Images with a wrong byte count, zero size or a side beyond
/// the device limit are replaced by a 1×1 magenta texture (and logged) rather than failing
/// the avatar: one broken texture should not hide the whole model.
pub(crate) fn upload(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    source: TextureSource<'_>,
) -> GpuTexture {
    let max = device.limits().max_texture_dimension_2d;
    let valid = source.width > 0
        && source.height > 0
        && source.width <= max
        && source.height <= max
        && source.rgba.len() == source.width as usize * source.height as usize * 4;
    if !valid {
        tracing::warn!(
            label,
            width = source.width,
            height = source.height,
            "unusable texture, using magenta"
        );
        let fallback = TextureSource {
            width: 1,
            height: 1,
            rgba: &[255, 0, 255, 255],
            srgb: source.srgb,
        };
        return upload_valid(device, queue, label, fallback);
    }
    upload_valid(device, queue, label, source)
}

fn upload_valid(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    label: &str,
    source: TextureSource<'_>,
) -> GpuTexture {
    let levels = mip_chain(source);
    let format = if source.srgb {
        wgpu::TextureFormat::Rgba8UnormSrgb
    } else {
        wgpu::TextureFormat::Rgba8Unorm
    };
    let texture = device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: source.width,
            height: source.height,
            depth_or_array_layers: 1,
        },
        mip_level_count: levels.len() as u32,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    for (level, (w, h, data)) in levels.iter().enumerate() {
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture: &texture,
                mip_level: level as u32,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            data,
            wgpu::TexelCopyBufferLayout {
                offset: 0,
                bytes_per_row: Some(w * 4),
                rows_per_image: Some(*h),
            },
            wgpu::Extent3d {
                width: *w,
                height: *h,
                depth_or_array_layers: 1,
            },
        );
    }
    let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
    GpuTexture {
        view,
        _texture: texture,
    }
}

/// Level 0 and every 2×2 box-filtered level down to 1×1, as (width, height, bytes).
fn mip_chain(source: TextureSource<'_>) -> Vec<(u32, u32, Vec<u8>)> {
    let mut levels = vec![(source.width, source.height, source.rgba.to_vec())];
    let decode = srgb_decode_table();
    loop {
        let (w, h, ref data) = levels[levels.len() - 1];
        if w == 1 && h == 1 {
            break;
        }
        let (nw, nh) = ((w / 2).max(1), (h / 2).max(1));
        let mut next = vec![0u8; nw as usize * nh as usize * 4];
        for y in 0..nh {
            for x in 0..nw {
                let mut sum = [0.0f32; 4];
                for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                    let sx = (x * 2 + dx).min(w - 1);
                    let sy = (y * 2 + dy).min(h - 1);
                    let i = (sy as usize * w as usize + sx as usize) * 4;
                    for c in 0..4 {
                        let v = data[i + c];
                        sum[c] += if source.srgb && c < 3 {
                            decode[v as usize]
                        } else {
                            v as f32 / 255.0
                        };
                    }
                }
                let o = (y as usize * nw as usize + x as usize) * 4;
                for c in 0..4 {
                    let mean = sum[c] * 0.25;
                    let encoded = if source.srgb && c < 3 {
                        linear_to_srgb(mean)
                    } else {
                        mean
                    };
                    next[o + c] = (encoded * 255.0).round().clamp(0.0, 255.0) as u8;
                }
            }
        }
        levels.push((nw, nh, next));
    }
    levels
}

fn srgb_decode_table() -> [f32; 256] {
    let mut table = [0.0; 256];
    for (i, v) in table.iter_mut().enumerate() {
        *v = srgb_to_linear(i as f32 / 255.0);
    }
    table
}

/// The sRGB EOTF.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// The inverse sRGB EOTF.
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.max(0.0);
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// 1×1 textures standing in for a material's missing slots.
pub(crate) struct DefaultTextures {
    /// Colour white: base, shade multiply, emissive, rim multiply.
    pub(crate) white_srgb: GpuTexture,
    /// Data white: outline width (G = 1), UV animation mask (B = 1).
    pub(crate) white_linear: GpuTexture,
    /// Colour black: no matcap.
    pub(crate) black_srgb: GpuTexture,
    /// Data black: no shading shift.
    pub(crate) black_linear: GpuTexture,
    /// A flat tangent-space normal.
    pub(crate) flat_normal: GpuTexture,
}

impl DefaultTextures {
    pub(crate) fn new(device: &wgpu::Device, queue: &wgpu::Queue) -> Self {
        let one = |label: &str, rgba: [u8; 4], srgb: bool| {
            upload(
                device,
                queue,
                label,
                TextureSource {
                    width: 1,
                    height: 1,
                    rgba: &rgba,
                    srgb,
                },
            )
        };
        Self {
            white_srgb: one("white (sRGB)", [255; 4], true),
            white_linear: one("white (linear)", [255; 4], false),
            black_srgb: one("black (sRGB)", [0, 0, 0, 255], true),
            black_linear: one("black (linear)", [0, 0, 0, 255], false),
            flat_normal: one("flat normal", [128, 128, 255, 255], false),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mip_chain_halves_down_to_one_pixel() {
        let rgba = vec![200u8; 6 * 3 * 4];
        let levels = mip_chain(TextureSource {
            width: 6,
            height: 3,
            rgba: &rgba,
            srgb: true,
        });
        let sizes: Vec<(u32, u32)> = levels.iter().map(|l| (l.0, l.1)).collect();
        assert_eq!(sizes, vec![(6, 3), (3, 1), (1, 1)]);
        // A flat image stays flat at every level.
        assert!(levels.iter().all(|l| l.2.iter().all(|&b| b == 200)));
    }

    #[test]
    fn srgb_downsampling_averages_light_not_bytes() {
        // Black and white pixels average to 50 % light, which is byte ~188 in sRGB, not 128.
        let rgba = [0, 0, 0, 255, 255, 255, 255, 255];
        let levels = mip_chain(TextureSource {
            width: 2,
            height: 1,
            rgba: &rgba,
            srgb: true,
        });
        let grey = levels[1].2[0];
        assert!((186..=190).contains(&grey), "got {grey}");
        let linear = mip_chain(TextureSource {
            width: 2,
            height: 1,
            rgba: &rgba,
            srgb: false,
        });
        assert!((127..=128).contains(&linear[1].2[0]));
    }
}
