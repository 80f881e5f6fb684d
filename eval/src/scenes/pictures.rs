//! Contact sheets: a few moments of a scene rendered by `pliant-render`'s offscreen
//! renderer (both posed avatars and the gift objects, seen from the side) and tiled into one
//! PNG. Without a GPU adapter (a CPU one such as lavapipe counts) there are no pictures and
//! the report says so.

use std::path::Path;

use glam::{Mat4, Vec3, Vec4};
use image::{Rgba, RgbaImage};
use pliant_avatar::Avatar;
use pliant_render::offscreen::{OffscreenRenderer, to_straight_alpha};
use pliant_render::{AvatarFrame, Background, Camera, FrameData, GiftObject, ModelId, RenderError};
use pliant_sim::GiftInfo;

use super::record::SceneFrame;
use crate::error::EvalError;

/// Frames per row of a contact sheet.
const COLUMNS: u32 = 3;
/// Pixels between tiles.
const GUTTER: u32 = 6;

/// A renderer with both scene models uploaded, reused for every scene of a run.
pub struct SheetRenderer<'a> {
    offscreen: OffscreenRenderer,
    models: [(ModelId, &'a Avatar); 2],
    tile: (u32, u32),
}

impl<'a> SheetRenderer<'a> {
    /// Opens a headless device. `Err` with the reason when there is no adapter or the
    /// renderer cannot start (the caller skips the pictures).
    pub fn new(models: [&'a Avatar; 2], tile: (u32, u32)) -> Result<Self, RenderError> {
        let mut offscreen = OffscreenRenderer::new(tile.0, tile.1)?;
        // One upload per avatar even when both are the same model: the renderer draws each
        // uploaded model once per frame.
        let subject = offscreen.add_model(models[0]);
        let partner = offscreen.add_model(models[1]);
        Ok(Self {
            offscreen,
            models: [(subject, models[0]), (partner, models[1])],
            tile,
        })
    }

    /// Renders `frames` and writes them as one sheet to `path`.
    pub fn write_sheet(
        &mut self,
        path: &Path,
        frames: &[SceneFrame],
        gap_z: f32,
    ) -> Result<(), EvalError> {
        let (w, h) = self.tile;
        let n = frames.len().max(1) as u32;
        let rows = n.div_ceil(COLUMNS);
        let cols = n.min(COLUMNS);
        let mut sheet = RgbaImage::from_pixel(
            cols * w + (cols + 1) * GUTTER,
            rows * h + (rows + 1) * GUTTER,
            Rgba([255, 255, 255, 255]),
        );
        for (i, frame) in frames.iter().enumerate() {
            let image = self.render(frame, gap_z).map_err(|e| EvalError::Plot {
                path: path.to_path_buf(),
                message: e.to_string(),
            })?;
            let (c, r) = (i as u32 % COLUMNS, i as u32 / COLUMNS);
            image::imageops::overlay(
                &mut sheet,
                &image,
                i64::from(GUTTER + c * (w + GUTTER)),
                i64::from(GUTTER + r * (h + GUTTER)),
            );
        }
        crate::plot::ensure_folder(path)?;
        sheet.save(path).map_err(|e| EvalError::Plot {
            path: path.to_path_buf(),
            message: e.to_string(),
        })
    }

    fn render(&mut self, frame: &SceneFrame, gap_z: f32) -> Result<RgbaImage, RenderError> {
        let mut avatars = Vec::with_capacity(2);
        for ((model, avatar), pose) in self.models.iter().zip(&frame.poses) {
            let mut avatar_frame = AvatarFrame::new(*model, avatar.node_world_matrices(pose));
            avatar_frame.meter.visible = false;
            avatars.push(avatar_frame);
        }
        let frame_data = FrameData {
            camera: side_camera(gap_z),
            background: Background::Chroma([236, 240, 244]),
            avatars,
            objects: frame.gifts.iter().map(gift_object).collect(),
            time_s: frame.t as f32,
            ..FrameData::default()
        };
        Ok(to_straight_alpha(self.offscreen.render(&frame_data)?))
    }
}

/// From the subject's right, a little in front, looking at the space between the two.
fn side_camera(gap_z: f32) -> Camera {
    let middle = Vec3::new(0.0, 1.05, 0.5 * gap_z);
    Camera {
        eye: middle + Vec3::new(-4.4, 0.2, 0.8),
        target: middle,
        ..Camera::default()
    }
}

fn gift_object(gift: &GiftInfo) -> GiftObject {
    let shape = match gift.shape {
        pliant_sim::GiftCollider::Ball { .. } => pliant_render::GiftMesh::Ball,
        pliant_sim::GiftCollider::Weight { .. } => pliant_render::GiftMesh::TenTonWeight,
        pliant_sim::GiftCollider::Box { .. } | pliant_sim::GiftCollider::Convex { .. } => {
            pliant_render::GiftMesh::Box
        }
    };
    let color = if gift.mass_kg >= 5.0 {
        Vec4::new(0.25, 0.25, 0.28, 1.0)
    } else {
        Vec4::new(0.95, 0.55, 0.15, 1.0)
    };
    GiftObject {
        shape,
        world_from_object: Mat4::from_rotation_translation(
            gift.transform.rotation,
            gift.transform.translation,
        ),
        size: 2.0 * gift.half_extents,
        color,
        shadow: true,
    }
}
