//! The control window's top bar: method, ONEWAY comparison, k_stiff, the performers'
//! contact indicators, gifts and the stream window button.

use super::command::UiCommand;
use super::panels::{contact_indicator_ui, controller_selector};
use crate::feedback::Contact;
use crate::runtime::{Command, Snapshot};
use crate::settings::Settings;

/// Draws the bar; what it asks for goes to `out`.
pub(crate) fn top_bar_ui(
    ui: &mut egui::Ui,
    settings: &mut Settings,
    snapshot: Option<&Snapshot>,
    stream_open: bool,
    contacts: [Contact; 2],
    out: &mut Vec<UiCommand>,
) {
    ui.horizontal_wrapped(|ui| {
        ui.strong("pliant");
        ui.separator();
        let current = settings.avatar.controller;
        if let Some(controller) = controller_selector(ui, current) {
            settings.avatar.controller = controller;
            out.push(Command::SetController(0, controller).into());
            out.push(UiCommand::SaveSettings);
        }
        let mut compare = settings.compare;
        if ui
            .checkbox(&mut compare, "Side by side with ONEWAY")
            .changed()
        {
            settings.compare = compare;
            out.push(Command::SetCompare(compare).into());
            out.push(UiCommand::SaveSettings);
        }
        ui.separator();
        let k = snapshot
            .and_then(|s| s.avatars.iter().find(|a| a.slot == 0 && !a.twin))
            .map_or(settings.avatar.sim.k_stiff, |a| a.k_stiff);
        if ui.button("Softer").clicked() {
            out.push(Command::NudgeKStiff(0, -1.0).into());
        }
        ui.label(format!("k_stiff {k:.1}"));
        if ui.button("Stiffer").clicked() {
            out.push(Command::NudgeKStiff(0, 1.0).into());
        }
        ui.separator();
        let slots = if settings.second_avatar.is_some() {
            2
        } else {
            1
        };
        for (slot, contact) in contacts.iter().enumerate().take(slots) {
            contact_indicator_ui(ui, slot, *contact);
        }
        ui.separator();
        if ui.button("Drop gift").clicked() {
            out.push(UiCommand::DropGift);
        }
        if ui.button("Clear gifts").clicked() {
            out.push(Command::ClearGifts.into());
        }
        ui.separator();
        let label = if stream_open {
            "Close stream window"
        } else {
            "Open stream window"
        };
        if ui.button(label).clicked() {
            out.push(UiCommand::ShowStreamWindow(!stream_open));
        }
    });
}
