//! The stream window: a second native window (an egui deferred viewport) showing only the
//! stream view, under a title that never changes so OBS window capture finds it after
//! restarts. It builds its own frames from the runtime's snapshots, so it keeps rendering
//! while the control window is minimized.
//!
//! Its client area is the output size in *physical* pixels, whatever the display's scale:
//! egui sizes windows in points, so the size asked for is `pixels / pixels_per_point`, with
//! the window's own scale read back from inside it (the first frame may use the control
//! window's). It cannot be resized (min = max = that size), so the frame always fills it
//! and OBS never captures bars; the output size is changed in the Output panel or with
//! `--stream-size`.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

use super::view3d::{self, SceneView};
use crate::settings::BackgroundSetting;
use crate::sync::MutexExt as _;

/// The stream window's title, exactly.
pub const STREAM_TITLE: &str = "pliant — stream";

/// Whether the stream window is open, and what its own frames report back.
#[derive(Debug, Default)]
pub struct StreamWindow {
    /// Whether it is shown.
    pub open: bool,
    closed_by_user: Arc<AtomicBool>,
    /// The stream window's pixels per point, once it has drawn a frame.
    pixels_per_point: Arc<Mutex<Option<f32>>>,
}

/// The size in points that gives `pixels` physical pixels at `pixels_per_point`.
pub(crate) fn points_for_pixels(pixels: (u32, u32), pixels_per_point: f32) -> egui::Vec2 {
    let ppp = if pixels_per_point.is_finite() && pixels_per_point > 0.0 {
        pixels_per_point
    } else {
        1.0
    };
    egui::vec2(pixels.0 as f32 / ppp, pixels.1 as f32 / ppp)
}

impl StreamWindow {
    /// A stream window, open or not.
    pub fn new(open: bool) -> Self {
        StreamWindow {
            open,
            ..StreamWindow::default()
        }
    }

    /// Declares the viewport for this frame (egui needs it every frame it should exist).
    /// Returns true when the user closed it with the window's close button.
    pub(crate) fn show(&mut self, ctx: &egui::Context, scene: &SceneView, has_gpu: bool) -> bool {
        let closed = self.closed_by_user.swap(false, Ordering::Relaxed);
        if closed {
            self.open = false;
        }
        if !self.open {
            return closed;
        }
        let stream = scene.stream_settings();
        let pixels = (stream.width.max(16), stream.height.max(16));
        let ppp = self
            .pixels_per_point
            .lock_unpoisoned()
            .unwrap_or_else(|| ctx.pixels_per_point());
        let size = points_for_pixels(pixels, ppp);
        let builder = egui::ViewportBuilder::default()
            .with_title(STREAM_TITLE)
            .with_app_id("pliant-stream")
            .with_inner_size(size)
            .with_min_inner_size(size)
            .with_max_inner_size(size)
            .with_resizable(false)
            .with_transparent(matches!(stream.background, BackgroundSetting::Transparent));
        let scene = scene.clone();
        let closed_flag = Arc::clone(&self.closed_by_user);
        let scale = Arc::clone(&self.pixels_per_point);
        ctx.show_viewport_deferred(
            egui::ViewportId::from_hash_of("pliant-stream"),
            builder,
            move |ui, class| {
                if ui.input(|i| i.viewport().close_requested()) {
                    closed_flag.store(true, Ordering::Relaxed);
                }
                if class == egui::ViewportClass::EmbeddedWindow {
                    // No native windows (tests): a small preview inside the parent.
                    let (rect, _) =
                        ui.allocate_exact_size(egui::vec2(320.0, 180.0), egui::Sense::hover());
                    view3d::show(ui, rect, &scene, has_gpu);
                } else {
                    let own = ui.ctx().pixels_per_point();
                    let mut known = scale.lock_unpoisoned();
                    if *known != Some(own) {
                        // Another scale than the control window's: ask for the right size
                        // at once (the builder follows from the next frame on).
                        *known = Some(own);
                        let size = points_for_pixels(pixels, own);
                        ui.ctx()
                            .send_viewport_cmd(egui::ViewportCommand::MinInnerSize(size));
                        ui.ctx()
                            .send_viewport_cmd(egui::ViewportCommand::MaxInnerSize(size));
                        ui.ctx()
                            .send_viewport_cmd(egui::ViewportCommand::InnerSize(size));
                    }
                    drop(known);
                    egui::CentralPanel::no_frame().show(ui, |ui| {
                        let rect = ui.max_rect();
                        view3d::show(ui, rect, &scene, has_gpu);
                    });
                }
                // Keep animating on its own, whatever the control window does.
                ui.ctx().request_repaint();
            },
        );
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn points_give_exact_pixels_at_common_scales() {
        for ppp in [1.0_f32, 1.25, 1.5, 1.75, 2.0, 3.0] {
            for pixels in [(1920, 1080), (1280, 720), (2560, 1440)] {
                let points = points_for_pixels(pixels, ppp);
                // egui-winit asks winit for `ppp * points` physical pixels, rounded.
                assert_eq!((points.x * ppp).round() as u32, pixels.0, "{ppp}");
                assert_eq!((points.y * ppp).round() as u32, pixels.1, "{ppp}");
            }
        }
        assert_eq!(
            points_for_pixels((100, 50), f32::NAN),
            egui::vec2(100.0, 50.0)
        );
    }
}
