//! Output panel: the VMC sender (pliant as a physics filter between apps) and the stream
//! window (resolution, background, meter).

use pliant_input::vmc::BoneSpace;

use super::context::PanelCx;
use crate::gui::command::{FilePurpose, UiCommand};
use crate::runtime::Command;
use crate::settings::{BackgroundSetting, Settings, check_not_own_input, is_this_host};

/// The Output panel.
#[derive(Debug, Default)]
pub struct OutputPanel {
    vmc_error: Option<String>,
    /// The last target checked for being this machine (checking binds a socket, so not
    /// every frame): the text and the answer.
    this_host: Option<(String, bool)>,
}

impl OutputPanel {
    /// The warning when the sender's target is pliant's own VMC input on this machine (the
    /// runtime refuses to send there).
    fn own_input_warning(&mut self, settings: &Settings) -> Option<String> {
        let target = settings.vmc_out_target().ok()?;
        let this_host = match &self.this_host {
            Some((text, answer)) if *text == settings.vmc_out => *answer,
            _ => {
                let answer = is_this_host(target.addr.ip());
                self.this_host = Some((settings.vmc_out.clone(), answer));
                answer
            }
        };
        check_not_own_input(target.addr, this_host, settings.vmc_input_ports())
            .err()
            .map(|e| e.to_string())
    }

    /// Draws the panel; `stream_open` says whether the stream window is open.
    pub fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelCx<'_>, stream_open: bool) {
        ui.heading("VMC sender");
        let mut restart = false;
        ui.horizontal(|ui| {
            ui.label("host:port");
            restart |= ui
                .text_edit_singleline(&mut cx.settings.vmc_out)
                .lost_focus();
        });
        ui.label(
            "Receiving apps (VSeeFace, Warudo, VNyan, VMagicMirror) listen on 39539: pliant's \
             own VMC input must then listen on another port (e.g. 39540).",
        );
        ui.horizontal(|ui| {
            let mut normalized = cx.settings.vmc_out_bones == BoneSpace::Normalized;
            if ui
                .checkbox(&mut normalized, "Normalized rig")
                .on_hover_text(
                    "VRM 1.0 bones relative to the normalized rig instead of the file's own \
                     rest (only for receivers set to expect it)",
                )
                .changed()
            {
                cx.settings.vmc_out_bones = if normalized {
                    BoneSpace::Normalized
                } else {
                    BoneSpace::FileRest
                };
                restart = true;
            }
        });
        ui.horizontal(|ui| {
            let mut enabled = cx.settings.vmc_out_enabled;
            if ui.checkbox(&mut enabled, "Send VMC").changed() {
                cx.settings.vmc_out_enabled = enabled;
                restart = true;
            }
        });
        if restart {
            self.vmc_error = None;
            if cx.settings.vmc_out_enabled {
                match cx.settings.vmc_out_target() {
                    Ok(target) => cx.send(Command::SetVmcOutput(Some(target))),
                    Err(e) => {
                        cx.settings.vmc_out_enabled = false;
                        self.vmc_error = Some(e.to_string());
                    }
                }
            } else {
                cx.send(Command::SetVmcOutput(None));
            }
            cx.send(UiCommand::SaveSettings);
        }
        if let Some(e) = self
            .vmc_error
            .clone()
            .or_else(|| self.own_input_warning(cx.settings))
        {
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
