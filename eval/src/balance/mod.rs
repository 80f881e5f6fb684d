//! `pliant eval balance` (beyond the paper, §5): the avatar stands in the IK's neutral stance
//! and cubes of 1, 10, 20 and 40 kg fly at 4 m/s into its chest, its back and each side. Per
//! push: the steps the balance layer took, how far a standing foot slid, how far the root
//! went and when it was back within 2 cm of the tracked root, how low the head came, and
//! how deep the body went into the floor; a CSV and a contact sheet per push. The cube is
//! taken away 0.3 s after the impact, before it reaches the floor, so a heavy block lying
//! against a foot does not keep pushing it.

mod record;
mod sheet;

use std::fmt;
use std::path::PathBuf;

use glam::Vec3;
use pliant_sim::{SimConfig, WorldConfig};
use serde::{Deserialize, Serialize};

use crate::avatar_ref::EvalAvatar;
use crate::csv;
use crate::error::EvalError;

/// Where a push comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PushDirection {
    /// Into the chest from the front (the cube flies −Z; the avatar faces +Z).
    Chest,
    /// Into the back (flying +Z).
    Back,
    /// Into the left side (the avatar's left is +X; flying −X).
    Left,
    /// Into the right side (flying +X).
    Right,
}

impl PushDirection {
    /// Every direction.
    pub const ALL: [PushDirection; 4] = [
        PushDirection::Chest,
        PushDirection::Back,
        PushDirection::Left,
        PushDirection::Right,
    ];

    /// The command-line name.
    pub const fn name(self) -> &'static str {
        match self {
            PushDirection::Chest => "chest",
            PushDirection::Back => "back",
            PushDirection::Left => "left",
            PushDirection::Right => "right",
        }
    }

    /// Parses a command-line name (case-insensitive).
    pub fn parse(name: &str) -> Option<PushDirection> {
        Self::ALL
            .into_iter()
            .find(|d| d.name().eq_ignore_ascii_case(name))
    }

    /// Unit flight direction of the cube.
    pub fn flight(self) -> Vec3 {
        match self {
            PushDirection::Chest => Vec3::NEG_Z,
            PushDirection::Back => Vec3::Z,
            PushDirection::Left => Vec3::NEG_X,
            PushDirection::Right => Vec3::X,
        }
    }
}

/// What `pliant eval balance` runs: every direction × mass.
#[derive(Clone, Debug)]
pub struct BalanceOptions<'a> {
    /// The avatar.
    pub avatar: EvalAvatar<'a>,
    /// Cube masses, kg.
    pub masses_kg: Vec<f32>,
    /// Where the pushes come from.
    pub directions: Vec<PushDirection>,
    /// Cube speed, m/s.
    pub speed_m_s: f32,
    /// Cube edge, m.
    pub cube_edge_m: f32,
    /// The avatar's k_stiff.
    pub k_stiff: f32,
    /// Recorded seconds from the launch.
    pub duration_s: f64,
    /// Seconds the stance is held before the launch.
    pub warm_up_s: f64,
    /// The world (`Default` = the simulation's).
    pub world: WorldConfig,
    /// The simulation (`Default` = the app's, balance on).
    pub sim: SimConfig,
    /// Where the CSV and PNG files go; `None` = measure only.
    pub out_dir: Option<PathBuf>,
}

impl<'a> BalanceOptions<'a> {
    /// 1, 10, 20 and 40 kg cubes of 0.25 m at 4 m/s from every direction, k_stiff 1.
    pub fn new(avatar: EvalAvatar<'a>) -> Self {
        Self {
            avatar,
            masses_kg: vec![1.0, 10.0, 20.0, 40.0],
            directions: PushDirection::ALL.to_vec(),
            speed_m_s: 4.0,
            cube_edge_m: 0.25,
            k_stiff: 1.0,
            duration_s: 4.0,
            warm_up_s: 1.0,
            world: WorldConfig::default(),
            sim: SimConfig::default(),
            out_dir: None,
        }
    }
}

/// One push's numbers (its `--json` fields).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BalanceRun {
    /// Where the push came from.
    pub direction: PushDirection,
    /// Cube mass, kg.
    pub mass_kg: f32,
    /// Steps the balance layer completed.
    pub steps: u64,
    /// Farthest a standing foot slid over the floor while it stood, m.
    pub max_planted_foot_slip_m: f64,
    /// Farthest the hips went from the tracked root, m.
    pub max_root_disp_m: f64,
    /// Seconds after the impact until the hips stay within 2 cm of the tracked root
    /// (`null`: not by the end).
    pub back_within_2cm_s: Option<f64>,
    /// Lowest head height over the standing head height.
    pub min_head_height_ratio: f64,
    /// Deepest the body went into the floor, m.
    pub max_floor_penetration_m: f64,
    /// When the cube first touched the avatar, s after the launch (`null`: it missed).
    pub impact_s: Option<f64>,
    /// The bone it touched first.
    pub impact_bone: Option<pliant_avatar::HumanoidBone>,
    /// Times the simulation blew up and reset the avatar (0 in a healthy run).
    pub resets: u64,
    /// Whether every recorded number was finite.
    pub finite: bool,
}

/// What `pliant eval balance` reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BalanceReport {
    /// Cube speed, m/s.
    pub speed_m_s: f32,
    /// Cube edge, m.
    pub cube_edge_m: f32,
    /// The avatar's k_stiff.
    pub k_stiff: f32,
    /// Whether the balance layer was on.
    pub balance: bool,
    /// One entry per direction × mass.
    pub runs: Vec<BalanceRun>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl BalanceReport {
    /// The run of `direction` with `mass_kg`, if it was run.
    pub fn run(&self, direction: PushDirection, mass_kg: f32) -> Option<&BalanceRun> {
        self.runs
            .iter()
            .find(|r| r.direction == direction && r.mass_kg == mass_kg)
    }
}

