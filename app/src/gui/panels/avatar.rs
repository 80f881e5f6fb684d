//! Avatar panel: open a VRM/glTF file (dialog, typed path, drag and drop, recent files), its
//! meta and licence with warnings, load errors as messages, and the second avatar slot.

use std::path::PathBuf;

use super::context::{PanelCx, slot_title};
use crate::gui::command::{FilePurpose, UiCommand};
use crate::runtime::Command;

/// The Avatar panel.
#[derive(Debug, Default)]
pub struct AvatarPanel {
    typed_path: [String; 2],
}

impl AvatarPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelCx<'_>) {
        for slot in 0..cx.slots() {
            ui.push_id(slot, |ui| self.slot_ui(ui, cx, slot));
            ui.separator();
        }
        if cx.settings.second_avatar.is_none() {
            if ui.button("Add second avatar").clicked() {
                cx.send(UiCommand::LoadAvatar(1, None));
            }
        } else if ui.button("Remove second avatar").clicked() {
            cx.settings.second_avatar = None;
            cx.send(Command::RemoveSecondAvatar);
            cx.send(UiCommand::SaveSettings);
        }
        ui.label("Tip: drop a .vrm or .glb file on the window to load it.");
        if !cx.settings.recent_avatars.is_empty() {
            ui.separator();
            ui.label("Recent files");
            let recent = cx.settings.recent_avatars.clone();
            for path in recent {
                if ui
                    .button(crate::runtime::file_label(&path))
                    .on_hover_text(path.display().to_string())
                    .clicked()
                {
                    cx.send(UiCommand::LoadAvatar(0, Some(path)));
                }
            }
        }
    }

    fn slot_ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelCx<'_>, slot: usize) {
        ui.heading(slot_title(slot));
        if cx.loading[slot] {
            ui.horizontal(|ui| {
                ui.spinner();
                ui.label("Loading avatar…");
            });
        }
        if let Some(view) = cx.avatar_view(slot) {
            let model = &view.model;
            let meta = &model.meta;
            egui::Grid::new("meta").num_columns(2).show(ui, |ui| {
                ui.label("Name");
                ui.label(&view.name);
                ui.end_row();
                ui.label("Format");
                ui.label(model.format.as_str());
                ui.end_row();
                ui.label("Authors");
                ui.label(if meta.authors.is_empty() {
                    "—".to_owned()
                } else {
                    meta.authors.join(", ")
                });
                ui.end_row();
                if let Some(version) = &meta.version {
                    ui.label("Version");
                    ui.label(version);
                    ui.end_row();
                }
                if let Some(url) = &meta.license_url {
                    ui.label("Licence");
                    ui.hyperlink(url);
                    ui.end_row();
                }
                if let Some(usage) = &meta.commercial_usage {
                    ui.label("Commercial use");
                    ui.label(usage);
                    ui.end_row();
                }
                ui.label("Bones");
                ui.label(model.skeleton.bones().count().to_string());
                ui.end_row();
            });
            for warning in meta.license_warnings() {
                ui.colored_label(
                    egui::Color32::from_rgb(230, 160, 40),
                    format!("Warning: {warning}"),
                );
            }
            if !model.warnings.is_empty() {
                ui.collapsing(format!("{} loading notes", model.warnings.len()), |ui| {
                    for w in &model.warnings {
                        ui.label(w.to_string());
                    }
                });
            }
        }
        if let Some(error) = &cx.load_errors[slot] {
            ui.colored_label(
                egui::Color32::from_rgb(230, 80, 80),
                format!("Could not load: {error}"),
            );
        }
        ui.horizontal(|ui| {
            if ui.button("Open avatar…").clicked() {
                cx.send(UiCommand::PickFile(FilePurpose::Avatar(slot)));
            }
            if ui.button("Built-in avatar").clicked() {
                cx.send(UiCommand::LoadAvatar(slot, None));
            }
        });
        ui.horizontal(|ui| {
            ui.add(
                egui::TextEdit::singleline(&mut self.typed_path[slot])
                    .hint_text("path to .vrm / .glb")
                    .desired_width(180.0),
            );
            if ui.button("Load").clicked() && !self.typed_path[slot].trim().is_empty() {
                let path = PathBuf::from(self.typed_path[slot].trim());
                cx.send(UiCommand::LoadAvatar(slot, Some(path)));
            }
        });
    }
}
