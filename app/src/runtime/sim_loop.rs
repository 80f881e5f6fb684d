//! The sim thread: a fixed-rate loop that, each step, applies waiting commands (the one
//! place every [`Command`] takes effect), reads the inputs, spawns due gifts, steps the
//! physics, reports hits, and publishes a [`Snapshot`] and the API state. It never waits on
//! the UI, the renderer or the API: commands and API requests arrive through channels it
//! drains without blocking.

use std::collections::HashSet;
use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, Sender};
use std::sync::{Arc, PoisonError};
use std::time::{Duration, Instant};

use glam::Vec3;
use pliant_avatar::HumanoidBone;
use pliant_input::SourceClock;
use pliant_input::vmc::VmcSender;
use pliant_sim::{Controller, GiftId, World, WorldConfig};

use super::command::{Command, FallingObject};
use super::gifts::GiftQueue;
use super::latency::{LatencyProbe, Smoothed};
use super::performer::{K_RANGE, Performer};
use super::snapshot::{GiftView, RuntimeStats, Snapshot, SnapshotCell};
use super::{Notice, new_performer};
use crate::api::{
    ApiCommand, ApiState, AvatarStatus, GiftItem, HitEvent, RuntimeEnd, SharedCatalogue, ThrowFrom,
    ThrowOrder,
};
use crate::settings::SourceSetting;

/// Space between avatars on the stage, m.
const SPACING_M: f32 = 1.1;
/// When the sim is this far behind its schedule it skips ahead instead of catching up.
const MAX_BEHIND: Duration = Duration::from_millis(100);
/// A drawn frame's latency report counts for this long.
const FRAME_REPORT_FRESH_S: f64 = 0.5;
/// VMC output rate, Hz.
const VMC_OUT_HZ: f64 = 60.0;

/// Everything the sim thread owns.
pub(crate) struct SimLoop {
    pub(crate) world: World,
    pub(crate) performers: Vec<Performer>,
    pub(crate) compare: bool,
    pub(crate) gifts: GiftQueue,
    pub(crate) api: RuntimeEnd,
    pub(crate) catalogue: SharedCatalogue,
    pub(crate) commands: Receiver<Command>,
    pub(crate) cell: SnapshotCell,
    pub(crate) notices: Sender<Notice>,
    pub(crate) clock: SourceClock,
    pub(crate) probe: Arc<LatencyProbe>,
    pub(crate) vmc_out: Option<VmcSender>,
    pub(crate) vmc_last_sent_s: f64,
    pub(crate) auto_blink: bool,
    pub(crate) generation: u64,
    pub(crate) seq: u64,
    pub(crate) stats: RuntimeStats,
    pub(crate) latency: Smoothed,
    pub(crate) rate_window: (Instant, u64, f32),
    /// The §4.2 scene preset being played (see `scene.rs`).
    pub(crate) scene: Option<super::scene::LiveScene>,
    /// How the world was made, so the supervisor can make it again after a crash.
    pub(crate) world_config: WorldConfig,
    /// The avatars before the last avatar change: what a crash right after a change falls
    /// back to.
    pub(crate) previous_avatars: Vec<(Arc<pliant_avatar::Avatar>, Option<std::path::PathBuf>)>,
    /// Where each slot's avatar came from (`None` = built-in).
    pub(crate) avatar_paths: Vec<Option<std::path::PathBuf>>,
    /// Crashes so far and the last one's reason, for `/api/state`.
    pub(crate) crashes: (u32, Option<String>),
}

