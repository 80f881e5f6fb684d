//! Input panel, per performer: the source (scripted motion, VMC port with status and
//! packets/s, BVH or recording with play/pause/scrub/loop), calibration, recording; and the
//! HID devices the machine has: each decodable one can drive a performer (the runtime opens
//! it) or be previewed here with a live trigger bar.

use pliant_ik::motions::Motion;
use pliant_input::hid::{HidDeviceInfo, HidError, HidSource, HidStatus, list_devices};
use pliant_input::{Liveness, SourceClock};

use super::context::{PanelCx, slot_title};
use crate::gui::command::{FilePurpose, UiCommand};
use crate::runtime::{Command, Playback};
use crate::settings::SourceSetting;

/// The Input panel.
#[derive(Default)]
pub struct InputPanel {
    vmc_port: [u16; 2],
    /// Whether "Listen" opens the VMC port to the network.
    vmc_lan: [bool; 2],
    hid_devices: Option<Result<Vec<HidDeviceInfo>, HidError>>,
    hid_open: Option<HidSource>,
    hid_error: Option<String>,
}

impl std::fmt::Debug for InputPanel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("InputPanel").finish_non_exhaustive()
    }
}

impl InputPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelCx<'_>) {
        for slot in 0..cx.slots() {
            ui.push_id(slot, |ui| self.slot_ui(ui, cx, slot));
            ui.separator();
        }
        self.hid_ui(ui, cx);
    }

    /// The source setting a slot was last given.
    fn source_of<'s>(&self, cx: &'s PanelCx<'_>, slot: usize) -> Option<&'s SourceSetting> {
        if slot == 0 {
            Some(&cx.settings.avatar.source)
        } else {
            cx.settings.second_avatar.as_ref().map(|s| &s.source)
        }
    }

    fn slot_ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelCx<'_>, slot: usize) {
        ui.heading(slot_title(slot));
        if self.vmc_port[slot] == 0 {
            self.vmc_port[slot] = if slot == 0 { 39539 } else { 39540 };
        }
        if let Some(view) = cx.avatar_view(slot).cloned() {
            let status = match view.source.liveness {
                Liveness::Live => "receiving".to_owned(),
                Liveness::NeverSeen => "waiting for data".to_owned(),
                Liveness::Lost { silent_for } => format!("lost ({silent_for:.1} s silent)"),
            };
            ui.label(format!("Source: {} — {status}", view.source.description));
            if view.source.packets_per_s > 0.0 {
                let unit = if matches!(self.source_of(cx, slot), Some(SourceSetting::Hid { .. })) {
                    "reports/s"
                } else {
                    "packets/s"
                };
                ui.label(format!("{:.0} {unit}", view.source.packets_per_s));
            }
            if let Some(trigger) = view.trigger {
                ui.add(egui::ProgressBar::new(trigger).text(format!("trigger {trigger:.2}")));
            }
            if let Some(playback) = view.source.playback {
                ui.horizontal(|ui| {
                    let label = if playback.playing { "Pause" } else { "Play" };
                    if ui.button(label).clicked() {
                        let action = if playback.playing {
                            Playback::Pause
                        } else {
                            Playback::Play
                        };
                        cx.send(Command::Playback(slot, action));
                    }
                    let mut looping = playback.looping;
                    if ui.checkbox(&mut looping, "Loop").changed() {
                        cx.send(Command::Playback(slot, Playback::Loop(looping)));
                    }
                });
                let mut position = playback.position_s;
                let slider = egui::Slider::new(&mut position, 0.0..=playback.duration_s.max(0.01))
                    .suffix(" s")
                    .text("position");
                if ui.add(slider).changed() {
                    cx.send(Command::Playback(slot, Playback::Seek(position)));
                }
            }
            ui.horizontal(|ui| {
                if ui
                    .button("Calibrate (T-pose)")
                    .on_hover_text("Stand in a T-pose: scales the input to the avatar")
                    .clicked()
                {
                    cx.send(Command::Calibrate(slot));
                }
                if view.source.recording {
                    if ui.button("Stop recording").clicked() {
                        cx.send(Command::StopRecording(slot));
                    }
                } else if ui.button("Record input…").clicked() {
                    cx.send(UiCommand::PickFile(FilePurpose::RecordTo(slot)));
                }
            });
            if (view.source.scale - 1.0).abs() > 1e-3 {
                ui.label(format!("Calibration scale {:.3}", view.source.scale));
            }
        }
        ui.label("Scripted demo motions");
        ui.horizontal_wrapped(|ui| {
            for motion in Motion::ALL {
                if ui.button(motion.name()).clicked() {
                    self.set_source(cx, slot, SourceSetting::Scripted { motion });
                }
            }
        });
        ui.horizontal(|ui| {
            ui.label("VMC port");
            ui.add(egui::DragValue::new(&mut self.vmc_port[slot]).range(1..=65535));
            ui.checkbox(&mut self.vmc_lan[slot], "from LAN")
                .on_hover_text(
                    "Listen on every network interface, not only 127.0.0.1 (VMC has no password)",
                );
            if ui.button("Listen").clicked() {
                let port = self.vmc_port[slot];
                let lan = self.vmc_lan[slot];
                self.set_source(cx, slot, SourceSetting::Vmc { port, lan });
            }
        });
        ui.horizontal(|ui| {
            if ui.button("Play BVH…").clicked() {
                cx.send(UiCommand::PickFile(FilePurpose::Bvh(slot)));
            }
            if ui.button("Play recording…").clicked() {
                cx.send(UiCommand::PickFile(FilePurpose::Recording(slot)));
            }
            if ui.button("Stand still").clicked() {
                self.set_source(cx, slot, SourceSetting::Idle);
            }
        });
    }

    fn set_source(&mut self, cx: &mut PanelCx<'_>, slot: usize, setting: SourceSetting) {
        if slot == 0 {
            cx.settings.avatar.source = setting.clone();
        } else if let Some(second) = &mut cx.settings.second_avatar {
            second.source = setting.clone();
        }
        cx.send(Command::SetSource(slot, setting));
        cx.send(UiCommand::SaveSettings);
    }

    fn hid_ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelCx<'_>) {
        ui.heading("HID devices");
        if ui.button("Scan HID devices").clicked() {
            self.hid_devices = Some(list_devices());
        }
        let mut preview = None;
        let mut drive = None;
        match &self.hid_devices {
            None => {}
            Some(Err(e)) => {
                ui.colored_label(egui::Color32::from_rgb(230, 80, 80), e.to_string());
            }
            Some(Ok(devices)) if devices.is_empty() => {
                ui.label("No HID devices visible (check udev permissions).");
            }
            Some(Ok(devices)) => {
                for device in devices {
                    ui.horizontal(|ui| {
                        let name = device.display_name();
                        let Some(model) = device.model else {
                            ui.label(format!("{name} (no decoder)"));
                            return;
                        };
                        let role = if model.is_headset() {
                            "turns the head"
                        } else {
                            "turns the hands, triggers set k_stiff"
                        };
                        ui.label(format!("{name} ({model:?})"))
                            .on_hover_text(format!("Orientation only: {role}"));
                        for slot in 0..cx.slots() {
                            let label = format!("Drive {}", slot_title(slot).to_lowercase());
                            if ui.button(label).clicked() {
                                drive = Some((slot, device.clone()));
                            }
                        }
                        if ui.button("Preview").clicked() {
                            preview = Some(device.clone());
                        }
                    });
                }
            }
        }
        if let Some((slot, device)) = drive {
            // The runtime opens its own reader; a preview of the same device is not needed.
            self.hid_open = None;
            let setting = SourceSetting::Hid {
                path: device.path,
                vendor_id: device.vendor_id,
                product_id: device.product_id,
            };
            self.set_source(cx, slot, setting);
        }
        if let Some(device) = preview {
            self.hid_open = None;
            match HidSource::open(&device, SourceClock::start()) {
                Ok(source) => {
                    self.hid_open = Some(source);
                    self.hid_error = None;
                }
                Err(e) => self.hid_error = Some(e.to_string()),
            }
        }
        if let Some(e) = &self.hid_error {
            ui.colored_label(egui::Color32::from_rgb(230, 80, 80), e.to_string());
        }
        if let Some(source) = &self.hid_open {
            if let HidStatus::Disconnected { reason } = source.status() {
                ui.colored_label(
                    egui::Color32::from_rgb(230, 80, 80),
                    format!("{}: lost ({reason})", source.name()),
                );
            }
            let frame = source.frame().unwrap_or_default();
            for (hand, analog) in [("left", frame.left), ("right", frame.right)] {
                let value = analog.trigger.unwrap_or(0.0);
                ui.add(egui::ProgressBar::new(value).text(format!("{hand} trigger {value:.2}")));
            }
            ui.ctx().request_repaint();
        }
    }
}
