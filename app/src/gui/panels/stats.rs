//! Stats panel: end-to-end latency, sim rate, step time, objects and hits.

use super::context::{PanelCx, method_label};

/// The Stats panel.
#[derive(Debug, Default)]
pub struct StatsPanel;

impl StatsPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelCx<'_>) {
        let Some(snapshot) = cx.snapshot else {
            ui.label("The simulation has not started yet.");
            return;
        };
        let stats = &snapshot.stats;
        egui::Grid::new("stats").num_columns(2).show(ui, |ui| {
            ui.label("Latency");
            ui.label(format!("{:.1} ms (sample → frame)", stats.latency_ms));
            ui.end_row();
            ui.label("Sim rate");
            ui.label(format!(
                "{:.0} Hz of {:.0} Hz",
                stats.measured_rate_hz, stats.target_rate_hz
            ));
            ui.end_row();
            ui.label("Slowest step");
            ui.label(format!("{:.2} ms", stats.max_step_ms));
            ui.end_row();
            ui.label("Resyncs");
            ui.label(stats.late_resyncs.to_string());
            ui.end_row();
            ui.label("Steps");
            ui.label(stats.steps.to_string());
            ui.end_row();
            ui.label("Objects");
            ui.label(format!("Objects: {} / {}", stats.objects, stats.object_cap));
            ui.end_row();
            ui.label("Queued");
            ui.label(stats.queued.to_string());
            ui.end_row();
            ui.label("Hits");
            ui.label(stats.hits.to_string());
            ui.end_row();
        });
        ui.separator();
        for avatar in &snapshot.avatars {
            ui.label(format!(
                "{}: {} k_stiff {:.1}",
                avatar.name,
                method_label(avatar.controller),
                avatar.k_stiff
            ));
        }
    }
}
