//! Gifts panel: the catalogue (built-in and user PNG items), what "Drop gift" throws (item,
//! spawn point, target, count, interval, cooldown), the global cap, clear-all, the
//! triggers, and the gift API's addresses and token.

use std::path::PathBuf;

use super::context::PanelCx;
use crate::api::{ThrowFrom, UserItemSpec};
use crate::gui::command::{FilePurpose, UiCommand};
use crate::runtime::Command;
use crate::sync::RwLockExt as _;

/// Bones a throw can aim at from the panel.
const TARGETS: [&str; 6] = ["head", "chest", "hips", "leftHand", "rightHand", "leftFoot"];

/// The Gifts panel.
#[derive(Debug)]
pub struct GiftsPanel {
    /// The user item being made.
    pub new_item: UserItemSpec,
    new_item_path: String,
}

impl Default for GiftsPanel {
    fn default() -> Self {
        GiftsPanel {
            new_item: UserItemSpec {
                name: String::new(),
                picture: PathBuf::new(),
                mass_kg: 0.5,
                size_m: 0.3,
                bounciness: 0.3,
            },
            new_item_path: String::new(),
        }
    }
}

impl GiftsPanel {
    /// Sets the picture of the item being made (from a file dialog).
    pub fn set_picture(&mut self, path: PathBuf) {
        self.new_item_path = path.display().to_string();
        self.new_item.picture = path;
    }

    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelCx<'_>) {
        let items: Vec<(String, String, f32, f32)> = cx
            .catalogue
            .read_unpoisoned()
            .items()
            .iter()
            .map(|i| (i.id.clone(), i.name.clone(), i.mass_kg, i.size_m))
            .collect();
        let gifts = &mut cx.settings.gifts;
        let mut changed = false;
        ui.heading("What the gift button throws");
        egui::Grid::new("gift-settings")
            .num_columns(2)
            .show(ui, |ui| {
                ui.label("Item");
                let current = items
                    .iter()
                    .find(|i| i.0 == gifts.item)
                    .map_or(gifts.item.clone(), |i| i.1.clone());
                egui::ComboBox::from_id_salt("gift-item")
                    .selected_text(current)
                    .show_ui(ui, |ui| {
                        for (id, name, mass, size) in &items {
                            changed |= ui
                                .selectable_value(
                                    &mut gifts.item,
                                    id.clone(),
                                    format!("{name} ({mass} kg, {size} m)"),
                                )
                                .changed();
                        }
                    });
                ui.end_row();
                ui.label("From");
                egui::ComboBox::from_id_salt("gift-from")
                    .selected_text(from_label(gifts.from))
                    .show_ui(ui, |ui| {
                        for from in [
                            ThrowFrom::Above,
                            ThrowFrom::Left,
                            ThrowFrom::Right,
                            ThrowFrom::Front,
                            ThrowFrom::Random,
                        ] {
                            changed |= ui
                                .selectable_value(&mut gifts.from, from, from_label(from))
                                .changed();
                        }
                    });
                ui.end_row();
                ui.label("Target");
                egui::ComboBox::from_id_salt("gift-target")
                    .selected_text(gifts.target.clone())
                    .show_ui(ui, |ui| {
                        for bone in TARGETS {
                            changed |= ui
                                .selectable_value(&mut gifts.target, bone.to_owned(), bone)
                                .changed();
                        }
                    });
                ui.end_row();
                ui.label("Count");
                changed |= ui
                    .add(egui::DragValue::new(&mut gifts.count).range(1..=50))
                    .changed();
                ui.end_row();
                ui.label("Interval (s)");
                changed |= ui
                    .add(
                        egui::DragValue::new(&mut gifts.interval_s)
                            .range(0.01..=5.0)
                            .speed(0.01),
                    )
                    .changed();
                ui.end_row();
                ui.label("Cooldown (s)");
                changed |= ui
                    .add(
                        egui::DragValue::new(&mut gifts.cooldown_s)
                            .range(0.0..=600.0)
                            .speed(0.1),
                    )
                    .changed();
                ui.end_row();
                ui.label("Object cap");
                if ui
                    .add(egui::DragValue::new(&mut gifts.object_cap).range(1..=200))
                    .changed()
                {
                    changed = true;
                    cx.out.push(Command::SetObjectCap(gifts.object_cap).into());
                }
                ui.end_row();
            });
        ui.horizontal(|ui| {
            if ui.button("Throw now").clicked() {
                cx.out.push(UiCommand::DropGift);
            }
            if ui.button("Clear all").clicked() {
                cx.out.push(Command::ClearGifts.into());
            }
        });
        if changed {
            cx.send(UiCommand::SaveSettings);
        }

