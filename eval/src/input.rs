//! How an evaluation hands its input samples to the simulation: the way the live app does
//! (causal), or knowing each sample one step early (the paper's setting, an upper bound).

use pliant_avatar::{Pose, PoseVelocity};
use pliant_sim::{AvatarId, World};
use serde::Serialize;

/// When an input sample reaches the simulation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum InputTiming {
    /// As live: a sample taken at time `s` is handed over before the first step that starts
    /// at or after `s`, through [`World::set_live_target`] — exactly the app's path. The
    /// body can only reach it by the end of that step; the input's own age (up to one input
    /// interval) is latency every method shares, ONEWAY included.
    #[default]
    Causal,
    /// The sample for a step's *end* is handed over before the step (the evaluation knows
    /// the next input). No live source can do this; it is the paper's setting and an upper
    /// bound on what the causal path can reach.
    Lookahead,
}

impl InputTiming {
    /// Both, causal first.
    pub const ALL: [InputTiming; 2] = [InputTiming::Causal, InputTiming::Lookahead];

    /// The command-line name.
    pub const fn name(self) -> &'static str {
        match self {
            InputTiming::Causal => "causal",
            InputTiming::Lookahead => "lookahead",
        }
    }

    /// Parses `causal` or `lookahead` (case-insensitive).
    pub fn parse(name: &str) -> Option<InputTiming> {
        Self::ALL
            .into_iter()
            .find(|t| t.name().eq_ignore_ascii_case(name))
    }

    /// The latest sample time that may be handed over before the step starting at `t`
    /// (step length `dt`).
    pub fn due(self, t: f64, dt: f64) -> f64 {
        match self {
            InputTiming::Causal => t,
            InputTiming::Lookahead => t + dt,
        }
    }

    /// Hands one sample (taken at evaluation time `s`; the world clock reads `origin + s`
    /// then) to avatar `id`.
    pub fn feed(
        self,
        world: &mut World,
        id: AvatarId,
        origin: f64,
        s: f64,
        pose: &Pose,
        velocity: &PoseVelocity,
    ) {
        match self {
            InputTiming::Causal => {
                world.set_live_target(id, pose, velocity);
            }
            InputTiming::Lookahead => {
                world.set_target(id, origin + s, pose, velocity);
            }
        }
    }
}

impl std::fmt::Display for InputTiming {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
