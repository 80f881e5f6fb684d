//! Decoding the file's images to RGBA8 under a memory budget.
//!
//! A 364 KB PNG can declare 11000² pixels, and twelve `images[]` entries can name the same
//! one, so decoding blindly needs gigabytes. Here every distinct source (buffer view or
//! URI) is decoded once, each image's header is read first and its size checked against
//! [`MAX_IMAGE_SIDE`] / [`MAX_IMAGE_PIXELS`], and the decoded total over all entries against
//! [`DECODED_BUDGET_BYTES`], before any pixel is decoded. The decoder also runs under the
//! `image` crate's [`image::Limits`], so a header that lies cannot make it allocate more.

use std::borrow::Cow;
use std::collections::HashMap;
use std::io::Cursor;

use gltf::json;
use rayon::prelude::*;

use crate::gltf_io::LoadError;
use crate::gltf_io::accessor::BufferData;
use crate::gltf_io::buffers::{Base, UriError, read_uri};
use crate::material::{ColorSpace, Image};
use crate::warning::LoadWarning;

/// Longest side of one image, in pixels (the largest texture common GPUs accept).
pub(crate) const MAX_IMAGE_SIDE: u32 = 16_384;
/// Most pixels in one image (64 Mpx: 256 MiB as RGBA8).
pub(crate) const MAX_IMAGE_PIXELS: u64 = 64 << 20;
/// Most bytes all decoded images of one avatar may take together (RGBA8).
pub(crate) const DECODED_BUDGET_BYTES: u64 = 1 << 30;

/// Where an image's bytes come from; equal sources are decoded once.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Source {
    View(usize),
    Uri(String),
}

/// One distinct source: its bytes and its size from the header, or why it is unusable
/// (a texture falls back to white).
struct Probed<'a> {
    bytes: Cow<'a, [u8]>,
    size: Result<(u32, u32), String>,
}

/// The bytes of a buffer view.
fn view_bytes<'a>(
    root: &json::Root,
    buffers: &'a BufferData,
    view: usize,
) -> Result<&'a [u8], String> {
    let view = root
        .buffer_views
        .get(view)
        .ok_or_else(|| format!("buffer view {view} does not exist"))?;
    let buffer = buffers
        .0
        .get(view.buffer.value())
        .ok_or_else(|| format!("buffer {} does not exist", view.buffer.value()))?;
    let start = view.byte_offset.map_or(0, |o| o.0) as usize;
    let end = start.saturating_add(view.byte_length.0 as usize);
    buffer
        .get(start..end)
        .ok_or_else(|| format!("bytes {start}..{end} lie outside its buffer"))
}

fn white(name: String) -> Image {
    Image {
        name,
        width: 1,
        height: 1,
        rgba8: vec![255; 4],
        color_space: ColorSpace::Srgb,
    }
}

fn limits(width: u32, height: u32) -> image::Limits {
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_IMAGE_SIDE);
    limits.max_image_height = Some(MAX_IMAGE_SIDE);
    // The decoded image plus the decoder's own buffers (a row cache, an RGB staging copy).
    limits.max_alloc = Some(u64::from(width) * u64::from(height) * 8 + (16 << 20));
    limits
}

fn reader(bytes: &[u8]) -> Result<image::ImageReader<Cursor<&[u8]>>, String> {
    image::ImageReader::new(Cursor::new(bytes))
        .with_guessed_format()
        .map_err(|e| e.to_string())
}

fn decode(bytes: &[u8], width: u32, height: u32) -> Result<image::RgbaImage, image::ImageError> {
    let mut reader = reader(bytes).map_err(|e| {
        image::ImageError::IoError(std::io::Error::new(std::io::ErrorKind::InvalidData, e))
    })?;
    reader.limits(limits(width, height));
    Ok(reader.decode()?.into_rgba8())
}