impl SimLoop {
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
            self.note_step_time(took);
            next += dt;
            let now = Instant::now();
            if next > now {
                std::thread::sleep(next - now);
            } else if now - next > MAX_BEHIND {
                // Far behind (a stalled machine): drop the backlog rather than snowball.
                next = now;
                self.stats.late_resyncs += 1;
            }
        }
        for performer in &mut self.performers {
            let _ = performer.stop_recording();
        }
    }

    /// One full step; `Break` when asked to shut down.
    pub(crate) fn step(&mut self) -> ControlFlow<()> {
        while let Ok(command) = self.commands.try_recv() {
            self.apply(command)?;
        }
        while let Some(command) = self.api.try_next_command() {
            self.apply(Command::Api(command))?;
        }
        let now_s = self.clock.now();
        for performer in &mut self.performers {
            performer.drive(&mut self.world, now_s);
        }
        self.drive_scene();
        self.spawn_due_gifts();
        self.world.step();
        for performer in &mut self.performers {
            performer.read_back(&self.world);
        }
        self.read_back_scene();
        self.report_hits();
        self.send_vmc();
        self.publish(now_s);
        ControlFlow::Continue(())
    }

    fn notice(&self, notice: Notice) {
        // The receiver may be gone (headless without a UI): nobody to tell.
        let _ = self.notices.send(notice);
    }

    fn error(&self, text: impl Into<String>) {
        let text = text.into();
        tracing::warn!("{text}");
        self.notice(Notice::Error(text));
    }

    fn info(&self, text: impl Into<String>) {
        self.notice(Notice::Info(text.into()));
    }

    /// Applies one command. The only place the simulation's state changes from outside.
    pub(crate) fn apply(&mut self, command: Command) -> ControlFlow<()> {
        match command {
            Command::SetController(slot, controller) => self.set_controller(slot, controller),
            Command::ToggleMethod => {
                if let Some(p) = self.performers.first() {
                    let next = if p.controller == Controller::Oneway {
                        Controller::Pliant
                    } else {
                        Controller::Oneway
                    };
                    self.set_controller(0, next);
                }
            }
            Command::SetCompare(compare) => {
                if self.compare != compare {
                    self.compare = compare;
                    self.relayout();
                }
            }
            Command::SetKStiff(slot, k) => {
                if let Some(p) = self.performers.get_mut(slot)
                    && k.is_finite()
                {
                    p.k_manual = k.clamp(K_RANGE.0, K_RANGE.1);
                    p.k_from_trigger = false;
                    p.k_stiff = p.k_manual;
                }
            }
            Command::NudgeKStiff(slot, delta) => {
                if let Some(p) = self.performers.get_mut(slot)
                    && delta.is_finite()
                {
                    // From the value in force (two nudges before a step add up).
                    let base = if p.k_from_trigger {
                        p.k_stiff
                    } else {
                        p.k_manual
                    };
                    p.k_manual = (base + delta).clamp(K_RANGE.0, K_RANGE.1);
                    p.k_from_trigger = false;
                    p.k_stiff = p.k_manual;
                }
            }
            Command::SetKFromTrigger(slot, on) => {
                if let Some(p) = self.performers.get_mut(slot) {
                    p.k_from_trigger = on;
                }
            }
            Command::SetPhysics(slot, sim) => {
                if let Some(p) = self.performers.get_mut(slot) {
                    p.k_manual = sim.k_stiff.clamp(K_RANGE.0, K_RANGE.1);
                    p.sim = *sim;
                    self.relayout();
                }
            }
            Command::SetAvatar { slot, avatar, path } => self.set_avatar(slot, avatar, path),
            Command::RemoveSecondAvatar => {
                if self.performers.len() > 1 {
                    let mut gone = self.performers.remove(1);
                    gone.remove_bodies(&mut self.world);
                    self.avatar_paths.truncate(1);
                    self.relayout();
                }
            }
            Command::SetSource(slot, setting) => {
                let now_s = self.clock.now();
                let clock = self.clock;
                if let Some(p) = self.performers.get_mut(slot)
                    && let Err(e) = p.set_source(setting, clock, now_s)
                {
                    self.error(e);
                }
            }
            Command::Playback(slot, action) => {
                if let Some(playback) = self
                    .performers
                    .get_mut(slot)
                    .and_then(|p| p.source.playback_mut())
                {
                    playback.control(action);
                }
            }
            Command::Calibrate(slot) => {
                if let Some(p) = self.performers.get_mut(slot) {
                    match p.calibrate() {
                        Ok(scale) => self.info(format!("calibrated: performer scale {scale:.3}")),
                        Err(e) => self.error(format!("calibration failed: {e}")),
                    }
                }
            }
            Command::StartRecording(slot, path) => {
                if let Some(p) = self.performers.get_mut(slot) {
                    match p.start_recording(&path) {
                        Ok(()) => self.info(format!("recording to {}", path.display())),
                        Err(e) => self.error(e),
                    }
                }
            }
            Command::StopRecording(slot) => {
                if let Some(p) = self.performers.get_mut(slot) {
                    match p.stop_recording() {
                        Ok(frames) => self.info(format!("recorded {frames} frames")),
                        Err(e) => self.error(format!("recording failed: {e}")),
                    }
                }
            }
            Command::Throw(order) => {
                let accepted = self.enqueue(&order);
                if accepted < order.count {
                    self.info(format!(
                        "{} of {} gifts fit under the cap of {}",
                        accepted, order.count, self.gifts.cap
                    ));
                }
            }
            Command::Api(ApiCommand::Clear) | Command::ClearGifts => {
                self.world.clear_gifts();
                self.gifts.clear();
            }
            Command::Api(api) => {
                for order in api.orders() {
                    self.enqueue(order);
                }
            }
            Command::SetObjectCap(cap) => {
                self.gifts.cap = cap.max(1);
                self.trim_to_cap();
            }
            Command::DropObject(kind) => self.drop_object(kind),
            Command::PlayScene(preset) => self.play_scene(preset),
            Command::StopScene => self.stop_scene(),
            Command::SetVmcOutput(target) => self.set_vmc_output(target),
            Command::SetAutoBlink(on) => {
                self.auto_blink = on;
                for p in &mut self.performers {
                    p.expressions.auto_blink = on;
                }
            }
            Command::ToggleExpression(slot, name) => {
                if let Some(p) = self.performers.get_mut(slot) {
                    p.expressions.toggle(&name);
                }
            }
            Command::Shutdown => return ControlFlow::Break(()),
            Command::CrashForTest => panic!("crash injected by Command::CrashForTest"),
        }
        ControlFlow::Continue(())
    }

    fn set_controller(&mut self, slot: usize, controller: Controller) {
        let Some(p) = self.performers.get_mut(slot) else {
            return;
        };
        p.controller = controller;
        for body in p.bodies.iter().filter(|b| !b.twin) {
            if let Err(e) = self.world.set_controller(body.id, controller) {
                tracing::warn!("cannot switch controller: {e}");
            }
        }
    }

    fn set_avatar(
        &mut self,
        slot: usize,
        avatar: Arc<pliant_avatar::Avatar>,
        path: Option<std::path::PathBuf>,
    ) {
        self.generation += 1;
        let now_s = self.clock.now();
        self.avatar_paths.resize(self.performers.len(), None);
        self.previous_avatars = self
            .performers
            .iter()
            .zip(&self.avatar_paths)
            .map(|(p, path)| (Arc::clone(&p.avatar), path.clone()))
            .collect();
        match self.avatar_paths.get_mut(slot) {
            Some(slot_path) => *slot_path = path.clone(),
            None => self.avatar_paths.push(path.clone()),
        }
        if let Some(old) = self.performers.get_mut(slot) {
            old.remove_bodies(&mut self.world);
            let setting = old.source_setting.clone();
            let (controller, sim, k_from_trigger) =
                (old.controller, old.sim.clone(), old.k_from_trigger);
            let (p, error) = new_performer(
                slot,
                avatar,
                self.generation,
                setting,
                controller,
                sim,
                k_from_trigger,
                self.auto_blink,
                self.clock,
                now_s,
            );
            self.performers[slot] = p;
            if let Some(e) = error {
                self.error(e);
            }
        } else if slot == self.performers.len() {
            let (p, error) = new_performer(
                slot,
                avatar,
                self.generation,
                SourceSetting::Scripted {
                    motion: pliant_ik::motions::Motion::HeadTurn,
                },
                Controller::Pliant,
                pliant_sim::SimConfig::default(),
                true,
                self.auto_blink,
                self.clock,
                now_s,
            );
            self.performers.push(p);
            if let Some(e) = error {
                self.error(e);
            }
        } else {
            self.error(format!("no avatar slot {slot}"));
            return;
        }
        self.relayout();
        let name = self.performers[slot].name.clone();
        match path {
            Some(path) => self.info(format!("loaded {name} from {}", path.display())),
            None => self.info(format!("loaded {name}")),
        }
    }

    /// Removes every body and adds them again at their stage places: left to right, each
    /// performer's ONEWAY twin (in compare mode) then the performer.
    pub(crate) fn relayout(&mut self) {
        // A playing scene owns the stage; any change of it ends the scene.
        self.drop_scene();
        for p in &mut self.performers {
            p.remove_bodies(&mut self.world);
        }
        let per = if self.compare { 2 } else { 1 };
        let total = self.performers.len() * per;
        let x_of = |i: usize| (i as f32 - 0.5 * (total as f32 - 1.0)) * SPACING_M;
        let mut errors = Vec::new();
        for (k, p) in self.performers.iter_mut().enumerate() {
            let first = k * per;
            let placements: Vec<Vec3> = if self.compare {
                // Main on the right of its twin.
                vec![Vec3::X * x_of(first + 1), Vec3::X * x_of(first)]
            } else {
                vec![Vec3::X * x_of(first)]
            };
            if let Err(e) = p.add_bodies(&mut self.world, &placements, self.compare) {
                errors.push(e);
            }
        }
        for e in errors {
            self.error(e);
        }
    }

    fn bodies_per_throw(&self) -> u32 {
        self.performers
            .iter()
            .map(|p| p.bodies.len() as u32)
            .sum::<u32>()
            .max(1)
    }

    fn enqueue(&mut self, order: &ThrowOrder) -> u32 {
        let live = self.world.stats().live_gifts as u32;
        let per = self.bodies_per_throw();
        let now = self.world.time();
        self.gifts.enqueue(order, now, live, per)
    }

    fn live_gift_ids(&self) -> HashSet<GiftId> {
        self.world.gifts().iter().map(|g| g.id).collect()
    }

    fn trim_to_cap(&mut self) {
        let live = self.live_gift_ids();
        while let Some(oldest) = self.gifts.over_cap(|id| live.contains(&id)) {
            self.world.remove_gift(oldest);
            if self.world.stats().live_gifts < self.gifts.cap as usize {
                break;
            }
        }
    }

    /// Spawns `item` at every body from `from`, aimed at `target`.
    fn spawn_everywhere(&mut self, item: &Arc<GiftItem>, target: HumanoidBone, from: ThrowFrom) {
        let targets: Vec<Vec3> = self
            .performers
            .iter()
            .flat_map(|p| p.bodies.iter().map(move |b| p.bone_in_world(b, target)))
            .collect();
        let from = self.gifts.resolve_from(from);
        for target_in_world in targets {
            let live = self.live_gift_ids();
            if let Some(oldest) = self.gifts.over_cap(|id| live.contains(&id)) {
                self.world.remove_gift(oldest);
            }
            let spec = self.gifts.spec_for(item, target_in_world, from);
            match self.world.spawn_gift(spec) {
                Ok(id) => self.gifts.spawned(id, Arc::clone(item)),
                Err(e) => self.error(format!("cannot spawn {}: {e}", item.name)),
            }
        }
    }

    fn spawn_due_gifts(&mut self) {
        let now = self.world.time();
        for throw in self.gifts.take_due(now) {
            self.spawn_everywhere(&throw.item, throw.target, throw.from);
        }
    }

    fn drop_object(&mut self, kind: FallingObject) {
        let catalogue = self
            .catalogue
            .read()
            .unwrap_or_else(PoisonError::into_inner);
        let (base, mass_kg, size_m, name) = match kind {
            FallingObject::Weight10Kg => ("weight-10t", 10.0, 0.3, "10 kg weight"),
            FallingObject::Ball1Kg => ("ball", 1.0, 0.22, "1 kg ball"),
            FallingObject::Cube3Kg => ("box", 3.0, 0.25, "3 kg cube"),
        };
        let Some(item) = catalogue.find_item(base).map(|i| {
            let mut item = GiftItem::clone(i);
            item.mass_kg = mass_kg;
            item.size_m = size_m;
            item.name = name.into();
            Arc::new(item)
        }) else {
            return;
        };
        drop(catalogue);
        self.spawn_everywhere(&item, HumanoidBone::Head, ThrowFrom::Above);
    }

    fn set_vmc_output(&mut self, target: Option<std::net::SocketAddr>) {
        self.vmc_out = None;
        self.stats.vmc_out = None;
        let (Some(target), Some(p)) = (target, self.performers.first()) else {
            return;
        };
        match VmcSender::new(target, p.avatar.skeleton.clone()) {
            Ok(sender) => {
                self.stats.vmc_out = Some(target.to_string());
                self.vmc_out = Some(sender);
            }
            Err(e) => self.error(format!("cannot send VMC to {target}: {e}")),
        }
    }

    fn send_vmc(&mut self) {
        let time = self.world.time();
        let Some(sender) = &self.vmc_out else {
            return;
        };
        if time - self.vmc_last_sent_s < 1.0 / VMC_OUT_HZ {
            return;
        }
        self.vmc_last_sent_s = time;
        let Some(body) = self
            .performers
            .first()
            .and_then(|p| p.bodies.iter().find(|b| !b.twin))
        else {
            return;
        };
        let mut pose = body.pose.clone();
        pose.hips_position -= body.placement;
        if let Err(e) = sender.send_pose(&pose, time as f32) {
            tracing::debug!("VMC send failed: {e}");
        }
    }

    fn report_hits(&mut self) {
        let now_s = self.clock.now();
        for hit in self.world.drain_hit_events() {
            let Some(p) = self
                .performers
                .iter_mut()
                .find(|p| p.bodies.iter().any(|b| b.id == hit.avatar))
            else {
                continue;
            };
            if matches!(hit.bone, HumanoidBone::Head | HumanoidBone::Neck) {
                p.expressions.flinch(now_s);
            }
            let name = p.name.clone();
            self.stats.hits += 1;
            if let Some(item) = self.gifts.item_of(hit.gift) {
                let impulse = (hit.direction * hit.impulse).to_array();
                self.api
                    .publish_hit(HitEvent::new(&name, hit.bone, item, impulse));
            }
        }
    }

    fn note_step_time(&mut self, took: Duration) {
        let ms = took.as_secs_f32() * 1000.0;
        let (since, steps_then, max_ms) = &mut self.rate_window;
        *max_ms = max_ms.max(ms);
        let elapsed = since.elapsed().as_secs_f32();
        if elapsed >= 1.0 {
            let steps = self.world.stats().steps;
            self.stats.measured_rate_hz = (steps - *steps_then) as f32 / elapsed;
            self.stats.max_step_ms = *max_ms;
            *since = Instant::now();
            *steps_then = steps;
            *max_ms = 0.0;
        }
    }

    fn publish(&mut self, now_s: f64) {
        let world_stats = self.world.stats();
        let newest_sample_s = self
            .performers
            .iter()
            .map(|p| p.newest_sample_s)
            .fold(0.0, f64::max);
        let latency_sample = match self.probe.frame_latency_ms(now_s, FRAME_REPORT_FRESH_S) {
            Some(ms) => ms,
            None => ((self.clock.now() - newest_sample_s) * 1000.0) as f32,
        };
        self.stats.latency_ms = self.latency.add(latency_sample, 30.0);
        self.stats.steps = world_stats.steps;
        self.stats.target_rate_hz = 1.0 / self.world.dt();
        self.stats.objects = world_stats.live_gifts as u32;
        self.stats.queued = self.gifts.queued() * self.bodies_per_throw();
        self.stats.object_cap = self.gifts.cap;

        let mut avatars = Vec::new();
        for p in &mut self.performers {
            avatars.extend(p.views(&self.world, now_s));
        }
        avatars.extend(self.scene_views());
        let gifts = self
            .world
            .gifts()
            .into_iter()
            .filter_map(|g| {
                let item = self.gifts.item_of(g.id)?;
                Some(GiftView {
                    id: g.id.0,
                    item_id: item.id.clone(),
                    shape: item.shape,
                    png: Arc::clone(&item.png),
                    transform: g.transform,
                    half_extents: g.half_extents,
                })
            })
            .collect();
        self.api.publish_state(ApiState {
            objects: self.stats.objects,
            queued: self.stats.queued,
            object_cap: self.stats.object_cap,
            latency_ms: self.stats.latency_ms,
            avatars: avatars
                .iter()
                .map(|a| AvatarStatus {
                    name: a.name.clone(),
                    method: a.controller.name().to_ascii_uppercase(),
                    k_stiff: a.k_stiff,
                })
                .collect(),
            sim_rate_hz: if self.stats.measured_rate_hz > 0.0 {
                self.stats.measured_rate_hz
            } else {
                self.stats.target_rate_hz
            },
            sim: crate::api::SimHealth::Running,
            sim_restarts: self.crashes.0,
            sim_error: self.crashes.1.clone(),
        });
        self.seq += 1;
        self.cell.publish(Snapshot {
            seq: self.seq,
            sim_time_s: self.world.time(),
            stepped_at: Instant::now(),
            dt_s: self.world.dt(),
            compare: self.compare,
            avatars,
            gifts,
            stats: self.stats.clone(),
            newest_sample_s,
        });
    }
}
