//! `pliant serve --headless`: sim, inputs and the gift API with no window.

use std::path::PathBuf;

use crate::runtime::{AvatarChoice, ServeOptions, UnusableAvatar, serve_headless};

use super::output::CliError;

/// Arguments of `pliant serve`.
#[derive(Debug, clap::Args)]
pub struct ServeArgs {
    /// Run without any window (the only mode so far; required so a future windowed server
    /// mode stays possible).
    #[arg(long, required = true)]
    pub headless: bool,
    /// A `.vrm`/`.glb` file, or `default` for the built-in avatar.
    #[arg(long, default_value = "default")]
    pub avatar: String,
    /// HTTP API port (default 8787).
    #[arg(long)]
    pub http_port: Option<u16>,
    /// T.I.T.S.-compatible WebSocket port (default 42069).
    #[arg(long)]
    pub tits_port: Option<u16>,
    /// Listen for VMC on this port instead of playing the demo motion.
    #[arg(long)]
    pub vmc_port: Option<u16>,
    /// Accept VMC from other machines (listen on every interface, not only 127.0.0.1).
    #[arg(long)]
    pub vmc_lan: bool,
}

/// Runs until the process is stopped.
pub fn run(args: &ServeArgs) -> Result<(), CliError> {
    let avatar = if args.avatar == "default" {
        AvatarChoice::Default
    } else {
        AvatarChoice::File(PathBuf::from(&args.avatar))
    };
    serve_headless(ServeOptions {
        avatar,
        http_port: args.http_port,
        tits_port: args.tits_port,
        vmc_port: args.vmc_port,
        vmc_lan: args.vmc_lan,
        ..ServeOptions::default()
    })
    .map_err(|e| match e.downcast_ref::<UnusableAvatar>() {
        Some(unusable) => CliError::unusable(unusable),
        None => CliError::from(e),
    })
}
