//! `pliant eval scenes` (paper §4.2): the paper's two-avatar scenes with a scripted partner
//! — high five, weak and strong slap (the slapped avatar relaxed and braced), handshake and
//! pulling by the hand (the paper's hand spring), a weak punch, brushing away a stroking
//! hand, refusing a hug, and falling objects with k_stiff raised mid-scene — played
//! headless, measured every physics step (deepest interpenetration between the avatars,
//! each probed bone's displacement from its input pose, who wins a pull or a push) and
//! written as a CSV per scene plus a rendered contact sheet.
//!
//! The scenes themselves (scripts, library, driver) live in `pliant-scenes`, which the app
//! uses to replay the same scenes live; this module measures them. The scene types its
//! report names are re-exported here.

mod pictures;
mod record;

pub use pliant_scenes::{FiredEvent, Role, SceneId, SceneScript};

use std::fmt;
use std::path::PathBuf;

use pliant_avatar::{Avatar, HumanoidBone};
use pliant_ik::SolverConfig;
use pliant_sim::{SimConfig, WorldConfig};
use serde::Serialize;

use crate::avatar_ref::EvalAvatar;
use crate::csv;
use crate::error::EvalError;

/// What `pliant eval scenes` runs.
#[derive(Clone, Debug)]
pub struct ScenesOptions<'a> {
    /// Which scenes (`--scene NAME|all`), in this order; slaps run relaxed and braced.
    pub scenes: Vec<SceneId>,
    /// The subject (slot 0).
    pub subject: EvalAvatar<'a>,
    /// The scripted partner (slot 1).
    pub partner: EvalAvatar<'a>,
    /// The two models to render contact sheets with (subject, partner); `None` = numbers only.
    pub models: Option<[&'a Avatar; 2]>,
    /// The world (physics rate, iterations; `Default` = the simulation's, 120 Hz).
    pub world: WorldConfig,
    /// The simulation parameters of both avatars (`Default` = the paper's).
    pub sim: SimConfig,
    /// The IK that turns the scripted paths into poses.
    pub solver: SolverConfig,
    /// Where the CSV, PNG and JSON files go; `None` = measure only.
    pub out_dir: Option<PathBuf>,
    /// Seconds the start pose is held before the script starts.
    pub warm_up_s: f64,
    /// Size of one contact-sheet frame, pixels.
    pub frame_size: (u32, u32),
}

impl<'a> ScenesOptions<'a> {
    /// Every scene with the same avatar for both roles, numbers only.
    pub fn new(avatar: EvalAvatar<'a>) -> Self {
        Self {
            scenes: SceneId::ALL.to_vec(),
            subject: avatar,
            partner: avatar,
            models: None,
            world: WorldConfig::default(),
            sim: SimConfig::default(),
            solver: SolverConfig::default(),
            out_dir: None,
            warm_up_s: 0.5,
            frame_size: (480, 360),
        }
    }
}

/// One probe's result.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ProbeResult {
    /// The probe's name (`subject_head`).
    pub name: String,
    /// Whose bone.
    pub role: Role,
    /// The bone.
    pub bone: HumanoidBone,
    /// Largest displacement of the bone's shape centre from the input pose within the
    /// probe's window, m.
    pub peak_disp_m: f64,
    /// When, s from the scene's start.
    pub peak_at_s: f64,
}

/// One scene variant's numbers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SceneRun {
    /// The variant's label (`slap-weak-k9`).
    pub label: String,
    /// The scene.
    pub scene: SceneId,
    /// The subject's k_stiff at the start.
    pub subject_k_stiff: f32,
    /// The partner's k_stiff.
    pub partner_k_stiff: f32,
    /// Deepest interpenetration between the two avatars over the scene, m (the target:
    /// ≤ 0.01).
    pub max_penetration_m: f64,
    /// When, s from the scene's start.
    pub max_penetration_at_s: f64,
    /// Between which bones (the subject's, the partner's); `None` when they never overlap.
    pub max_penetration_bones: Option<(HumanoidBone, HumanoidBone)>,
    /// The probes, in script order.
    pub probes: Vec<ProbeResult>,
    /// Who won a push or pull (moved less from its input pose), where the scene has one.
    pub winner: Option<Role>,
    /// What the events did.
    pub events: Vec<FiredEvent>,
    /// Avatars the simulation had to reset (blow-ups; 0 is healthy).
    pub sim_resets: u64,
    /// Files written for this scene.
    pub files: Vec<PathBuf>,
}

impl SceneRun {
    /// A probe by name.
    pub fn probe(&self, name: &str) -> Option<&ProbeResult> {
        self.probes.iter().find(|p| p.name == name)
    }
}

/// Whether contact sheets were drawn.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case", tag = "status", content = "reason")]
pub enum Pictures {
    /// One PNG per scene.
    Written,
    /// Not drawn, and why (no GPU adapter, ...).
    Skipped(String),
    /// No output folder or no models were given.
    NotRequested,
}

