//! The input contract: target poses arrive at the caller's rate (30–120 Hz) with their
//! velocities and timestamps; the simulation samples them at its own fixed steps,
//! interpolating between samples and briefly extrapolating past the newest one.

use std::collections::VecDeque;

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, PoseVelocity};

/// One accepted target.
#[derive(Clone, Debug, PartialEq)]
pub struct TargetSample {
    /// World-clock time of the sample, s.
    pub time: f64,
    /// The pose (normalized humanoid space).
    pub pose: Pose,
    /// Its velocities.
    pub velocity: PoseVelocity,
}

/// The recent targets of one avatar.
#[derive(Clone, Debug)]
pub struct TargetTrack {
    samples: VecDeque<TargetSample>,
    max_extrapolation_s: f64,
}

const KEPT_SAMPLES: usize = 8;

impl TargetTrack {
    /// A track holding one sample.
    pub fn new(first: TargetSample, max_extrapolation_s: f32) -> Self {
        let mut samples = VecDeque::with_capacity(KEPT_SAMPLES);
        samples.push_back(first);
        Self {
            samples,
            max_extrapolation_s: f64::from(max_extrapolation_s.max(0.0)),
        }
    }

    /// The newest sample.
    pub fn latest(&self) -> &TargetSample {
        // The track is created with one sample and `push` never empties it.
        &self.samples[self.samples.len() - 1]
    }

    /// Adds a sample newer than the newest (the caller checks the order); a sample with the
    /// same time replaces the newest.
    pub fn push(&mut self, sample: TargetSample) {
        if self.latest().time == sample.time {
            self.samples.pop_back();
        }
        self.samples.push_back(sample);
        while self.samples.len() > KEPT_SAMPLES {
            self.samples.pop_front();
        }
    }

    /// The target pose and velocity at world time `t`.
    pub fn sample_at(&self, t: f64) -> (Pose, PoseVelocity) {
        let latest = self.latest();
        if t >= latest.time {
            let ahead = t - latest.time;
            if ahead <= self.max_extrapolation_s {
                return (extrapolate(latest, ahead as f32), latest.velocity.clone());
            }
            let held = extrapolate(latest, self.max_extrapolation_s as f32);
            return (held, PoseVelocity::default());
        }
        let first = &self.samples[0];
        if t <= first.time {
            return (first.pose.clone(), first.velocity.clone());
        }
        let i = self
            .samples
            .iter()
            .position(|s| s.time > t)
            .unwrap_or(self.samples.len() - 1)
            .max(1);
        let (a, b) = (&self.samples[i - 1], &self.samples[i]);
        let w = ((t - a.time) / (b.time - a.time)).clamp(0.0, 1.0) as f32;
        (
            blend_pose(&a.pose, &b.pose, w),
            blend_velocity(&a.velocity, &b.velocity, w),
        )
    }
}

/// Moves a sample forward by `dt` with its own velocities (`dq/dt = ½ ω q`).
fn extrapolate(sample: &TargetSample, dt: f32) -> Pose {
    if dt <= 0.0 {
        return sample.pose.clone();
    }
    let mut pose = sample.pose.clone();
    pose.hips_position += sample.velocity.hips_linear * dt;
    for (q, w) in pose
        .rotations
        .iter_mut()
        .zip(sample.velocity.angular.iter())
    {
        *q = (Quat::from_scaled_axis(*w * dt) * *q).normalize();
    }
    pose
}

/// Slerps every rotation and lerps the hips position.
pub fn blend_pose(a: &Pose, b: &Pose, w: f32) -> Pose {
    let mut rotations = [Quat::IDENTITY; HumanoidBone::COUNT];
    for (i, r) in rotations.iter_mut().enumerate() {
        *r = a.rotations[i].slerp(b.rotations[i], w);
    }
    Pose {
        hips_position: a.hips_position.lerp(b.hips_position, w),
        rotations,
    }
}

