//! The sim thread: a fixed-rate loop that, each step, applies waiting commands (the one
//! place every [`Command`] takes effect), reads the inputs, spawns due gifts, steps the
//! physics, reports hits, and publishes a snapshot and the API state. It never waits on
//! the UI, the renderer or the API: commands and API requests arrive through channels it
//! drains without blocking.
//!
//! The loop only sequences its parts, each of which owns its state: the [`Stage`] (the
//! performers), the [`GiftDirector`], the [`LiveScene`] while one plays, the [`VmcOutput`]
//! and the [`StatsPublisher`].

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use std::sync::Arc;

use pliant_avatar::Avatar;
use pliant_input::SourceClock;
use pliant_sim::{World, WorldConfig};

use super::collab_session::CollabSession;
use super::command::{Command, ScenePreset};
use super::gift_director::GiftDirector;
use super::notice::{Notice, Notices};
use super::scene::LiveScene;
use super::stage::{AvatarSource, Stage, StageChange};
use super::stats_publisher::{StatsPublisher, StepOutput};
use super::vmc_output::VmcOutput;
use crate::api::{ApiCommand, RuntimeEnd, SimHealth};
use crate::settings::SourceSetting;
use pliant_input::collab::{CollabLink, Role};

/// When the sim is this far behind its schedule it skips ahead instead of catching up.
const MAX_BEHIND: Duration = Duration::from_millis(100);

/// The channels the sim thread reads and writes.
pub(crate) struct SimChannels {
    /// Commands from the UI, hotkeys and the command line.
    pub commands: Receiver<Command>,
    /// The API's end: its requests in, hits and state out.
    pub api: RuntimeEnd,
    /// Messages for the status line.
    pub notices: Notices,
}

/// Everything the sim thread owns.
pub(crate) struct SimLoop {
    world: World,
    /// How the world was made, so the supervisor can make it again after a crash.
    world_config: WorldConfig,
    clock: SourceClock,
    stage: Stage,
    gifts: GiftDirector,
    /// The §4.2 scene preset being played.
    scene: Option<LiveScene>,
    /// The two-PC collab, host or guest, while one runs.
    collab: Option<CollabSession>,
    vmc: VmcOutput,
    publisher: StatsPublisher,
    channels: SimChannels,
}

impl SimLoop {
    /// A loop over a fresh world made from `world_config`, with the stage laid out.
    pub(crate) fn new(
        world_config: WorldConfig,
        clock: SourceClock,
        stage: Stage,
        gifts: GiftDirector,
        publisher: StatsPublisher,
        channels: SimChannels,
    ) -> Self {
        let mut sim = SimLoop {
            world: World::new(world_config.clone()),
            world_config,
            clock,
            stage,
            gifts,
            scene: None,
            collab: None,
            vmc: VmcOutput::off(),
            publisher,
            channels,
        };
        sim.relayout();
        sim
    }

    /// Where the loop tells the user things.
    pub(crate) fn notices(&self) -> &Notices {
        &self.channels.notices
    }

    /// Runs until `stop` is set or a [`Command::Shutdown`] arrives. A panic in a step
    /// unwinds out of here to the supervisor (`supervisor.rs`), which rebuilds the world.
    pub(crate) fn run(&mut self, stop: &AtomicBool) {
        let dt = Duration::from_secs_f32(self.world.dt());
        let mut next = Instant::now();
        while !stop.load(Ordering::Relaxed) {
            let started = Instant::now();
            if self.step().is_break() {
                break;
            }
            let took = started.elapsed();
            self.publisher
                .note_step_time(took, self.world.stats().steps);
            next += dt;
            let now = Instant::now();
            if next > now {
                std::thread::sleep(next - now);
            } else if now - next > MAX_BEHIND {
                // Far behind (a stalled machine): drop the backlog rather than snowball.
                next = now;
                self.publisher.note_late_resync();
            }
        }
        self.stage.stop_recordings();
    }

    /// One full step; `Break` when asked to shut down.
    pub(crate) fn step(&mut self) -> ControlFlow<()> {
        while let Ok(command) = self.channels.commands.try_recv() {
            self.apply(command)?;
        }
        while let Some(command) = self.channels.api.try_next_command() {
            self.apply(Command::Api(command))?;
        }
        let now_s = self.clock.now();
        if let Some(collab) = &mut self.collab {
            collab.before_drive(&mut self.stage);
        }
        self.stage.drive(&mut self.world, now_s);
        self.drive_scene();
        self.gifts
            .spawn_due(&mut self.world, &self.stage, &self.channels.notices);
        self.world.step();
        self.stage.read_back(&self.world);
        if let Some(scene) = &mut self.scene {
            scene.read_back(&self.world);
        }
        let hits = self.gifts.report_hits(
            &mut self.world,
            &mut self.stage,
            &self.channels.api,
            self.clock.now(),
        );
        self.publisher.note_hits(hits);
        self.vmc.send(&self.world, &self.stage);
        self.publish(now_s);
        ControlFlow::Continue(())
    }

