//! The runtime that wires input → IK → sim → (render, API): the simulation runs on its own
//! named thread at its fixed rate (restarted by a supervisor if it ever crashes), live
//! inputs on their own threads, the gift API on its own tokio runtime. The UI and the
//! renderer read the newest [`Snapshot`] through a [`SnapshotCell`] and send [`Command`]s;
//! nothing here ever waits on a frame.
//!
//! # Quick start
//! ```no_run
//! use pliant_app::runtime::{Command, Runtime, RuntimeOptions};
//! use std::sync::Arc;
//! # fn main() -> anyhow::Result<()> {
//! let avatar = Arc::new(pliant_avatar::Avatar::builtin_default()?);
//! let runtime = Runtime::start(RuntimeOptions::demo(avatar))?;
//! runtime.send(Command::ClearGifts);
//! if let Some(snapshot) = runtime.snapshot() {
//!     println!("{} avatars, {} objects", snapshot.avatars.len(), snapshot.stats.objects);
//! }
//! # Ok(()) }
//! ```

mod command;
mod expressions;
mod gifts;
mod headless;
mod latency;
mod performer;
mod scene;
mod sim_loop;
mod snapshot;
mod source;
mod supervisor;

pub use command::{Command, FallingObject, Playback, Slot};
pub use headless::{AvatarChoice, HeadlessServer, ServeOptions, UnusableAvatar, serve_headless};
pub use latency::LatencyProbe;
pub use scene::{ScenePreset, SubjectMotion};
pub use snapshot::{
    AvatarView, GiftView, PlaybackView, RuntimeStats, Snapshot, SnapshotCell, SourceView,
    blend_poses,
};

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::sync::{Arc, PoisonError};
use std::thread::JoinHandle;
use std::time::Instant;

use anyhow::Context as _;
use pliant_avatar::Avatar;
use pliant_input::SourceClock;
use pliant_sim::{Controller, SimConfig, World, WorldConfig};

use crate::api::{
    ApiConfig, ApiHandles, ApiServer, DEFAULT_COMMAND_QUEUE, GiftCatalogue, SharedCatalogue,
};
use crate::settings::{AvatarSettings, Settings, SourceSetting};
use expressions::Expressions;
use gifts::GiftQueue;
use performer::Performer;
use sim_loop::SimLoop;
use source::InputSource;

/// Something the runtime wants the user to know (shown in the status line).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Notice {
    /// Something worked.
    Info(String),
    /// Something failed (a file, a port, ...).
    Error(String),
}

/// How to start the runtime.
#[derive(Clone, Debug)]
pub struct RuntimeOptions {
    /// The first performer's avatar.
    pub avatar: Arc<Avatar>,
    /// Its settings (source, controller, physics).
    pub avatar_settings: AvatarSettings,
    /// A second performer, if any.
    pub second: Option<(Arc<Avatar>, AvatarSettings)>,
    /// Show a ONEWAY twin beside each performer.
    pub compare: bool,
    /// Physics rate, Hz.
    pub sim_rate_hz: f32,
    /// Cap on live gift objects.
    pub object_cap: u32,
    /// User gift items to add to the catalogue.
    pub user_items: Vec<crate::api::UserItemSpec>,
    /// The gift API, or `None` for no servers.
    pub api: Option<ApiConfig>,
    /// VMC sender target.
    pub vmc_out: Option<SocketAddr>,
    /// Automatic blinking.
    pub auto_blink: bool,
}

impl RuntimeOptions {
    /// The first-run demo: the avatar waving under PLIANT beside its ONEWAY twin, the API
    /// on its default ports.
    pub fn demo(avatar: Arc<Avatar>) -> Self {
        RuntimeOptions::from_settings(&Settings::default(), avatar)
    }

    /// Options from saved settings (the avatar file itself is loaded by the caller).
    pub fn from_settings(settings: &Settings, avatar: Arc<Avatar>) -> Self {
        RuntimeOptions {
            avatar,
            avatar_settings: settings.avatar.clone(),
            second: None,
            compare: settings.compare,
            sim_rate_hz: settings.sim_rate_hz,
            object_cap: settings.gifts.object_cap,
            user_items: settings.gifts.user_items.clone(),
            api: Some(settings.api.clone()),
            vmc_out: if settings.vmc_out_enabled {
                settings.vmc_out.parse().ok()
            } else {
                None
            },
            auto_blink: settings.auto_blink,
        }
    }
}

/// The running runtime. Dropping it stops the sim thread and the API servers.
pub struct Runtime {
    commands: Sender<Command>,
    cell: SnapshotCell,
    notices: Receiver<Notice>,
    handles: ApiHandles,
    server: Option<ApiServer>,
    api_error: Option<String>,
    clock: SourceClock,
    probe: Arc<LatencyProbe>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    health: supervisor::HealthCell,
}

