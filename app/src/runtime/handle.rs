//! The runtime's handle, owned by the UI thread (or the headless server): it starts the gift
//! API and the sim thread, sends [`Command`]s, reads the newest [`Snapshot`] and drains the
//! [`Notice`]s. Dropping it stops the sim thread and the servers.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender, channel};
use std::thread::JoinHandle;

use anyhow::Context as _;
use pliant_avatar::Avatar;
use pliant_input::SourceClock;
use pliant_sim::WorldConfig;

use super::command::Command;
use super::gift_director::GiftDirector;
use super::latency::LatencyProbe;
use super::notice::{Notice, Notices};
use super::performer::{Performer, SlotSetup};
use super::sim_loop::{SimChannels, SimLoop};
use super::snapshot::{Snapshot, SnapshotCell};
use super::stage::Stage;
use super::stats_publisher::StatsPublisher;
use super::supervisor;
use crate::api::{
    ApiConfig, ApiError, ApiHandles, ApiServer, CatalogueError, DEFAULT_COMMAND_QUEUE,
    GiftCatalogue, SharedCatalogue, SimHealth, UserItemSpec,
};
use crate::settings::{AvatarSettings, Settings, VmcOutTarget};
use crate::sync::RwLockExt as _;

/// The gift API's servers could not start (the app works on without them).
#[derive(Debug, thiserror::Error)]
#[error("gift API not started: {0}")]
pub struct ApiNotStarted(#[source] pub ApiError);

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
    pub user_items: Vec<UserItemSpec>,
    /// The gift API, or `None` for no servers.
    pub api: Option<ApiConfig>,
    /// VMC sender target.
    pub vmc_out: Option<VmcOutTarget>,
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
                settings.vmc_out_target().ok()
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

impl Runtime {
    /// Builds the world, starts the API servers (a failure to bind is reported, not fatal:
    /// the app works without them) and the sim thread `pliant-sim`.
    pub fn start(options: RuntimeOptions) -> anyhow::Result<Runtime> {
        let clock = SourceClock::start();
        let (notices_tx, notices) = channel();
        let notices_tx = Notices::new(notices_tx);
        let catalogue = open_catalogue(&options.user_items, &notices_tx)?;
        let (handles, api_end) = ApiHandles::link(Arc::clone(&catalogue), DEFAULT_COMMAND_QUEUE);
        let (server, api_error) = match options.api.clone() {
            Some(config) => match ApiServer::start(config, handles.clone()) {
                Ok(server) => (Some(server), None),
                Err(e) => {
                    let text = ApiNotStarted(e).to_string();
                    notices_tx.send(Notice::Error(text.clone()));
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
        let stage = open_stage(&options, clock, &notices_tx);
        let (commands, command_rx) = channel();
        let probe = Arc::new(LatencyProbe::default());
        let cell = SnapshotCell::default();
        let mut sim = SimLoop::new(
            world_config,
            clock,
            stage,
            GiftDirector::new(options.object_cap, catalogue),
            StatsPublisher::new(cell.clone(), clock, Arc::clone(&probe)),
            SimChannels {
                commands: command_rx,
                api: api_end,
                notices: notices_tx,
            },
        );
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
    pub fn sim_health(&self) -> SimHealth {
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
    pub fn restart_api(&mut self, config: Option<ApiConfig>) -> Result<(), ApiNotStarted> {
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
                let error = ApiNotStarted(e);
                self.api_error = Some(error.to_string());
                Err(error)
            }
        }
    }

    /// Adds a user item to the catalogue (the API lists it at once); returns its id.
    pub fn add_user_item(&self, spec: &UserItemSpec) -> Result<String, CatalogueError> {
        let mut catalogue = self.handles.catalogue.write_unpoisoned();
        catalogue.add_user_item(spec).map(|item| item.id.clone())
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

/// The built-in gift catalogue with the user's items (an item that cannot be made is a
/// notice).
fn open_catalogue(
    user_items: &[UserItemSpec],
    notices: &Notices,
) -> anyhow::Result<SharedCatalogue> {
    let mut catalogue = GiftCatalogue::builtin().context("building the gift catalogue")?;
    for spec in user_items {
        if let Err(e) = catalogue.add_user_item(spec) {
            notices.send(Notice::Error(format!("gift {}: {e}", spec.name)));
        }
    }
    Ok(catalogue.into_shared())
}

/// The performers the options name, their sources opened (a source that cannot open is a
/// notice and leaves its slot idle).
fn open_stage(options: &RuntimeOptions, clock: SourceClock, notices: &Notices) -> Stage {
    let now_s = clock.now();
    let mut slots = vec![(Arc::clone(&options.avatar), options.avatar_settings.clone())];
    slots.extend(options.second.clone());
    let mut performers = Vec::new();
    let mut errors = Vec::new();
    for (slot, (avatar, settings)) in slots.into_iter().enumerate() {
        let setup = SlotSetup {
            source: settings.source,
            controller: settings.controller,
            sim: settings.sim,
            k_from_trigger: settings.k_from_trigger,
        };
        let (p, error) = Performer::open(
            slot,
            avatar,
            slot as u64,
            setup,
            options.auto_blink,
            clock,
            now_s,
        );
        errors.extend(error);
        performers.push(p);
    }
    for e in errors {
        notices.send(Notice::Error(e.to_string()));
    }
    let avatar_paths = std::iter::once(options.avatar_settings.path.clone())
        .chain(options.second.iter().map(|(_, s)| s.path.clone()))
        .collect();
    Stage::new(
        performers,
        options.compare,
        options.auto_blink,
        avatar_paths,
    )
}
