//! `pliant inspect <FILE|default> [--json]`.

use std::path::PathBuf;

use pliant_avatar::Avatar;

use super::output::{CliError, print_report};

/// Arguments of `pliant inspect`.
#[derive(Debug, clap::Args)]
pub struct InspectArgs {
    /// A `.vrm`, `.glb` or `.gltf` file, or `default` for the built-in avatar.
    pub file: String,
    /// Print JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Loads the avatar and prints its summary; an unusable file exits with status 2.
pub fn run(args: &InspectArgs) -> Result<(), CliError> {
    let avatar = load_avatar_arg(&args.file).map_err(CliError::unusable)?;
    print_report(&avatar.summary(), args.json)
}

/// Loads `default` (the built-in avatar) or a file path, as every `--avatar` option does.
pub fn load_avatar_arg(arg: &str) -> Result<Avatar, String> {
    if arg == "default" {
        return Avatar::builtin_default().map_err(|e| format!("built-in avatar: {e}"));
    }
    let path = PathBuf::from(arg);
    Avatar::load(&path).map_err(|e| format!("{}: {e}", path.display()))
}
