//! The sim thread's supervisor: if a step panics (a solver meeting input it cannot handle),
//! the thread does not die. The supervisor logs why, reports `"sim": "restarting"` through
//! `/api/state` and a notice, waits a moment, and rebuilds the world: first with the
//! avatars from before the last avatar change (the usual culprit), then, if that crashes
//! too, with the built-in avatar alone. A third crash within [`CRASH_WINDOW`] gives up and
//! reports `"failed"` instead of a stale healthy snapshot. It is the "one-for-one" restart
//! strategy of Erlang/OTP supervisors, with its restart intensity limit.

use std::panic::{self, AssertUnwindSafe};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

use pliant_avatar::Avatar;
use pliant_sim::World;

use super::command::Command;
use super::gifts::GiftQueue;
use super::sim_loop::SimLoop;
use super::{Notice, new_performer};
use crate::api::SimHealth;
use crate::settings::SourceSetting;

/// Crashes closer together than this count toward giving up.
pub(crate) const CRASH_WINDOW: Duration = Duration::from_secs(30);
/// Pause before a restart, so `restarting` is visible and a crash loop cannot spin.
const RESTART_DELAY: Duration = Duration::from_millis(100);

/// The health the runtime's owner can read without a snapshot, and the avatar files a
/// restart fell back to (so the app stops remembering the one that crashed).
#[derive(Clone, Debug, Default)]
pub(crate) struct HealthCell(Arc<AtomicU8>, Arc<Mutex<Option<Vec<Option<PathBuf>>>>>);

impl HealthCell {
    pub(crate) fn get(&self) -> SimHealth {
        match self.0.load(Ordering::Relaxed) {
            1 => SimHealth::Restarting,
            2 => SimHealth::Failed,
            _ => SimHealth::Running,
        }
    }

    /// The avatar files (`None` = built-in) of the last restart, once.
    pub(crate) fn take_restarted_with(&self) -> Option<Vec<Option<PathBuf>>> {
        self.1.lock().unwrap_or_else(PoisonError::into_inner).take()
    }

    fn set(&self, health: SimHealth) {
        let code = match health {
            SimHealth::Running => 0,
            SimHealth::Restarting => 1,
            SimHealth::Failed => 2,
        };
        self.0.store(code, Ordering::Relaxed);
    }
}

/// What a crashed step's panic said, on one line.
fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    let text = payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into());
    let line: String = text.split_whitespace().collect::<Vec<_>>().join(" ");
    line.chars().take(200).collect()
}

/// Runs the sim loop until it stops normally, restarting it after each crash.
pub(crate) fn supervise(mut sim: SimLoop, stop: &AtomicBool, health: &HealthCell) {
    let mut recent: Vec<Instant> = Vec::new();
    loop {
        let outcome = panic::catch_unwind(AssertUnwindSafe(|| sim.run(stop)));
        if outcome.is_ok() {
            return;
        }
        let why = outcome
            .err()
            .map_or_else(String::new, |p| panic_text(p.as_ref()));
        let now = Instant::now();
        recent.retain(|t| now.duration_since(*t) < CRASH_WINDOW);
        recent.push(now);
        sim.crashes = (sim.crashes.0 + 1, Some(why.clone()));
        tracing::error!("the simulation crashed: {why}");
        let fallback = match recent.len() {
            1 => Some(previous_avatars(&sim)),
            2 => Avatar::builtin_default()
                .ok()
                .map(|a| vec![(Arc::new(a), None)]),
            _ => None,
        };
        let Some(avatars) = fallback else {
            fail(&mut sim, stop, health, &why);
            return;
        };
        health.set(SimHealth::Restarting);
        publish_health(&mut sim, SimHealth::Restarting);
        let _ = sim.notices.send(Notice::Error(format!(
            "the simulation crashed ({why}); restarting"
        )));
        std::thread::sleep(RESTART_DELAY);
        let paths = avatars.iter().map(|(_, path)| path.clone()).collect();
        let names = rebuild(&mut sim, avatars);
        *health.1.lock().unwrap_or_else(PoisonError::into_inner) = Some(paths);
        health.set(SimHealth::Running);
        let _ = sim.notices.send(Notice::Error(format!(
            "the simulation was restarted with {names} after a crash ({why})"
        )));
        // Publish at once, so `/api/state` does not keep saying "restarting".
        let _ = sim.step();
    }
}

