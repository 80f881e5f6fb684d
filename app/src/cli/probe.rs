//! `pliant probe vmc|bvh`: look at what a tracking source delivers.

use std::path::PathBuf;

use super::output::{CliError, print_report};

/// Arguments of `pliant probe`.
#[derive(Debug, clap::Args)]
pub struct ProbeArgs {
    /// Which source to probe.
    #[command(subcommand)]
    pub source: ProbeSource,
}

/// The sources `pliant probe` can look at.
#[derive(Debug, clap::Subcommand)]
pub enum ProbeSource {
    /// Listen for VMC protocol (OSC over UDP) and report what arrived.
    Vmc {
        /// UDP port to listen on.
        #[arg(long, default_value_t = 39539)]
        port: u16,
        /// How long to listen.
        #[arg(long, default_value_t = 5.0)]
        seconds: f64,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
    /// Parse a BVH file and retarget it to the default avatar.
    Bvh {
        /// The `.bvh` file.
        file: PathBuf,
        /// Metres per BVH unit (detected when omitted).
        #[arg(long)]
        scale: Option<f32>,
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// Runs the probe; a port that cannot be bound or a bad file exits with status 2.
pub fn run(args: &ProbeArgs) -> Result<(), CliError> {
    match &args.source {
        ProbeSource::Vmc {
            port,
            seconds,
            json,
        } => {
            let report = pliant_eval::probe::vmc(*port, *seconds).map_err(CliError::unusable)?;
            print_report(&report, *json)
        }
        ProbeSource::Bvh { file, scale, json } => {
            // The error names the file already.
            let report = pliant_eval::probe::bvh(file, *scale).map_err(CliError::unusable)?;
            print_report(&report, *json)
        }
    }
}
