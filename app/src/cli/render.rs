//! `pliant render`: one stream-view frame to a PNG, with no window.

use std::path::PathBuf;

use pliant_avatar::{Avatar, Pose};
use pliant_ik::{BodySolver, SolverConfig, motions::Motion};
use pliant_render::{Background, CameraFraming, RenderError, offscreen};

use super::inspect::load_avatar_arg;
use super::output::CliError;
use crate::api::K_STIFF_RANGE;

/// Arguments of `pliant render`.
#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// A `.vrm`/`.glb` file, or `default` for the built-in avatar.
    #[arg(long, default_value = "default")]
    pub avatar: String,
    /// `rest`, or `demo:T` for the built-in demo motion (a wave, solved by our IK) at T seconds.
    #[arg(long, default_value = "rest")]
    pub pose: String,
    /// Output size, `WIDTHxHEIGHT`.
    #[arg(long, default_value = "1920x1080")]
    pub size: String,
    /// `transparent` or a chroma key colour `#RRGGBB`.
    #[arg(long, default_value = "transparent")]
    pub background: String,
    /// k_stiff shown by the meter (1..9); the meter is hidden without it.
    #[arg(long)]
    pub meter: Option<f32>,
    /// Camera framing: `full`, `upper` or `face`.
    #[arg(long, default_value = "full")]
    pub camera: String,
    /// Where to write the PNG.
    #[arg(long)]
    pub out: PathBuf,
}

/// Renders and writes the PNG; no GPU adapter or a bad avatar exits with status 2.
pub fn run(args: &RenderArgs) -> Result<(), CliError> {
    let (width, height) = parse_size(&args.size).ok_or_else(|| {
        CliError::usage(format!(
            "--size {:?}: expected WIDTHxHEIGHT, e.g. 1280x720",
            args.size
        ))
    })?;
    let background = Background::parse(&args.background)
        .filter(|b| *b != Background::Image)
        .ok_or_else(|| {
            CliError::usage(format!(
                "--background {:?}: expected transparent or #RRGGBB",
                args.background
            ))
        })?;
    let framing = CameraFraming::from_name(&args.camera).ok_or_else(|| {
        CliError::usage(format!(
            "--camera {:?}: expected full, upper or face",
            args.camera
        ))
    })?;
    if let Some(k) = args
        .meter
        .filter(|k| !(K_STIFF_RANGE.0..=K_STIFF_RANGE.1).contains(k))
    {
        return Err(CliError::usage(format!(
            "--meter {k}: k_stiff runs from 1 to 9"
        )));
    }
    let avatar = load_avatar_arg(&args.avatar).map_err(CliError::unusable)?;
    let pose = parse_pose(&args.pose, &avatar)?;
    let request = offscreen::RenderRequest {
        width,
        height,
        background,
        meter_k: args.meter,
        framing,
        node_world: Some(avatar.node_world_matrices(&pose)),
        ..Default::default()
    };
    let image = offscreen::render_png(&avatar, &request).map_err(|e| match e {
        RenderError::NoAdapter => CliError::unusable(e),
        other => CliError::usage(other),
    })?;
    image
        .save(&args.out)
        .map_err(|e| CliError::usage(format!("{}: {e}", args.out.display())))
}

/// `WIDTHxHEIGHT`, each 16..=8192.
pub(super) fn parse_size(text: &str) -> Option<(u32, u32)> {
    let (w, h) = text.split_once(['x', 'X'])?;
    let w: u32 = w.trim().parse().ok()?;
    let h: u32 = h.trim().parse().ok()?;
    ((16..=8192).contains(&w) && (16..=8192).contains(&h)).then_some((w, h))
}

/// `rest`, or `demo:T`: the wave motion solved by the IK from 0 to T at 60 Hz (so the
/// solver's state — heading, planted feet — is what a live run would have at T).
fn parse_pose(text: &str, avatar: &Avatar) -> Result<Pose, CliError> {
    if text == "rest" {
        return Ok(avatar.skeleton.rest_pose());
    }
    let bad = || CliError::usage(format!("--pose {text:?}: expected rest or demo:SECONDS"));
    let t: f64 = text
        .strip_prefix("demo:")
        .and_then(|t| t.parse().ok())
        .filter(|t: &f64| t.is_finite() && *t >= 0.0)
        .ok_or_else(bad)?;
    let motion = Motion::Wave;
    let t = t.min(motion.duration_s());
    let mut solver = BodySolver::new(&avatar.skeleton, SolverConfig::default());
    let steps = (t * 60.0).ceil() as usize;
    let mut pose = avatar.skeleton.rest_pose();
    for i in 0..=steps {
        let time = (i as f64 / 60.0).min(t);
        pose = solver
            .solve(time, &motion.targets(&avatar.skeleton, time))
            .pose;
    }
    Ok(pose)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_and_reject_nonsense() {
        assert_eq!(parse_size("1280x720"), Some((1280, 720)));
        assert_eq!(parse_size("640X360"), Some((640, 360)));
        assert_eq!(parse_size("0x720"), None);
        assert_eq!(parse_size("wide"), None);
        assert_eq!(parse_size("99999x10"), None);
    }
}
