//! Output panel: the VMC sender (pliant as a physics filter between apps) and the stream
//! window (resolution, background, meter).

use super::context::PanelCx;
use crate::gui::command::{FilePurpose, UiCommand};
use crate::runtime::Command;
use crate::settings::BackgroundSetting;

/// The Output panel.
#[derive(Debug, Default)]
pub struct OutputPanel {
    vmc_error: Option<String>,
}

impl OutputPanel {
    /// Draws the panel; `stream_open` says whether the stream window is open.
    pub fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelCx<'_>, stream_open: bool) {
        ui.heading("VMC sender");
        ui.horizontal(|ui| {
            ui.label("host:port");
            ui.text_edit_singleline(&mut cx.settings.vmc_out);
        });
        ui.horizontal(|ui| {
            let mut enabled = cx.settings.vmc_out_enabled;
            if ui.checkbox(&mut enabled, "Send VMC").changed() {
                self.vmc_error = None;
                if enabled {
                    match cx.settings.vmc_out.trim().parse() {
                        Ok(addr) => {
                            cx.settings.vmc_out_enabled = true;
                            cx.send(Command::SetVmcOutput(Some(addr)));
                        }
                        Err(_) => {
                            self.vmc_error = Some(format!(
                                "\"{}\" is not an address like 127.0.0.1:39540",
                                cx.settings.vmc_out
                            ));
                        }
                    }
                } else {
                    cx.settings.vmc_out_enabled = false;
                    cx.send(Command::SetVmcOutput(None));
                }
                cx.send(UiCommand::SaveSettings);
            }
        });
        if let Some(e) = &self.vmc_error {
            ui.colored_label(egui::Color32::from_rgb(230, 80, 80), e);
        }
        if let Some(target) = cx.snapshot.and_then(|s| s.stats.vmc_out.clone()) {
            ui.label(format!("sending to {target}"));
        }
        ui.separator();

        ui.heading("Stream window");
        let label = if stream_open {
            "Hide stream window"
        } else {
            "Show stream window"
        };
        if ui.button(label).clicked() {
            cx.send(UiCommand::ShowStreamWindow(!stream_open));
        }
        let stream = &mut cx.settings.stream;
        let mut changed = false;
        ui.horizontal(|ui| {
            ui.label("Resolution");
            changed |= ui
                .add(egui::DragValue::new(&mut stream.width).range(64..=7680))
                .changed();
            ui.label("×");
            changed |= ui
                .add(egui::DragValue::new(&mut stream.height).range(64..=4320))
                .changed();
        });
        ui.horizontal_wrapped(|ui| {
            let bg = &mut stream.background;
            if ui
                .selectable_label(matches!(bg, BackgroundSetting::Transparent), "Transparent")
                .clicked()
            {
                *bg = BackgroundSetting::Transparent;
                changed = true;
            }
            if ui
                .selectable_label(
                    *bg == BackgroundSetting::Chroma { rgb: [0, 255, 0] },
                    "Green",
                )
                .clicked()
            {
                *bg = BackgroundSetting::Chroma { rgb: [0, 255, 0] };
                changed = true;
            }
            if ui
                .selectable_label(
                    *bg == BackgroundSetting::Chroma { rgb: [0, 0, 255] },
                    "Blue",
                )
                .clicked()
            {
                *bg = BackgroundSetting::Chroma { rgb: [0, 0, 255] };
                changed = true;
            }
            if let BackgroundSetting::Chroma { rgb } = bg
                && ui.color_edit_button_srgb(rgb).changed()
            {
                changed = true;
            }
            if ui.button("Image…").clicked() {
                cx.out.push(UiCommand::PickFile(FilePurpose::Background));
            }
        });
        changed |= ui.checkbox(&mut stream.meter, "k_stiff meter").changed();
        changed |= ui
            .checkbox(&mut stream.open_at_start, "Open the stream window at start")
            .changed();
        if changed {
            cx.send(UiCommand::StreamSettingsChanged);
            cx.send(UiCommand::SaveSettings);
        }
        ui.label("OBS: add a Window Capture of \"pliant — stream\" (title never changes).");
        ui.separator();
        crate::gui::camera_control::camera_ui(ui, cx.settings, cx.out);
        ui.separator();
        super::feedback::feedback_ui(ui, cx);
    }
}
