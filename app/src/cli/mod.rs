//! The command line: `pliant [COMMAND]`. With no command the GUI starts; each subcommand is a
//! module here that turns a library report into text or JSON.

mod bench;
mod eval;
mod inspect;
mod output;
mod probe;
mod render;
mod serve;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Exit status for "the input is not usable" (bad file, no GPU adapter ...).
pub const EXIT_UNUSABLE: u8 = 2;

/// pliant: a physically reacting avatar for VTubers and VR performers.
#[derive(Debug, Parser)]
#[command(name = "pliant", version, about, long_about = None)]
pub struct Cli {
    /// What to do; without one the desktop app starts.
    #[command(subcommand)]
    pub command: Option<Command>,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Print an avatar's summary (format, bones, meshes, licence ...).
    Inspect(inspect::InspectArgs),
    /// Look at what a tracking source (VMC, BVH) delivers.
    Probe(probe::ProbeArgs),
    /// Measure whole-scene performance.
    Bench(bench::BenchArgs),
    /// Run an evaluation and report its numbers.
    Eval(eval::EvalArgs),
    /// Render one frame of the stream view to a PNG, headless.
    Render(render::RenderArgs),
    /// Run the sim, inputs and the gift API without the GUI.
    Serve(serve::ServeArgs),
}

/// Parses the command line and runs it; errors become one line on stderr.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Inspect(args)) => inspect::run(&args),
        Some(Command::Probe(args)) => probe::run(&args),
        Some(Command::Bench(args)) => bench::run(&args),
        Some(Command::Eval(args)) => eval::run(&args),
        Some(Command::Render(args)) => render::run(&args),
        Some(Command::Serve(args)) => serve::run(&args),
        None => crate::gui::run(crate::gui::GuiOptions::default()).map_err(output::CliError::from),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pliant: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
