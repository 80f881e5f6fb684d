//! `pliant eval matrix`: every evaluation that a streamer's own avatar must pass, run on a
//! family of avatars — the sample models a user brings and generated mannequin variants
//! (sizes, a big head, an A-pose rest, rotated rest bones, no optional bones). Per avatar:
//! tracking on the causal (live) path at 60 and 90 Hz, hits of 1 and 10 kg on all five
//! targets at k_stiff 1 and 9, and a 500-gift barrage. One table of cases (CSV, JSON and a
//! PNG of the worst margins); a case passes when it meets the project's targets.
//!
//! The point is insensitivity: a fix that works for the built-in avatar only fails here.

mod avatars;
mod barrage;
mod cases;
mod picture;
mod verdict;

use std::fmt;
use std::path::PathBuf;

use pliant_avatar::Avatar;
use pliant_sim::{SimConfig, WorldConfig};
use serde::Serialize;

use crate::error::EvalError;

pub use avatars::{Skipped, from_folder, mannequin_family};
pub use cases::{HIT_RESIDUAL_M, TRACKING_LIMITS, TrackingLimits};

/// One avatar of the matrix.
pub struct MatrixAvatar {
    /// Its name in the table (a file name or a variant's name).
    pub name: String,
    /// The loaded model.
    pub avatar: Avatar,
}

/// What `pliant eval matrix` runs.
pub struct MatrixOptions {
    /// The avatars.
    pub avatars: Vec<MatrixAvatar>,
    /// Input rates of the causal tracking cases, Hz.
    pub input_rates_hz: Vec<f64>,
    /// Gift masses of the hit cases, kg.
    pub hit_masses_kg: Vec<f32>,
    /// k_stiff values of the hit cases.
    pub hit_k_stiffs: Vec<f32>,
    /// Gifts in the barrage (0 = no barrage case).
    pub barrage_gifts: usize,
    /// The world (`Default` = the simulation's).
    pub world: WorldConfig,
    /// The simulation parameters (`Default` = the app's; [`SimConfig::paper`] for `--paper`).
    pub sim: SimConfig,
    /// Where `matrix.csv`, `matrix.json` and `matrix.png` go; `None` = measure only.
    pub out_dir: Option<PathBuf>,
    /// Files offered that were not humanoid avatars (reported, not run).
    pub skipped: Vec<Skipped>,
}

impl MatrixOptions {
    /// The full matrix on `avatars`: causal tracking at 60 and 90 Hz, 1 and 10 kg hits at
    /// k_stiff 1 and 9 on every target, 500 gifts.
    pub fn new(avatars: Vec<MatrixAvatar>) -> Self {
        Self {
            avatars,
            input_rates_hz: vec![60.0, 90.0],
            hit_masses_kg: vec![1.0, 10.0],
            hit_k_stiffs: vec![1.0, 9.0],
            barrage_gifts: 500,
            world: WorldConfig::default(),
            sim: SimConfig::default(),
            out_dir: None,
            skipped: Vec::new(),
        }
    }
}

/// One row of the table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MatrixCase {
    /// The avatar's name.
    pub avatar: String,
    /// The case (`tracking-60hz`, `hit-back-10kg-k1`, `barrage-500`).
    pub case: String,
    /// Whether it met every target.
    pub pass: bool,
    /// Why not (empty when it passed).
    #[serde(skip_serializing_if = "String::is_empty")]
    pub why: String,
    /// How close to its tightest limit, as measured / limit (≤ 1 passes that limit).
    pub worst_ratio: f64,
    /// Everything measured, by name.
    #[serde(flatten)]
    pub fields: serde_json::Map<String, serde_json::Value>,
}

/// What `pliant eval matrix` reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MatrixReport {
    /// Every case of every avatar.
    pub cases: Vec<MatrixCase>,
    /// Cases that failed.
    pub failures: usize,
    /// Files offered that were not humanoid avatars.
    pub skipped: Vec<Skipped>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

impl MatrixReport {
    /// The case closest to (or furthest past) its limit.
    pub fn worst(&self) -> Option<&MatrixCase> {
        self.cases
            .iter()
            .max_by(|a, b| a.worst_ratio.total_cmp(&b.worst_ratio))
    }
}

/// Runs the matrix.
pub fn run(options: &MatrixOptions) -> Result<MatrixReport, EvalError> {
    if options.avatars.is_empty() {
        return Err(EvalError::InvalidOption("the matrix has no avatars".into()));
    }
    let mut all = Vec::new();
    for entry in &options.avatars {
        all.extend(cases::avatar_cases(options, entry)?);
    }
    let failures = all.iter().filter(|c| !c.pass).count();
    let mut files = Vec::new();
    if let Some(dir) = &options.out_dir {
        files.extend(picture::write_all(dir, &all)?);
    }
    Ok(MatrixReport {
        cases: all,
        failures,
        skipped: options.skipped.clone(),
        files,
    })
}

impl fmt::Display for MatrixReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:<40} {:<24} {:>5} {:>8}  why",
            "avatar", "case", "pass", "worst"
        )?;
        for c in &self.cases {
            writeln!(
                f,
                "{:<40} {:<24} {:>5} {:>8.3}  {}",
                c.avatar,
                c.case,
                if c.pass { "ok" } else { "FAIL" },
                c.worst_ratio,
                c.why
            )?;
        }
        for s in &self.skipped {
            writeln!(f, "skipped {}: {}", s.file, s.why)?;
        }
        writeln!(f, "{} cases, {} failures", self.cases.len(), self.failures)?;
        if let Some(w) = self.worst() {
            writeln!(
                f,
                "worst case: {} {} at {:.3} of its limit{}",
                w.avatar,
                w.case,
                w.worst_ratio,
                if w.why.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", w.why)
                }
            )?;
        }
        for file in &self.files {
            writeln!(f, "wrote {}", file.display())?;
        }
        Ok(())
    }
}
