//! `pliant`: the desktop app and its command-line tools. Thin: parses the command line and
//! hands over to `pliant_app::cli`.

fn main() -> std::process::ExitCode {
    pliant_app::cli::main()
}
