//! `pliant eval hit` (paper §4.4): the avatar holds a static input pose (the IK's neutral
//! stance) and a cube flies into it (by default a 10 kg, 0.2 m cube at 4.1 m/s into the
//! back of the head). Per run: the head's peak displacement from the input pose, the time
//! until it is back within 2 cm, its displacement 1.5 s after the impact and the cube's
//! rebound speed.

mod record;
mod target;

use std::fmt;
use std::path::PathBuf;

use pliant_sim::{Controller, SimConfig, WorldConfig};
use serde::Serialize;

use crate::avatar_ref::EvalAvatar;
use crate::csv;
use crate::error::EvalError;
use crate::method::Methods;
use crate::plot::{Chart, Series, color, draw_charts};

pub use target::HitTarget;

/// What `pliant eval hit` runs: every combination of method, mass and k_stiff.
#[derive(Clone, Debug)]
pub struct HitOptions<'a> {
    /// The avatar.
    pub avatar: EvalAvatar<'a>,
    /// Which controllers (`--method`).
    pub methods: Methods,
    /// Cube masses, kg (`--mass 10`, or several: the paper's 10 and 1).
    pub masses_kg: Vec<f32>,
    /// Cube speed, m/s (`--speed`, paper 4.1).
    pub speed_m_s: f32,
    /// Where it hits (`--target`).
    pub target: HitTarget,
    /// The avatar's k_stiff values (`--kstiff`; 1 relaxed .. 9 braced).
    pub k_stiffs: Vec<f32>,
    /// Cube edge, m.
    pub cube_edge_m: f32,
    /// Recorded seconds from the cube's launch.
    pub duration_s: f64,
    /// The world (physics rate, iterations; `Default` = the simulation's, 120 Hz).
    pub world: WorldConfig,
    /// The simulation parameters (`Default` = the paper's).
    pub sim: SimConfig,
    /// Where `hit.csv` and `hit.png` go; `None` = measure only.
    pub out_dir: Option<PathBuf>,
    /// Seconds the static pose is held before the launch.
    pub warm_up_s: f64,
}

impl<'a> HitOptions<'a> {
    /// The paper's setup: every method, a 10 kg cube at 4.1 m/s into the back of the head.
    pub fn new(avatar: EvalAvatar<'a>) -> Self {
        Self {
            avatar,
            methods: Methods::All,
            masses_kg: vec![10.0],
            speed_m_s: 4.1,
            target: HitTarget::HeadBack,
            k_stiffs: vec![1.0],
            cube_edge_m: 0.2,
            duration_s: 3.0,
            world: WorldConfig::default(),
            sim: SimConfig::default(),
            out_dir: None,
            warm_up_s: 1.0,
        }
    }
}

/// One run's numbers (its `--json` fields).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HitRun {
    /// The controller.
    pub method: Controller,
    /// Cube mass, kg.
    pub mass_kg: f32,
    /// The avatar's k_stiff.
    pub k_stiff: f32,
    /// Largest head displacement from the input pose, m.
    pub head_peak_disp_m: f64,
    /// When the peak happened, s after the impact.
    pub peak_after_s: f64,
    /// Seconds after the impact until the head stays within 2 cm (`null`: not by the end).
    pub recover_s: Option<f64>,
    /// Head displacement 1.5 s after the impact, m (`null` if the recording is shorter).
    pub disp_after_1_5s_m: Option<f64>,
    /// Fastest speed of the cube back away from the avatar within 0.5 s of the impact,
    /// m/s (negative: it never reversed, and this is its slowest forward speed).
    pub object_rebound_m_s: f64,
    /// When the cube first touched the avatar, s after the launch (`null`: it missed).
    pub impact_s: Option<f64>,
    /// The bone it touched first.
    pub impact_bone: Option<pliant_avatar::HumanoidBone>,
    /// Times the simulation blew up and reset the avatar (0 in a healthy run).
    pub resets: u64,
    /// Whether every recorded head position was finite.
    pub finite: bool,
}

/// What `pliant eval hit` reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HitReport {
    /// Where the cube was aimed.
    pub target: HitTarget,
    /// Cube speed, m/s.
    pub speed_m_s: f32,
    /// Cube edge, m.
    pub cube_edge_m: f32,
    /// One entry per method × mass × k_stiff.
    pub runs: Vec<HitRun>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl HitReport {
    /// The run of `method` with `mass_kg` and `k_stiff`, if it was run.
    pub fn run(&self, method: Controller, mass_kg: f32, k_stiff: f32) -> Option<&HitRun> {
        self.runs
            .iter()
            .find(|r| r.method == method && r.mass_kg == mass_kg && r.k_stiff == k_stiff)
    }
}

