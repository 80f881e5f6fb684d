//! `pliant eval report --out DIR`: every figure and summary the documentation shows, from
//! one command — the tracking sweep on every method (`tracking.png`, `tracking_<method>.csv`,
//! `tracking.json`), the hit test on every method × 10 and 1 kg × k_stiff 1 and 9
//! (`hit.png`, `hit.csv`, `hit.json`), the pull, brush-away and hug scenes with their
//! contact sheets (`scene_<label>.png`, `scene_<label>.csv`, `scenes.json`) and the balance
//! pushes (`balance.json` for 1, 10, 20 and 40 kg from every side; the 40 kg pushes' contact
//! sheets and CSVs, `balance_<side>_40kg.png|csv`).
//!
//! Each part's settings are one function here ([`tracking_options`], [`hit_options`],
//! [`scenes_options`]), so a test can rerun the fast parts and compare them with the
//! committed JSON.

use std::fmt;
use std::path::{Path, PathBuf};

use pliant_avatar::Avatar;
use serde::Serialize;

use crate::avatar_ref::EvalAvatar;
use crate::balance::{self, BalanceOptions, BalanceReport};
use crate::error::EvalError;
use crate::hit::{self, HitOptions, HitReport};
use crate::scenes::{self, SceneId, ScenesOptions, ScenesReport};
use crate::tracking::{self, TrackingOptions, TrackingReport};

/// The JSON file of the tracking part.
pub const TRACKING_JSON: &str = "tracking.json";
/// The JSON file of the hit part.
pub const HIT_JSON: &str = "hit.json";
/// The balance summary's file name.
pub const BALANCE_JSON: &str = "balance.json";
/// The scenes whose contact sheets the documentation shows.
pub const SCENES: [SceneId; 3] = [SceneId::Pull, SceneId::BrushAway, SceneId::Hug];

/// The tracking part: every method, causal input at the default rate, files into `out_dir`.
pub fn tracking_options<'a>(avatar: EvalAvatar<'a>, out_dir: Option<&Path>) -> TrackingOptions<'a> {
    let mut options = TrackingOptions::new(avatar);
    options.out_dir = out_dir.map(Path::to_path_buf);
    options
}

/// The hit part: every method × a 10 and a 1 kg cube × k_stiff 1 and 9, into the back of
/// the head at 4.1 m/s.
pub fn hit_options<'a>(avatar: EvalAvatar<'a>, out_dir: Option<&Path>) -> HitOptions<'a> {
    let mut options = HitOptions::new(avatar);
    options.masses_kg = vec![10.0, 1.0];
    options.k_stiffs = vec![1.0, 9.0];
    options.out_dir = out_dir.map(Path::to_path_buf);
    options
}

/// The scenes part: [`SCENES`] with `model` in both roles (contact sheets when a GPU
/// adapter exists).
pub fn scenes_options<'a>(
    avatar: EvalAvatar<'a>,
    model: &'a Avatar,
    out_dir: &Path,
) -> ScenesOptions<'a> {
    let mut options = ScenesOptions::new(avatar);
    options.scenes = SCENES.to_vec();
    options.models = Some([model, model]);
    options.out_dir = Some(out_dir.to_path_buf());
    options
}

/// The balance part: 1, 10, 20 and 40 kg from every side at k_stiff 1.
pub fn balance_options<'a>(avatar: EvalAvatar<'a>, out_dir: Option<&Path>) -> BalanceOptions<'a> {
    let mut options = BalanceOptions::new(avatar);
    options.out_dir = out_dir.map(Path::to_path_buf);
    options
}

/// What `pliant eval report` produced.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Report {
    /// The tracking part.
    pub tracking: TrackingReport,
    /// The hit part.
    pub hit: HitReport,
    /// The scenes part.
    pub scenes: ScenesReport,
    /// The balance part.
    pub balance: BalanceReport,
    /// Every file written, in order.
    pub files: Vec<PathBuf>,
}

/// Runs every part on `avatar` (drawn as `model` in the scenes) and writes all files into
/// `out_dir`.
pub fn run(avatar: EvalAvatar<'_>, model: &Avatar, out_dir: &Path) -> Result<Report, EvalError> {
    let mut files = Vec::new();
    let tracking = tracking::run(&tracking_options(avatar, Some(out_dir)))?;
    files.extend(tracking.files.iter().cloned());
    let path = out_dir.join(TRACKING_JSON);
    crate::write_json(&path, &tracking)?;
    files.push(path);

    let hit = hit::run(&hit_options(avatar, Some(out_dir)))?;
    files.extend(hit.files.iter().cloned());
    let path = out_dir.join(HIT_JSON);
    crate::write_json(&path, &hit)?;
    files.push(path);

    let scenes = scenes::run(&scenes_options(avatar, model, out_dir))?;
    files.extend(scenes.files.iter().cloned());
    files.push(out_dir.join("scenes.json"));

    let balance = balance::run(&balance_options(avatar, None))?;
    let path = out_dir.join(BALANCE_JSON);
    crate::write_json(&path, &balance)?;
    files.push(path);
    let mut heaviest = balance_options(avatar, Some(out_dir));
    heaviest.masses_kg = vec![40.0];
    files.extend(balance::run(&heaviest)?.files);
    Ok(Report {
        tracking,
        hit,
        scenes,
        balance,
        files,
    })
}

impl fmt::Display for Report {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "tracking")?;
        write_indented(f, &without_files(&self.tracking.to_string()))?;
        writeln!(f, "hit")?;
        write_indented(f, &without_files(&self.hit.to_string()))?;
        writeln!(f, "scenes")?;
        write_indented(f, &without_files(&self.scenes.to_string()))?;
        writeln!(f, "balance")?;
        write_indented(f, &without_files(&self.balance.to_string()))?;
        for file in &self.files {
            writeln!(f, "wrote {}", file.display())?;
        }
        Ok(())
    }
}

/// A part's text without its own `wrote …` lines (the report lists every file once).
fn without_files(text: &str) -> String {
    text.lines()
        .filter(|l| !l.starts_with("wrote "))
        .map(|l| format!("{l}\n"))
        .collect()
}

fn write_indented(f: &mut fmt::Formatter<'_>, text: &str) -> fmt::Result {
    for line in text.lines() {
        writeln!(f, "  {line}")?;
    }
    Ok(())
}
