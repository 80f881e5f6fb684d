//! `pliant eval tracking` (paper §4.3, Fig. 7–8): the right hand target sweeps in a
//! straight line at 5 m/s; the upper-body joint targets come from our IK; each controller's
//! simulated hand is compared with the IK's own solved hand (IK error excluded) and the
//! right shoulder, right elbow and chest angles with the IK's, at every physics step.

pub mod metrics;
mod plot;
mod record;

use std::fmt;
use std::path::PathBuf;

use pliant_ik::SolverConfig;
use pliant_sim::{Controller, SimConfig, WorldConfig};
use serde::Serialize;

use crate::avatar_ref::EvalAvatar;
use crate::error::EvalError;
use crate::input::InputTiming;
use crate::method::Methods;

/// The default input rate, Hz (real sources deliver 30–120 Hz).
pub const DEFAULT_INPUT_HZ: f64 = 90.0;

pub use record::{JointSample, TrackedJoint};

/// What `pliant eval tracking` runs.
#[derive(Clone, Debug)]
pub struct TrackingOptions<'a> {
    /// The avatar (`--avatar FILE|default`).
    pub avatar: EvalAvatar<'a>,
    /// Which controllers (`--method`).
    pub methods: Methods,
    /// Where the CSV and PNG files go (`--out DIR`); `None` = measure only.
    pub out_dir: Option<PathBuf>,
    /// The world (physics rate, iterations; `Default` = the simulation's, 120 Hz).
    pub world: WorldConfig,
    /// Rate of the IK input, Hz (`--input-hz`, default 90: real sources deliver 30–120 Hz);
    /// `None` = one IK solve per physics step.
    pub input_rate_hz: Option<f64>,
    /// When a sample reaches the simulation (`--input`, default causal: as the app).
    pub input: InputTiming,
    /// The avatar's k_stiff.
    pub k_stiff: f32,
    /// The simulation parameters (`Default` = the paper's).
    pub sim: SimConfig,
    /// The IK solver's configuration.
    pub solver: SolverConfig,
    /// Seconds the start pose is held before the sweep begins (besides the sweep's own rest).
    pub warm_up_s: f64,
}

impl<'a> TrackingOptions<'a> {
    /// The live setup on `avatar`: every method, physics 120 Hz, causal input at 90 Hz, no
    /// output files.
    pub fn new(avatar: EvalAvatar<'a>) -> Self {
        Self {
            avatar,
            methods: Methods::All,
            out_dir: None,
            world: WorldConfig::default(),
            input_rate_hz: Some(DEFAULT_INPUT_HZ),
            input: InputTiming::Causal,
            k_stiff: 1.0,
            sim: SimConfig::default(),
            solver: SolverConfig::default(),
            warm_up_s: 1.0,
        }
    }
}

/// The summary of one controller (its `--json` fields).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MethodTracking {
    /// The controller.
    pub method: Controller,
    /// Largest hand error d(t), m.
    pub peak_err_m: f64,
    /// Mean d(t) over the constant-speed part, m.
    pub moving_err_m: f64,
    /// Largest distance past the stop point along the motion, m.
    pub overshoot_m: f64,
    /// Seconds after the target stops until d(t) stays < 5 mm (`null`: not by the end).
    pub settle_s: Option<f64>,
    /// Time shift best aligning the simulated hand path with the reference while moving, s.
    pub lag_s: f64,
    /// Largest rotation-angle error of each measured joint, degrees.
    pub joint_peak_err_deg: Vec<JointPeak>,
}

/// A joint's largest rotation-angle error over the run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointPeak {
    /// Which joint.
    pub joint: TrackedJoint,
    /// Largest angle between simulated and reference local rotation, degrees.
    pub peak_err_deg: f64,
}

/// The sweep that was run.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepInfo {
    /// Target hand speed, m/s.
    pub speed_m_s: f64,
    /// The target starts moving, s.
    pub move_start_s: f64,
    /// The target stops, s.
    pub move_stop_s: f64,
    /// Recorded duration, s.
    pub duration_s: f64,
    /// Length of the straight line, m.
    pub length_m: f64,
}