/// What `pliant eval scenes` reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ScenesReport {
    /// One entry per scene variant.
    pub runs: Vec<SceneRun>,
    /// Whether the contact sheets exist.
    pub pictures: Pictures,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl ScenesReport {
    /// The run with this label (`handshake`, `slap-strong-k9`).
    pub fn run(&self, label: &str) -> Option<&SceneRun> {
        self.runs.iter().find(|r| r.label == label)
    }
}

/// Runs the scenes; writes `scene_<label>.csv` (and `scene_<label>.png` when a GPU
/// adapter exists and models are given) into `out_dir`.
pub fn run(options: &ScenesOptions<'_>) -> Result<ScenesReport, EvalError> {
    if options.scenes.is_empty() {
        return Err(EvalError::InvalidOption("no scene chosen".into()));
    }
    if !(options.warm_up_s.is_finite() && (0.0..=10.0).contains(&options.warm_up_s)) {
        return Err(EvalError::InvalidOption("warm-up must be 0..10 s".into()));
    }
    let (fw, fh) = options.frame_size;
    if !((16..=4096).contains(&fw) && (16..=4096).contains(&fh)) {
        return Err(EvalError::InvalidOption(
            "frame size must be 16..4096 px".into(),
        ));
    }
    let mut sheets = None;
    let mut pictures = Pictures::NotRequested;
    if let (Some(models), Some(_)) = (options.models, &options.out_dir) {
        match pictures::SheetRenderer::new(models, options.frame_size) {
            Ok(renderer) => {
                sheets = Some(renderer);
                pictures = Pictures::Written;
            }
            Err(e) => pictures = Pictures::Skipped(e.to_string()),
        }
    }
    let mut runs = Vec::new();
    let mut files = Vec::new();
    for id in &options.scenes {
        for script in id.scripts(options.subject.skeleton, options.partner.skeleton) {
            let trace = record::record(&script, options)?;
            let mut run = trace.summary;
            if let Some(dir) = &options.out_dir {
                let csv_path = dir.join(format!("scene_{}.csv", script.label));
                write_csv(&csv_path, &script, &trace.samples)?;
                run.files.push(csv_path);
                if let Some(renderer) = sheets.as_mut() {
                    let png = dir.join(format!("scene_{}.png", script.label));
                    let gap_z = script.actors[1].world_from_actor.translation.z;
                    renderer.write_sheet(&png, &trace.frames, gap_z)?;
                    run.files.push(png);
                }
            }
            files.extend(run.files.iter().cloned());
            runs.push(run);
        }
    }
    let report = ScenesReport {
        runs,
        pictures,
        files,
    };
    if let Some(dir) = &options.out_dir {
        let json = dir.join("scenes.json");
        crate::write_json(&json, &report)?;
    }
    Ok(report)
}

/// `scene_<label>.csv`: time, interpenetration, the subject's k_stiff, then every probe's
/// displacement.
fn write_csv(
    path: &std::path::Path,
    script: &SceneScript,
    samples: &[record::SceneSample],
) -> Result<(), EvalError> {
    let mut header = vec![
        "time_s".to_string(),
        "penetration_m".to_string(),
        "subject_k_stiff".to_string(),
    ];
    header.extend(script.probes.iter().map(|p| format!("{}_disp_m", p.name)));
    let rows: Vec<Vec<f64>> = samples
        .iter()
        .map(|s| {
            let mut row = vec![s.t, s.penetration_m, s.subject_k_stiff];
            row.extend(&s.probe_disp_m);
            row
        })
        .collect();
    csv::write_numeric(path, &header, &rows)
}

impl fmt::Display for ScenesReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:<20} {:>5} {:>5} {:>14} {:<8} probes (peak displacement from input, m)",
            "scene", "k_sub", "k_par", "max_penetr_m", "winner"
        )?;
        for r in &self.runs {
            let probes: Vec<String> = r
                .probes
                .iter()
                .map(|p| format!("{} {:.4}", p.name, p.peak_disp_m))
                .collect();
            writeln!(
                f,
                "{:<20} {:>5} {:>5} {:>14.4} {:<8} {}",
                r.label,
                r.subject_k_stiff,
                r.partner_k_stiff,
                r.max_penetration_m,
                r.winner.map_or("-", Role::name),
                probes.join(", ")
            )?;
            if let Some((a, b)) = r.max_penetration_bones {
                writeln!(
                    f,
                    "    deepest overlap at t={:.2} s: subject {a} / partner {b}",
                    r.max_penetration_at_s
                )?;
            }
            for e in &r.events {
                writeln!(f, "    t={:.2} s: {}", e.at_s, e.outcome)?;
            }
        }
        match &self.pictures {
            Pictures::Written => writeln!(f, "contact sheets written")?,
            Pictures::Skipped(why) => writeln!(f, "pictures skipped: {why}")?,
            Pictures::NotRequested => {}
        }
        for file in &self.files {
            writeln!(f, "wrote {}", file.display())?;
        }
        Ok(())
    }
}
