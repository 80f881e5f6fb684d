//! The performers on the stage: each slot's avatar, source and bodies, the compare twins, and
//! the avatars that were there before the last change (what a crash right after a change
//! falls back to). It applies the commands about performers and lays their bodies out side
//! by side.

use std::path::PathBuf;
use std::sync::Arc;

use glam::Vec3;
use pliant_avatar::{Avatar, HumanoidBone};
use pliant_input::SourceClock;
use pliant_sim::{AvatarId, Controller, World};

use super::command::Command;
use super::contact;
use super::notice::{Notice, Notices};
use super::performer::{Body, Performer, SlotSetup};
use super::snapshot::AvatarView;
use super::source::SourceError;
use crate::api::K_STIFF_RANGE;

/// Space between avatars on the stage, m.
const SPACING_M: f32 = 1.1;

/// An avatar and the file it came from (`None` = built-in).
pub(crate) type AvatarSource = (Arc<Avatar>, Option<PathBuf>);

/// What a performer command did to the stage.
#[derive(Clone, Debug, PartialEq, Eq)]
#[must_use = "a changed stage must be laid out again"]
pub(crate) enum StageChange {
    /// The bodies stand where they stood.
    Kept,
    /// The bodies must be laid out again, and then the user told this (if anything).
    Relayout(Option<String>),
}

/// Every performer slot, in slot order.
pub(crate) struct Stage {
    performers: Vec<Performer>,
    compare: bool,
    auto_blink: bool,
    /// Grows with each new model, so the renderer re-uploads.
    generation: u64,
    /// Where each slot's avatar came from (`None` = built-in).
    avatar_paths: Vec<Option<PathBuf>>,
    /// The avatars before the last avatar change.
    previous: Vec<AvatarSource>,
}

impl Stage {
    /// A stage of opened performers (no bodies yet: [`Stage::relayout`] adds them).
    pub(crate) fn new(
        performers: Vec<Performer>,
        compare: bool,
        auto_blink: bool,
        avatar_paths: Vec<Option<PathBuf>>,
    ) -> Self {
        Stage {
            performers,
            compare,
            auto_blink,
            generation: 16,
            avatar_paths,
            previous: Vec::new(),
        }
    }

    /// The performers, slot 0 first.
    pub(crate) fn performers(&self) -> &[Performer] {
        &self.performers
    }

    /// The performers, to drive or to hand to a scene.
    pub(crate) fn performers_mut(&mut self) -> &mut [Performer] {
        &mut self.performers
    }

    /// Whether each performer has a ONEWAY twin beside it.
    pub(crate) fn compare(&self) -> bool {
        self.compare
    }