/// Decodes every image to RGBA8. An image that cannot be decoded becomes a 1×1 white texel
/// and a warning, so one broken texture does not reject the avatar; an image that may not
/// be read (see [`super::buffers`]) or breaks the size limits rejects it.
pub(crate) fn decode_images(
    root: &json::Root,
    buffers: &BufferData,
    base: Base<'_>,
    warnings: &mut Vec<LoadWarning>,
) -> Result<Vec<Image>, LoadError> {
    let image_error = |index: usize, reason: String| LoadError::Image { index, reason };
    // Entry → distinct source.
    let mut sources: Vec<Source> = Vec::new();
    let mut source_of: Vec<Result<usize, String>> = Vec::with_capacity(root.images.len());
    let mut index_of: HashMap<Source, usize> = HashMap::new();
    for image in &root.images {
        let source = match (&image.buffer_view, &image.uri) {
            (Some(view), _) => Source::View(view.value()),
            (None, Some(uri)) => Source::Uri(uri.clone()),
            (None, None) => {
                source_of.push(Err("has neither a buffer view nor a URI".into()));
                continue;
            }
        };
        let next = sources.len();
        let index = *index_of.entry(source.clone()).or_insert(next);
        if index == next {
            sources.push(source);
        }
        source_of.push(Ok(index));
    }

    // Read each distinct source and its header.
    let mut probed: Vec<Result<Probed<'_>, String>> = Vec::with_capacity(sources.len());
    for (s, source) in sources.iter().enumerate() {
        let first_entry = source_of
            .iter()
            .position(|e| *e == Ok(s))
            .unwrap_or_default();
        let bytes = match source {
            Source::View(view) => view_bytes(root, buffers, *view).map(Cow::Borrowed),
            Source::Uri(uri) => match read_uri(uri, base) {
                Ok(bytes) => Ok(Cow::Owned(bytes)),
                Err(UriError::Refused(reason)) => return Err(image_error(first_entry, reason)),
                Err(UriError::Unreadable(reason)) => Err(reason),
            },
        };
        probed.push(bytes.map(|bytes| {
            let size = reader(&bytes).and_then(|r| r.into_dimensions().map_err(|e| e.to_string()));
            Probed { bytes, size }
        }));
    }

    // Check sizes and the budget over every entry (a repeated source is decoded once but
    // copied into each entry, so each copy counts).
    let mut total: u64 = 0;
    for (index, source) in source_of.iter().enumerate() {
        let Some(Ok(Probed {
            size: Ok((w, h)), ..
        })) = source.as_ref().ok().map(|&s| &probed[s])
        else {
            continue;
        };
        let pixels = u64::from(*w) * u64::from(*h);
        if *w > MAX_IMAGE_SIDE || *h > MAX_IMAGE_SIDE || pixels > MAX_IMAGE_PIXELS {
            return Err(image_error(
                index,
                format!(
                    "is {w}×{h} pixels; images may be at most {MAX_IMAGE_SIDE} pixels a side and {} Mpx",
                    MAX_IMAGE_PIXELS >> 20
                ),
            ));
        }
        total += pixels * 4;
        if total > DECODED_BUDGET_BYTES {
            return Err(image_error(
                index,
                format!(
                    "the images decoded so far need {} MiB, more than the {} MiB budget",
                    total >> 20,
                    DECODED_BUDGET_BYTES >> 20
                ),
            ));
        }
    }

    let mut decoded: Vec<Result<image::RgbaImage, Failure>> = probed
        .par_iter()
        .map(|probe| {
            let probe = probe.as_ref().map_err(|r| Failure::Broken(r.clone()))?;
            let (w, h) = probe.size.clone().map_err(Failure::Broken)?;
            decode(&probe.bytes, w, h).map_err(|e| match e {
                image::ImageError::Limits(limit) => Failure::Limit(limit.to_string()),
                other => Failure::Broken(other.to_string()),
            })
        })
        .collect();
    // The last entry using a source takes its pixels; earlier ones copy them.
    let mut uses = vec![0_usize; sources.len()];
    for &s in source_of.iter().flatten() {
        uses[s] += 1;
    }
    let mut out = Vec::with_capacity(root.images.len());
    for (index, source) in source_of.iter().enumerate() {
        let name = root.images[index].name.clone().unwrap_or_default();
        let pixels = match source {
            Err(reason) => Err(Failure::Broken(reason.clone())),
            Ok(s) => {
                uses[*s] -= 1;
                match &mut decoded[*s] {
                    Ok(rgba) if uses[*s] == 0 => Ok(std::mem::take(rgba)),
                    Ok(rgba) => Ok(rgba.clone()),
                    Err(failure) => Err(failure.clone()),
                }
            }
        };
        match pixels {
            Ok(rgba) => out.push(Image {
                name,
                width: rgba.width(),
                height: rgba.height(),
                rgba8: rgba.into_raw(),
                color_space: ColorSpace::Srgb,
            }),
            Err(Failure::Limit(reason)) => {
                return Err(image_error(
                    index,
                    format!("decoding exceeds a limit: {reason}"),
                ));
            }
            Err(Failure::Broken(reason)) => {
                warnings.push(LoadWarning::ImageUndecodable {
                    image: index,
                    reason,
                });
                out.push(white(name));
            }
        }
    }
    Ok(out)
}

/// Why one source gave no pixels.
#[derive(Clone, Debug)]
enum Failure {
    /// The decoder hit a limit: the avatar is refused.
    Limit(String),
    /// The bytes are not a decodable image: the texture falls back to white.
    Broken(String),
}