/// Runs the balance evaluation; writes a CSV and a contact sheet per push into `out_dir`.
pub fn run(options: &BalanceOptions<'_>) -> Result<BalanceReport, EvalError> {
    let positive = |v: f32| v.is_finite() && v > 0.0;
    if options.masses_kg.is_empty() || !options.masses_kg.iter().all(|&m| positive(m)) {
        return Err(EvalError::InvalidOption(
            "cube masses must be positive".into(),
        ));
    }
    if options.directions.is_empty() {
        return Err(EvalError::InvalidOption("no push direction".into()));
    }
    if !positive(options.speed_m_s) || !positive(options.cube_edge_m) || !positive(options.k_stiff)
    {
        return Err(EvalError::InvalidOption(
            "speed, cube edge and k_stiff must be positive".into(),
        ));
    }
    if !(options.duration_s.is_finite() && (0.5..=60.0).contains(&options.duration_s)) {
        return Err(EvalError::InvalidOption(
            "duration must be 0.5..60 s".into(),
        ));
    }
    let mut runs = Vec::new();
    let mut files = Vec::new();
    for &direction in &options.directions {
        for &mass in &options.masses_kg {
            let trace = record::record(options, direction, mass)?;
            if let Some(dir) = &options.out_dir {
                let stem = sheet::stem(direction, mass);
                let csv_path = dir.join(format!("balance_{stem}.csv"));
                write_csv(&csv_path, &trace)?;
                files.push(csv_path);
                let png = dir.join(format!("balance_{stem}.png"));
                let title = format!(
                    "{} kg cube at {:.1} m/s into the {} ({} steps, slip {:.1} mm)",
                    mass,
                    options.speed_m_s,
                    direction.name(),
                    trace.summary.steps,
                    1000.0 * trace.summary.max_planted_foot_slip_m
                );
                sheet::draw(&png, &trace, &title)?;
                files.push(png);
            }
            runs.push(trace.summary);
        }
    }
    Ok(BalanceReport {
        speed_m_s: options.speed_m_s,
        cube_edge_m: options.cube_edge_m,
        k_stiff: options.k_stiff,
        balance: options.sim.balance.is_some(),
        runs,
        files,
    })
}

/// A push's CSV: per step the root's displacement, the head height ratio, both feet and
/// whether they stand, whether the balance holds the body, and the floor penetration.
fn write_csv(path: &std::path::Path, trace: &record::BalanceTrace) -> Result<(), EvalError> {
    let header: Vec<String> = [
        "time_s",
        "root_disp_m",
        "head_height_ratio",
        "hips_height_ratio",
        "left_foot_x_m",
        "left_foot_y_m",
        "left_foot_z_m",
        "right_foot_x_m",
        "right_foot_y_m",
        "right_foot_z_m",
        "left_planted",
        "right_planted",
        "left_goal_x_m",
        "left_goal_y_m",
        "left_goal_z_m",
        "right_goal_x_m",
        "right_goal_y_m",
        "right_goal_z_m",
        "balance_active",
        "floor_penetration_m",
    ]
    .map(String::from)
    .to_vec();
    let flag = |b: bool| if b { 1.0 } else { 0.0 };
    let rows: Vec<Vec<f64>> = trace
        .samples
        .iter()
        .map(|s| {
            let [l, r] = s.feet.map(|f| f.as_dvec3());
            let [gl, gr] = s.goals.map(|f| f.as_dvec3());
            vec![
                s.t,
                s.root_disp_m,
                s.head_height_ratio,
                s.hips_height_ratio,
                l.x,
                l.y,
                l.z,
                r.x,
                r.y,
                r.z,
                flag(s.planted[0]),
                flag(s.planted[1]),
                gl.x,
                gl.y,
                gl.z,
                gr.x,
                gr.y,
                gr.z,
                flag(s.active),
                s.floor_penetration_m,
            ]
        })
        .collect();
    csv::write_numeric(path, &header, &rows)
}

impl fmt::Display for BalanceReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "balance ({}): {:.2} m cubes at {:.1} m/s, k_stiff {}",
            if self.balance { "on" } else { "off" },
            self.cube_edge_m,
            self.speed_m_s,
            self.k_stiff
        )?;
        writeln!(
            f,
            "{:<6} {:>7} {:>5} {:>23} {:>15} {:>17} {:>21} {:>23} {:>10}",
            "push",
            "mass_kg",
            "steps",
            "max_planted_foot_slip_m",
            "max_root_disp_m",
            "back_within_2cm_s",
            "min_head_height_ratio",
            "max_floor_penetration_m",
            "impact"
        )?;
        for r in &self.runs {
            let back = r
                .back_within_2cm_s
                .map_or_else(|| "never".to_string(), |v| format!("{v:.3}"));
            writeln!(
                f,
                "{:<6} {:>7} {:>5} {:>23.4} {:>15.4} {:>17} {:>21.3} {:>23.4} {:>10}",
                r.direction.name(),
                r.mass_kg,
                r.steps,
                r.max_planted_foot_slip_m,
                r.max_root_disp_m,
                back,
                r.min_head_height_ratio,
                r.max_floor_penetration_m,
                r.impact_bone.map_or("missed", |b| b.vrm1_name())
            )?;
        }
        for file in &self.files {
            writeln!(f, "wrote {}", file.display())?;
        }
        Ok(())
    }
}
