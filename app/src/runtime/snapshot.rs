//! What the sim thread hands to the UI and the renderer after every step, and the handoff
//! itself: the sim builds a fresh [`Snapshot`] and swaps an `Arc` under a mutex held only for
//! the pointer swap; readers clone the `Arc` the same way. Neither side ever waits on the
//! other's work, so a slow frame cannot slow physics.

use std::sync::{Arc, Mutex};
use std::time::Instant;

use glam::Vec3;
use pliant_avatar::{Avatar, Pose, RigidTransform};
use pliant_input::Liveness;
use pliant_sim::{BalanceStatus, Controller};

use crate::api::{ActiveExpression, GiftShape};
use crate::sync::MutexExt as _;
use pliant_input::collab::LinkStatus;

/// A file source's playback state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlaybackView {
    /// Seconds from the start.
    pub position_s: f64,
    /// Length in seconds.
    pub duration_s: f64,
    /// Whether time advances.
    pub playing: bool,
    /// Whether it wraps at the end.
    pub looping: bool,
}

/// A slot's input as the Input panel shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct SourceView {
    /// `"scripted wave"`, `"VMC on 0.0.0.0:39539"`, ...
    pub description: String,
    /// Receiving, lost or never seen.
    pub liveness: Liveness,
    /// Datagrams (or samples) per second over the last second.
    pub packets_per_s: f32,
    /// Present for BVH files and recordings.
    pub playback: Option<PlaybackView>,
    /// Whether live input is being recorded.
    pub recording: bool,
    /// The calibration scale applied to 3-point input.
    pub scale: f32,
}

/// One simulated avatar.
#[derive(Clone, Debug)]
pub struct AvatarView {
    /// The slot (0, 1) it belongs to; a compare twin shares its slot.
    pub slot: usize,
    /// Whether this is the ONEWAY twin of compare mode.
    pub twin: bool,
    /// Display name.
    pub name: String,
    /// The loaded model (shared, never copied).
    pub model: Arc<Avatar>,
    /// Changes whenever the slot gets another model (the renderer re-uploads then).
    pub model_generation: u64,
    /// The simulated pose after the newest step.
    pub pose: Pose,
    /// The simulated pose one step before (the renderer blends between them).
    pub previous_pose: Pose,
    /// Its controller.
    pub controller: Controller,
    /// k_stiff in force.
    pub k_stiff: f32,
    /// The live trigger value, when the input has one.
    pub trigger: Option<f32>,
    /// Whether the trigger drives k_stiff.
    pub k_from_trigger: bool,
    /// Expression weights by VRM 1.0 name.
    pub expressions: Vec<(String, f32)>,
    /// The expression set through the control API that shows now, if any.
    pub ordered_expression: Option<ActiveExpression>,
    /// Total simulated mass, kg.
    pub total_mass_kg: f32,
    /// The weak gain ratio in force.
    pub p_ratio: f32,
    /// The input.
    pub source: SourceView,
    /// How far the simulated body is from its tracked pose (largest joint distance), m.
    pub displacement_m: f32,
    /// The slots of the other avatars it touches now.
    pub touching: Vec<usize>,
    /// What its balance layer is doing (holding after a heavy push, or idle, and the steps
    /// taken); `None` when it has none (switched off, no legs, or simulated elsewhere).
    pub balance: Option<BalanceStatus>,
}

/// One live gift object.
#[derive(Clone, Debug, PartialEq)]
pub struct GiftView {
    /// The sim's id (stable for the object's life).
    pub id: u64,
    /// The catalogue item's id (`"box"`).
    pub item_id: String,
    /// The item's shape kind.
    pub shape: GiftShape,
    /// The item's 256×256 PNG.
    pub png: Arc<[u8]>,
    /// Pose of its centre.
    pub transform: RigidTransform,
    /// Half extents of its bounding box, m.
    pub half_extents: Vec3,
}

/// Counters for the stats panel and `/api/state`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RuntimeStats {
    /// Steps run since start.
    pub steps: u64,
    /// The configured fixed rate, Hz.
    pub target_rate_hz: f32,
    /// Steps per second actually achieved over the last second.
    pub measured_rate_hz: f32,
    /// Longest wall time of one step over the last second, ms.
    pub max_step_ms: f32,
    /// Times the sim fell so far behind that it skipped ahead.
    pub late_resyncs: u64,
    /// Live gift objects.
    pub objects: u32,
    /// Gifts received but not spawned yet.
    pub queued: u32,
    /// The cap on live objects.
    pub object_cap: u32,
    /// Tracking sample → displayed frame, ms (smoothed; sample → step when nothing draws).
    pub latency_ms: f32,
    /// Hits reported since start.
    pub hits: u64,
    /// Whether the VMC sender runs, and where to.
    pub vmc_out: Option<String>,
    /// The collab link, when this pliant hosts or joins one.
    pub collab: Option<LinkStatus>,
}

