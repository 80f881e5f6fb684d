//! `pliant inspect <FILE|default> [--json]`.

use std::path::PathBuf;

use pliant_avatar::{Avatar, LoadError};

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

/// Why an `--avatar` argument gave no avatar.
#[derive(Debug, thiserror::Error)]
pub enum AvatarArgError {
    /// The built-in avatar did not load (a broken build).
    #[error("built-in avatar: {0}")]
    Builtin(#[source] LoadError),
    /// The file could not be read or is not a usable avatar.
    #[error("{}: {source}", path.display())]
    File {
        /// The file named on the command line.
        path: PathBuf,
        /// What was wrong with it.
        #[source]
        source: LoadError,
    },
}

/// Loads `default` (the built-in avatar) or a file path, as every `--avatar` option does.
pub fn load_avatar_arg(arg: &str) -> Result<Avatar, AvatarArgError> {
    if arg == "default" {
        return Avatar::builtin_default().map_err(AvatarArgError::Builtin);
    }
    let path = PathBuf::from(arg);
    Avatar::load(&path).map_err(|source| AvatarArgError::File { path, source })
}
