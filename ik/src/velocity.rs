//! Pose velocities for the physics (ω_goal): finite differences of consecutive poses over
//! the input timeline, low-pass filtered.
//!
//! Convention (as [`PoseVelocity`]): `angular[b]` is bone `b`'s angular velocity relative to
//! its parent, in the parent's frame, so with `q` its local rotation `dq/dt = ½·ω·q`. Over a
//! step `dt` the finite difference is therefore `ω = rotvec(q₁·q₀⁻¹) / dt`, the shortest
//! rotation between the two samples.

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, PoseVelocity};

/// Gaps longer than this (seconds) between samples are treated as a restart: the
/// difference across them would be meaningless.
pub const MAX_GAP_S: f64 = 0.5;

/// The rotation vector (axis × angle, radians) of a unit quaternion, shortest path.
pub fn rotation_vector(q: Quat) -> Vec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = Vec3::new(q.x, q.y, q.z);
    let sin_half = v.length();
    if sin_half < 1e-7 {
        // Small-angle limit: angle ≈ 2·sin(angle/2).
        return v * 2.0;
    }
    let angle = 2.0 * sin_half.atan2(q.w.clamp(-1.0, 1.0));
    let result = v * (angle / sin_half);
    if result.is_finite() {
        result
    } else {
        Vec3::ZERO
    }
}

/// Raw finite-difference velocities from `before` to `after`, `dt` seconds apart
/// (zero velocities when `dt` is not positive and finite).
pub fn finite_difference(before: &Pose, after: &Pose, dt: f32) -> PoseVelocity {
    let mut velocity = PoseVelocity::default();
    if !(dt.is_finite() && dt > 0.0) {
        return velocity;
    }
    let linear = (after.hips_position - before.hips_position) / dt;
    velocity.hips_linear = if linear.is_finite() {
        linear
    } else {
        Vec3::ZERO
    };
    for i in 0..HumanoidBone::COUNT {
        let change = after.rotations[i] * before.rotations[i].inverse();
        velocity.angular[i] = rotation_vector(change) / dt;
    }
    velocity
}

/// Differentiates a stream of poses: call [`update`](Self::update) with each pose and its
/// time. The output is an exponential moving average of the finite differences with time
/// constant `time_constant_s` (0 = no filtering).
#[derive(Clone, Debug)]
pub struct VelocityEstimator {
    time_constant_s: f32,
    previous: Option<(f64, Pose)>,
    filtered: PoseVelocity,
}

impl VelocityEstimator {
    /// A new estimator; negative or non-finite time constants mean no filtering.
    pub fn new(time_constant_s: f32) -> Self {
        Self {
            time_constant_s: if time_constant_s.is_finite() {
                time_constant_s.max(0.0)
            } else {
                0.0
            },
            previous: None,
            filtered: PoseVelocity::default(),
        }
    }

    /// Forgets the history; the next update returns zero velocities.
    pub fn reset(&mut self) {
        self.previous = None;
        self.filtered = PoseVelocity::default();
    }

    /// Feeds the pose at `time_s` and returns the filtered velocities. The first sample,
    /// a sample after a gap over [`MAX_GAP_S`] or a time that went backwards restarts at zero;
    /// a repeated time returns the last estimate unchanged.
    pub fn update(&mut self, time_s: f64, pose: &Pose) -> PoseVelocity {
        let Some((previous_time, previous_pose)) = &self.previous else {
            self.previous = Some((time_s, pose.clone()));
            self.filtered = PoseVelocity::default();
            return self.filtered.clone();
        };
        let dt = time_s - previous_time;
        if dt == 0.0 {
            return self.filtered.clone();
        }
        if !(dt > 0.0 && dt <= MAX_GAP_S) {
            self.previous = Some((time_s, pose.clone()));
            self.filtered = PoseVelocity::default();
            return self.filtered.clone();
        }
        let raw = finite_difference(previous_pose, pose, dt as f32);
        let alpha = if self.time_constant_s > 0.0 {
            1.0 - (-(dt as f32) / self.time_constant_s).exp()
        } else {
            1.0
        };
        self.filtered.hips_linear += (raw.hips_linear - self.filtered.hips_linear) * alpha;
        for (filtered, raw) in self.filtered.angular.iter_mut().zip(raw.angular) {
            *filtered += (raw - *filtered) * alpha;
        }
        self.previous = Some((time_s, pose.clone()));
        self.filtered.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spinning_pose(t: f32, omega: Vec3) -> Pose {
        let mut pose = pliant_avatar::mannequin::skeleton().rest_pose();
        let angle = omega.length() * t;
        let axis = omega.try_normalize().unwrap_or(Vec3::Y);
        pose.set_rotation(
            HumanoidBone::RightLowerArm,
            Quat::from_axis_angle(axis, angle) * Quat::from_rotation_x(0.3),
        );
        pose.hips_position = Vec3::new(0.0, 0.9, 0.5 * t);
        pose
    }

    #[test]
    fn finite_difference_integrates_back() {
        let omega = Vec3::new(0.5, -2.0, 1.0);
        let dt = 1.0 / 90.0;
        let a = spinning_pose(0.2, omega);
        let b = spinning_pose(0.2 + dt, omega);
        let v = finite_difference(&a, &b, dt);
        let i = HumanoidBone::RightLowerArm.index();
        assert!((v.angular[i] - omega).length() < 1e-3, "{:?}", v.angular[i]);
        // dq/dt = ½ ω q: integrating ω over dt from a gives b.
        let integrated = Quat::from_scaled_axis(v.angular[i] * dt) * a.rotations[i];
        assert!(integrated.dot(b.rotations[i]).abs() > 1.0 - 1e-6);
        assert!((v.hips_linear - Vec3::new(0.0, 0.0, 0.5)).length() < 1e-3);
    }

    #[test]
    fn filtered_estimate_converges_to_the_true_velocity() {
        let omega = Vec3::new(0.0, 3.0, 0.0);
        let mut estimator = VelocityEstimator::new(0.02);
        let mut last = PoseVelocity::default();
        for frame in 0..60 {
            let t = frame as f64 / 90.0;
            last = estimator.update(t, &spinning_pose(t as f32, omega));
        }
        let i = HumanoidBone::RightLowerArm.index();
        assert!((last.angular[i] - omega).length() < 1e-3);
    }

    #[test]
    fn gaps_and_repeats_restart_or_hold() {
        let omega = Vec3::new(0.0, 3.0, 0.0);
        let mut estimator = VelocityEstimator::new(0.0);
        estimator.update(0.0, &spinning_pose(0.0, omega));
        let v = estimator.update(0.01, &spinning_pose(0.01, omega));
        let held = estimator.update(0.01, &spinning_pose(0.01, omega));
        assert_eq!(v, held);
        let after_gap = estimator.update(5.0, &spinning_pose(5.0, omega));
        assert_eq!(after_gap, PoseVelocity::default());
    }

    #[test]
    fn rotation_vector_takes_the_short_way() {
        let q = Quat::from_rotation_z(3.5); // same as -2.78 rad
        let v = rotation_vector(q);
        assert!((v.z + (std::f32::consts::TAU - 3.5)).abs() < 1e-4, "{v:?}");
    }
}