    /// Applies one command. The only place the simulation's state changes from outside.
    pub(crate) fn apply(&mut self, command: Command) -> ControlFlow<()> {
        let notices = &self.channels.notices;
        match command {
            Command::Shutdown => return ControlFlow::Break(()),
            Command::CrashForTest => panic!("crash injected by Command::CrashForTest"),
            Command::PlayScene(_)
            | Command::Throw(_)
            | Command::Shove
            | Command::Api(ApiCommand::Scene(_))
                if self.is_guest() =>
            {
                notices.error(
                    "this pliant is a collab guest: scenes and gifts play on the host".to_owned(),
                );
            }
            Command::Api(
                ApiCommand::Throw(_) | ApiCommand::Barrage(_) | ApiCommand::ActivateTrigger { .. },
            ) if self.is_guest() => {
                notices.error("this pliant is a collab guest: throw gifts on the host".to_owned());
            }
            Command::PlayScene(preset) => self.play_scene(preset),
            Command::Shove => self.shove(),
            Command::StopScene => self.stop_scene(),
            Command::SetVmcOutput(target) => self.vmc.set_target(target, &self.stage, notices),
            Command::StartCollab(link) => self.start_collab(link),
            Command::StopCollab => {
                if self.collab.take().is_some() {
                    // The guest's slot lets go of the link (its thread ends with it).
                    let now_s = self.clock.now();
                    for p in self.stage.performers_mut() {
                        if p.source.is_collab() {
                            let _ = p.set_source(SourceSetting::Idle, self.clock, now_s);
                        }
                    }
                    self.channels.notices.info("collab ended".to_owned());
                    self.relayout();
                }
            }
            Command::Api(ApiCommand::Avatar(control)) => {
                for command in Command::from_avatar_control(control) {
                    self.apply(command)?;
                }
            }
            Command::Api(ApiCommand::Scene(order)) => {
                self.apply(Command::from_scene_order(order))?
            }
            command @ (Command::Throw(_)
            | Command::Api(_)
            | Command::ClearGifts
            | Command::SetObjectCap(_)
            | Command::DropObject(_)) => {
                self.gifts
                    .apply(command, &mut self.world, &self.stage, notices);
            }
            command => {
                let change = self
                    .stage
                    .apply(command, &mut self.world, self.clock, notices);
                if let StageChange::Relayout(then) = change {
                    self.relayout();
                    if let Some(text) = then {
                        self.channels.notices.info(text);
                    }
                }
            }
        }
        ControlFlow::Continue(())
    }

    /// Lays the stage out again; a playing scene owns the stage, so any change of it ends
    /// the scene. A collab guest keeps no bodies: the host simulates them.
    fn relayout(&mut self) {
        self.drop_scene();
        self.stage.relayout(&mut self.world, &self.channels.notices);
        if self.is_guest() {
            self.stage.remove_bodies(&mut self.world);
            self.world.clear_gifts();
        }
    }

    fn is_guest(&self) -> bool {
        self.collab
            .as_ref()
            .is_some_and(|c| c.role() == Role::Guest)
    }

    /// Hosts or joins over `link`. A host makes sure slot 1 exists for the guest.
    fn start_collab(&mut self, link: Arc<CollabLink>) {
        let role = link.role();
        let local = link.local_addr();
        self.collab = Some(CollabSession::new(link, &self.channels.notices));
        if role == Role::Host && self.stage.performers().len() < 2 {
            match Avatar::builtin_default() {
                Ok(avatar) => {
                    let add = Command::SetAvatar {
                        slot: 1,
                        avatar: Arc::new(avatar),
                        path: None,
                    };
                    let _ = self.apply(add);
                }
                Err(e) => self
                    .channels
                    .notices
                    .error(format!("cannot add the guest's avatar: {e}")),
            }
        }
        self.relayout();
        let text = match (role, local) {
            (Role::Host, Some(addr)) => format!("hosting a collab on {addr}"),
            (Role::Host, None) => "hosting a collab".to_owned(),
            (Role::Guest, _) => "joined a collab: your avatar is simulated by the host".to_owned(),
        };
        self.channels.notices.info(text);
    }

