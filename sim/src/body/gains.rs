//! Joint PD gains from the body (eq. 5–6): heavier subtrees get stiffer joints.

use serde::{Deserialize, Serialize};

use super::BodyModel;
use crate::config::GainRule;

/// Stiffness and damping of one implicit PD.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize, Default)]
pub struct PdGains {
    /// P, N·m/rad (or N/m for linear drives).
    pub stiffness: f32,
    /// D, N·m·s/rad (or N·s/m).
    pub damping: f32,
}

impl PdGains {
    /// Both gains multiplied by `factor`.
    pub fn scaled(self, factor: f32) -> Self {
        Self {
            stiffness: self.stiffness * factor,
            damping: self.damping * factor,
        }
    }
}

/// Eq. 5–6 for one joint with subtree inertia `i`: `P = max(P_ratio·I, P_min)`,
/// `D = 2·sqrt(P·I)`.
pub fn joint_gains(rule: GainRule, subtree_inertia: f32) -> PdGains {
    let stiffness = (rule.p_ratio * subtree_inertia).max(rule.p_min);
    PdGains {
        stiffness,
        damping: 2.0 * (stiffness * subtree_inertia.max(0.0)).sqrt(),
    }
}

/// Gains of every joint of a body model, in part order (the root's entry is unused).
pub fn gains_for(model: &BodyModel, rule: GainRule) -> Vec<PdGains> {
    model
        .parts()
        .iter()
        .map(|p| joint_gains(rule, p.subtree_inertia))
        .collect()
}

/// The tracking sim's joint gains: the weak gains with P ×`factor` and D ×`factor`
/// (paper) or, with `critical`, D from eq. 6 on the multiplied P.
pub fn tracking_gains(
    weak: &[PdGains],
    model: &BodyModel,
    factor: f32,
    critical: bool,
) -> Vec<PdGains> {
    weak.iter()
        .zip(model.parts())
        .map(|(g, p)| {
            let stiffness = g.stiffness * factor;
            let damping = if critical {
                2.0 * (stiffness * p.subtree_inertia.max(0.0)).sqrt()
            } else {
                g.damping * factor
            };
            PdGains { stiffness, damping }
        })
        .collect()
}
