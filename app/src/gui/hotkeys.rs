//! Keyboard shortcuts of the control window (ignored while a text field has focus).

use super::command::UiCommand;
use crate::runtime::Command;

/// Expressions on the number keys 1–5.
pub const EXPRESSION_KEYS: [(egui::Key, &str); 5] = [
    (egui::Key::Num1, "happy"),
    (egui::Key::Num2, "angry"),
    (egui::Key::Num3, "sad"),
    (egui::Key::Num4, "relaxed"),
    (egui::Key::Num5, "surprised"),
];

/// The shortcuts, for the help text.
pub const HELP: &str = "Space drop gift · C clear · M toggle ONEWAY/PLIANT · Up/Down k_stiff · \
                        1–5 expressions · B blink on/off · Ctrl+1–4 camera slot \
                        (Ctrl+Shift saves)";

/// The commands the keys pressed this frame ask for; `auto_blink` is the current setting.
pub fn commands(ctx: &egui::Context, auto_blink: bool) -> Vec<UiCommand> {
    if ctx.egui_wants_keyboard_input() {
        return Vec::new();
    }
    ctx.input(|input| {
        let mut out = Vec::new();
        let pressed = |key| input.key_pressed(key);
        if pressed(egui::Key::Space) {
            out.push(UiCommand::DropGift);
        }
        if pressed(egui::Key::C) {
            out.push(Command::ClearGifts.into());
        }
        if pressed(egui::Key::M) {
            out.push(Command::ToggleMethod.into());
        }
        if pressed(egui::Key::ArrowUp) {
            out.push(Command::NudgeKStiff(0, 1.0).into());
        }
        if pressed(egui::Key::ArrowDown) {
            out.push(Command::NudgeKStiff(0, -1.0).into());
        }
        if pressed(egui::Key::B) {
            out.push(Command::SetAutoBlink(!auto_blink).into());
        }
        // Ctrl+digit belongs to the camera slots.
        for (key, name) in EXPRESSION_KEYS {
            if pressed(key) && !input.modifiers.command {
                out.push(Command::ToggleExpression(0, name.to_owned()).into());
            }
        }
        out
    })
}
