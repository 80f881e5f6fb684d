//! `pliant bench sim [--json]`: whole-scene physics numbers (the micro-benches are criterion's,
//! in `sim/benches/`).

use super::output::{CliError, print_report};

/// Arguments of `pliant bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// What to measure.
    #[command(subcommand)]
    pub target: BenchTarget,
}

/// What `pliant bench` can measure.
#[derive(Debug, clap::Subcommand)]
pub enum BenchTarget {
    /// The dual simulation: µs per physics step (default avatar, PLIANT, 10 s arm motion,
    /// balance off), µs per step while the balance holds a pushed avatar beside the same
    /// push with the balance off, and the real-time factor of a 2-avatar + 100-gift scene.
    Sim {
        /// Print JSON instead of text.
        #[arg(long)]
        json: bool,
    },
}

/// Runs the benchmark and prints its report.
pub fn run(args: &BenchArgs) -> Result<(), CliError> {
    match args.target {
        BenchTarget::Sim { json } => {
            let report = pliant_eval::bench::run(&pliant_eval::bench::BenchOptions::default());
            print_report(&report, json)
        }
    }
}
