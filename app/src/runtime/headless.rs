//! `pliant serve --headless`: the sim, the inputs and the gift API with no window (tests, or
//! a streaming PC that renders elsewhere through the VMC sender).

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context as _;

use super::avatar_file::load_avatar;
use super::command::Command;
use super::handle::{Runtime, RuntimeOptions};
use super::notice::Notice;
use crate::settings::{
    Settings, SourceSetting, VmcOutTarget, check_not_own_input, is_this_host, vmc_input_port,
};
use pliant_input::collab::CollabLink;

/// The avatar given to the headless server cannot be used (the CLI exits with status 2).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UnusableAvatar(pub String);

/// Which avatar the headless server simulates.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub enum AvatarChoice {
    /// The built-in default avatar.
    #[default]
    Default,
    /// A VRM / glTF file.
    File(PathBuf),
}

impl AvatarChoice {
    /// `default` → [`AvatarChoice::Default`], anything else a file path (the CLI's
    /// `--avatar FILE|default`).
    pub fn parse(text: &str) -> Self {
        if text.eq_ignore_ascii_case("default") {
            AvatarChoice::Default
        } else {
            AvatarChoice::File(PathBuf::from(text))
        }
    }
}

/// A two-PC collab for the headless server to host or join.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum CollabChoice {
    /// Host on this UDP port (0: any free one), on 127.0.0.1, or on every interface with
    /// `lan` (which needs a token).
    Host {
        /// The port.
        port: u16,
        /// Listen beyond this PC.
        lan: bool,
    },
    /// Join the host at `HOST:PORT`.
    Join(String),
}

/// Options of the headless server (clap-free; the CLI maps its flags onto these).
#[derive(Clone, Debug)]
pub struct ServeOptions {
    /// The avatar.
    pub avatar: AvatarChoice,
    /// HTTP port (`None` = the settings' or 8787; 0 = any free port).
    pub http_port: Option<u16>,
    /// T.I.T.S. port (`None` = the settings' or 42069; 0 = any free port).
    pub tits_port: Option<u16>,
    /// Listen for VMC on this port instead of playing the demo motion.
    pub vmc_port: Option<u16>,
    /// Listen for VMC on every network interface, not only `127.0.0.1`.
    pub vmc_lan: bool,
    /// Send the simulated avatar to this VMC receiver (overrides the settings' sender).
    pub vmc_out: Option<VmcOutTarget>,
    /// Settings to start from (defaults when `None`; `serve_headless` then reads the
    /// user's settings file if there is one).
    pub settings: Option<Settings>,
    /// Stop after this long (`None` = run until the process ends).
    pub run_for: Option<Duration>,
    /// Host or join a collab.
    pub collab: Option<CollabChoice>,
    /// The collab token: a host requires it of its guest (default: the API token), a
    /// guest presents it.
    pub collab_token: Option<String>,
}

impl Default for ServeOptions {
    fn default() -> Self {
        ServeOptions {
            avatar: AvatarChoice::Default,
            http_port: None,
            tits_port: None,
            vmc_port: None,
            vmc_lan: false,
            vmc_out: None,
            settings: None,
            run_for: None,
            collab: None,
            collab_token: None,
        }
    }
}

/// A running headless server.
#[derive(Debug)]
pub struct HeadlessServer {
    runtime: Runtime,
    /// Where the collab socket is bound, when one runs.
    collab_addr: Option<SocketAddr>,
}

impl HeadlessServer {
    /// Loads the avatar and starts the runtime with the API. Fails when the avatar cannot
    /// be loaded or the API cannot bind (headless without its API is pointless).
    pub fn start(options: &ServeOptions) -> anyhow::Result<HeadlessServer> {
        let settings = options.settings.clone().unwrap_or_default();
        let path = match &options.avatar {
            AvatarChoice::Default => None,
            AvatarChoice::File(path) => Some(path.as_path()),
        };
        let avatar = load_avatar(path).map_err(|e| UnusableAvatar(e.to_string()))?;
        let mut runtime_options = RuntimeOptions::from_settings(&settings, avatar);
        // No one watches a headless ONEWAY twin.
        runtime_options.compare = false;
        if let Some(port) = options.vmc_port {
            runtime_options.avatar_settings.source = SourceSetting::Vmc {
                port,
                lan: options.vmc_lan,
            };
        }
        if let Some(target) = options.vmc_out {
            let ports = vmc_input_port(&runtime_options.avatar_settings.source);
            check_not_own_input(target.addr, is_this_host(target.addr.ip()), ports)?;
            runtime_options.vmc_out = Some(target);
        }
        let mut api = settings.api.clone();
        if let Some(port) = options.http_port {
            api.http_port = port;
        }
        if let Some(port) = options.tits_port {
            api.tits_port = port;
        }
        runtime_options.api = Some(api);
        let runtime = Runtime::start(runtime_options).context("starting the runtime")?;
        if let Some(error) = runtime.api_error() {
            anyhow::bail!("{error}");
        }
        let mut collab_addr = None;
        if let Some(choice) = &options.collab {
            let token = options.collab_token.clone().or(settings.api.token.clone());
            let link = choice.open(token, &avatar_name(&options.avatar), runtime.clock())?;
            collab_addr = link.local_addr();
            runtime.send(Command::StartCollab(Arc::new(link)));
        }
        Ok(HeadlessServer {
            runtime,
            collab_addr,
        })
    }

