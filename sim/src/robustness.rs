//! Keeping bad input and numerical blow-ups out of the simulation: targets are validated and
//! clamped before they are used, and a blown-up avatar is detected after each step.

use glam::Vec3;
use pliant_avatar::{Pose, PoseVelocity};
use serde::Serialize;

use crate::config::Limits;
use crate::target::TargetSample;

/// Why a target was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TargetRejection {
    /// A number in the pose, velocity or time is NaN or infinite.
    #[error("the target contains a NaN or infinite number")]
    NonFinite,
    /// A rotation is (near) zero and cannot be normalised.
    #[error("the target contains a zero-length rotation")]
    DegenerateRotation,
    /// Older than the newest accepted target.
    #[error("the target is older than the newest accepted one")]
    OutOfOrder,
}

/// What happened to a target handed to the simulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum TargetOutcome {
    /// Used as given.
    Accepted,
    /// Used after clamping (a teleport, an absurd speed, a non-unit rotation).
    Clamped,
    /// Ignored.
    Rejected,
}

/// Validates a target against the previous accepted one; returns the sample to use and
/// whether anything was clamped.
pub fn sanitize_target(
    time: f64,
    pose: &Pose,
    velocity: &PoseVelocity,
    previous: Option<&TargetSample>,
    limits: &Limits,
) -> Result<(TargetSample, bool), TargetRejection> {
    let finite_velocity =
        velocity.hips_linear.is_finite() && velocity.angular.iter().all(|w| w.is_finite());
    if !time.is_finite() || !pose.is_finite() || !finite_velocity {
        return Err(TargetRejection::NonFinite);
    }
    if let Some(prev) = previous
        && time < prev.time
    {
        return Err(TargetRejection::OutOfOrder);
    }
    let mut clamped = false;
    let mut pose = pose.clone();
    for q in pose.rotations.iter_mut() {
        let len = q.length();
        if len < 1e-3 {
            return Err(TargetRejection::DegenerateRotation);
        }
        if (len - 1.0).abs() > 1e-3 {
            clamped = true;
        }
        *q /= len;
    }
    let mut velocity = velocity.clone();
    for w in velocity.angular.iter_mut() {
        clamped |= clamp_length(w, limits.max_joint_speed);
    }
    clamped |= clamp_length(&mut velocity.hips_linear, limits.max_root_speed);
    if let Some(prev) = previous {
        // A hips jump faster than max_root_speed is a teleport: approach it at that speed.
        let dt = (time - prev.time) as f32;
        let allowed = limits.max_root_speed * dt + 0.02;
        let mut step = pose.hips_position - prev.pose.hips_position;
        if clamp_length(&mut step, allowed) {
            pose.hips_position = prev.pose.hips_position + step;
            clamped = true;
        }
    }
    Ok((
        TargetSample {
            time,
            pose,
            velocity,
        },
        clamped,
    ))
}

/// Shortens `v` to `max` if longer; returns whether it did.
fn clamp_length(v: &mut Vec3, max: f32) -> bool {
    let len = v.length();
    if len > max {
        *v *= max / len;
        true
    } else {
        false
    }
}

/// Whether one body's state is out of the sane range.
pub fn is_blown_up(
    position: Vec3,
    linear_velocity: Vec3,
    angular_velocity: Vec3,
    target_position: Vec3,
    limits: &Limits,
) -> bool {
    !position.is_finite()
        || !linear_velocity.is_finite()
        || !angular_velocity.is_finite()
        || linear_velocity.length() > limits.blowup_speed
        || angular_velocity.length() > limits.blowup_angular_speed
        || (position - target_position).length() > limits.blowup_distance
}

#[cfg(test)]
mod tests {
    use super::*;
    use pliant_avatar::{HumanoidBone, mannequin};

    fn rest() -> Pose {
        mannequin::skeleton().rest_pose()
    }

    #[test]
    fn nan_and_zero_rotations_are_rejected() {
        let limits = Limits::default();
        let mut pose = rest();
        pose.hips_position.x = f32::NAN;
        let v = PoseVelocity::default();
        assert_eq!(
            sanitize_target(0.0, &pose, &v, None, &limits).err(),
            Some(TargetRejection::NonFinite)
        );
        let mut pose = rest();
        pose.rotations[HumanoidBone::Head.index()] = glam::Quat::from_xyzw(0.0, 0.0, 0.0, 0.0);
        assert_eq!(
            sanitize_target(0.0, &pose, &v, None, &limits).err(),
            Some(TargetRejection::DegenerateRotation)
        );
        let mut v = PoseVelocity::default();
        v.angular[3] = Vec3::INFINITY;
        assert!(sanitize_target(0.0, &rest(), &v, None, &limits).is_err());
    }

    #[test]
    fn a_teleport_is_clamped_to_the_root_speed_limit() {
        let limits = Limits::default();
        let v = PoseVelocity::default();
        let (first, _) = sanitize_target(0.0, &rest(), &v, None, &limits).expect("ok");
        let mut far = rest();
        far.hips_position += Vec3::X * 100.0;
        let (s, clamped) = sanitize_target(0.1, &far, &v, Some(&first), &limits).expect("ok");
        assert!(clamped);
        let moved = (s.pose.hips_position - first.pose.hips_position).length();
        assert!((moved - (15.0 * 0.1 + 0.02)).abs() < 1e-4, "{moved}");
        assert_eq!(
            sanitize_target(-1.0, &rest(), &v, Some(&first), &limits).err(),
            Some(TargetRejection::OutOfOrder)
        );
    }
}
