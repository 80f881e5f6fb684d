//! The command line: `pliant [COMMAND]`. With no command the GUI starts; each subcommand is a
//! module here that turns a library report into text or JSON.

mod inspect;
mod output;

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
}

/// Parses the command line and runs it; errors become one line on stderr.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Some(Command::Inspect(args)) => inspect::run(&args),
        None => Err(output::CliError::usage(
            "the desktop app is not built yet; run `pliant --help` for the tools",
        )),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("pliant: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
