//! The one frame type every tracking source produces, and the trait a source implements.

use std::collections::BTreeMap;
use std::time::Instant;

use glam::Vec3;
use pliant_avatar::{Pose, RigidTransform};

/// Which hand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Hand {
    /// The performer's (and avatar's) left hand, at +X in our world.
    Left,
    /// The right hand, at −X.
    Right,
}

/// What body part an extra tracker is strapped to, when known.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackerRole {
    /// Waist / pelvis tracker.
    Hips,
    /// Chest tracker.
    Chest,
    /// Left foot.
    LeftFoot,
    /// Right foot.
    RightFoot,
    /// Left elbow.
    LeftElbow,
    /// Right elbow.
    RightElbow,
    /// Left knee.
    LeftKnee,
    /// Right knee.
    RightKnee,
}

/// One extra tracker (beyond head and hands) in our world frame.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Tracker {
    /// The device's identity as the source names it (an OpenVR serial for VMC).
    pub serial: String,
    /// The body part, if the source or the configuration says.
    pub role: Option<TrackerRole>,
    /// The tracker's pose, `world_from_tracker`.
    pub pose: RigidTransform,
}

/// Analog inputs of one hand, each 0..1 when present.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HandAnalog {
    /// Trigger pull (index finger), 0 released .. 1 fully pulled.
    pub trigger: Option<f32>,
    /// Grip squeeze, 0 .. 1.
    pub grip: Option<f32>,
}

/// Everything a tracking source knows at one instant, in our world convention (metres,
/// right-handed, +Y up, the avatar faces +Z, its left hand at +X).
///
/// A 3-point source fills `head`, `left_hand`, `right_hand` and goes through IK; a source that
/// already has a full body (a VMC performer, a BVH file) fills `body` and skips IK.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct TrackingFrame {
    /// Seconds on the source's clock (see [`SourceClock`]) when this state was last updated.
    pub timestamp: f64,
    /// Head pose (`world_from_head`), if tracked.
    pub head: Option<RigidTransform>,
    /// Left hand / controller pose, if tracked.
    pub left_hand: Option<RigidTransform>,
    /// Right hand / controller pose, if tracked.
    pub right_hand: Option<RigidTransform>,
    /// Extra trackers (hips, feet, elbows, knees, unassigned).
    pub trackers: Vec<Tracker>,
    /// A full-body normalized pose, when the source has one.
    pub body: Option<Pose>,
    /// Left-hand analog values.
    pub left: HandAnalog,
    /// Right-hand analog values.
    pub right: HandAnalog,
    /// Button states by name (`"left:ClickTrigger"`, `"cross"`); `true` = held.
    pub buttons: BTreeMap<String, bool>,
    /// Blendshape (expression) values by their case-sensitive name, 0..1.
    pub blendshapes: BTreeMap<String, f32>,
}

impl TrackingFrame {
    /// The analog values of one hand.
    pub fn analog(&self, hand: Hand) -> HandAnalog {
        match hand {
            Hand::Left => self.left,
            Hand::Right => self.right,
        }
    }

    /// The pose of one hand, if tracked.
    pub fn hand(&self, hand: Hand) -> Option<RigidTransform> {
        match hand {
            Hand::Left => self.left_hand,
            Hand::Right => self.right_hand,
        }
    }

    /// Whether every number in the frame is finite (NaN-free); recordings require it.
    pub fn is_finite(&self) -> bool {
        let transform_ok = |t: &RigidTransform| t.translation.is_finite() && t.rotation.is_finite();
        let analog_ok = |a: &HandAnalog| {
            a.trigger.is_none_or(f32::is_finite) && a.grip.is_none_or(f32::is_finite)
        };
        self.timestamp.is_finite()
            && [self.head, self.left_hand, self.right_hand]
                .iter()
                .flatten()
                .all(transform_ok)
            && self.trackers.iter().all(|t| transform_ok(&t.pose))
            && self.body.as_ref().is_none_or(Pose::is_finite)
            && analog_ok(&self.left)
            && analog_ok(&self.right)
            && self.blendshapes.values().all(|v| v.is_finite())
    }

