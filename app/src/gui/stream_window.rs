//! The stream window: a second native window (an egui deferred viewport) showing only the
//! stream view, under a title that never changes so OBS window capture finds it after
//! restarts. It builds its own frames from the runtime's snapshots, so it keeps rendering
//! while the control window is minimized.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use super::view3d::{self, SceneView};
use crate::settings::BackgroundSetting;

/// The stream window's title, exactly.
pub const STREAM_TITLE: &str = "pliant — stream";

/// Whether the stream window is open, and the flag its close button sets.
#[derive(Debug, Default)]
pub struct StreamWindow {
    /// Whether it is shown.
    pub open: bool,
    closed_by_user: Arc<AtomicBool>,
}

impl StreamWindow {
    /// A stream window, open or not.
    pub fn new(open: bool) -> Self {
        StreamWindow {
            open,
            closed_by_user: Arc::default(),
        }
    }

    /// Declares the viewport for this frame (egui needs it every frame it should exist).
    pub(crate) fn show(&mut self, ctx: &egui::Context, scene: &SceneView, has_gpu: bool) {
        if self.closed_by_user.swap(false, Ordering::Relaxed) {
            self.open = false;
        }
        if !self.open {
            return;
        }
        let stream = scene.stream_settings();
        let builder = egui::ViewportBuilder::default()
            .with_title(STREAM_TITLE)
            .with_app_id("pliant-stream")
            .with_inner_size([stream.width as f32, stream.height as f32])
            .with_transparent(matches!(stream.background, BackgroundSetting::Transparent));
        let scene = scene.clone();
        let closed = Arc::clone(&self.closed_by_user);
        ctx.show_viewport_deferred(
            egui::ViewportId::from_hash_of("pliant-stream"),
            builder,
            move |ui, class| {
                if ui.input(|i| i.viewport().close_requested()) {
                    closed.store(true, Ordering::Relaxed);
                }
                if class == egui::ViewportClass::EmbeddedWindow {
                    // No native windows (tests): a small preview inside the parent.
                    let (rect, _) =
                        ui.allocate_exact_size(egui::vec2(320.0, 180.0), egui::Sense::hover());
                    view3d::show(ui, rect, &scene, has_gpu);
                } else {
                    egui::CentralPanel::no_frame().show(ui, |ui| {
                        let rect = ui.max_rect();
                        view3d::show(ui, rect, &scene, has_gpu);
                    });
                }
                // Keep animating on its own, whatever the control window does.
                ui.ctx().request_repaint();
            },
        );
    }
}
