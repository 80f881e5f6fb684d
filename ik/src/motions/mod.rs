//! Built-in scripted motions: functions of time giving [`ThreePointTargets`] for a given
//! skeleton. Used by `pliant eval ik`, the physics tests and the paper's tracking evaluation
//! (the 5 m/s sweep, §4.3).
//!
//! Every motion starts and ends in (or at rest at) a neutral stance and scales with the
//! skeleton, so it works for any avatar. Time outside `0..duration` clamps to the ends.

mod arm_swing;
mod gestures;
mod sweep;

pub use arm_swing::arm_swing;
pub use sweep::Sweep;

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, RigidTransform, Skeleton};

use crate::ThreePointTargets;

/// A built-in scripted motion.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Motion {
    /// The paper's tracking test: the right hand moves in a straight line at a constant
    /// 5 m/s between two points in front of the body, arm stretched at both ends, at rest
    /// before and after. See [`Sweep`].
    Sweep5MetresPerSecond,
    /// The right hand raised beside the head, waving side to side.
    Wave,
    /// The left hand reaches across the body to the right front and back.
    ReachAcross,
    /// The head drops into a crouch and rises again; the hands follow.
    Crouch,
    /// The head turns left and right past the heading dead zone, nodding a little.
    HeadTurn,
}

/// A motion's name and duration, as listed by [`all`].
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct MotionInfo {
    /// The motion.
    pub motion: Motion,
    /// Its name (`"sweep_5ms"`, `"wave"`, ...).
    pub name: &'static str,
    /// Its duration in seconds.
    pub duration_s: f64,
}

/// Every built-in motion with its name and duration.
pub fn all() -> Vec<MotionInfo> {
    Motion::ALL
        .iter()
        .map(|&motion| MotionInfo {
            motion,
            name: motion.name(),
            duration_s: motion.duration_s(),
        })
        .collect()
}

impl Motion {
    /// Every motion, in listing order.
    pub const ALL: [Motion; 5] = [
        Motion::Sweep5MetresPerSecond,
        Motion::Wave,
        Motion::ReachAcross,
        Motion::Crouch,
        Motion::HeadTurn,
    ];

    /// The motion's name.
    pub fn name(self) -> &'static str {
        match self {
            Motion::Sweep5MetresPerSecond => "sweep_5ms",
            Motion::Wave => "wave",
            Motion::ReachAcross => "reach_across",
            Motion::Crouch => "crouch",
            Motion::HeadTurn => "head_turn",
        }
    }

    /// Looks a motion up by its [`name`](Self::name).
    pub fn from_name(name: &str) -> Option<Motion> {
        Self::ALL.iter().copied().find(|m| m.name() == name)
    }

    /// Duration in seconds (the same for every skeleton).
    pub fn duration_s(self) -> f64 {
        match self {
            Motion::Sweep5MetresPerSecond => sweep::DURATION_S,
            Motion::Wave => gestures::WAVE_DURATION_S,
            Motion::ReachAcross => gestures::REACH_DURATION_S,
            Motion::Crouch => gestures::CROUCH_DURATION_S,
            Motion::HeadTurn => gestures::HEAD_TURN_DURATION_S,
        }
    }

    /// The targets at `time_s` (seconds from the motion's start) for `skeleton`.
    pub fn targets(self, skeleton: &Skeleton, time_s: f64) -> ThreePointTargets {
        let t = if time_s.is_finite() {
            time_s.clamp(0.0, self.duration_s())
        } else {
            0.0
        };
        match self {
            Motion::Sweep5MetresPerSecond => Sweep::for_skeleton(skeleton).targets(skeleton, t),
            Motion::Wave => gestures::wave(skeleton, t),
            Motion::ReachAcross => gestures::reach_across(skeleton, t),
            Motion::Crouch => gestures::crouch(skeleton, t),
            Motion::HeadTurn => gestures::head_turn(skeleton, t),
        }
    }
}

/// Size of a skeleton relative to the 1.6 m mannequin the motions were designed on.
pub(crate) fn body_scale(skeleton: &Skeleton) -> f32 {
    let h = skeleton.height();
    if h.is_finite() && h > 0.1 {
        h / 1.6
    } else {
        1.0
    }
}