    /// The runtime (send commands, read snapshots).
    pub fn runtime(&self) -> &Runtime {
        &self.runtime
    }

    /// Where the HTTP API listens.
    pub fn http_addr(&self) -> Option<SocketAddr> {
        self.runtime.api().map(|s| s.http_addr())
    }

    /// Where the T.I.T.S.-compatible API listens.
    pub fn tits_addr(&self) -> Option<SocketAddr> {
        self.runtime.api().and_then(|s| s.tits_addr())
    }

    /// Where the collab socket is bound (host: where guests join), when one runs.
    pub fn collab_addr(&self) -> Option<SocketAddr> {
        self.collab_addr
    }

    /// Stops everything.
    pub fn shutdown(self) {
        self.runtime.shutdown();
    }
}

impl CollabChoice {
    /// Opens the link this choice names: a host requires `token` of its guest (and cannot
    /// host beyond loopback without one), a guest presents it and introduces itself as
    /// `name`.
    pub fn open(
        &self,
        token: Option<String>,
        name: &str,
        clock: pliant_input::SourceClock,
    ) -> anyhow::Result<CollabLink> {
        match self {
            CollabChoice::Host { port, lan } => {
                let ip = if *lan {
                    IpAddr::V4(Ipv4Addr::UNSPECIFIED)
                } else {
                    IpAddr::V4(Ipv4Addr::LOCALHOST)
                };
                CollabLink::host(SocketAddr::new(ip, *port), token, clock)
                    .context("hosting the collab")
            }
            CollabChoice::Join(host) => {
                CollabLink::join(host, token, name.to_owned(), clock).context("joining the collab")
            }
        }
    }
}

/// The name a guest introduces itself with.
fn avatar_name(choice: &AvatarChoice) -> String {
    match choice {
        AvatarChoice::Default => "default".into(),
        AvatarChoice::File(path) => path
            .file_stem()
            .map_or_else(|| "guest".into(), |s| s.to_string_lossy().into_owned()),
    }
}

/// Runs the headless server until `options.run_for` passes (or forever), logging notices.
pub fn serve_headless(options: ServeOptions) -> anyhow::Result<()> {
    let mut options = options;
    if options.settings.is_none() {
        options.settings = Settings::default_path()
            .map(|path| Settings::load(&path))
            .transpose()
            .context("reading the settings")?;
    }
    let server = HeadlessServer::start(&options)?;
    if let Some(api) = server.runtime().api() {
        tracing::info!(
            "gift API on http://{} (viewer page {})",
            api.http_addr(),
            api.viewer_url()
        );
        eprintln!("pliant: serving the gift API on http://{}", api.http_addr());
        if let Some(tits) = api.tits_addr() {
            eprintln!("pliant: T.I.T.S.-compatible API on ws://{tits}/websocket");
        }
        if let Some(token) = api.token() {
            eprintln!("pliant: API token {token}");
        }
    }
    match (&options.collab, server.collab_addr()) {
        (Some(CollabChoice::Host { .. }), Some(addr)) => {
            eprintln!("pliant: hosting a collab on udp://{addr}");
        }
        (Some(CollabChoice::Join(host)), _) => {
            eprintln!("pliant: joining the collab at udp://{host}");
        }
        _ => {}
    }
    if let Some(target) = options.vmc_out {
        eprintln!(
            "pliant: sending VMC to {} (bones: {})",
            target.addr,
            target.bones.as_str()
        );
    }
    let started = std::time::Instant::now();
    let mut watch = crate::source_watch::SourceWatch::default();
    loop {
        if let Some(snapshot) = server.runtime().snapshot() {
            watch.observe_snapshot(&snapshot);
        }
        for notice in server.runtime().drain_notices() {
            match notice {
                Notice::Info(text) => tracing::info!("{text}"),
                Notice::Error(text) => tracing::warn!("{text}"),
            }
        }
        if options
            .run_for
            .is_some_and(|limit| started.elapsed() >= limit)
        {
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    server.shutdown();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn avatar_choice_parses_default_and_paths() {
        assert_eq!(AvatarChoice::parse("Default"), AvatarChoice::Default);
        assert_eq!(
            AvatarChoice::parse("me.vrm"),
            AvatarChoice::File(PathBuf::from("me.vrm"))
        );
    }
}