impl std::fmt::Debug for Runtime {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Runtime")
            .field("api", &self.server.as_ref().map(ApiServer::http_addr))
            .finish_non_exhaustive()
    }
}

/// Makes a performer, falling back to the rest pose when its source cannot open (the
/// error is returned for a notice).
#[expect(
    clippy::too_many_arguments,
    reason = "a slot is made from all its parts once"
)]
pub(crate) fn new_performer(
    slot: usize,
    avatar: Arc<Avatar>,
    generation: u64,
    setting: SourceSetting,
    controller: Controller,
    sim: SimConfig,
    k_from_trigger: bool,
    auto_blink: bool,
    clock: SourceClock,
    now_s: f64,
) -> (Performer, Option<String>) {
    let (source, setting, error) = match InputSource::open(&setting, &avatar.skeleton, clock, now_s)
    {
        Ok(source) => (source, setting, None),
        Err(e) => (InputSource::Idle, SourceSetting::Idle, Some(e)),
    };
    let expressions = Expressions::new(auto_blink, now_s, 0x5eed + slot as u64);
    let performer = Performer::new(
        slot,
        avatar,
        generation,
        source,
        setting,
        controller,
        sim,
        k_from_trigger,
        expressions,
    );
    (performer, error)
}

impl Runtime {
    /// Builds the world, starts the API servers (a failure to bind is reported, not fatal:
    /// the app works without them) and the sim thread `pliant-sim`.
    pub fn start(options: RuntimeOptions) -> anyhow::Result<Runtime> {
        let clock = SourceClock::start();
        let (notices_tx, notices) = channel();
        let mut catalogue = GiftCatalogue::builtin().context("building the gift catalogue")?;
        for spec in &options.user_items {
            if let Err(e) = catalogue.add_user_item(spec) {
                let _ = notices_tx.send(Notice::Error(format!("gift {}: {e}", spec.name)));
            }
        }
        let catalogue: SharedCatalogue = catalogue.into_shared();
        let (handles, api_end) = ApiHandles::link(Arc::clone(&catalogue), DEFAULT_COMMAND_QUEUE);
        let (server, api_error) = match options.api.clone() {
            Some(config) => match ApiServer::start(config, handles.clone()) {
                Ok(server) => (Some(server), None),
                Err(e) => {
                    let text = format!("gift API not started: {e}");
                    let _ = notices_tx.send(Notice::Error(text.clone()));
                    (None, Some(text))
                }
            },
            None => (None, None),
        };

        let world_config = WorldConfig {
            rate_hz: options.sim_rate_hz,
            max_gifts: (options.object_cap as usize).max(200),
            ..WorldConfig::default()
        };
        let world = World::new(world_config.clone());
        let now_s = clock.now();
        let mut performers = Vec::new();
        let mut errors = Vec::new();
        let mut slots = vec![(Arc::clone(&options.avatar), options.avatar_settings.clone())];
        slots.extend(options.second.clone());
        for (slot, (avatar, settings)) in slots.into_iter().enumerate() {
            let (p, error) = new_performer(
                slot,
                avatar,
                slot as u64,
                settings.source,
                settings.controller,
                settings.sim,
                settings.k_from_trigger,
                options.auto_blink,
                clock,
                now_s,
            );
            errors.extend(error);
            performers.push(p);
        }
        let (commands, command_rx) = channel();
        let probe = Arc::new(LatencyProbe::default());
        let cell = SnapshotCell::default();
        let mut sim = SimLoop {
            world,
            performers,
            compare: options.compare,
            gifts: GiftQueue::new(options.object_cap, 0x9e37_79b9),
            api: api_end,
            catalogue,
            commands: command_rx,
            cell: cell.clone(),
            notices: notices_tx.clone(),
            clock,
            probe: Arc::clone(&probe),
            vmc_out: None,
            vmc_last_sent_s: f64::NEG_INFINITY,
            auto_blink: options.auto_blink,
            generation: 16,
            seq: 0,
            stats: RuntimeStats::default(),
            latency: latency::Smoothed::default(),
            rate_window: (Instant::now(), 0, 0.0),
            scene: None,
            world_config,
            previous_avatars: Vec::new(),
            avatar_paths: std::iter::once(options.avatar_settings.path.clone())
                .chain(options.second.iter().map(|(_, s)| s.path.clone()))
                .collect(),
            crashes: (0, None),
        };
        for e in errors {
            let _ = notices_tx.send(Notice::Error(e));
        }
        sim.relayout();
        if options.vmc_out.is_some() {
            let _ = sim.apply(Command::SetVmcOutput(options.vmc_out));
        }
        // Publish once before the thread starts so readers never see "nothing yet".
        let _ = sim.step();
        let stop = Arc::new(AtomicBool::new(false));
        let health = supervisor::HealthCell::default();
        let thread = std::thread::Builder::new()
            .name("pliant-sim".into())
            .spawn({
                let stop = Arc::clone(&stop);
                let health = health.clone();
                move || supervisor::supervise(sim, &stop, &health)
            })
            .context("starting the sim thread")?;
        Ok(Runtime {
            commands,
            cell,
            notices,
            handles,
            server,
            api_error,
            clock,
            probe,
            stop,
            thread: Some(thread),
            health,
        })
    }

