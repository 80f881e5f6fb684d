//! Physics panel, per performer: controller, k_stiff with the live trigger value, total
//! mass, P_ratio, the balance under heavy pushes with its live state, advanced gains, foot
//! pinning; and the paper's falling-object scene.

use pliant_sim::{Balance, Controller, RootGains};

use super::context::{PanelCx, balance_label, method_label, slot_title};
use crate::api::K_STIFF_RANGE;
use crate::runtime::{Command, FallingObject};

/// The Physics panel.
#[derive(Debug, Default)]
pub struct PhysicsPanel;

impl PhysicsPanel {
    /// Draws the panel.
    pub fn ui(&mut self, ui: &mut egui::Ui, cx: &mut PanelCx<'_>) {
        for slot in 0..cx.slots() {
            ui.push_id(slot, |ui| slot_ui(ui, cx, slot));
            ui.separator();
        }
        ui.heading("Scene: falling objects (§4.2)");
        ui.horizontal_wrapped(|ui| {
            if ui.button("Drop 10 kg weight").clicked() {
                cx.send(Command::DropObject(FallingObject::Weight10Kg));
            }
            if ui.button("Drop 1 kg ball").clicked() {
                cx.send(Command::DropObject(FallingObject::Ball1Kg));
            }
            if ui.button("Drop 3 kg cube").clicked() {
                cx.send(Command::DropObject(FallingObject::Cube3Kg));
            }
        });
        ui.label("Raise k_stiff while they fall and the avatar endures.");
    }
}

/// A controller selector; returns the choice when it changes.
pub fn controller_selector(ui: &mut egui::Ui, current: Controller) -> Option<Controller> {
    let mut chosen = None;
    ui.horizontal(|ui| {
        for controller in Controller::ALL {
            if ui
                .selectable_label(current == controller, method_label(controller))
                .clicked()
                && current != controller
            {
                chosen = Some(controller);
            }
        }
    });
    chosen
}

fn slot_ui(ui: &mut egui::Ui, cx: &mut PanelCx<'_>, slot: usize) {
    ui.heading(slot_title(slot));
    let (live_k, trigger, mass) = cx.avatar_view(slot).map_or((None, None, None), |v| {
        (Some(v.k_stiff), v.trigger, Some(v.total_mass_kg))
    });
    // `None`: nothing simulated to report on; `Some(None)`: the body has no balance.
    let live_balance = cx.avatar_view(slot).map(|v| v.balance.clone());
    let Some(settings) = (if slot == 0 {
        Some(&mut cx.settings.avatar)
    } else {
        cx.settings.second_avatar.as_mut()
    }) else {
        return;
    };
    let mut commands = Vec::new();
    let mut controller = settings.controller;
    egui::ComboBox::from_label("controller")
        .selected_text(method_label(controller))
        .show_ui(ui, |ui| {
            for c in Controller::ALL {
                ui.selectable_value(&mut controller, c, method_label(c));
            }
        });
    if controller != settings.controller {
        settings.controller = controller;
        commands.push(Command::SetController(slot, controller));
    }
    let mut k = live_k.unwrap_or(settings.sim.k_stiff);
    let response =
        ui.add(egui::Slider::new(&mut k, K_STIFF_RANGE.0..=K_STIFF_RANGE.1).text("k_stiff"));
    if response.changed() {
        settings.sim.k_stiff = k;
        settings.k_from_trigger = false;
        commands.push(Command::SetKStiff(slot, k));
    }
    ui.horizontal(|ui| {
        if ui
            .checkbox(&mut settings.k_from_trigger, "k_stiff from trigger")
            .changed()
        {
            commands.push(Command::SetKFromTrigger(slot, settings.k_from_trigger));
        }
        match trigger {
            Some(t) => ui.label(format!("live trigger {t:.2}")),
            None => ui.label("no trigger in this input"),
        };
    });
    if let Some(mass) = mass {
        ui.label(format!("Simulated mass {mass:.1} kg"));
    }
    let sim = &mut settings.sim;
    let mut changed = false;
    changed |= ui
        .add(egui::Slider::new(&mut sim.body.total_mass_kg, 10.0..=150.0).text("total mass (kg)"))
        .changed();
    changed |= ui
        .add(
            egui::Slider::new(&mut sim.weak.p_ratio, 1.0..=300.0)
                .logarithmic(true)
                .text("P_ratio"),
        )
        .changed();
    ui.horizontal(|ui| {
        let mut balance = sim.balance.is_some();
        if ui
            .checkbox(&mut balance, "Balance (step under heavy pushes)")
            .on_hover_text(
                "A push that would move the hips more than a few centimetres makes the \
                 root compliant, holds the feet and lets the avatar step, then brings it \
                 back (PLIANT only)",
            )
            .changed()
        {
            sim.balance = balance.then(Balance::default);
            changed = true;
        }
        if let Some(live) = &live_balance {
            ui.label(balance_label(live.as_ref()));
        }
    });
    ui.collapsing("Advanced gains", |ui| {
        changed |= ui
            .add(
                egui::Slider::new(&mut sim.strong.p_ratio, 100.0..=10_000.0)
                    .logarithmic(true)
                    .text("PD-STRONG P_ratio"),
            )
            .changed();
        changed |= ui
            .add(
                egui::Slider::new(&mut sim.tracking_gain_factor, 10.0..=5000.0)
                    .logarithmic(true)
                    .text("tracking gain factor"),
            )
            .changed();
        changed |= ui
            .add(
                egui::Slider::new(&mut sim.root.linear_p, 1000.0..=200_000.0)
                    .logarithmic(true)
                    .text("root P (linear)"),
            )
            .changed();
        changed |= ui
            .add(
                egui::Slider::new(&mut sim.root.angular_p, 100.0..=50_000.0)
                    .logarithmic(true)
                    .text("root P (angular)"),
            )
            .changed();
        let mut pinning = sim.foot_pinning.is_some();
        if ui.checkbox(&mut pinning, "Foot pinning").changed() {
            sim.foot_pinning = pinning.then_some(RootGains {
                linear_p: 20_000.0,
                linear_d: 2_000.0,
                angular_p: 2_000.0,
                angular_d: 200.0,
            });
            changed = true;
        }
    });
    ui.horizontal(|ui| {
        if ui.button("Apply physics").clicked() {
            commands.push(Command::SetPhysics(slot, Box::new(sim.clone())));
        }
        if changed {
            ui.label("edited: apply to rebuild the body");
        }
    });
    for command in commands {
        cx.send(command);
    }
    cx.send_if_changed();
}