/// The mean velocity that carries pose `a` to pose `b` in `dt` seconds: hips displacement
/// over `dt`, and per bone the rotation vector of `b·a⁻¹` (parent frame) over `dt`.
pub fn mean_velocity(a: &Pose, b: &Pose, dt: f32) -> PoseVelocity {
    let inv = 1.0 / dt.max(1e-6);
    let mut angular = [Vec3::ZERO; HumanoidBone::COUNT];
    for (i, w) in angular.iter_mut().enumerate() {
        let mut delta = b.rotations[i] * a.rotations[i].inverse();
        if delta.w < 0.0 {
            delta = -delta;
        }
        *w = delta.to_scaled_axis() * inv;
    }
    PoseVelocity {
        hips_linear: (b.hips_position - a.hips_position) * inv,
        angular,
    }
}

fn blend_velocity(a: &PoseVelocity, b: &PoseVelocity, w: f32) -> PoseVelocity {
    let mut angular = [Vec3::ZERO; HumanoidBone::COUNT];
    for (i, v) in angular.iter_mut().enumerate() {
        *v = a.angular[i].lerp(b.angular[i], w);
    }
    PoseVelocity {
        hips_linear: a.hips_linear.lerp(b.hips_linear, w),
        angular,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pliant_avatar::mannequin;

    fn sample(time: f64, angle: f32, rate: f32) -> TargetSample {
        let mut pose = mannequin::skeleton().rest_pose();
        pose.set_rotation(HumanoidBone::LeftLowerArm, Quat::from_rotation_y(angle));
        let mut velocity = PoseVelocity::default();
        velocity.angular[HumanoidBone::LeftLowerArm.index()] = Vec3::Y * rate;
        TargetSample {
            time,
            pose,
            velocity,
        }
    }

    fn elbow_angle(pose: &Pose) -> f32 {
        let (axis, angle) = pose.rotation(HumanoidBone::LeftLowerArm).to_axis_angle();
        angle * axis.y.signum()
    }

    #[test]
    fn interpolates_between_samples_and_extrapolates_briefly() {
        let mut track = TargetTrack::new(sample(0.0, 0.0, 1.0), 0.05);
        track.push(sample(1.0 / 30.0, 1.0 / 30.0, 1.0));
        let (mid, _) = track.sample_at(1.0 / 60.0);
        assert!((elbow_angle(&mid) - 1.0 / 60.0).abs() < 1e-5);
        let (ahead, v) = track.sample_at(1.0 / 30.0 + 0.02);
        assert!((elbow_angle(&ahead) - (1.0 / 30.0 + 0.02)).abs() < 1e-5);
        assert_eq!(v.angular[HumanoidBone::LeftLowerArm.index()], Vec3::Y);
        // Past the extrapolation window the pose is held with zero velocity.
        let (held, v) = track.sample_at(1.0);
        assert!((elbow_angle(&held) - (1.0 / 30.0 + 0.05)).abs() < 1e-5);
        assert_eq!(v, PoseVelocity::default());
    }

    /// The step velocity carries the step's start pose exactly to its end pose (so the
    /// implicit PD, aiming at `q + h·ω`, aims at the end pose).
    #[test]
    fn mean_velocity_carries_one_pose_to_the_other() {
        let a = sample(0.0, 0.2, 0.0);
        let mut b = sample(0.0, 1.1, 0.0);
        b.pose.hips_position += Vec3::new(0.1, -0.05, 0.3);
        let dt = 1.0 / 120.0;
        let v = mean_velocity(&a.pose, &b.pose, dt);
        let moved = extrapolate(
            &TargetSample {
                time: 0.0,
                pose: a.pose.clone(),
                velocity: v,
            },
            dt,
        );
        assert!((moved.hips_position - b.pose.hips_position).length() < 1e-5);
        for (x, y) in moved.rotations.iter().zip(&b.pose.rotations) {
            assert!(x.angle_between(*y) < 1e-4);
        }
    }
}
