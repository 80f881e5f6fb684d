//! `pliant serve --headless`: sim, inputs and the gift API with no window.

use std::net::{SocketAddr, ToSocketAddrs};
use std::path::PathBuf;

use pliant_input::vmc::BoneSpace;

use crate::runtime::{AvatarChoice, CollabChoice, ServeOptions, UnusableAvatar, serve_headless};

use super::output::CliError;
use crate::settings::{Settings, VmcOutTarget};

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
    /// Open the T.I.T.S. socket to the LAN without a token (T.I.T.S. clients cannot send
    /// one): anyone on the network can throw; rate limits stay on.
    #[arg(long)]
    pub tits_lan: bool,
    /// Send the simulated avatar over VMC to HOST:PORT (without a value 127.0.0.1:39539,
    /// where VSeeFace, Warudo, VNyan and VMagicMirror listen).
    #[arg(
        long,
        value_name = "HOST:PORT",
        num_args = 0..=1,
        default_missing_value = "127.0.0.1:39539"
    )]
    pub vmc_out: Option<String>,
    /// Send VRM 1.0 bones in the normalized rig instead of the file's own rest.
    #[arg(long, requires = "vmc_out")]
    pub vmc_out_normalized: bool,
    /// Host a two-PC collab on this UDP port: a guest's performer joins this scene as the
    /// second avatar, and the simulated scene is sent back to it.
    #[arg(long, value_name = "PORT", conflicts_with = "collab_join")]
    pub collab_host: Option<u16>,
    /// Join the collab hosted at HOST:PORT: this performer is simulated there, and the
    /// host's scene is shown here.
    #[arg(long, value_name = "HOST:PORT")]
    pub collab_join: Option<String>,
    /// Host the collab for other PCs (every interface, not only 127.0.0.1); needs a token.
    #[arg(long, requires = "collab_host")]
    pub collab_lan: bool,
    /// The collab token a host requires (default: the API token) and a guest presents.
    #[arg(long, value_name = "TOKEN")]
    pub collab_token: Option<String>,
}

/// The settings file with the T.I.T.S. socket's LAN mode on, when `--tits-lan` asks for it
/// (`None` lets the server read the file itself).
fn lan_settings(tits_lan: bool) -> Result<Option<Settings>, CliError> {
    if !tits_lan {
        return Ok(None);
    }
    let mut settings = match Settings::default_path() {
        Some(path) => Settings::load(&path)
            .map_err(|e| CliError::from(anyhow::Error::from(e).context("reading the settings")))?,
        None => Settings::default(),
    };
    settings.api.tits_lan = true;
    Ok(Some(settings))
}

/// The `--vmc-out` target, the host name resolved.
fn vmc_out_target(args: &ServeArgs) -> Result<Option<VmcOutTarget>, CliError> {
    let Some(text) = &args.vmc_out else {
        return Ok(None);
    };
    let addr: Option<SocketAddr> = text
        .to_socket_addrs()
        .map_err(|e| CliError::usage(format!("--vmc-out {text}: {e} (expected HOST:PORT)")))?
        .next();
    let addr = addr.ok_or_else(|| CliError::usage(format!("--vmc-out {text}: no address")))?;
    let bones = if args.vmc_out_normalized {
        BoneSpace::Normalized
    } else {
        BoneSpace::FileRest
    };
    Ok(Some(VmcOutTarget { addr, bones }))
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
        vmc_out: vmc_out_target(args)?,
        collab: match (args.collab_host, &args.collab_join) {
            (Some(port), _) => Some(CollabChoice::Host {
                port,
                lan: args.collab_lan,
            }),
            (None, Some(host)) => Some(CollabChoice::Join(host.clone())),
            (None, None) => None,
        },
        collab_token: args.collab_token.clone(),
        settings: lan_settings(args.tits_lan)?,
        ..ServeOptions::default()
    })
    .map_err(|e| match e.downcast_ref::<UnusableAvatar>() {
        Some(unusable) => CliError::unusable(unusable),
        None => CliError::from(e),
    })
}
