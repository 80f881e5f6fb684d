//! The control window's status line (loading, sim numbers, the newest message or the
//! hotkeys) and the settings-file banner above the panels.

use std::collections::VecDeque;
use std::time::Instant;

use super::hotkeys;
use crate::runtime::{Notice, Snapshot};

/// How long a message stays in the status line.
const MESSAGE_S: f32 = 8.0;

/// Draws the status line; messages older than [`MESSAGE_S`] are dropped.
pub(crate) fn status_line_ui(
    ui: &mut egui::Ui,
    loading: bool,
    snapshot: Option<&Snapshot>,
    messages: &mut VecDeque<(Instant, Notice)>,
) {
    ui.horizontal(|ui| {
        if loading {
            ui.spinner();
            ui.label("Loading avatar…");
            ui.separator();
        }
        if let Some(s) = snapshot {
            ui.label(format!(
                "latency {:.1} ms · sim {:.0} Hz · {} objects · {} hits",
                s.stats.latency_ms, s.stats.measured_rate_hz, s.stats.objects, s.stats.hits
            ));
            ui.separator();
        }
        let now = Instant::now();
        messages.retain(|(at, _)| now.duration_since(*at).as_secs_f32() < MESSAGE_S);
        match messages.back() {
            Some((_, Notice::Error(text))) => {
                ui.colored_label(egui::Color32::from_rgb(230, 80, 80), text);
            }
            Some((_, Notice::Info(text))) => {
                ui.label(text);
            }
            None => {
                ui.weak(hotkeys::HELP);
            }
        }
    });
}

/// The banner about the settings file, as a top panel; true when dismissed.
pub(crate) fn banner_ui(ui: &mut egui::Ui, text: &str) -> bool {
    let mut dismissed = false;
    egui::Panel::top("settings-banner").show(ui, |ui| {
        ui.horizontal_wrapped(|ui| {
            ui.colored_label(egui::Color32::from_rgb(230, 180, 60), text);
            dismissed = ui.button("Dismiss").clicked();
        });
    });
    dismissed
}
