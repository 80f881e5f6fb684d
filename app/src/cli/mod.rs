//! The command line: `pliant [COMMAND]`. With no command the GUI starts; each subcommand is a
//! module here that turns a library report into text or JSON.

mod bench;
mod eval;
mod gui;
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
#[command(
    name = "pliant",
    version,
    about,
    long_about = None,
    args_conflicts_with_subcommands = true
)]
pub struct Cli {
    /// What to do; without one the desktop app starts.
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The desktop app's options (only without a subcommand).
    #[command(flatten)]
    pub gui: gui::GuiArgs,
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

/// Parses the command line, installs logging and runs it; errors become one line on stderr.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    // The app and the server log to a file beside the settings too; one-shot tools only to
    // stderr, so they never touch the user's config folder.
    let log_file = match &cli.command {
        None => cli
            .gui
            .settings
            .clone()
            .or_else(crate::settings::Settings::default_path),
        Some(Command::Serve(_)) => crate::settings::Settings::default_path(),
        Some(_) => None,
    }
    .map(|settings| crate::logging::log_path_beside(&settings));
    crate::logging::init(log_file.as_deref());
    let result = match cli.command {
        Some(Command::Inspect(args)) => inspect::run(&args),
        Some(Command::Probe(args)) => probe::run(&args),
        Some(Command::Bench(args)) => bench::run(&args),
        Some(Command::Eval(args)) => eval::run(&args),
        Some(Command::Render(args)) => render::run(&args),
        Some(Command::Serve(args)) => serve::run(&args),
        None => cli
            .gui
            .options()
            .and_then(|options| crate::gui::run(options).map_err(output::CliError::from)),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pliant: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