/// The avatars to restart with after a first crash: the set before the last change, or
/// the current one when there was no change.
fn previous_avatars(sim: &SimLoop) -> Vec<(Arc<Avatar>, Option<PathBuf>)> {
    if sim.previous_avatars.is_empty() {
        sim.performers
            .iter()
            .enumerate()
            .map(|(slot, p)| {
                let path = sim.avatar_paths.get(slot).cloned().flatten();
                (Arc::clone(&p.avatar), path)
            })
            .collect()
    } else {
        sim.previous_avatars.clone()
    }
}

/// A fresh world with `avatars` in the performers' slots, keeping each slot's settings;
/// returns the avatars' names for the notice.
fn rebuild(sim: &mut SimLoop, avatars: Vec<(Arc<Avatar>, Option<PathBuf>)>) -> String {
    // Sources hold sockets and devices: close the old ones before opening them again.
    let old: Vec<_> = std::mem::take(&mut sim.performers)
        .into_iter()
        .map(|p| {
            (
                p.source_setting.clone(),
                p.controller,
                p.sim.clone(),
                p.k_from_trigger,
            )
        })
        .collect();
    sim.scene = None;
    sim.world = World::new(sim.world_config.clone());
    sim.gifts = GiftQueue::new(sim.gifts.cap, 0x9e37_79b9);
    sim.previous_avatars = Vec::new();
    sim.avatar_paths = avatars.iter().map(|(_, path)| path.clone()).collect();
    let now_s = sim.clock.now();
    let mut names = Vec::new();
    for (slot, (avatar, _)) in avatars.into_iter().enumerate() {
        let (setting, controller, config, k_from_trigger) =
            old.get(slot).cloned().unwrap_or_else(|| {
                (
                    SourceSetting::Idle,
                    pliant_sim::Controller::Pliant,
                    pliant_sim::SimConfig::default(),
                    true,
                )
            });
        sim.generation += 16;
        let (performer, error) = new_performer(
            slot,
            avatar,
            sim.generation,
            setting,
            controller,
            config,
            k_from_trigger,
            sim.auto_blink,
            sim.clock,
            now_s,
        );
        if let Some(e) = error {
            let _ = sim.notices.send(Notice::Error(e));
        }
        names.push(performer.name.clone());
        sim.performers.push(performer);
    }
    sim.relayout();
    // The new world counts steps from zero.
    sim.rate_window = (Instant::now(), 0, 0.0);
    sim.stats.measured_rate_hz = 0.0;
    names.join(" and ")
}

/// Publishes the last state with `health` in it.
fn publish_health(sim: &mut SimLoop, health: SimHealth) {
    let mut state = (*sim.api.last_state()).clone();
    state.sim = health;
    state.sim_restarts = sim.crashes.0;
    state.sim_error = sim.crashes.1.clone();
    state.sim_rate_hz = 0.0;
    sim.api.publish_state(state);
}

/// Gives up: reports `failed` and keeps answering commands (dropping them) until shutdown,
/// so senders never block and `/api/state` stays truthful.
fn fail(sim: &mut SimLoop, stop: &AtomicBool, health: &HealthCell, why: &str) {
    health.set(SimHealth::Failed);
    publish_health(sim, SimHealth::Failed);
    tracing::error!(
        "the simulation crashed {} times in {CRASH_WINDOW:?}; not restarting",
        sim.crashes.0
    );
    let _ = sim.notices.send(Notice::Error(format!(
        "the simulation keeps crashing ({why}); stopped. Load another avatar and restart pliant"
    )));
    while !stop.load(Ordering::Relaxed) {
        match sim.commands.recv_timeout(Duration::from_millis(100)) {
            Ok(Command::Shutdown) => return,
            Ok(_) | Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {}
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => return,
        }
        while sim.api.try_next_command().is_some() {}
    }
}
