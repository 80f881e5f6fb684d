//! The paper's tracking test (§4.3): the right hand moves in a straight line at a constant
//! 5 m/s between two points in front of the body, at rest before and after. Both points lie
//! at the arm's full reach from the right shoulder (50° to the right of straight ahead and
//! 30° across to the left, both 10° below the shoulder), so the arm starts and ends
//! stretched and the shoulder and elbow do most of the work in between.

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, RigidTransform, Skeleton};

use super::{neutral_targets, rest};
use crate::ThreePointTargets;
use crate::geometry::{rotation_arc, unit_or};

/// Total duration of the sweep motion (seconds).
pub(crate) const DURATION_S: f64 = 3.0;
/// Rest before the hand starts moving (seconds).
const REST_BEFORE_S: f64 = 1.0;
/// Hand speed along the line on the built-in avatar (m/s); other avatars scale it with
/// their arm reach (see [`Sweep::for_skeleton`]).
const SPEED_M_S: f32 = 5.0;
/// Start direction from the shoulder: degrees to the right of ahead, degrees below level.
const START_DIRECTION_DEG: (f32, f32) = (50.0, 10.0);
/// Stop direction: degrees to the left of ahead (across the body), degrees below level.
const STOP_DIRECTION_DEG: (f32, f32) = (30.0, 10.0);

/// The 5 m/s sweep for one skeleton: where the right hand starts and stops, and when.
///
/// The hand is at `start` until `move_start_s`, moves along the straight line at exactly
/// `speed_m_s` (velocity steps at both ends, as in the paper), and stays at `stop` from
/// `move_stop_s` to `duration_s`. The constant-speed interval is
/// [`constant_speed_interval`](Self::constant_speed_interval).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Sweep {
    /// Right wrist position at rest before the move (world).
    pub start: Vec3,
    /// Right wrist position at rest after the move (world).
    pub stop: Vec3,
    /// Speed along the line (m/s).
    pub speed_m_s: f32,
    /// When the hand leaves `start` (seconds from the motion's start).
    pub move_start_s: f64,
    /// When the hand reaches `stop`.
    pub move_stop_s: f64,
    /// Duration of the whole motion (the rest after the move is at least 1 s).
    pub duration_s: f64,
    /// The right shoulder (upper-arm joint) at rest, from which both ends are at full reach.
    pub shoulder: Vec3,
    /// The right arm's reach (upper + lower arm).
    pub reach: f32,
}

/// A direction from the right shoulder: `right_deg` to the right of ahead (+Z; negative =
/// across to the left), `down_deg` below level.
fn direction(right_deg: f32, down_deg: f32) -> Vec3 {
    let (right, down) = (right_deg.to_radians(), down_deg.to_radians());
    Vec3::new(
        -right.sin() * down.cos(),
        -down.sin(),
        right.cos() * down.cos(),
    )
}

/// Upper plus lower right arm.
fn arm_reach(skeleton: &Skeleton) -> f32 {
    skeleton.bone_length(HumanoidBone::RightUpperArm)
        + skeleton.bone_length(HumanoidBone::RightLowerArm)
}

impl Sweep {
    /// The sweep for `skeleton`: 5 m/s on the built-in avatar, and on any other the same
    /// performer's sweep as calibration maps it (hand positions scale with the arm, so the
    /// speed does too and the sweep takes the same time on every avatar).
    pub fn for_skeleton(skeleton: &Skeleton) -> Self {
        let shoulder = rest(skeleton, HumanoidBone::RightUpperArm);
        let reach = arm_reach(skeleton);
        let reference = arm_reach(&pliant_avatar::mannequin::skeleton());
        let speed = if reference > 0.0 && reach.is_finite() && reach > 0.0 {
            SPEED_M_S * (reach / reference)
        } else {
            SPEED_M_S
        };
        let start = shoulder + direction(START_DIRECTION_DEG.0, START_DIRECTION_DEG.1) * reach;
        let stop = shoulder + direction(-STOP_DIRECTION_DEG.0, STOP_DIRECTION_DEG.1) * reach;
        let travel = f64::from((stop - start).length() / speed);
        Self {
            start,
            stop,
            speed_m_s: speed,
            move_start_s: REST_BEFORE_S,
            move_stop_s: REST_BEFORE_S + travel,
            duration_s: DURATION_S.max(REST_BEFORE_S + travel + 1.0),
            shoulder,
            reach,
        }
    }

    /// The interval `(start, end)` in seconds during which the hand moves at constant speed.
    pub fn constant_speed_interval(&self) -> (f64, f64) {
        (self.move_start_s, self.move_stop_s)
    }

    /// Right wrist position at `time_s`.
    pub fn hand_position(&self, time_s: f64) -> Vec3 {
        let span = self.move_stop_s - self.move_start_s;
        if span <= 0.0 || time_s <= self.move_start_s {
            return if time_s <= self.move_start_s {
                self.start
            } else {
                self.stop
            };
        }
        let u = ((time_s - self.move_start_s) / span).clamp(0.0, 1.0) as f32;
        self.start.lerp(self.stop, u)
    }

    /// Right hand rotation at `time_s`: the fingers point along the arm (from the shoulder
    /// to the hand), palm kept as close to down as that allows.
    pub fn hand_rotation(&self, time_s: f64) -> Quat {
        let along_arm = unit_or(self.hand_position(time_s) - self.shoulder, Vec3::NEG_X);
        rotation_arc(Vec3::NEG_X, along_arm)
    }

    /// The full targets at `time_s`: head and left hand in the neutral stance.
    pub fn targets(&self, skeleton: &Skeleton, time_s: f64) -> ThreePointTargets {
        let mut targets = neutral_targets(skeleton);
        targets.right_hand =
            RigidTransform::new(self.hand_position(time_s), self.hand_rotation(time_s));
        targets
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_moves_at_five_metres_per_second_between_rests() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let sweep = Sweep::for_skeleton(&skeleton);
        assert!(sweep.move_start_s >= 0.5);
        assert!(sweep.duration_s - sweep.move_stop_s >= 1.0);
        let (t0, t1) = sweep.constant_speed_interval();
        let dt = 1e-3;
        let mut t = t0 + dt;
        while t + dt < t1 {
            let v = (sweep.hand_position(t + dt) - sweep.hand_position(t)).length() / dt as f32;
            assert!((v - 5.0).abs() < 0.01, "speed {v} at {t}");
            t += 0.01;
        }
        assert_eq!(sweep.hand_position(0.0), sweep.start);
        assert_eq!(sweep.hand_position(sweep.duration_s), sweep.stop);
        // Both ends at full reach (arm stretched); the middle well inside it.
        for end in [sweep.start, sweep.stop] {
            assert!(((end - sweep.shoulder).length() - sweep.reach).abs() < 1e-4);
            assert!(end.z > 0.2, "in front of the body: {end:?}");
        }
        let middle = sweep.hand_position(0.5 * (t0 + t1));
        assert!((middle - sweep.shoulder).length() < 0.85 * sweep.reach);
        // Straight line.
        let line = (sweep.stop - sweep.start).normalize_or_zero();
        let off_line = (middle - sweep.start) - line * (middle - sweep.start).dot(line);
        assert!(off_line.length() < 1e-5);
    }
}
