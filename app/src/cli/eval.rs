//! `pliant eval ...`: the project's measured evaluations.

use std::path::PathBuf;

use pliant_eval::{
    EvalAvatar, InputTiming, Methods, balance, hit, matrix, report, scenes, tracking,
};
use pliant_sim::SimConfig;

use super::inspect::load_avatar_arg;
use super::output::{CliError, print_fields, print_report};
use crate::api::K_STIFF_RANGE;

/// Arguments of `pliant eval`.
#[derive(Debug, clap::Args)]
pub struct EvalArgs {
    /// Which evaluation to run.
    #[command(subcommand)]
    pub which: EvalWhich,
}

/// The evaluations.
#[derive(Debug, clap::Subcommand)]
pub enum EvalWhich {
    /// The IK on the built-in scripted motions: reach errors, solve time, elbow/knee flips.
    Ik {
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// The paper's tracking test (Fig. 7–8): the right hand sweeps at 5 m/s.
    Tracking {
        /// Method, avatar, output folder, JSON.
        #[command(flatten)]
        common: CommonEvalArgs,
        /// `causal` (as the live app: a sample reaches the sim after it was taken) or
        /// `lookahead` (the paper's setting: the sample for a step's end is known before
        /// the step; an upper bound no live source reaches).
        #[arg(long, default_value = "causal")]
        input: String,
        /// Input (IK) rate, Hz; real sources deliver 30–120 Hz.
        #[arg(long, default_value_t = tracking::DEFAULT_INPUT_HZ)]
        input_hz: f64,
    },
    /// The paper's hit test (§4.4): a cube flies into the avatar under a static pose.
    Hit {
        /// Method, avatar, output folder, JSON.
        #[command(flatten)]
        common: CommonEvalArgs,
        /// Cube mass in kg; several comma-separated (e.g. `10,1`).
        #[arg(long, default_value = "10")]
        mass: String,
        /// Cube speed, m/s.
        #[arg(long, default_value_t = 4.1)]
        speed: f32,
        /// Where the cube hits: head-back, head-front, head-side, chest, back.
        #[arg(long, default_value = "head-back")]
        target: String,
        /// k_stiff of the hit avatar; several comma-separated (e.g. `1,9`).
        #[arg(long, default_value = "1")]
        kstiff: String,
    },
    /// Beyond the paper (§5): cubes of 1, 10, 20 and 40 kg at 4 m/s into the chest, the back
    /// and each side of a standing avatar; per push the steps taken, how far a standing foot
    /// slid, the root's displacement and return, the lowest head height and the floor
    /// penetration; a CSV and a contact sheet per push with `--out`.
    Balance {
        /// A `.vrm`/`.glb` file, or `default` for the built-in avatar.
        #[arg(long, default_value = "default")]
        avatar: String,
        /// Cube masses in kg, comma-separated.
        #[arg(long, default_value = "1,10,20,40")]
        mass: String,
        /// Push directions, comma-separated: chest, back, left, right.
        #[arg(long, default_value = "chest,back,left,right")]
        direction: String,
        /// Cube speed, m/s.
        #[arg(long, default_value_t = 4.0)]
        speed: f32,
        /// k_stiff of the pushed avatar.
        #[arg(long, default_value_t = 1.0)]
        kstiff: f32,
        /// Output folder, JSON, `--paper` (the paper's root: no balance layer).
        #[command(flatten)]
        output: EvalOutputArgs,
    },
    /// Every evaluation on a family of avatars: generated mannequin variants and the
    /// humanoid models of `--models` folders; one table, `failures` = cases missing a
    /// target.
    Matrix {
        /// A folder of `.vrm`/`.glb`/`.gltf` files to add (repeatable); non-humanoid files
        /// are listed as skipped.
        #[arg(long)]
        models: Vec<PathBuf>,
        /// Leave out the generated mannequin variants.
        #[arg(long)]
        no_variants: bool,
        /// Output folder, JSON, `--paper`.
        #[command(flatten)]
        output: EvalOutputArgs,
    },
    /// The paper's two-avatar scenes (§4.2) with a scripted partner: interpenetration,
    /// displacements, who wins a pull; a CSV and a contact sheet per scene.
    Scenes {
        /// A scene (high-five, slap-weak, slap-strong, handshake, pull, punch,
        /// falling-objects, brush-away, hug) or `all`.
        #[arg(long, default_value = "all")]
        scene: String,
        /// A `.vrm`/`.glb` file, or `default` for the built-in avatar (both roles).
        #[arg(long, default_value = "default")]
        avatar: String,
        /// Output folder, JSON, `--paper`.
        #[command(flatten)]
        output: EvalOutputArgs,
    },
    /// Every figure, table and summary the documentation shows, rewritten into one folder:
    /// the tracking sweep, the hit test (10 and 1 kg, k_stiff 1 and 9) and the pull,
    /// brush-away and hug scenes, on the built-in avatar.
    Report {
        /// Folder for the JSON, CSV and PNG files (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// Where an evaluation's files and report go, and which simulation it runs.
#[derive(Debug, clap::Args)]
pub struct EvalOutputArgs {
    /// Folder for the CSV, PNG and JSON files (created if missing); none are written without it.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// The paper's simulation exactly: every mechanism beyond it (the load reflex, the root
    /// feedforward, the balance) off.
    #[arg(long)]
    pub paper: bool,
}

impl EvalOutputArgs {
    /// The simulation parameters these options select.
    fn sim(&self) -> SimConfig {
        if self.paper {
            SimConfig::paper()
        } else {
            SimConfig::default()
        }
    }
}

/// Options every physics evaluation shares.
#[derive(Debug, clap::Args)]
pub struct CommonEvalArgs {
    /// `oneway`, `pd-weak`, `pd-strong`, `pliant` or `all`.
    #[arg(long, default_value = "all")]
    pub method: String,
    /// A `.vrm`/`.glb` file, or `default` for the built-in avatar.
    #[arg(long, default_value = "default")]
    pub avatar: String,
    /// Output folder, JSON, `--paper`.
    #[command(flatten)]
    pub output: EvalOutputArgs,
}

/// Runs the evaluation and prints its report.
pub fn run(args: &EvalArgs) -> Result<(), CliError> {
    match &args.which {
        EvalWhich::Ik { json } => print_fields(&pliant_eval::ik::run(), *json),
        EvalWhich::Tracking {
            common,
            input,
            input_hz,
        } => {
            let avatar = load_avatar_arg(&common.avatar).map_err(CliError::unusable)?;
            let vertices = avatar.rest_vertices_by_bone();
            let mut options = tracking::TrackingOptions::new(EvalAvatar::new(
                &avatar.skeleton,
                Some(vertices.as_slice()),
            ));
            options.methods = parse_methods(&common.method)?;
            options.out_dir = common.output.out.clone();
            options.sim = common.output.sim();
            options.input = InputTiming::parse(input).ok_or_else(|| {
                CliError::usage(format!("--input {input:?}: expected causal or lookahead"))
            })?;
            options.input_rate_hz = Some(*input_hz);
            let report = tracking::run(&options).map_err(CliError::usage)?;
            print_report(&report, common.output.json)
        }
        EvalWhich::Hit {
            common,
            mass,
            speed,
            target,
            kstiff,
        } => {
            let avatar = load_avatar_arg(&common.avatar).map_err(CliError::unusable)?;
            let vertices = avatar.rest_vertices_by_bone();
            let mut options =
                hit::HitOptions::new(EvalAvatar::new(&avatar.skeleton, Some(vertices.as_slice())));
            options.methods = parse_methods(&common.method)?;
            options.out_dir = common.output.out.clone();
            options.sim = common.output.sim();
            options.masses_kg = parse_list(mass, "--mass", 0.01..=100_000.0)?;
            options.k_stiffs = parse_list(kstiff, "--kstiff", K_STIFF_RANGE.0..=K_STIFF_RANGE.1)?;
            if !(speed.is_finite() && (0.0..=100.0).contains(speed)) {
                return Err(CliError::usage(format!(
                    "--speed {speed}: expected 0..100 m/s"
                )));
            }
            options.speed_m_s = *speed;
            options.target = hit::HitTarget::parse(target).ok_or_else(|| {
                CliError::usage(format!(
                    "--target {target:?}: expected head-back, head-front, head-side, chest or back"
                ))
            })?;
            let report = hit::run(&options).map_err(CliError::usage)?;
            print_report(&report, common.output.json)
        }
        EvalWhich::Balance {
            avatar,
            mass,
            direction,
            speed,
            kstiff,
            output,
        } => {
            let avatar = load_avatar_arg(avatar).map_err(CliError::unusable)?;
            let vertices = avatar.rest_vertices_by_bone();
            let mut options = balance::BalanceOptions::new(EvalAvatar::new(
                &avatar.skeleton,
                Some(vertices.as_slice()),
            ));
            options.out_dir = output.out.clone();
            options.sim = output.sim();
            options.masses_kg = parse_list(mass, "--mass", 0.01..=100_000.0)?;
            options.directions = direction
                .split(',')
                .map(|d| {
                    balance::PushDirection::parse(d.trim()).ok_or_else(|| {
                        CliError::usage(format!(
                            "--direction {d:?}: expected chest, back, left or right"
                        ))
                    })
                })
                .collect::<Result<_, _>>()?;
            if !(speed.is_finite() && (0.0..=100.0).contains(speed) && *speed > 0.0) {
                return Err(CliError::usage(format!(
                    "--speed {speed}: expected 0..100 m/s"
                )));
            }
            options.speed_m_s = *speed;
            if !(kstiff.is_finite() && (K_STIFF_RANGE.0..=K_STIFF_RANGE.1).contains(kstiff)) {
                return Err(CliError::usage(format!(
                    "--kstiff {kstiff}: expected {} to {}",
                    K_STIFF_RANGE.0, K_STIFF_RANGE.1
                )));
            }
            options.k_stiff = *kstiff;
            let report = balance::run(&options).map_err(CliError::usage)?;
            print_report(&report, output.json)
        }
        EvalWhich::Matrix {
            models,
            no_variants,
            output,
        } => run_matrix(models, *no_variants, output),
        EvalWhich::Scenes {
            scene,
            avatar,
            output,
        } => run_scenes(scene, avatar, output),
        EvalWhich::Report { out, json } => {
            let avatar = load_avatar_arg("default").map_err(CliError::unusable)?;
            let vertices = avatar.rest_vertices_by_bone();
            let eval_avatar = EvalAvatar::new(&avatar.skeleton, Some(vertices.as_slice()));
            let report = report::run(eval_avatar, &avatar, out).map_err(CliError::usage)?;
            print_report(&report, *json)
        }
    }
}

/// `pliant eval scenes`: the same avatar in both roles; pictures when a GPU adapter exists
/// (without one the numbers are still written and a line says the pictures were skipped).
fn run_scenes(scene: &str, avatar: &str, output: &EvalOutputArgs) -> Result<(), CliError> {
    let ids = if scene.eq_ignore_ascii_case("all") {
        scenes::SceneId::ALL.to_vec()
    } else {
        vec![scenes::SceneId::parse(scene).ok_or_else(|| {
            let names: Vec<&str> = scenes::SceneId::ALL.iter().map(|s| s.name()).collect();
            CliError::usage(format!(
                "--scene {scene:?}: expected {} or all",
                names.join(", ")
            ))
        })?]
    };
    let avatar = load_avatar_arg(avatar).map_err(CliError::unusable)?;
    let vertices = avatar.rest_vertices_by_bone();
    let mut options =
        scenes::ScenesOptions::new(EvalAvatar::new(&avatar.skeleton, Some(vertices.as_slice())));
    options.scenes = ids;
    options.sim = output.sim();
    options.models = Some([&avatar, &avatar]);
    options.out_dir = output.out.clone();
    let report = scenes::run(&options).map_err(CliError::usage)?;
    if output.json
        && let scenes::Pictures::Skipped(why) = &report.pictures
    {
        // The text report carries this line itself; with --json stdout stays pure JSON.
        eprintln!("pictures skipped: {why}");
    }
    print_report(&report, output.json)
}

/// `pliant eval matrix`.
fn run_matrix(
    models: &[PathBuf],
    no_variants: bool,
    output: &EvalOutputArgs,
) -> Result<(), CliError> {
    let mut avatars = if no_variants {
        Vec::new()
    } else {
        matrix::mannequin_family().map_err(CliError::usage)?
    };
    let mut skipped = Vec::new();
    for dir in models {
        let (found, not) = matrix::from_folder(dir).map_err(CliError::unusable)?;
        avatars.extend(found);
        skipped.extend(not);
    }
    let mut options = matrix::MatrixOptions::new(avatars);
    options.skipped = skipped;
    options.out_dir = output.out.clone();
    options.sim = output.sim();
    let report = matrix::run(&options).map_err(CliError::usage)?;
    print_report(&report, output.json)
}

fn parse_methods(name: &str) -> Result<Methods, CliError> {
    Methods::parse(name).ok_or_else(|| {
        CliError::usage(format!(
            "--method {name:?}: expected oneway, pd-weak, pd-strong, pliant or all"
        ))
    })
}

/// A comma-separated list of numbers inside `range`.
fn parse_list(
    text: &str,
    flag: &str,
    range: std::ops::RangeInclusive<f32>,
) -> Result<Vec<f32>, CliError> {
    text.split(',')
        .map(|v| {
            v.trim()
                .parse::<f32>()
                .ok()
                .filter(|x| range.contains(x))
                .ok_or_else(|| {
                    CliError::usage(format!(
                        "{flag} {text:?}: expected numbers in {}..{}, comma-separated",
                        range.start(),
                        range.end()
                    ))
                })
        })
        .collect()
}
