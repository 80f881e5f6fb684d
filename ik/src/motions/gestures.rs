//! The other scripted motions: a wave, reaching across the body, a crouch and a head turn.
//! Each eases out of the neutral stance, does its thing, and eases back.

use glam::{Mat3, Quat, Vec3};
use pliant_avatar::{HumanoidBone, RigidTransform, Skeleton};

use super::{blend, body_scale, ease, neutral_targets, rest};
use crate::ThreePointTargets;
use crate::geometry::{rotation_arc, unit_or};

pub(crate) const WAVE_DURATION_S: f64 = 4.0;
pub(crate) const REACH_DURATION_S: f64 = 3.0;
pub(crate) const CROUCH_DURATION_S: f64 = 4.0;
pub(crate) const HEAD_TURN_DURATION_S: f64 = 4.0;

/// Right hand raised beside the head, palm forward, waving side to side at 1.5 Hz.
pub(crate) fn wave(skeleton: &Skeleton, t: f64) -> ThreePointTargets {
    let s = body_scale(skeleton);
    let mut targets = neutral_targets(skeleton);
    let shoulder = rest(skeleton, HumanoidBone::RightUpperArm);
    let centre = shoulder + Vec3::new(-0.20, 0.22, 0.15) * s;
    let phase = (std::f64::consts::TAU * 1.5 * (t - 0.8).max(0.0)).sin() as f32;
    let amplitude = ease(t, 0.8, 1.2) * (1.0 - ease(t, 2.8, 3.2));
    // Fingers (rest −X) up, palm (rest −Y) forward.
    let palm_forward = Quat::from_mat3(&Mat3::from_cols(Vec3::NEG_Y, Vec3::NEG_Z, Vec3::X));
    let waving = RigidTransform::new(
        centre + Vec3::X * (0.10 * s * phase * amplitude),
        Quat::from_rotation_z(0.35 * phase * amplitude) * palm_forward,
    );
    let raise = ease(t, 0.0, 0.8) * (1.0 - ease(t, 3.2, 4.0));
    targets.right_hand = blend(&targets.right_hand, &waving, raise);
    targets
}

/// The left hand reaches across to the right front of the body and back; the head leans
/// after it a little.
pub(crate) fn reach_across(skeleton: &Skeleton, t: f64) -> ThreePointTargets {
    let s = body_scale(skeleton);
    let mut targets = neutral_targets(skeleton);
    let left_shoulder = rest(skeleton, HumanoidBone::LeftUpperArm);
    let right_shoulder = rest(skeleton, HumanoidBone::RightUpperArm);
    let far = right_shoulder + Vec3::new(0.0, -0.08, 0.32) * s;
    let along = unit_or(far - left_shoulder, Vec3::Z);
    // Fingers (rest +X) along the reach, palm as close to down as that allows.
    let reaching = RigidTransform::new(far, rotation_arc(Vec3::X, along));
    let w = ease(t, 0.0, 1.0) * (1.0 - ease(t, 2.0, 3.0));
    targets.left_hand = blend(&targets.left_hand, &reaching, w);
    targets.head.translation += Vec3::new(-0.03, -0.02, 0.04) * (s * w);
    targets.head.rotation = Quat::from_rotation_y(-0.3 * w) * Quat::from_rotation_x(0.15 * w);
    targets
}

/// The head drops 0.35 m (scaled) and moves a little forward, holds, and rises; the hands
/// follow the head.
pub(crate) fn crouch(skeleton: &Skeleton, t: f64) -> ThreePointTargets {
    let s = body_scale(skeleton);
    let mut targets = neutral_targets(skeleton);
    let w = ease(t, 0.3, 1.8) * (1.0 - ease(t, 2.4, 3.9));
    let drop = Vec3::new(0.0, -0.35, 0.08) * (s * w);
    targets.head.translation += drop;
    targets.head.rotation = Quat::from_rotation_x(0.2 * w);
    for hand in [&mut targets.left_hand, &mut targets.right_hand] {
        hand.translation += drop + Vec3::new(0.0, 0.05, 0.05) * (s * w);
    }
    targets
}

/// The head turns ±70° (past the 25° heading dead zone) over 4 s while nodding ±10°; the
/// hands stay in the neutral stance.
pub(crate) fn head_turn(skeleton: &Skeleton, t: f64) -> ThreePointTargets {
    let mut targets = neutral_targets(skeleton);
    let envelope = ease(t, 0.0, 0.5) * (1.0 - ease(t, 3.5, 4.0));
    let yaw = 70f32.to_radians() * (std::f64::consts::TAU * t / 3.0).sin() as f32 * envelope;
    let pitch = 10f32.to_radians() * (std::f64::consts::TAU * t / 1.5).sin() as f32 * envelope;
    targets.head.rotation = Quat::from_rotation_y(yaw) * Quat::from_rotation_x(pitch);
    targets
}