    /// Whether the simulation runs, is being restarted after a crash, or gave up.
    pub fn sim_health(&self) -> crate::api::SimHealth {
        self.health.get()
    }

    /// After the sim was restarted on other avatars than the ones that crashed: each
    /// slot's avatar file now in use (`None` = built-in), once, so the app can stop
    /// remembering the file that crashed.
    pub fn take_restarted_avatars(&self) -> Option<Vec<Option<std::path::PathBuf>>> {
        self.health.take_restarted_with()
    }

    /// Sends a command; it takes effect before the next step.
    pub fn send(&self, command: Command) {
        if self.commands.send(command).is_err() {
            tracing::warn!("the sim thread has stopped; command dropped");
        }
    }

    /// The newest snapshot.
    pub fn snapshot(&self) -> Option<Arc<Snapshot>> {
        self.cell.latest()
    }

    /// The handoff cell (for a window that reads snapshots on its own).
    pub fn snapshot_cell(&self) -> SnapshotCell {
        self.cell.clone()
    }

    /// Messages since the last call.
    pub fn drain_notices(&self) -> Vec<Notice> {
        self.notices.try_iter().collect()
    }

    /// The clock tracking samples are stamped with.
    pub fn clock(&self) -> SourceClock {
        self.clock
    }

    /// Where drawn frames report their latency.
    pub fn latency_probe(&self) -> Arc<LatencyProbe> {
        Arc::clone(&self.probe)
    }

    /// The gift API server, if it runs.
    pub fn api(&self) -> Option<&ApiServer> {
        self.server.as_ref()
    }

    /// Why the API is not running, if it failed to start.
    pub fn api_error(&self) -> Option<&str> {
        self.api_error.as_deref()
    }

    /// The API's handles (catalogue, state).
    pub fn api_handles(&self) -> &ApiHandles {
        &self.handles
    }

    /// The shared gift catalogue.
    pub fn catalogue(&self) -> SharedCatalogue {
        Arc::clone(&self.handles.catalogue)
    }

    /// Restarts the API servers with a new configuration (ports, token, cooldowns).
    pub fn restart_api(&mut self, config: Option<ApiConfig>) -> Result<(), String> {
        if let Some(old) = self.server.take() {
            old.shutdown();
        }
        self.api_error = None;
        let Some(config) = config else {
            return Ok(());
        };
        match ApiServer::start(config, self.handles.clone()) {
            Ok(server) => {
                self.server = Some(server);
                Ok(())
            }
            Err(e) => {
                let text = format!("gift API not started: {e}");
                self.api_error = Some(text.clone());
                Err(text)
            }
        }
    }

    /// Adds a user item to the catalogue (the API lists it at once).
    pub fn add_user_item(&self, spec: &crate::api::UserItemSpec) -> Result<String, String> {
        let mut catalogue = self
            .handles
            .catalogue
            .write()
            .unwrap_or_else(PoisonError::into_inner);
        catalogue
            .add_user_item(spec)
            .map(|item| item.id.clone())
            .map_err(|e| e.to_string())
    }

    /// Stops the sim thread and the servers.
    pub fn shutdown(mut self) {
        self.stop_and_join();
    }

    fn stop_and_join(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        let _ = self.commands.send(Command::Shutdown);
        if let Some(thread) = self.thread.take()
            && thread.join().is_err()
        {
            tracing::error!("the sim thread panicked");
        }
        if let Some(server) = self.server.take() {
            server.shutdown();
        }
    }
}

impl Drop for Runtime {
    fn drop(&mut self) {
        self.stop_and_join();
    }
}

/// Loads an avatar file, or the built-in one for `None`, as a readable error.
pub fn load_avatar(path: Option<&std::path::Path>) -> Result<Arc<Avatar>, String> {
    match path {
        None => Avatar::builtin_default()
            .map(Arc::new)
            .map_err(|e| format!("the built-in avatar failed to load: {e}")),
        Some(path) => Avatar::load(path)
            .map(Arc::new)
            .map_err(|e| format!("cannot load {}: {e}", path.display())),
    }
}

/// The file name part of a path, for messages.
pub fn file_label(path: &std::path::Path) -> String {
    path.file_name().map_or_else(
        || path.display().to_string(),
        |n| n.to_string_lossy().into_owned(),
    )
}
