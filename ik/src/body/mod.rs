//! The 3-point body solver: head and hand targets → a full normalized [`Pose`] and its
//! velocities, in the manner of full-body VR IK solvers such as VRIK (written from scratch).
//!
//! Each [`BodySolver::solve`] runs these stages in order:
//! 1. `sanitize_targets`: non-finite targets fall back to the last good ones;
//! 2. `update_heading`: the body yaw follows the head yaw past a dead zone;
//! 3. `place_hips`: hips under the head (offset, crouch share), pulled within leg reach;
//! 4. `solve_spine`: FABRIK hips → head with cone and twist limits, then the hips shift so
//!    the head lands exactly on its target;
//! 5. `update_feet` / `solve_legs`: planted (or stepping, or tracked) feet, two-bone legs;
//! 6. `solve_arms`: shoulder lift/turn, two-bone arms with a non-flipping elbow pole;
//! 7. the velocity estimator differentiates the pose over the input timeline.

mod arms;
mod config;
mod layout;
mod legs;
mod spine;
mod targets;

pub use config::{SolverConfig, SteppingConfig};
pub use targets::{ExtraTargets, ThreePointTargets};

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, PoseVelocity, RigidTransform, Skeleton};

use crate::geometry::{wrap_angle, yaw_of};
use crate::velocity::VelocityEstimator;
use layout::Layout;
use legs::FootState;
use targets::finite_transform;

/// A solved frame: the pose the physics should follow and its velocities (ω_goal).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolvedPose {
    /// The full normalized pose (fingers, eyes, jaw and toes stay at identity).
    pub pose: Pose,
    /// Filtered finite-difference velocities of the pose over the input timeline.
    pub velocity: PoseVelocity,
}

/// Turns head + hand targets into full-body poses for one skeleton, frame after frame.
///
/// It keeps what continuity needs: the body heading, the planted feet (and steps in
/// progress), the last good targets, and the velocity filter. Create one per avatar and
/// call [`solve`](Self::solve) once per input sample, with increasing times.
///
/// # Example
/// ```
/// use pliant_ik::{BodySolver, SolverConfig, ThreePointTargets};
/// let skeleton = pliant_avatar::mannequin::skeleton();
/// let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
/// // Hands in front at the waist, then the right one raised a little.
/// let mut targets: ThreePointTargets = pliant_ik::motions::neutral_targets(&skeleton);
/// targets.right_hand.translation += glam::Vec3::new(0.0, 0.1, 0.05);
/// let solved = solver.solve(0.0, &targets);
/// let world = skeleton.world_transforms(&solved.pose);
/// let hand = world[pliant_avatar::HumanoidBone::RightHand.index()].translation;
/// assert!((hand - targets.right_hand.translation).length() < 0.005);
/// ```
#[derive(Clone, Debug)]
pub struct BodySolver {
    config: SolverConfig,
    layout: Layout,
    rest_pose: Pose,
    /// Scratch: world transforms of the bones solved so far this frame.
    world: [RigidTransform; HumanoidBone::COUNT],
    /// Body yaw about +Y (radians); `None` until the first frame.
    heading: Option<f32>,
    feet: Option<[FootState; 2]>,
    last_targets: ThreePointTargets,
    last_time: Option<f64>,
    velocity: VelocityEstimator,
}

impl BodySolver {
    /// A solver for `skeleton` (any humanoid: optional chest, upper chest, neck and
    /// shoulders may be absent; fingers are left at identity).
    pub fn new(skeleton: &Skeleton, config: SolverConfig) -> Self {
        Self {
            config,
            layout: Layout::new(skeleton),
            rest_pose: skeleton.rest_pose(),
            world: [RigidTransform::IDENTITY; HumanoidBone::COUNT],
            heading: None,
            feet: None,
            last_targets: ThreePointTargets::rest(skeleton),
            last_time: None,
            velocity: VelocityEstimator::new(config.velocity_filter_time),
        }
    }

    /// The configuration in use.
    pub fn config(&self) -> &SolverConfig {
        &self.config
    }

    /// Forgets the heading, the planted feet and the velocity history (e.g. after the
    /// performer recalibrates or the input jumps); the next solve starts afresh.
    pub fn reset(&mut self) {
        self.heading = None;
        self.feet = None;
        self.last_time = None;
        self.velocity.reset();
    }

    /// The current body heading (yaw about +Y, radians), once a frame has been solved.
    pub fn heading(&self) -> Option<f32> {
        self.heading
    }