/// Everything the UI and the renderer read, as of one sim step.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// Increases by one per published snapshot.
    pub seq: u64,
    /// Sim time of the step, s.
    pub sim_time_s: f64,
    /// Wall time of the step.
    pub stepped_at: Instant,
    /// The fixed step, s.
    pub dt_s: f32,
    /// Whether compare mode (ONEWAY twin) is on.
    pub compare: bool,
    /// The avatars, slot 0 first (its twin, when shown, right after it).
    pub avatars: Vec<AvatarView>,
    /// The gift objects.
    pub gifts: Vec<GiftView>,
    /// Counters.
    pub stats: RuntimeStats,
    /// Source-clock time of the newest tracking sample this step used, s.
    pub newest_sample_s: f64,
}

/// The handoff cell. Cheap to clone; both sides hold the lock only to swap or copy an `Arc`.
#[derive(Clone, Debug, Default)]
pub struct SnapshotCell {
    newest: Arc<Mutex<Option<Arc<Snapshot>>>>,
}

impl SnapshotCell {
    /// Publishes a new snapshot (sim side).
    pub fn publish(&self, snapshot: Snapshot) {
        let snapshot = Arc::new(snapshot);
        let old = {
            let mut slot = self.newest.lock_unpoisoned();
            slot.replace(snapshot)
        };
        // The old snapshot is dropped here, outside the lock.
        drop(old);
    }

    /// The newest snapshot, if the sim has published one.
    pub fn latest(&self) -> Option<Arc<Snapshot>> {
        self.newest.lock_unpoisoned().clone()
    }
}

/// Blends two poses: hips lerped, rotations slerped (`alpha` 0 = `a`, 1 = `b`).
pub fn blend_poses(a: &Pose, b: &Pose, alpha: f32) -> Pose {
    let alpha = if alpha.is_finite() {
        alpha.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let mut out = b.clone();
    out.hips_position = a.hips_position.lerp(b.hips_position, alpha);
    for (o, (ra, rb)) in out
        .rotations
        .iter_mut()
        .zip(a.rotations.iter().zip(b.rotations.iter()))
    {
        *o = ra.slerp(*rb, alpha);
    }
    out
}

impl AvatarView {
    /// The pose to draw `alpha` of the way from the previous step to the newest.
    pub fn pose_at(&self, alpha: f32) -> Pose {
        blend_poses(&self.previous_pose, &self.pose, alpha)
    }
}

impl Snapshot {
    /// How far `now` is past this step, in steps (0..1), for blending.
    pub fn alpha_at(&self, now: Instant) -> f32 {
        let since = now.saturating_duration_since(self.stepped_at).as_secs_f32();
        if self.dt_s > 0.0 {
            (since / self.dt_s).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;
    use pliant_avatar::HumanoidBone;

    #[test]
    fn blending_is_exact_at_the_ends_and_halfway_between() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let a = skeleton.rest_pose();
        let mut b = a.clone();
        b.hips_position += Vec3::new(0.2, 0.0, 0.0);
        b.set_rotation(HumanoidBone::Head, Quat::from_rotation_y(1.0));
        let mid = blend_poses(&a, &b, 0.5);
        assert!((mid.hips_position.x - a.hips_position.x - 0.1).abs() < 1e-6);
        let angle = mid
            .rotation(HumanoidBone::Head)
            .angle_between(Quat::IDENTITY);
        assert!((angle - 0.5).abs() < 1e-4);
        assert_eq!(blend_poses(&a, &b, 1.0).hips_position, b.hips_position);
        assert_eq!(blend_poses(&a, &b, f32::NAN).hips_position, b.hips_position);
    }

    #[test]
    fn the_cell_hands_over_the_newest() {
        let cell = SnapshotCell::default();
        assert!(cell.latest().is_none());
        let snapshot = |seq| Snapshot {
            seq,
            sim_time_s: 0.0,
            stepped_at: Instant::now(),
            dt_s: 1.0 / 120.0,
            compare: false,
            avatars: Vec::new(),
            gifts: Vec::new(),
            stats: RuntimeStats::default(),
            newest_sample_s: 0.0,
        };
        cell.publish(snapshot(1));
        let held = cell.latest().expect("published");
        cell.publish(snapshot(2));
        assert_eq!(held.seq, 1, "a reader keeps its snapshot");
        assert_eq!(cell.latest().map(|s| s.seq), Some(2));
    }
}