    /// The tracker with a role, if present.
    pub fn tracker(&self, role: TrackerRole) -> Option<&Tracker> {
        self.trackers.iter().find(|t| t.role == Some(role))
    }

    /// Position of the head, if tracked (a convenience for tests and probes).
    pub fn head_in_world(&self) -> Option<Vec3> {
        self.head.map(|h| h.translation)
    }
}

/// Whether a live source is sending.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "state")]
pub enum Liveness {
    /// Nothing has arrived yet.
    NeverSeen,
    /// Data arrived within the timeout.
    Live,
    /// Nothing arrived for longer than the timeout; the source holds its last frame.
    Lost {
        /// Seconds since the last data.
        silent_for: f64,
    },
}

/// How long a live source may stay silent before it is shown as lost (VMC, HID).
pub const LOST_AFTER_S: f64 = 0.5;

impl Liveness {
    /// Liveness from the time of the last data (`None` = never) and the current time.
    pub fn from_last_seen(last: Option<f64>, now: f64, timeout: f64) -> Self {
        match last {
            None => Liveness::NeverSeen,
            Some(t) if now - t > timeout => Liveness::Lost {
                silent_for: now - t,
            },
            Some(_) => Liveness::Live,
        }
    }

    /// Whether the source is live.
    pub fn is_live(self) -> bool {
        self == Liveness::Live
    }
}

/// A monotonic clock shared by the app and its sources: seconds since an epoch `Instant`.
///
/// Live sources stamp data with it, so `now` passed to [`TrackingSource::frame_at`] and the
/// frames' timestamps are on one time line.
#[derive(Clone, Copy, Debug)]
pub struct SourceClock {
    epoch: Instant,
}

impl SourceClock {
    /// A clock whose zero is now.
    pub fn start() -> Self {
        Self {
            epoch: Instant::now(),
        }
    }

    /// A clock whose zero is `epoch`.
    pub fn from_epoch(epoch: Instant) -> Self {
        Self { epoch }
    }

    /// Seconds since the epoch.
    pub fn now(&self) -> f64 {
        self.epoch.elapsed().as_secs_f64()
    }
}

impl Default for SourceClock {
    fn default() -> Self {
        Self::start()
    }
}

/// Anything that produces [`TrackingFrame`]s: the VMC receiver, a HID gamepad, a BVH player,
/// a recording, or (wrapped by the app) a scripted motion.
///
/// `now` is seconds on the caller's clock; a live source compares it with the times its data
/// arrived (on the same [`SourceClock`]), a file source uses it as playback time.
pub trait TrackingSource {
    /// A short human-readable description (`"VMC on 0.0.0.0:39539"`).
    fn describe(&self) -> String;

    /// The latest frame at time `now`, or `None` if the source has produced nothing yet.
    /// A lost live source keeps returning its last frame (the avatar holds its pose).
    fn frame_at(&mut self, now: f64) -> Option<TrackingFrame>;

    /// Whether the source is sending at time `now`. File sources are always live.
    fn liveness(&self, now: f64) -> Liveness;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn liveness_turns_lost_after_the_timeout() {
        assert_eq!(
            Liveness::from_last_seen(None, 3.0, LOST_AFTER_S),
            Liveness::NeverSeen
        );
        assert_eq!(
            Liveness::from_last_seen(Some(1.0), 1.4, LOST_AFTER_S),
            Liveness::Live
        );
        let lost = Liveness::from_last_seen(Some(1.0), 1.6, LOST_AFTER_S);
        assert!(matches!(lost, Liveness::Lost { silent_for } if (silent_for - 0.6).abs() < 1e-9));
    }

    #[test]
    fn non_finite_frames_are_detected() {
        let mut frame = TrackingFrame::default();
        assert!(frame.is_finite());
        frame.left.trigger = Some(f32::NAN);
        assert!(!frame.is_finite());
        frame.left.trigger = Some(0.5);
        frame.head = Some(RigidTransform::new(
            Vec3::new(0.0, f32::INFINITY, 0.0),
            glam::Quat::IDENTITY,
        ));
        assert!(!frame.is_finite());
    }
}
