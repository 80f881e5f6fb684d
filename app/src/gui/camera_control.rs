//! Directing the stream camera from the control window: drag on the preview to orbit
//! (left button) or pan (right or middle button), scroll to zoom, double-click to undo
//! both; Ctrl+1..4 recall a saved camera slot, Ctrl+Shift+1..4 store the current camera
//! there; the preset buttons and slots in the Output panel ([`camera_ui`]).

use super::command::UiCommand;
use crate::settings::{CAMERA_SLOTS, CameraShot, FramingSetting, Settings};

/// Degrees of orbit per point dragged.
const ORBIT_DEG_PER_POINT: f32 = 0.35;
/// Zoom factor per point scrolled (e^(0.0025 · points)).
const ZOOM_PER_POINT: f32 = 0.0025;

const SLOT_KEYS: [egui::Key; CAMERA_SLOTS] = [
    egui::Key::Num1,
    egui::Key::Num2,
    egui::Key::Num3,
    egui::Key::Num4,
];

/// The camera after this frame's mouse input on the preview at `rect`, if it changed.
pub(crate) fn preview_input(
    ui: &mut egui::Ui,
    rect: egui::Rect,
    shot: &CameraShot,
) -> Option<CameraShot> {
    let response = ui.interact(
        rect,
        ui.scope_id().with("camera-preview"),
        egui::Sense::click_and_drag(),
    );
    let mut next = *shot;
    if response.double_clicked() {
        next = CameraShot {
            framing: shot.framing,
            ..CameraShot::default()
        };
    }
    let delta = response.drag_delta();
    if response.dragged_by(egui::PointerButton::Primary) {
        next.yaw_deg -= delta.x * ORBIT_DEG_PER_POINT;
        next.pitch_deg += delta.y * ORBIT_DEG_PER_POINT;
    } else if response.dragged_by(egui::PointerButton::Secondary)
        || response.dragged_by(egui::PointerButton::Middle)
    {
        let height = rect.height().max(1.0);
        next.pan[0] += delta.x / height;
        next.pan[1] -= delta.y / height;
    }
    if response.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            next.zoom *= (scroll * ZOOM_PER_POINT).exp();
        }
    }
    let next = tidy(next);
    (next != *shot).then_some(next)
}

/// Keeps a shot in range (the render crate clamps too; this keeps the saved file tidy).
fn tidy(mut shot: CameraShot) -> CameraShot {
    shot.yaw_deg = shot.yaw_deg.rem_euclid(360.0);
    if shot.yaw_deg > 180.0 {
        shot.yaw_deg -= 360.0;
    }
    shot.pitch_deg = shot.pitch_deg.clamp(-80.0, 80.0);
    shot.zoom = shot.zoom.clamp(0.2, 8.0);
    shot.pan = shot.pan.map(|p| p.clamp(-2.0, 2.0));
    shot
}

/// Ctrl+1..4 and Ctrl+Shift+1..4 pressed this frame.
pub(crate) fn slot_hotkeys(ctx: &egui::Context) -> Vec<UiCommand> {
    if ctx.egui_wants_keyboard_input() {
        return Vec::new();
    }
    ctx.input(|input| {
        if !input.modifiers.command {
            return Vec::new();
        }
        SLOT_KEYS
            .iter()
            .enumerate()
            .filter(|(_, key)| input.key_pressed(**key))
            .map(|(slot, _)| {
                if input.modifiers.shift {
                    UiCommand::StoreCameraSlot(slot)
                } else {
                    UiCommand::RecallCameraSlot(slot)
                }
            })
            .collect()
    })
}

/// The camera section of the Output panel: presets, reset, slots.
pub(crate) fn camera_ui(ui: &mut egui::Ui, settings: &Settings, out: &mut Vec<UiCommand>) {
    ui.heading("Camera");
    let shot = settings.stream.camera;
    ui.horizontal_wrapped(|ui| {
        for (framing, label) in [
            (FramingSetting::Face, "Face"),
            (FramingSetting::Upper, "Bust"),
            (FramingSetting::Full, "Full body"),
        ] {
            if ui
                .selectable_label(shot.framing == framing, label)
                .clicked()
            {
                out.push(UiCommand::SetCamera(CameraShot {
                    framing,
                    ..CameraShot::default()
                }));
            }
        }
        if ui.button("Reset view").clicked() {
            out.push(UiCommand::SetCamera(CameraShot {
                framing: shot.framing,
                ..CameraShot::default()
            }));
        }
    });
    ui.weak(
        "On the preview: drag to orbit, right-drag to pan, scroll to zoom, double-click to reset.",
    );
    ui.horizontal_wrapped(|ui| {
        for slot in 0..CAMERA_SLOTS {
            let saved = settings.stream.camera_slot(slot);
            let label = format!("Slot {}", slot + 1);
            let recall = ui.add_enabled(saved.is_some(), egui::Button::new(label));
            if recall
                .on_hover_text(format!(
                    "Ctrl+{} (the API: POST /api/camera/{})",
                    slot + 1,
                    slot + 1
                ))
                .clicked()
            {
                out.push(UiCommand::RecallCameraSlot(slot));
            }
            if ui
                .small_button("save")
                .on_hover_text(format!("Ctrl+Shift+{}", slot + 1))
                .clicked()
            {
                out.push(UiCommand::StoreCameraSlot(slot));
            }
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tidy_keeps_shots_in_range() {
        let wild = tidy(CameraShot {
            yaw_deg: 540.0,
            pitch_deg: -200.0,
            zoom: 100.0,
            pan: [9.0, -9.0],
            ..CameraShot::default()
        });
        assert_eq!(wild.yaw_deg, 180.0);
        assert_eq!(wild.pitch_deg, -80.0);
        assert_eq!(wild.zoom, 8.0);
        assert_eq!(wild.pan, [2.0, -2.0]);
        assert_eq!(tidy(CameraShot::default()), CameraShot::default());
    }
}