    /// Starts a preset on a cleared stage. Errors come back as notices and the stage is
    /// put back.
    fn play_scene(&mut self, preset: ScenePreset) {
        self.drop_scene();
        self.stage.remove_bodies(&mut self.world);
        let title = preset.scene.title();
        match LiveScene::start(preset, &mut self.world, self.stage.performers_mut()) {
            Ok(scene) => {
                self.scene = Some(scene);
                self.channels
                    .notices
                    .send(Notice::Info(format!("playing the scene: {title}")));
            }
            Err(e) => {
                self.channels
                    .notices
                    .send(Notice::Error(format!("cannot play {title}: {e}")));
                self.relayout();
            }
        }
    }

    /// Throws the shove at the subject: the scene's while one plays, else the first
    /// performer's body.
    fn shove(&mut self) {
        let subject = match &self.scene {
            Some(scene) => Some(scene.subject()),
            None => self.stage.lead_body().map(|b| b.id),
        };
        let Some(subject) = subject else {
            self.channels
                .notices
                .error("cannot shove: no avatar in slot 0".to_owned());
            return;
        };
        let _ = self
            .gifts
            .shove(subject, &mut self.world, &self.channels.notices);
    }

    /// Stops the preset and puts the usual stage back.
    fn stop_scene(&mut self) {
        if self.scene.is_some() {
            self.relayout();
        }
    }

    /// Removes the scene's springs, gifts and bodies (the stage is not rebuilt).
    fn drop_scene(&mut self) {
        if let Some(scene) = self.scene.take() {
            scene.finish(&mut self.world, self.stage.performers_mut());
        }
    }

    /// Before a step: the scene's entrance or script; a failing script ends the scene.
    fn drive_scene(&mut self) {
        let Some(scene) = &mut self.scene else {
            return;
        };
        match scene.drive(&mut self.world) {
            Ok(spawned) => {
                for gift in spawned {
                    self.gifts.adopt_scene_gift(gift, &self.world);
                }
            }
            Err(e) => {
                self.channels.notices.send(Notice::Error(e.to_string()));
                self.stop_scene();
            }
        }
    }

    fn publish(&mut self, now_s: f64) {
        let mut avatars = self.stage.views(&self.world, now_s);
        if let Some(scene) = &self.scene {
            avatars.extend(scene.views(&self.world, self.stage.performers()));
        }
        let mut gifts = self.gifts.views(&self.world);
        if let Some(collab) = &mut self.collab {
            collab.after_step(&self.world, &self.stage, &avatars, &gifts);
            if let Some((remote_avatars, remote_gifts)) =
                collab.remote_views(&self.stage, self.gifts.catalogue(), now_s)
            {
                avatars = remote_avatars;
                gifts = remote_gifts;
            }
        }
        let output = StepOutput {
            avatars,
            gifts,
            compare: self.stage.compare(),
            newest_sample_s: self.stage.newest_sample_s(),
            queued: self.gifts.queued(&self.stage),
            object_cap: self.gifts.cap(),
            vmc_out: self.vmc.target_label(),
            scene: self.scene.as_ref().map(|s| s.name().to_owned()),
            collab: self.collab.as_ref().map(|c| c.link().status()),
        };
        self.publisher
            .publish(&self.world, output, now_s, &mut self.channels.api);
    }

    /// Counts a crash; returns how many there were.
    pub(crate) fn note_crash(&mut self, why: &str) -> u32 {
        self.publisher.note_crash(why)
    }

    /// The avatars to restart with after a first crash.
    pub(crate) fn restart_avatars(&self) -> Vec<AvatarSource> {
        self.stage.restart_avatars()
    }

    /// Publishes the last state with `health` in it.
    pub(crate) fn publish_health(&mut self, health: SimHealth) {
        self.publisher
            .publish_health(&mut self.channels.api, health);
    }

    /// A fresh world with `avatars` in the performers' slots, keeping each slot's setup;
    /// returns the avatars' names for the notice.
    pub(crate) fn rebuild(&mut self, avatars: Vec<AvatarSource>) -> String {
        self.scene = None;
        // The link (and the guest it talks to) outlives a crash of the world.
        self.world = World::new(self.world_config.clone());
        self.gifts.reset();
        let names = self
            .stage
            .reopen(avatars, self.clock, &self.channels.notices);
        self.relayout();
        // The new world counts steps from zero.
        self.publisher.restart_rate();
        names.join(" and ")
    }

    /// After giving up: drops every command until shutdown, so senders never block.
    pub(crate) fn idle_until_shutdown(&mut self, stop: &AtomicBool) {
        while !stop.load(Ordering::Relaxed) {
            match self
                .channels
                .commands
                .recv_timeout(Duration::from_millis(100))
            {
                Ok(Command::Shutdown) | Err(RecvTimeoutError::Disconnected) => return,
                Ok(_) | Err(RecvTimeoutError::Timeout) => {}
            }
            while self.channels.api.try_next_command().is_some() {}
        }
    }
}