/// A rest joint position (zero if the bone is missing, which required bones never are).
pub(crate) fn rest(skeleton: &Skeleton, bone: HumanoidBone) -> Vec3 {
    skeleton.rest_position(bone).unwrap_or(Vec3::ZERO)
}

/// Mirrors a point across the body's mid-plane (x ↦ −x).
pub(crate) fn mirror_point(p: Vec3) -> Vec3 {
    Vec3::new(-p.x, p.y, p.z)
}

/// Mirrors a rotation across the body's mid-plane (a left-hand orientation becomes the
/// matching right-hand one).
pub(crate) fn mirror_rotation(q: Quat) -> Quat {
    Quat::from_xyzw(q.x, -q.y, -q.z, q.w)
}

/// The relaxed hand orientation of the neutral stance (left hand): fingers forward, palm
/// turned half inward, thumb up and in, as when holding controllers.
pub(crate) fn neutral_left_hand_rotation() -> Quat {
    Quat::from_rotation_z(-std::f32::consts::FRAC_PI_4)
        * Quat::from_rotation_y(-std::f32::consts::FRAC_PI_2)
}

/// The neutral stance: head at its rest joint looking ahead, hands in front at the waist
/// with the elbows bent, as a performer holds controllers.
pub fn neutral_targets(skeleton: &Skeleton) -> ThreePointTargets {
    let s = body_scale(skeleton);
    let left_shoulder = rest(skeleton, HumanoidBone::LeftUpperArm);
    let right_shoulder = rest(skeleton, HumanoidBone::RightUpperArm);
    let offset = Vec3::new(0.10, -0.30, 0.25) * s;
    let left = neutral_left_hand_rotation();
    ThreePointTargets {
        head: RigidTransform::new(rest(skeleton, HumanoidBone::Head), Quat::IDENTITY),
        left_hand: RigidTransform::new(left_shoulder + offset, left),
        right_hand: RigidTransform::new(
            right_shoulder + mirror_point(offset),
            mirror_rotation(left),
        ),
        extras: Default::default(),
    }
}

/// Smooth 0→1 ease of `t` over `[start, end]` (cubic smoothstep).
pub(crate) fn ease(t: f64, start: f64, end: f64) -> f32 {
    if end <= start {
        return if t < start { 0.0 } else { 1.0 };
    }
    let u = ((t - start) / (end - start)).clamp(0.0, 1.0) as f32;
    u * u * (3.0 - 2.0 * u)
}

/// Blends two transforms (lerp and slerp).
pub(crate) fn blend(a: &RigidTransform, b: &RigidTransform, w: f32) -> RigidTransform {
    RigidTransform::new(
        a.translation.lerp(b.translation, w),
        a.rotation.slerp(b.rotation, w),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_motion_is_listed_named_and_finite() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let listed = all();
        assert_eq!(listed.len(), Motion::ALL.len());
        for info in listed {
            assert_eq!(Motion::from_name(info.name), Some(info.motion));
            assert!(info.duration_s > 1.0);
            for i in 0..=100 {
                let t = info.duration_s * f64::from(i) / 100.0;
                let targets = info.motion.targets(&skeleton, t);
                for p in [targets.head, targets.left_hand, targets.right_hand] {
                    assert!(
                        p.translation.is_finite() && p.rotation.is_finite(),
                        "{}",
                        info.name
                    );
                    assert!((p.rotation.length() - 1.0).abs() < 1e-4);
                }
            }
        }
    }

    #[test]
    fn mirrored_neutral_hands_are_symmetric() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let n = neutral_targets(&skeleton);
        assert!((mirror_point(n.left_hand.translation) - n.right_hand.translation).length() < 1e-6);
        // Right hand: fingers (rest −X) forward, palm (rest −Y) down and inward (+X).
        let fingers = n.right_hand.rotation * Vec3::NEG_X;
        let palm = n.right_hand.rotation * Vec3::NEG_Y;
        assert!(fingers.z > 0.99, "{fingers:?}");
        assert!(palm.x > 0.6 && palm.y < -0.6, "{palm:?}");
    }
}
