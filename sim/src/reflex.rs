//! The load reflex (beyond the paper; [`crate::LoadReflex`] has the why): one stiffening
//! factor per avatar for its trunk, raised while contact has held the trunk away from the
//! tracking body for longer than a reaction time, relaxed when the load is gone.
//!
//! Only the trunk (spine to head) and the shoulders take part. They carry what lands on the
//! body and set where the head is; a load on a shoulder that only the spine resisted would
//! fold the shoulder under it, and the gap between shoulder and head would close on the
//! gift like a vice. The arms and legs stay as compliant as the paper's weak PD, so an arm
//! caught against a gift yields instead of squeezing it into the chest (stiffening every
//! joint made a 10 kg cube wedged between arm and body jitter under ever larger forces).

use pliant_avatar::HumanoidBone;

use crate::config::LoadReflex;

/// Whether `bone` is part of the trunk (spine to head, and the shoulders) that the reflex
/// watches and stiffens.
pub fn is_trunk(bone: HumanoidBone) -> bool {
    matches!(
        bone,
        HumanoidBone::Spine
            | HumanoidBone::Chest
            | HumanoidBone::UpperChest
            | HumanoidBone::Neck
            | HumanoidBone::Head
            | HumanoidBone::LeftShoulder
            | HumanoidBone::RightShoulder
    )
}

/// One avatar's reflex state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReflexState {
    /// How long the body has been loaded without a break, s.
    loaded_for_s: f32,
    /// Low-passed load, as the un-stiffened deflection it would cause, rad.
    load_rad: f32,
    /// The factor on the joints' P in force.
    stiffening: f32,
}

impl Default for ReflexState {
    fn default() -> Self {
        Self {
            loaded_for_s: 0.0,
            load_rad: 0.0,
            stiffening: 1.0,
        }
    }
}

impl ReflexState {
    /// The factor on the joints' P in force (1 = none).
    pub fn stiffening(&self) -> f32 {
        self.stiffening
    }

    /// Back to relaxed (a reset or a controller switch).
    pub fn relax(&mut self) {
        *self = Self::default();
    }

    /// Advances by `dt` with `deflection_rad`, the largest joint angle between the main
    /// body and the tracking body now, under a PD of `k_stiff` times the weak gains;
    /// returns the stiffening for the coming step.
    pub fn update(
        &mut self,
        params: &LoadReflex,
        deflection_rad: f32,
        k_stiff: f32,
        dt: f32,
    ) -> f32 {
        let k = if k_stiff.is_finite() {
            k_stiff.max(1e-3)
        } else {
            1.0
        };
        let deflection = if deflection_rad.is_finite() {
            deflection_rad.max(0.0)
        } else {
            0.0
        };
        // The load the body carries, as the deflection the paper's weak PD (k_stiff 1, no
        // stiffening) would show: with k_stiff × stiffening in force it deflects that many
        // times less.
        let load = deflection * self.stiffening * k;
        let tau = params.time_constant_s.max(dt).max(1e-3);
        self.load_rad += (load - self.load_rad) * (dt / tau).min(1.0);
        if load > params.onset_rad {
            self.loaded_for_s += dt;
        } else if self.load_rad < params.onset_rad {
            self.loaded_for_s = 0.0;
        }
        let max = params.max_stiffening.max(1.0);
        let wanted = if self.loaded_for_s >= params.reaction_s {
            (self.load_rad / (params.deflection_rad.max(1e-6) * k)).clamp(1.0, max)
        } else {
            1.0
        };
        // Tense up within one time constant, relax over one as well.
        self.stiffening += (wanted - self.stiffening) * (dt / tau).min(1.0);
        if !self.stiffening.is_finite() {
            self.stiffening = 1.0;
        }
        self.stiffening = self.stiffening.clamp(1.0, max);
        self.stiffening
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const DT: f32 = 1.0 / 120.0;

    /// Feeds a deflection that responds to the stiffening like a spring under a constant
    /// load (`load / stiffening`) for `seconds`; returns (time, stiffening) samples.
    fn under_load(load: f32, seconds: f32, state: &mut ReflexState) -> Vec<(f32, f32)> {
        let params = LoadReflex::default();
        let steps = (seconds / DT) as usize;
        (0..steps)
            .map(|i| {
                let deflection = load / state.stiffening();
                (i as f32 * DT, state.update(&params, deflection, 1.0, DT))
            })
            .collect()
    }

    #[test]
    fn a_short_push_does_not_trigger_the_reflex() {
        let mut state = ReflexState::default();
        let params = LoadReflex::default();
        let during = under_load(0.3, params.reaction_s * 0.8, &mut state);
        assert!(during.iter().all(|&(_, s)| s == 1.0), "{during:?}");
        let after = under_load(0.0, 1.0, &mut state);
        assert!(after.iter().all(|&(_, s)| s == 1.0));
    }

    #[test]
    fn a_lasting_load_is_carried_down_to_the_set_deflection_then_released() {
        let params = LoadReflex::default();
        let mut state = ReflexState::default();
        // Needs a stiffening of 0.15 / 0.004 = 37.5, inside the cap.
        let load = 0.15;
        let samples = under_load(load, 2.0, &mut state);
        let last = samples.last().map_or(1.0, |s| s.1);
        let deflection = load / last;
        assert!(
            deflection <= params.deflection_rad * 1.2,
            "deflection {deflection} with stiffening {last}"
        );
        // Before the reaction time nothing happened.
        assert!(
            samples
                .iter()
                .filter(|(t, _)| *t < params.reaction_s - DT)
                .all(|&(_, s)| s == 1.0)
        );
        // It holds (no let-go once the body is straight), then relaxes when the load goes.
        assert!(last > 0.9 * (load / params.deflection_rad).min(params.max_stiffening));
        under_load(0.0, 2.0, &mut state);
        assert!(state.stiffening() < 1.01, "{}", state.stiffening());
    }

    #[test]
    fn a_load_beyond_the_cap_is_carried_at_the_cap_and_nan_is_ignored() {
        let params = LoadReflex::default();
        let mut state = ReflexState::default();
        under_load(5.0, 2.0, &mut state);
        assert!((state.stiffening() - params.max_stiffening).abs() < 0.5);
        let s = state.update(&params, f32::NAN, 1.0, DT);
        assert!(s.is_finite() && s >= 1.0);
    }
}