    /// Applies a command about performers (other commands leave the stage as it is).
    pub(crate) fn apply(
        &mut self,
        command: Command,
        world: &mut World,
        clock: SourceClock,
        notices: &Notices,
    ) -> StageChange {
        match command {
            Command::SetController(slot, controller) => {
                self.set_controller(world, slot, controller)
            }
            Command::ToggleMethod => {
                if let Some(p) = self.performers.first() {
                    let next = if p.controller == Controller::Oneway {
                        Controller::Pliant
                    } else {
                        Controller::Oneway
                    };
                    self.set_controller(world, 0, next);
                }
            }
            Command::SetCompare(compare) if self.compare != compare => {
                self.compare = compare;
                return StageChange::Relayout(None);
            }
            Command::SetKStiff(slot, k) => {
                if let Some(p) = self.performers.get_mut(slot)
                    && k.is_finite()
                {
                    p.k_manual = k.clamp(K_STIFF_RANGE.0, K_STIFF_RANGE.1);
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
                    p.k_manual = (base + delta).clamp(K_STIFF_RANGE.0, K_STIFF_RANGE.1);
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
                    p.k_manual = sim.k_stiff.clamp(K_STIFF_RANGE.0, K_STIFF_RANGE.1);
                    p.sim = *sim;
                    return StageChange::Relayout(None);
                }
            }
            Command::SetAvatar { slot, avatar, path } => {
                return self.set_avatar(world, slot, avatar, path, clock, notices);
            }
            Command::RemoveSecondAvatar if self.performers.len() > 1 => {
                let mut gone = self.performers.remove(1);
                gone.remove_bodies(world);
                self.avatar_paths.truncate(1);
                return StageChange::Relayout(None);
            }
            Command::SetSource(slot, setting) => {
                if let Some(p) = self.performers.get_mut(slot)
                    && let Err(e) = p.set_source(setting, clock, clock.now())
                {
                    notices.error(e.to_string());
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
                        Ok(scale) => {
                            notices.info(format!("calibrated: performer scale {scale:.3}"))
                        }
                        Err(e) => notices.error(format!("calibration failed: {e}")),
                    }
                }
            }
            Command::StartRecording(slot, path) => {
                if let Some(p) = self.performers.get_mut(slot) {
                    match p.start_recording(&path) {
                        Ok(()) => notices.info(format!("recording to {}", path.display())),
                        Err(e) => notices.error(e.to_string()),
                    }
                }
            }
            Command::StopRecording(slot) => {
                if let Some(p) = self.performers.get_mut(slot) {
                    match p.stop_recording() {
                        Ok(frames) => notices.info(format!("recorded {frames} frames")),
                        Err(e) => notices.error(format!("recording failed: {e}")),
                    }
                }
            }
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
            Command::SetExpression(slot, order) => {
                if let Some(p) = self.performers.get_mut(slot) {
                    let now_s = clock.now();
                    p.expressions
                        .order(&order.name, order.weight, order.hold_s, now_s);
                }
            }
            _ => {}
        }
        StageChange::Kept
    }

    fn set_controller(&mut self, world: &mut World, slot: usize, controller: Controller) {
        let Some(p) = self.performers.get_mut(slot) else {
            return;
        };
        p.controller = controller;
        for body in p.bodies.iter().filter(|b| !b.twin) {
            if let Err(e) = world.set_controller(body.id, controller) {
                tracing::warn!("cannot switch controller: {e}");
            }
        }
    }

    /// Puts `avatar` in `slot` (the next free slot adds a performer), keeping the slot's
    /// setup; remembers the avatars before the change.
    fn set_avatar(
        &mut self,
        world: &mut World,
        slot: usize,
        avatar: Arc<Avatar>,
        path: Option<PathBuf>,
        clock: SourceClock,
        notices: &Notices,
    ) -> StageChange {
        self.generation += 1;
        let now_s = clock.now();
        self.avatar_paths.resize(self.performers.len(), None);
        self.previous = self.current_avatars();
        match self.avatar_paths.get_mut(slot) {
            Some(slot_path) => *slot_path = path.clone(),
            None => self.avatar_paths.push(path.clone()),
        }
        let setup = if let Some(old) = self.performers.get_mut(slot) {
            old.remove_bodies(world);
            old.setup()
        } else if slot == self.performers.len() {
            SlotSetup::default()
        } else {
            notices.error(format!("no avatar slot {slot}"));
            return StageChange::Kept;
        };
        let (p, error) = self.open(slot, avatar, setup, clock, now_s);
        if slot == self.performers.len() {
            self.performers.push(p);
        } else {
            self.performers[slot] = p;
        }
        if let Some(e) = error {
            notices.error(e.to_string());
        }
        let name = &self.performers[slot].name;
        StageChange::Relayout(Some(match path {
            Some(path) => format!("loaded {name} from {}", path.display()),
            None => format!("loaded {name}"),
        }))
    }

    /// A performer of the current model generation (see [`Performer::open`]).
    fn open(
        &self,
        slot: usize,
        avatar: Arc<Avatar>,
        setup: SlotSetup,
        clock: SourceClock,
        now_s: f64,
    ) -> (Performer, Option<SourceError>) {
        Performer::open(
            slot,
            avatar,
            self.generation,
            setup,
            self.auto_blink,
            clock,
            now_s,
        )
    }

    /// Each slot's avatar and file now.
    fn current_avatars(&self) -> Vec<AvatarSource> {
        self.performers
            .iter()
            .enumerate()
            .map(|(slot, p)| {
                let path = self.avatar_paths.get(slot).cloned().flatten();
                (Arc::clone(&p.avatar), path)
            })
            .collect()
    }

    /// The avatars to restart with after a first crash: the set before the last change, or
    /// the current one when there was no change.
    pub(crate) fn restart_avatars(&self) -> Vec<AvatarSource> {
        if self.previous.is_empty() {
            self.current_avatars()
        } else {
            self.previous.clone()
        }
    }

    /// Opens `avatars` again in the performers' slots (for a fresh world), keeping each
    /// slot's setup; returns the avatars' names.
    pub(crate) fn reopen(
        &mut self,
        avatars: Vec<AvatarSource>,
        clock: SourceClock,
        notices: &Notices,
    ) -> Vec<String> {
        // Sources hold sockets and devices: close the old ones before opening them again.
        let old: Vec<SlotSetup> = std::mem::take(&mut self.performers)
            .iter()
            .map(Performer::setup)
            .collect();
        self.previous = Vec::new();
        self.avatar_paths = avatars.iter().map(|(_, path)| path.clone()).collect();
        let now_s = clock.now();
        let mut names = Vec::new();
        for (slot, (avatar, _)) in avatars.into_iter().enumerate() {
            let setup = old.get(slot).cloned().unwrap_or_else(|| SlotSetup {
                source: crate::settings::SourceSetting::Idle,
                ..SlotSetup::default()
            });
            self.generation += 16;
            let (performer, error) = self.open(slot, avatar, setup, clock, now_s);
            if let Some(e) = error {
                notices.send(Notice::Error(e.to_string()));
            }
            names.push(performer.name.clone());
            self.performers.push(performer);
        }
        names
    }

    /// Removes every performer's bodies from the world.
    pub(crate) fn remove_bodies(&mut self, world: &mut World) {
        for p in &mut self.performers {
            p.remove_bodies(world);
        }
    }

    /// Removes every body and adds them again at their stage places: left to right, each
    /// performer's ONEWAY twin (in compare mode) then the performer.
    pub(crate) fn relayout(&mut self, world: &mut World, notices: &Notices) {
        self.remove_bodies(world);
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
            if let Err(e) = p.add_bodies(world, &placements, self.compare) {
                errors.push(e);
            }
        }
        for e in errors {
            notices.error(e.to_string());
        }
    }

    /// Reads every source and gives every body its target.
    pub(crate) fn drive(&mut self, world: &mut World, now_s: f64) {
        for performer in &mut self.performers {
            performer.drive(world, now_s);
        }
    }

    /// Reads the simulated poses back after a step.
    pub(crate) fn read_back(&mut self, world: &World) {
        for performer in &mut self.performers {
            performer.read_back(world);
        }
    }

    /// Bodies a throw aims at (every body gets its own copy of each gift), at least 1.
    pub(crate) fn bodies_per_throw(&self) -> u32 {
        self.performers
            .iter()
            .map(|p| p.bodies.len() as u32)
            .sum::<u32>()
            .max(1)
    }

    /// Where `bone` is on every body, in world space.
    pub(crate) fn targets(&self, bone: HumanoidBone) -> Vec<Vec3> {
        self.performers
            .iter()
            .flat_map(|p| p.bodies.iter().map(move |b| p.bone_in_world(b, bone)))
            .collect()
    }

    /// A hit on `avatar`'s `bone`: the performer flinches at a head hit. Returns the
    /// performer's name, or `None` when no performer owns that body.
    pub(crate) fn take_hit(
        &mut self,
        avatar: AvatarId,
        bone: HumanoidBone,
        now_s: f64,
    ) -> Option<&str> {
        let p = self
            .performers
            .iter_mut()
            .find(|p| p.bodies.iter().any(|b| b.id == avatar))?;
        if matches!(bone, HumanoidBone::Head | HumanoidBone::Neck) {
            p.expressions.flinch(now_s);
        }
        Some(&p.name)
    }

    /// Views of every performer's bodies for the snapshot.
    pub(crate) fn views(&mut self, world: &World, now_s: f64) -> Vec<AvatarView> {
        let mut avatars = Vec::new();
        let mut ids = Vec::new();
        for p in &mut self.performers {
            avatars.extend(p.views(world, now_s));
            ids.extend(p.bodies.iter().map(|b| b.id));
        }
        contact::mark_touching(world, &mut avatars, &ids);
        avatars
    }

    /// Source-clock time of the newest sample any performer used.
    pub(crate) fn newest_sample_s(&self) -> f64 {
        self.performers
            .iter()
            .map(|p| p.newest_sample_s)
            .fold(0.0, f64::max)
    }

    /// The main body of slot 0 (what the VMC sender sends).
    pub(crate) fn lead_body(&self) -> Option<&Body> {
        self.performers
            .first()
            .and_then(|p| p.bodies.iter().find(|b| !b.twin))
    }

    /// Stops every recording (the sim thread is ending).
    pub(crate) fn stop_recordings(&mut self) {
        for performer in &mut self.performers {
            let _ = performer.stop_recording();
        }
    }
}
