//! The cases of one avatar and their pass rules.

use pliant_sim::Controller;
use serde_json::json;

use super::verdict::{Verdict, fields};
use super::{MatrixAvatar, MatrixCase, MatrixOptions, barrage};
use crate::avatar_ref::EvalAvatar;
use crate::error::EvalError;
use crate::hit::{self, HitTarget};
use crate::input::InputTiming;
use crate::method::Methods;
use crate::tracking;

/// The tracking targets on the causal path, relative to ONEWAY (the input's own latency,
/// which every method shares, is not PLIANT's to remove).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingLimits {
    /// PLIANT's peak error may exceed ONEWAY's by this much, m.
    pub peak_over_oneway_m: f64,
    /// PLIANT's mean error while moving may exceed ONEWAY's by this much, m.
    pub moving_over_oneway_m: f64,
    /// Largest overshoot past the stop, m.
    pub overshoot_m: f64,
    /// Longest settling time after the stop, s.
    pub settle_s: f64,
    /// PD-WEAK's peak must be at least this many times PLIANT's (the paper's ranking).
    pub pd_weak_over_pliant: f64,
}

/// The project's tracking targets.
pub const TRACKING_LIMITS: TrackingLimits = TrackingLimits {
    peak_over_oneway_m: 0.010,
    moving_over_oneway_m: 0.005,
    overshoot_m: 0.010,
    settle_s: 0.15,
    pd_weak_over_pliant: 3.0,
};

/// The head must be back within this distance of the pose 1.5 s after a hit, m.
pub const HIT_RESIDUAL_M: f64 = 0.02;

/// Every case of one avatar.
pub fn avatar_cases(
    options: &MatrixOptions,
    entry: &MatrixAvatar,
) -> Result<Vec<MatrixCase>, EvalError> {
    let vertices = entry.avatar.rest_vertices_by_bone();
    let vertices = (!vertices.iter().all(Vec::is_empty)).then_some(vertices);
    let avatar = EvalAvatar::new(&entry.avatar.skeleton, vertices.as_deref());
    let mut out = Vec::new();
    for &rate in &options.input_rates_hz {
        out.push(tracking_case(options, &entry.name, avatar, rate)?);
    }
    for target in HitTarget::ALL {
        out.extend(hit_cases(options, &entry.name, avatar, target)?);
    }
    if options.barrage_gifts > 0 {
        out.push(barrage::case(options, &entry.name, avatar)?);
    }
    Ok(out)
}

fn tracking_case(
    options: &MatrixOptions,
    name: &str,
    avatar: EvalAvatar<'_>,
    rate_hz: f64,
) -> Result<MatrixCase, EvalError> {
    let mut t = tracking::TrackingOptions::new(avatar);
    t.methods = Methods::All;
    t.world = options.world.clone();
    t.sim = options.sim.clone();
    t.input = InputTiming::Causal;
    t.input_rate_hz = Some(rate_hz);
    let report = tracking::run(&t)?;
    let get = |c: Controller| {
        report
            .method(c)
            .ok_or_else(|| EvalError::InvalidOption(format!("{} did not run", c.name())))
    };
    let (oneway, pliant, weak) = (
        get(Controller::Oneway)?,
        get(Controller::Pliant)?,
        get(Controller::PdWeak)?,
    );
    let limits = TRACKING_LIMITS;
    let mut v = Verdict::default();
    v.at_most(
        "peak over ONEWAY",
        pliant.peak_err_m - oneway.peak_err_m,
        limits.peak_over_oneway_m,
    );
    v.at_most(
        "moving over ONEWAY",
        pliant.moving_err_m - oneway.moving_err_m,
        limits.moving_over_oneway_m,
    );
    v.at_most("overshoot", pliant.overshoot_m, limits.overshoot_m);
    v.at_most(
        "settle",
        pliant.settle_s.unwrap_or(f64::INFINITY),
        limits.settle_s,
    );
    v.at_most(
        "PLIANT peak × 3 over PD-WEAK's",
        limits.pd_weak_over_pliant * pliant.peak_err_m,
        weak.peak_err_m,
    );
    let f = fields(json!({
        "input_hz": rate_hz,
        "oneway_peak_err_m": oneway.peak_err_m,
        "oneway_moving_err_m": oneway.moving_err_m,
        "pliant_peak_err_m": pliant.peak_err_m,
        "pliant_moving_err_m": pliant.moving_err_m,
        "pliant_overshoot_m": pliant.overshoot_m,
        "pliant_settle_s": pliant.settle_s,
        "pd_weak_peak_err_m": weak.peak_err_m,
    }));
    Ok(v.case(name, format!("tracking-{rate_hz:.0}hz"), f))
}

fn hit_cases(
    options: &MatrixOptions,
    name: &str,
    avatar: EvalAvatar<'_>,
    target: HitTarget,
) -> Result<Vec<MatrixCase>, EvalError> {
    let mut h = hit::HitOptions::new(avatar);
    h.methods = Methods::One(Controller::Pliant);
    h.masses_kg.clone_from(&options.hit_masses_kg);
    h.k_stiffs.clone_from(&options.hit_k_stiffs);
    h.target = target;
    h.world = options.world.clone();
    h.sim = options.sim.clone();
    let report = hit::run(&h)?;
    Ok(report
        .runs
        .iter()
        .map(|r| {
            let mut v = Verdict::default();
            let residual = r.disp_after_1_5s_m.unwrap_or(f64::INFINITY);
            v.at_most("head 1.5 s after", residual, HIT_RESIDUAL_M);
            v.at_most("resets", r.resets as f64, 0.0);
            if !r.finite {
                v.fail("non-finite head position");
            }
            if r.impact_s.is_none() {
                v.fail("the cube missed");
            }
            let f = fields(json!({
                "target": target.name(),
                "mass_kg": r.mass_kg,
                "k_stiff": r.k_stiff,
                "head_peak_disp_m": r.head_peak_disp_m,
                "disp_after_1_5s_m": r.disp_after_1_5s_m,
                "recover_s": r.recover_s,
                "resets": r.resets,
            }));
            v.case(
                name,
                format!("hit-{}-{}kg-k{}", target.name(), r.mass_kg, r.k_stiff),
                f,
            )
        })
        .collect())
}
