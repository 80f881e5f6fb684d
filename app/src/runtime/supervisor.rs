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
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use pliant_avatar::Avatar;

use super::notice::Notice;
use super::sim_loop::SimLoop;
use crate::api::SimHealth;
use crate::sync::MutexExt as _;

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
        self.1.lock_unpoisoned().take()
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
        let crashes = sim.note_crash(&why);
        tracing::error!("the simulation crashed: {why}");
        let fallback = match recent.len() {
            1 => Some(sim.restart_avatars()),
            2 => Avatar::builtin_default()
                .ok()
                .map(|a| vec![(Arc::new(a), None)]),
            _ => None,
        };
        let Some(avatars) = fallback else {
            fail(&mut sim, stop, health, &why, crashes);
            return;
        };
        health.set(SimHealth::Restarting);
        sim.publish_health(SimHealth::Restarting);
        sim.notices().send(Notice::Error(format!(
            "the simulation crashed ({why}); restarting"
        )));
        std::thread::sleep(RESTART_DELAY);
        let paths = avatars.iter().map(|(_, path)| path.clone()).collect();
        let names = sim.rebuild(avatars);
        *health.1.lock_unpoisoned() = Some(paths);
        health.set(SimHealth::Running);
        sim.notices().send(Notice::Error(format!(
            "the simulation was restarted with {names} after a crash ({why})"
        )));
        // Publish at once, so `/api/state` does not keep saying "restarting".
        let _ = sim.step();
    }
}

/// Gives up: reports `failed` and keeps answering commands (dropping them) until shutdown,
/// so senders never block and `/api/state` stays truthful.
fn fail(sim: &mut SimLoop, stop: &AtomicBool, health: &HealthCell, why: &str, crashes: u32) {
    health.set(SimHealth::Failed);
    sim.publish_health(SimHealth::Failed);
    tracing::error!("the simulation crashed {crashes} times in {CRASH_WINDOW:?}; not restarting");
    sim.notices().send(Notice::Error(format!(
        "the simulation keeps crashing ({why}); stopped. Load another avatar and restart pliant"
    )));
    sim.idle_until_shutdown(stop);
}
