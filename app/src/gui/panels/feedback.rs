//! Hit feedback controls (sound volume, per-item sound files, rumble strength) and the top
//! bar's contact indicator.

use super::context::{PanelCx, slot_title};
use crate::feedback::Contact;
use crate::gui::command::{FilePurpose, UiCommand};

/// One performer's contact light: grey at rest, brighter red the harder their avatar was
/// just hit, with the side and bone hit.
pub fn contact_indicator_ui(ui: &mut egui::Ui, slot: usize, contact: Contact) {
    let level = contact.level();
    let (rect, response) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
    let grey = egui::Color32::from_gray(70);
    let red = egui::Color32::from_rgb(240, 60, 50);
    let color = grey.lerp_to_gamma(red, level.clamp(0.0, 1.0));
    ui.painter().circle_filled(rect.center(), 6.0, color);
    let text = match contact.bone {
        Some(bone) if level > 0.0 => format!(
            "{}: contact {:.0} % on {} (left {:.0} %, right {:.0} %)",
            slot_title(slot),
            100.0 * level,
            bone.vrm1_name(),
            100.0 * contact.motors.left,
            100.0 * contact.motors.right
        ),
        _ => format!("{}: no contact", slot_title(slot)),
    };
    response.on_hover_text(text);
    ui.label(if slot == 0 { "contact" } else { "contact 2" });
}

/// The feedback section of the Output panel.
pub fn feedback_ui(ui: &mut egui::Ui, cx: &mut PanelCx<'_>) {
    ui.heading("Hit feedback");
    let f = &mut cx.settings.feedback;
    let mut changed = false;
    changed |= ui.checkbox(&mut f.sounds, "Hit sounds").changed();
    ui.add_enabled_ui(f.sounds, |ui| {
        changed |= ui
            .add(egui::Slider::new(&mut f.volume, 0.0..=1.0).text("Volume"))
            .changed();
    });
    changed |= ui
        .checkbox(
            &mut f.rumble,
            "Rumble the performer's DualShock 4 / DualSense",
        )
        .changed();
    ui.add_enabled_ui(f.rumble, |ui| {
        changed |= ui
            .add(egui::Slider::new(&mut f.rumble_strength, 0.0..=1.0).text("Strength"))
            .changed();
    });
    let item = cx.settings.gifts.item.clone();
    ui.horizontal_wrapped(|ui| {
        match cx.settings.feedback.item_sounds.get(&item) {
            Some(path) => ui.label(format!("\"{item}\" sound: {}", path.display())),
            None => ui.label(format!("\"{item}\" sound: built in")),
        };
        if ui.button("Sound file…").clicked() {
            cx.out.push(UiCommand::PickFile(FilePurpose::ItemSound));
        }
        if cx.settings.feedback.item_sounds.contains_key(&item) && ui.button("Built in").clicked() {
            cx.settings.feedback.item_sounds.remove(&item);
            changed = true;
        }
    });
    if changed {
        cx.send(UiCommand::SaveSettings);
    }
}