    /// Solves one frame at input time `time_s` (seconds on the input timeline; velocities
    /// are finite differences over it). Never panics and never returns NaN: non-finite
    /// targets are replaced by the last good ones.
    pub fn solve(&mut self, time_s: f64, targets: &ThreePointTargets) -> SolvedPose {
        let time_s = if time_s.is_finite() {
            time_s
        } else {
            self.last_time.unwrap_or(0.0)
        };
        if self.last_time.is_some_and(|last| time_s < last) {
            // Time went backwards: a new recording or a seek. Start afresh.
            self.reset();
        }
        self.last_time = Some(time_s);
        let targets = self.sanitize_targets(targets);
        let heading = self.update_heading(&targets);
        let heading_rotation = Quat::from_rotation_y(heading);
        let mut pose = self.rest_pose.clone();

        let feet = self.initial_feet(&targets, heading);
        let hips_guess = self.place_hips(&targets, heading_rotation, &feet);
        let hips = self.solve_spine(&mut pose, hips_guess, &targets, heading);
        let feet = self.update_feet(time_s, &targets, hips, heading, feet);
        self.feet = Some(feet);
        self.solve_legs(&mut pose, &targets, &feet);
        self.solve_arms(&mut pose, &targets);

        let velocity = self.velocity.update(time_s, &pose);
        SolvedPose { pose, velocity }
    }

    /// Replaces each non-finite target by the last good one and remembers the good ones.
    fn sanitize_targets(&mut self, targets: &ThreePointTargets) -> ThreePointTargets {
        let last = &self.last_targets;
        let pick =
            |t: &RigidTransform, fallback: RigidTransform| finite_transform(t).unwrap_or(fallback);
        let extras = &targets.extras;
        let clean = ThreePointTargets {
            head: pick(&targets.head, last.head),
            left_hand: pick(&targets.left_hand, last.left_hand),
            right_hand: pick(&targets.right_hand, last.right_hand),
            extras: ExtraTargets {
                hips: extras.hips.as_ref().and_then(finite_transform),
                left_foot: extras.left_foot.as_ref().and_then(finite_transform),
                right_foot: extras.right_foot.as_ref().and_then(finite_transform),
                left_elbow_hint: targets::finite_point(extras.left_elbow_hint),
                right_elbow_hint: targets::finite_point(extras.right_elbow_hint),
                left_knee_hint: targets::finite_point(extras.left_knee_hint),
                right_knee_hint: targets::finite_point(extras.right_knee_hint),
            },
        };
        self.last_targets = clean;
        clean
    }

    /// Heading follows the head's yaw only beyond the dead zone (or the hips tracker's yaw
    /// exactly, when there is one).
    fn update_heading(&mut self, targets: &ThreePointTargets) -> f32 {
        let tracked = targets.extras.hips.and_then(|h| yaw_of(h.rotation));
        let head_yaw = yaw_of(targets.head.rotation);
        let heading = match (tracked, self.heading, head_yaw) {
            (Some(yaw), _, _) => yaw,
            (None, None, yaw) => yaw.unwrap_or(0.0),
            (None, Some(previous), None) => previous,
            (None, Some(previous), Some(yaw)) => {
                let difference = wrap_angle(yaw - previous);
                let excess = difference.abs() - self.config.heading_dead_zone.max(0.0);
                if excess > 0.0 {
                    wrap_angle(previous + excess * difference.signum())
                } else {
                    previous
                }
            }
        };
        self.heading = Some(heading);
        heading
    }

    /// Hips guess: the rest hips relative to the feet, moved by a share of the head's
    /// displacement, then pulled back within leg reach of the planted feet.
    fn place_hips(
        &self,
        targets: &ThreePointTargets,
        heading_rotation: Quat,
        feet: &[FootState; 2],
    ) -> Vec3 {
        if let Some(hips) = targets.extras.hips {
            return hips.translation;
        }
        let layout = &self.layout;
        let config = &self.config;
        let feet_middle = (feet[0].position + feet[1].position) * 0.5;
        let rest_feet_middle = layout.rest_feet_middle();
        let head_reference = feet_middle + heading_rotation * (layout.rest_head - rest_feet_middle);
        let hips_reference = feet_middle + heading_rotation * (layout.rest_hips - rest_feet_middle);
        let delta = targets.head.translation - head_reference;
        let horizontal = Vec3::new(delta.x, 0.0, delta.z) * config.body_position_stiffness;
        let drop = (-delta.y).max(0.0);
        let vertical = if delta.y < 0.0 {
            delta.y * config.crouch_hips_share
        } else {
            delta.y
        };
        let back = heading_rotation * Vec3::NEG_Z * (drop * config.crouch_back_shift);
        let mut hips = hips_reference
            + horizontal
            + Vec3::Y * vertical
            + back
            + heading_rotation * config.hips_offset;
        // Keep each hip joint within its leg's reach of the foot (two passes, as the two
        // legs pull in different directions).
        for _ in 0..2 {
            for (leg, foot) in layout.legs.iter().zip(feet) {
                let hip_joint = hips + heading_rotation * leg.root_offset;
                let from_foot = hip_joint - foot.position;
                let distance = from_foot.length();
                if distance > leg.reach && distance > 0.0 {
                    hips -= from_foot * ((distance - leg.reach) / distance);
                }
            }
        }
        hips
    }
}

#[cfg(test)]
mod tests;
