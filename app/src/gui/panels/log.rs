//! Log panel: the warnings and errors logged so far (newest first), from
//! [`crate::logging::recent`], and where the full log file is.

use crate::logging::{self, LogLine};

/// The Log panel.
#[derive(Debug, Default)]
pub struct LogPanel {
    /// Show errors only.
    errors_only: bool,
}

impl LogPanel {
    /// Draws the panel; `log_file` is where the full log goes, when it has a file.
    pub fn ui(&mut self, ui: &mut egui::Ui, log_file: Option<&std::path::Path>) {
        let lines = logging::recent();
        ui.horizontal(|ui| {
            ui.checkbox(&mut self.errors_only, "Errors only");
            if ui.button("Clear").clicked() {
                logging::clear_recent();
            }
        });
        match log_file {
            Some(path) => ui.weak(format!("Everything is logged to {}", path.display())),
            None => ui.weak("Everything is logged to stderr"),
        };
        ui.separator();
        let shown: Vec<&LogLine> = lines
            .iter()
            .rev()
            .filter(|l| !self.errors_only || l.level == tracing::Level::ERROR)
            .collect();
        if shown.is_empty() {
            ui.label("No warnings or errors.");
            return;
        }
        for line in shown {
            let color = if line.level == tracing::Level::ERROR {
                egui::Color32::from_rgb(230, 80, 80)
            } else {
                egui::Color32::from_rgb(230, 180, 60)
            };
            ui.horizontal_wrapped(|ui| {
                ui.colored_label(color, line.level.as_str());
                ui.weak(format!("{:>5}s {}", line.at_s, line.target));
                ui.label(&line.text);
            });
        }
    }
}