/// What `pliant eval tracking` reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TrackingReport {
    /// Physics rate, Hz.
    pub rate_hz: f64,
    /// IK input rate, Hz.
    #[serde(rename = "input_hz")]
    pub input_rate_hz: f64,
    /// When a sample reached the simulation.
    pub input: InputTiming,
    /// The avatar's k_stiff.
    pub k_stiff: f32,
    /// The motion.
    pub sweep: SweepInfo,
    /// One summary per controller.
    pub methods: Vec<MethodTracking>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl TrackingReport {
    /// The summary of one controller, if it was run.
    pub fn method(&self, method: Controller) -> Option<&MethodTracking> {
        self.methods.iter().find(|m| m.method == method)
    }
}

/// Runs the tracking evaluation; writes `tracking_<method>.csv` and `tracking.png` into
/// `out_dir` when given.
pub fn run(options: &TrackingOptions<'_>) -> Result<TrackingReport, EvalError> {
    if !(options.world.rate_hz.is_finite() && (30.0..=2000.0).contains(&options.world.rate_hz)) {
        return Err(EvalError::InvalidOption(format!(
            "physics rate {} Hz is outside 30..2000",
            options.world.rate_hz
        )));
    }
    if let Some(rate) = options.input_rate_hz
        && !(rate.is_finite() && (10.0..=2000.0).contains(&rate))
    {
        return Err(EvalError::InvalidOption(format!(
            "input rate {rate} Hz is outside 10..2000"
        )));
    }
    let sweep = pliant_ik::motions::Sweep::for_skeleton(options.avatar.skeleton);
    let mut runs = Vec::new();
    for method in options.methods.controllers() {
        runs.push(record::record(options, &sweep, method)?);
    }
    let mut files = Vec::new();
    if let Some(dir) = &options.out_dir {
        for run in &runs {
            let path = dir.join(format!("tracking_{}.csv", run.method.name()));
            run.write_csv(&path)?;
            files.push(path);
        }
        let path = dir.join("tracking.png");
        plot::draw(&path, &runs)?;
        files.push(path);
    }
    let window = record::window(&sweep);
    let methods = runs.iter().map(|r| r.summary(&window)).collect();
    let (t0, t1) = sweep.constant_speed_interval();
    Ok(TrackingReport {
        rate_hz: f64::from(options.world.rate_hz),
        input_rate_hz: options
            .input_rate_hz
            .unwrap_or(f64::from(options.world.rate_hz)),
        input: options.input,
        k_stiff: options.k_stiff,
        sweep: SweepInfo {
            speed_m_s: f64::from(sweep.speed_m_s),
            move_start_s: t0,
            move_stop_s: t1,
            duration_s: sweep.duration_s,
            length_m: f64::from((sweep.stop - sweep.start).length()),
        },
        methods,
        files,
    })
}

impl fmt::Display for TrackingReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "tracking: right hand {:.2} m at {:.1} m/s ({:.3}–{:.3} s), physics {:.0} Hz, IK input {:.0} Hz {}, k_stiff {}",
            self.sweep.length_m,
            self.sweep.speed_m_s,
            self.sweep.move_start_s,
            self.sweep.move_stop_s,
            self.rate_hz,
            self.input_rate_hz,
            self.input,
            self.k_stiff
        )?;
        writeln!(
            f,
            "{:<10} {:>11} {:>12} {:>11} {:>9} {:>8}   joint peak error (deg)",
            "method", "peak_err_m", "moving_err_m", "overshoot_m", "settle_s", "lag_s"
        )?;
        for m in &self.methods {
            let settle = m
                .settle_s
                .map_or_else(|| "never".to_string(), |s| format!("{s:.3}"));
            let joints: Vec<String> = m
                .joint_peak_err_deg
                .iter()
                .map(|j| format!("{} {:.1}", j.joint.name(), j.peak_err_deg))
                .collect();
            writeln!(
                f,
                "{:<10} {:>11.4} {:>12.4} {:>11.4} {:>9} {:>8.4}   {}",
                m.method.name(),
                m.peak_err_m,
                m.moving_err_m,
                m.overshoot_m,
                settle,
                m.lag_s,
                joints.join(", ")
            )?;
        }
        for file in &self.files {
            writeln!(f, "wrote {}", file.display())?;
        }
        Ok(())
    }
}
