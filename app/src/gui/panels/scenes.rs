//! Scenes panel: the paper's §4.2 scenes as presets, played live with the scripted partner
//! in slot 1 and, in slot 0, either the scene's own script or the performer's motion; and
//! the shove, a heavy push into the subject's chest that the balance takes by stepping.

use pliant_scenes::SceneId;

use super::context::{PanelCx, balance_label};
use crate::runtime::{Command, ScenePreset, SubjectMotion};

/// The Scenes panel.
#[derive(Debug)]
pub struct ScenesPanel {
    /// Who moves slot 0.
    subject: SubjectMotion,
    /// Start over at the end.
    looping: bool,
    /// The preset last started here (`None` = none playing).
    playing: Option<ScenePreset>,
}

impl Default for ScenesPanel {
    fn default() -> Self {
        Self {
            subject: SubjectMotion::Scripted,
            looping: true,
            playing: None,
        }
    }
}

/// The button label of a preset (`Weak slap (k_stiff 9)`).
pub fn preset_label(scene: SceneId, k_stiff: f32) -> String {
    if scene.subject_k_stiffs().len() > 1 {
        format!("{} (k_stiff {k_stiff})", scene.title())
    } else {
        scene.title().to_string()
    }
}

impl ScenesPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelCx<'_>) {
        ui.heading("Scenes from the paper (§4.2)");
        ui.label(
            "A scripted partner faces the first performer; contact, springs and objects \
             are simulated. Changing the stage (avatar, physics, compare) ends the scene.",
        );
        ui.horizontal(|ui| {
            ui.label("First performer:");
            ui.selectable_value(&mut self.subject, SubjectMotion::Scripted, "scripted");
            ui.selectable_value(&mut self.subject, SubjectMotion::Performer, "my motion");
        });
        ui.checkbox(&mut self.looping, "loop");
        ui.separator();
        for scene in SceneId::ALL {
            for &k in scene.subject_k_stiffs() {
                let label = preset_label(scene, k);
                let active = self
                    .playing
                    .is_some_and(|p| p.scene == scene && p.subject_k_stiff == k);
                if ui.selectable_label(active, label).clicked() {
                    let preset = ScenePreset {
                        scene,
                        subject_k_stiff: k,
                        subject: self.subject,
                        looping: self.looping,
                    };
                    self.playing = Some(preset);
                    cx.send(Command::PlayScene(preset));
                }
            }
        }
        ui.separator();
        let partner = cx
            .snapshot
            .and_then(|s| s.avatars.iter().find(|a| a.slot == 1 && !a.twin));
        match (self.playing, partner) {
            (Some(_), Some(view)) => {
                ui.label(format!(
                    "playing: {} — k_stiff {:.1}",
                    view.name, view.k_stiff
                ));
            }
            (Some(_), None) => {
                ui.label("starting…");
            }
            (None, _) => {
                ui.label("no scene playing");
            }
        }
        if ui
            .add_enabled(self.playing.is_some(), egui::Button::new("Stop scene"))
            .clicked()
        {
            self.playing = None;
            cx.send(Command::StopScene);
        }
        ui.separator();
        ui.heading("Push");
        ui.horizontal_wrapped(|ui| {
            if ui
                .button("Shove")
                .on_hover_text(
                    "A 20 kg soft cube thrown at 4 m/s into the first performer's chest \
                     from the front",
                )
                .clicked()
            {
                cx.send(Command::Shove);
            }
            if let Some(view) = cx.avatar_view(0) {
                ui.label(balance_label(view.balance.as_ref()));
            }
        });
    }
}