/// Runs the hit evaluation; writes `hit.csv` and `hit.png` into `out_dir` when given.
pub fn run(options: &HitOptions<'_>) -> Result<HitReport, EvalError> {
    let positive = |v: f32| v.is_finite() && v > 0.0;
    if options.masses_kg.is_empty() || !options.masses_kg.iter().all(|&m| positive(m)) {
        return Err(EvalError::InvalidOption(
            "cube masses must be positive".into(),
        ));
    }
    if options.k_stiffs.is_empty() || !options.k_stiffs.iter().all(|&k| positive(k)) {
        return Err(EvalError::InvalidOption("k_stiff must be positive".into()));
    }
    if !positive(options.speed_m_s) || !positive(options.cube_edge_m) {
        return Err(EvalError::InvalidOption(
            "speed and cube edge must be positive".into(),
        ));
    }
    if !(options.duration_s.is_finite() && (0.5..=60.0).contains(&options.duration_s)) {
        return Err(EvalError::InvalidOption(
            "duration must be 0.5..60 s".into(),
        ));
    }
    let mut traces = Vec::new();
    for method in options.methods.controllers() {
        for &mass in &options.masses_kg {
            for &k_stiff in &options.k_stiffs {
                traces.push(record::record(options, method, mass, k_stiff)?);
            }
        }
    }
    let mut files = Vec::new();
    if let Some(dir) = &options.out_dir {
        let csv_path = dir.join("hit.csv");
        write_csv(&csv_path, &traces)?;
        files.push(csv_path);
        let png = dir.join("hit.png");
        draw(&png, &traces, options)?;
        files.push(png);
    }
    Ok(HitReport {
        target: options.target,
        speed_m_s: options.speed_m_s,
        cube_edge_m: options.cube_edge_m,
        runs: traces.iter().map(|t| t.summary.clone()).collect(),
        files,
    })
}

fn run_label(r: &HitRun) -> String {
    format!("{} {} kg k{}", r.method.name(), r.mass_kg, r.k_stiff)
}

fn column_stem(r: &HitRun) -> String {
    format!("{}_{}kg_k{}", r.method.name(), r.mass_kg, r.k_stiff).replace('.', "p")
}

/// `hit.csv`: time since launch, then per run the head displacement and the cube's velocity
/// along the flight direction.
fn write_csv(path: &std::path::Path, traces: &[record::HitTrace]) -> Result<(), EvalError> {
    let mut header = vec!["time_s".to_string()];
    for t in traces {
        let stem = column_stem(&t.summary);
        header.push(format!("head_disp_m_{stem}"));
        header.push(format!("cube_v_along_m_s_{stem}"));
    }
    let rows_n = traces.iter().map(|t| t.samples.len()).max().unwrap_or(0);
    let mut rows = Vec::with_capacity(rows_n);
    for i in 0..rows_n {
        let time = traces
            .iter()
            .find_map(|t| t.samples.get(i))
            .map_or(f64::NAN, |s| s.t);
        let mut row = vec![time];
        for t in traces {
            let s = t.samples.get(i);
            row.push(s.map_or(f64::NAN, |s| s.head_disp_m));
            row.push(s.map_or(f64::NAN, |s| s.cube_v_along_m_s));
        }
        rows.push(row);
    }
    csv::write_numeric(path, &header, &rows)
}

fn draw(
    path: &std::path::Path,
    traces: &[record::HitTrace],
    options: &HitOptions<'_>,
) -> Result<(), EvalError> {
    let chart = Chart {
        title: format!(
            "Head displacement after a {:.1} m cube at {:.1} m/s ({})",
            options.cube_edge_m,
            options.speed_m_s,
            options.target.name()
        ),
        x_label: "time since launch [s]".to_string(),
        y_label: "head displacement [m]".to_string(),
        series: traces
            .iter()
            .enumerate()
            .map(|(i, t)| Series {
                label: run_label(&t.summary),
                color: color(i),
                dashed: false,
                points: t.samples.iter().map(|s| (s.t, s.head_disp_m)).collect(),
            })
            .collect(),
    };
    draw_charts(path, (1400, 800), 1, 1, &[chart])
}

impl fmt::Display for HitReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "hit: {:.2} m cube at {:.1} m/s into {}",
            self.cube_edge_m,
            self.speed_m_s,
            self.target.name()
        )?;
        writeln!(
            f,
            "{:<10} {:>7} {:>7} {:>16} {:>9} {:>17} {:>18} {:>8}",
            "method",
            "mass_kg",
            "k_stiff",
            "head_peak_disp_m",
            "recover_s",
            "disp_after_1_5s_m",
            "object_rebound_m_s",
            "impact"
        )?;
        let opt = |v: Option<f64>| v.map_or_else(|| "never".to_string(), |v| format!("{v:.4}"));
        for r in &self.runs {
            writeln!(
                f,
                "{:<10} {:>7} {:>7} {:>16.4} {:>9} {:>17} {:>18.3} {:>8}",
                r.method.name(),
                r.mass_kg,
                r.k_stiff,
                r.head_peak_disp_m,
                opt(r.recover_s),
                opt(r.disp_after_1_5s_m),
                r.object_rebound_m_s,
                r.impact_bone.map_or("missed", |b| b.vrm1_name())
            )?;
        }
        for file in &self.files {
            writeln!(f, "wrote {}", file.display())?;
        }
        Ok(())
    }
}
