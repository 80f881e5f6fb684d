//! A joint-space motion for physics benchmarks: both arms swing at the shoulder and bend at
//! the elbow at 1.2 Hz, with exact angular velocities (no IK involved).

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, PoseVelocity, Skeleton};

/// The pose and velocity of the arm swing at time `t` (s): both arms, shoulder and elbow,
/// 1.2 Hz, from the rest pose. The whole-scene bench (`pliant bench sim`) and the sim's
/// criterion benches step the physics with it.
pub fn arm_swing(skeleton: &Skeleton, t: f64) -> (Pose, PoseVelocity) {
    let w = std::f64::consts::TAU * 1.2;
    let (s, c) = ((w * t).sin() as f32, (w * t).cos() as f32);
    let wf = w as f32;
    let mut pose = skeleton.rest_pose();
    let mut velocity = PoseVelocity::default();
    for (upper, lower, sign) in [
        (
            HumanoidBone::RightUpperArm,
            HumanoidBone::RightLowerArm,
            1.0,
        ),
        (HumanoidBone::LeftUpperArm, HumanoidBone::LeftLowerArm, -1.0),
    ] {
        pose.set_rotation(upper, Quat::from_rotation_z(sign * 0.9 * s));
        velocity.angular[upper.index()] = Vec3::Z * sign * 0.9 * wf * c;
        pose.set_rotation(lower, Quat::from_rotation_y(-sign * 0.6 * (1.0 - c)));
        velocity.angular[lower.index()] = Vec3::Y * -sign * 0.6 * wf * s;
    }
    (pose, velocity)
}
