//! What every panel gets to draw with: the settings, the newest snapshot, the queue of
//! requests, and the labels the panels share.

use crate::api::ApiServer;
use crate::api::SharedCatalogue;
use crate::runtime::Snapshot;
use crate::settings::Settings;

use crate::gui::command::UiCommand;

/// What a panel may read and where it sends its requests.
pub struct PanelCx<'a> {
    /// The settings (panels edit them; the app saves them).
    pub settings: &'a mut Settings,
    /// The newest snapshot.
    pub snapshot: Option<&'a Snapshot>,
    /// Requests to run at the end of the frame.
    pub out: &'a mut Vec<UiCommand>,
    /// The gift API, if it runs.
    pub api: Option<&'a ApiServer>,
    /// Why the API does not run.
    pub api_error: Option<&'a str>,
    /// The gift catalogue.
    pub catalogue: &'a SharedCatalogue,
    /// The last avatar load error per slot.
    pub load_errors: &'a [Option<String>; 2],
    /// Slots being loaded.
    pub loading: &'a [bool; 2],
}

impl PanelCx<'_> {
    /// Asks for the settings to be saved when this frame sent anything.
    pub(crate) fn send_if_changed(&mut self) {
        if self.out.iter().any(|c| matches!(c, UiCommand::Runtime(_))) {
            self.out.push(UiCommand::SaveSettings);
        }
    }

    /// Queues a request.
    pub fn send(&mut self, command: impl Into<UiCommand>) {
        self.out.push(command.into());
    }

    /// The main (non-twin) avatar view of a slot.
    pub fn avatar_view(&self, slot: usize) -> Option<&crate::runtime::AvatarView> {
        self.snapshot?
            .avatars
            .iter()
            .find(|a| a.slot == slot && !a.twin)
    }

    /// How many performer slots are in use.
    pub fn slots(&self) -> usize {
        if self.settings.second_avatar.is_some() {
            2
        } else {
            1
        }
    }
}

/// "First performer" / "Second performer".
pub fn slot_title(slot: usize) -> &'static str {
    if slot == 0 {
        "First performer"
    } else {
        "Second performer"
    }
}

/// The balance layer's live state in a few words: `balance: idle, 2 steps taken`,
/// `balance: holding, left foot stepping, 3 steps taken`, `balance: off`.
pub fn balance_label(status: Option<&pliant_sim::BalanceStatus>) -> String {
    let Some(status) = status else {
        return "balance: off".to_owned();
    };
    let steps = match status.steps {
        1 => "1 step taken".to_owned(),
        n => format!("{n} steps taken"),
    };
    if !status.active {
        return format!("balance: idle, {steps}");
    }
    let stepping = status
        .feet
        .iter()
        .zip(["left", "right"])
        .find(|(foot, _)| !foot.planted)
        .map_or(String::new(), |(_, side)| format!(", {side} foot stepping"));
    format!("balance: holding{stepping}, {steps}")
}

/// The controller's name as the paper writes it.
pub fn method_label(controller: pliant_sim::Controller) -> &'static str {
    match controller {
        pliant_sim::Controller::Oneway => "ONEWAY",
        pliant_sim::Controller::PdWeak => "PD-WEAK",
        pliant_sim::Controller::PdStrong => "PD-STRONG",
        pliant_sim::Controller::Pliant => "PLIANT",
    }
}

#[cfg(test)]
mod tests {
    use glam::Vec3;
    use pliant_avatar::HumanoidBone;
    use pliant_sim::{BalanceStatus, FootStatus};

    use super::balance_label;

    #[test]
    fn the_balance_label_says_idle_holding_and_which_foot_steps() {
        let foot = |bone, planted| FootStatus {
            bone,
            planted,
            goal: Vec3::ZERO,
        };
        let mut status = BalanceStatus {
            active: false,
            steps: 1,
            feet: [
                foot(HumanoidBone::LeftFoot, false),
                foot(HumanoidBone::RightFoot, false),
            ],
        };
        assert_eq!(balance_label(None), "balance: off");
        assert_eq!(balance_label(Some(&status)), "balance: idle, 1 step taken");
        status.active = true;
        status.steps = 3;
        status.feet[0].planted = true;
        assert_eq!(
            balance_label(Some(&status)),
            "balance: holding, right foot stepping, 3 steps taken"
        );
        status.feet[1].planted = true;
        assert_eq!(
            balance_label(Some(&status)),
            "balance: holding, 3 steps taken"
        );
    }
}