        ui.separator();
        ui.heading("Triggers");
        let triggers: Vec<String> = cx
            .catalogue
            .read_unpoisoned()
            .triggers()
            .iter()
            .map(|t| t.name.clone())
            .collect();
        ui.horizontal_wrapped(|ui| {
            for name in triggers {
                if ui.button(format!("Fire \"{name}\"")).clicked() {
                    cx.send(UiCommand::FireTrigger(name));
                }
            }
        });

        ui.separator();
        ui.heading("Your own item (PNG)");
        egui::Grid::new("user-item").num_columns(2).show(ui, |ui| {
            ui.label("Name");
            ui.text_edit_singleline(&mut self.new_item.name);
            ui.end_row();
            ui.label("Picture");
            ui.horizontal(|ui| {
                if ui.text_edit_singleline(&mut self.new_item_path).changed() {
                    self.new_item.picture = PathBuf::from(self.new_item_path.trim());
                }
                if ui.button("…").clicked() {
                    cx.out.push(UiCommand::PickFile(FilePurpose::ItemPicture));
                }
            });
            ui.end_row();
            ui.label("Mass (kg)");
            ui.add(
                egui::DragValue::new(&mut self.new_item.mass_kg)
                    .range(0.01..=10_000.0)
                    .speed(0.05),
            );
            ui.end_row();
            ui.label("Size (m)");
            ui.add(
                egui::DragValue::new(&mut self.new_item.size_m)
                    .range(0.02..=2.0)
                    .speed(0.01),
            );
            ui.end_row();
            ui.label("Bounciness");
            ui.add(egui::Slider::new(&mut self.new_item.bounciness, 0.0..=1.0));
            ui.end_row();
        });
        if ui.button("Add item").clicked() {
            cx.send(UiCommand::AddUserItem(self.new_item.clone()));
        }

        ui.separator();
        ui.heading("Gift API");
        match (cx.api, cx.api_error) {
            (Some(api), _) => {
                ui.label(format!("HTTP http://{}", api.http_addr()));
                if let Some(tits) = api.tits_addr() {
                    ui.label(format!("T.I.T.S. ws://{tits}/websocket"));
                }
                if api.tits_lan() {
                    ui.colored_label(
                        egui::Color32::from_rgb(230, 160, 40),
                        "Warning: the T.I.T.S. socket is open to the LAN without a token: anyone on \
                         this network can throw (rate limits still apply).",
                    );
                }
                ui.hyperlink_to("Viewer page", api.viewer_url());
                if let Some(token) = api.token() {
                    ui.label(format!("Token: {token}"));
                }
            }
            (None, Some(e)) => {
                ui.colored_label(egui::Color32::from_rgb(230, 80, 80), e);
            }
            (None, None) => {
                ui.label("The gift API is off.");
            }
        }
        let running_lan = cx.api.is_some_and(|api| api.tits_lan());
        let api = &mut cx.settings.api;
        let mut api_changed = false;
        ui.horizontal(|ui| {
            ui.label("HTTP port");
            api_changed |= ui.add(egui::DragValue::new(&mut api.http_port)).changed();
            ui.label("T.I.T.S. port");
            api_changed |= ui.add(egui::DragValue::new(&mut api.tits_port)).changed();
        });
        api_changed |= ui
            .checkbox(&mut api.tits_lan, "T.I.T.S. from LAN (no token)")
            .on_hover_text(
                "Lets T.I.T.S. clients on other machines connect; they cannot send a token, \
                 so anyone on the network can throw. Rate limits stay on.",
            )
            .changed();
        if api.tits_lan != running_lan {
            ui.label("The LAN setting applies after \"Restart gift API\".");
        }
        ui.horizontal(|ui| {
            ui.label("Item cooldown (s)");
            api_changed |= ui
                .add(egui::DragValue::new(&mut api.item_cooldown_s).range(0.0..=600.0))
                .changed();
            ui.label("Trigger cooldown (s)");
            api_changed |= ui
                .add(egui::DragValue::new(&mut api.trigger_cooldown_s).range(0.0..=600.0))
                .changed();
        });
        if ui.button("Restart gift API").clicked() || api_changed {
            if api_changed {
                cx.send(UiCommand::SaveSettings);
            } else {
                cx.send(UiCommand::RestartApi);
            }
        }
    }
}

fn from_label(from: ThrowFrom) -> &'static str {
    match from {
        ThrowFrom::Above => "above the head",
        ThrowFrom::Left => "from the left",
        ThrowFrom::Right => "from the right",
        ThrowFrom::Front => "from the front",
        ThrowFrom::Random => "random",
    }
}
