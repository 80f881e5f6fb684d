//! The analog trigger → contact stiffness mapping of the PLIANT paper: `k_stiff = 1 + 8·trigger`,
//! with a configurable hand and response curve.

use crate::frame::{Hand, TrackingFrame};

/// Which trigger drives the stiffness.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StiffnessHand {
    /// Only this hand's trigger.
    Hand(Hand),
    /// Whichever trigger is pulled further.
    Either,
}

/// How the trigger value (0..1) is shaped before the linear map.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum StiffnessCurve {
    /// `t` (the paper's mapping).
    Linear,
    /// `t^gamma`: gamma > 1 gives finer control near release.
    Gamma(f32),
    /// `3t² − 2t³`: soft at both ends.
    Smoothstep,
}

impl StiffnessCurve {
    /// Applies the curve to a trigger value, clamped to 0..1 first (NaN counts as 0).
    pub fn shape(self, trigger: f32) -> f32 {
        let t = if trigger.is_nan() {
            0.0
        } else {
            trigger.clamp(0.0, 1.0)
        };
        match self {
            StiffnessCurve::Linear => t,
            StiffnessCurve::Gamma(gamma) if gamma.is_finite() && gamma > 0.0 => t.powf(gamma),
            StiffnessCurve::Gamma(_) => t,
            StiffnessCurve::Smoothstep => t * t * (3.0 - 2.0 * t),
        }
    }
}

/// Trigger → k_stiff: `k_min + (k_max − k_min)·curve(trigger)`; the paper's values are
/// `k_min = 1`, `k_max = 9` (so `1 + 8·trigger`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StiffnessMapping {
    /// Which trigger is read.
    pub hand: StiffnessHand,
    /// The response curve.
    pub curve: StiffnessCurve,
    /// Stiffness with the trigger released.
    pub k_min: f32,
    /// Stiffness with the trigger fully pulled.
    pub k_max: f32,
}

impl Default for StiffnessMapping {
    /// The paper's mapping on the right trigger.
    fn default() -> Self {
        Self {
            hand: StiffnessHand::Hand(Hand::Right),
            curve: StiffnessCurve::Linear,
            k_min: 1.0,
            k_max: 9.0,
        }
    }
}

impl StiffnessMapping {
    /// k_stiff for a trigger value.
    pub fn k_stiff_for_trigger(&self, trigger: f32) -> f32 {
        self.k_min + (self.k_max - self.k_min) * self.curve.shape(trigger)
    }

    /// k_stiff for a frame; a missing trigger counts as released.
    pub fn k_stiff(&self, frame: &TrackingFrame) -> f32 {
        let trigger_of = |hand: Hand| frame.analog(hand).trigger.unwrap_or(0.0);
        let trigger = match self.hand {
            StiffnessHand::Hand(hand) => trigger_of(hand),
            StiffnessHand::Either => trigger_of(Hand::Left).max(trigger_of(Hand::Right)),
        };
        self.k_stiff_for_trigger(trigger)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_the_papers_linear_map() {
        let m = StiffnessMapping::default();
        assert_eq!(m.k_stiff_for_trigger(0.0), 1.0);
        assert_eq!(m.k_stiff_for_trigger(1.0), 9.0);
        assert!((m.k_stiff_for_trigger(0.25) - 3.0).abs() < 1e-6);
        assert_eq!(m.k_stiff_for_trigger(7.0), 9.0, "clamped");
        assert_eq!(m.k_stiff_for_trigger(f32::NAN), 1.0);
    }

    #[test]
    fn hand_and_curve_are_honoured() {
        let mut frame = TrackingFrame::default();
        frame.left.trigger = Some(0.5);
        frame.right.trigger = Some(0.25);
        let right = StiffnessMapping::default();
        assert!((right.k_stiff(&frame) - 3.0).abs() < 1e-6);
        let left = StiffnessMapping {
            hand: StiffnessHand::Hand(Hand::Left),
            ..right
        };
        assert!((left.k_stiff(&frame) - 5.0).abs() < 1e-6);
        let either_gamma = StiffnessMapping {
            hand: StiffnessHand::Either,
            curve: StiffnessCurve::Gamma(2.0),
            ..right
        };
        assert!(
            (either_gamma.k_stiff(&frame) - 3.0).abs() < 1e-6,
            "1 + 8·0.5²"
        );
        let smooth = StiffnessMapping {
            curve: StiffnessCurve::Smoothstep,
            ..left
        };
        assert!(
            (smooth.k_stiff(&frame) - 5.0).abs() < 1e-6,
            "smoothstep(0.5) = 0.5"
        );
        assert_eq!(
            StiffnessMapping::default().k_stiff(&TrackingFrame::default()),
            1.0
        );
    }
}
