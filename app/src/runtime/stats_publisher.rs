//! The stats publisher: measures the sim's rate and step times and the input-to-frame
//! latency, counts hits and crashes, and after every step publishes the [`Snapshot`] for the
//! UI and the renderer and the state `/api/state` reports.

use std::sync::Arc;
use std::time::{Duration, Instant};

use pliant_input::SourceClock;
use pliant_sim::World;

use super::latency::{LatencyProbe, Smoothed};
use super::snapshot::{AvatarView, GiftView, RuntimeStats, Snapshot, SnapshotCell};
use crate::api::{ApiState, AvatarStatus, RuntimeEnd, SimHealth};
use pliant_input::collab::LinkStatus;

/// A drawn frame's latency report counts for this long.
const FRAME_REPORT_FRESH_S: f64 = 0.5;

/// What one step produced, to publish.
pub(crate) struct StepOutput {
    /// Every simulated avatar, slot 0 first.
    pub avatars: Vec<AvatarView>,
    /// The live gifts.
    pub gifts: Vec<GiftView>,
    /// Whether the ONEWAY twins are shown.
    pub compare: bool,
    /// Source-clock time of the newest tracking sample the step used, s.
    pub newest_sample_s: f64,
    /// Gifts received but not spawned yet.
    pub queued: u32,
    /// The cap on live objects.
    pub object_cap: u32,
    /// Where the VMC sender sends, if it runs.
    pub vmc_out: Option<String>,
    /// The scene preset playing, by name.
    pub scene: Option<String>,
    /// The collab link, when one runs.
    pub collab: Option<LinkStatus>,
}

/// The crashes the supervisor recovered from.
#[derive(Clone, Debug, Default)]
struct Crashes {
    count: u32,
    last: Option<String>,
}

/// The stats and the two places they are published.
pub(crate) struct StatsPublisher {
    cell: SnapshotCell,
    clock: SourceClock,
    probe: Arc<LatencyProbe>,
    seq: u64,
    stats: RuntimeStats,
    latency: Smoothed,
    /// Start of the rate window, the step count then, and the longest step in it (ms).
    rate_window: (Instant, u64, f32),
    crashes: Crashes,
}

impl StatsPublisher {
    /// Publishes into `cell`, with latency from `probe` (or from `clock` when nothing
    /// draws).
    pub(crate) fn new(cell: SnapshotCell, clock: SourceClock, probe: Arc<LatencyProbe>) -> Self {
        StatsPublisher {
            cell,
            clock,
            probe,
            seq: 0,
            stats: RuntimeStats::default(),
            latency: Smoothed::default(),
            rate_window: (Instant::now(), 0, 0.0),
            crashes: Crashes::default(),
        }
    }

    /// Counts one step's wall time; once a second, the measured rate and longest step.
    pub(crate) fn note_step_time(&mut self, took: Duration, steps: u64) {
        let ms = took.as_secs_f32() * 1000.0;
        let (since, steps_then, max_ms) = &mut self.rate_window;
        *max_ms = max_ms.max(ms);
        let elapsed = since.elapsed().as_secs_f32();
        if elapsed >= 1.0 {
            self.stats.measured_rate_hz = (steps - *steps_then) as f32 / elapsed;
            self.stats.max_step_ms = *max_ms;
            *since = Instant::now();
            *steps_then = steps;
            *max_ms = 0.0;
        }
    }

    /// Counts a skip ahead of a sim that fell too far behind.
    pub(crate) fn note_late_resync(&mut self) {
        self.stats.late_resyncs += 1;
    }

    /// Counts hits on performers.
    pub(crate) fn note_hits(&mut self, hits: u64) {
        self.stats.hits += hits;
    }

    /// Counts a crash; returns how many there were.
    pub(crate) fn note_crash(&mut self, why: &str) -> u32 {
        self.crashes.count += 1;
        self.crashes.last = Some(why.to_owned());
        self.crashes.count
    }

    /// A new world counts steps from zero: the rate is measured afresh.
    pub(crate) fn restart_rate(&mut self) {
        self.rate_window = (Instant::now(), 0, 0.0);
        self.stats.measured_rate_hz = 0.0;
    }

    /// Publishes the last state again with `health` in it (no step to report).
    pub(crate) fn publish_health(&self, api: &mut RuntimeEnd, health: SimHealth) {
        let mut state = (*api.last_state()).clone();
        state.sim = health;
        state.sim_restarts = self.crashes.count;
        state.sim_error = self.crashes.last.clone();
        state.sim_rate_hz = 0.0;
        api.publish_state(state);
    }

    /// Publishes a step: the API state, then the snapshot.
    pub(crate) fn publish(
        &mut self,
        world: &World,
        output: StepOutput,
        now_s: f64,
        api: &mut RuntimeEnd,
    ) {
        let world_stats = world.stats();
        let latency_sample = match self.probe.frame_latency_ms(now_s, FRAME_REPORT_FRESH_S) {
            Some(ms) => ms,
            None => ((self.clock.now() - output.newest_sample_s) * 1000.0) as f32,
        };
        self.stats.latency_ms = self.latency.add(latency_sample, 30.0);
        self.stats.steps = world_stats.steps;
        self.stats.target_rate_hz = 1.0 / world.dt();
        self.stats.objects = world_stats.live_gifts as u32;
        self.stats.queued = output.queued;
        self.stats.object_cap = output.object_cap;
        self.stats.vmc_out = output.vmc_out;
        self.stats.collab.clone_from(&output.collab);
        api.publish_state(ApiState {
            objects: self.stats.objects,
            queued: self.stats.queued,
            object_cap: self.stats.object_cap,
            latency_ms: self.stats.latency_ms,
            avatars: output
                .avatars
                .iter()
                .map(|a| AvatarStatus {
                    name: a.name.clone(),
                    method: a.controller.name().to_ascii_uppercase(),
                    k_stiff: a.k_stiff,
                    slot: a.slot,
                    twin: a.twin,
                    expressions: a.model.expressions.iter().map(|e| e.name.clone()).collect(),
                    expression: a.ordered_expression.clone(),
                    displacement_m: a.displacement_m,
                    touching: a.touching.clone(),
                })
                .collect(),
            sim_rate_hz: if self.stats.measured_rate_hz > 0.0 {
                self.stats.measured_rate_hz
            } else {
                self.stats.target_rate_hz
            },
            sim: SimHealth::Running,
            sim_restarts: self.crashes.count,
            sim_error: self.crashes.last.clone(),
            scene: output.scene,
            collab: output.collab,
        });
        self.seq += 1;
        self.cell.publish(Snapshot {
            seq: self.seq,
            sim_time_s: world.time(),
            stepped_at: Instant::now(),
            dt_s: world.dt(),
            compare: output.compare,
            avatars: output.avatars,
            gifts: output.gifts,
            stats: self.stats.clone(),
            newest_sample_s: output.newest_sample_s,
        });
    }
}
