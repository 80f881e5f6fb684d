//! One leg of the body model and its two-bone solve: the hip, knee and ankle rotations that
//! put the foot's joint at a world point with a given world rotation, keeping the knee's
//! bend plane of the pose it starts from.
//!
//! Written here rather than taken from `pliant-ik`: the simulation must not depend on the
//! IK crate, and this solve works on the body model's parts (their rest joint offsets and
//! the pose's part transforms), not on a skeleton.

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, RigidTransform};

use crate::body::BodyModel;

/// The parts of one leg (indices into [`BodyModel::parts`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Leg {
    /// The thigh (its joint is the hip).
    pub upper: usize,
    /// The shank (its joint is the knee).
    pub lower: usize,
    /// The foot (its joint is the ankle).
    pub foot: usize,
    /// Hip to knee, m.
    pub upper_length: f32,
    /// Knee to ankle, m.
    pub lower_length: f32,
}

impl Leg {
    /// The left (`left`) or right leg of `model`; `None` when the model lacks one of its
    /// three bones or they are not a chain.
    pub fn of(model: &BodyModel, left: bool) -> Option<Leg> {
        let (u, l, f) = if left {
            (
                HumanoidBone::LeftUpperLeg,
                HumanoidBone::LeftLowerLeg,
                HumanoidBone::LeftFoot,
            )
        } else {
            (
                HumanoidBone::RightUpperLeg,
                HumanoidBone::RightLowerLeg,
                HumanoidBone::RightFoot,
            )
        };
        let (upper, lower, foot) = (model.part_of(u)?, model.part_of(l)?, model.part_of(f)?);
        let parts = model.parts();
        if parts[lower].parent != Some(upper) || parts[foot].parent != Some(lower) {
            return None;
        }
        parts[upper].parent?;
        let upper_length = parts[lower].joint_in_world - parts[upper].joint_in_world;
        let lower_length = parts[foot].joint_in_world - parts[lower].joint_in_world;
        let (upper_length, lower_length) = (upper_length.length(), lower_length.length());
        (upper_length > 1e-3 && lower_length > 1e-3).then_some(Leg {
            upper,
            lower,
            foot,
            upper_length,
            lower_length,
        })
    }

    /// Hip to ankle with the knee straight, m.
    pub fn length(&self) -> f32 {
        self.upper_length + self.lower_length
    }

    /// Solves the leg of `pose` (whose part transforms are `parts`) so that the ankle is at
    /// `ankle` and the foot turned to `foot_rotation` (world); writes the thigh's, shank's
    /// and foot's local rotations into `pose`. A point out of reach is reached toward.
    pub fn solve(
        &self,
        model: &BodyModel,
        parts: &[RigidTransform],
        ankle: Vec3,
        foot_rotation: Quat,
        pose: &mut Pose,
    ) {
        let hip = parts[self.upper].translation;
        let knee = parts[self.lower].translation;
        let (mut thigh, mut shank) = (parts[self.upper].rotation, parts[self.lower].rotation);
        let (la, lb) = (self.upper_length, self.lower_length);
        let to_goal = ankle - hip;
        let d = to_goal
            .length()
            .clamp((la - lb).abs() + 1e-4, (la + lb) * (1.0 - 1e-4));
        // The knee: bend (or straighten) about the thigh's side axis, always the same one (an
        // axis taken from the pose's own bend flips as the leg passes straight, and the knee
        // with it). The bend is measured in the plane across that axis.
        let (a, b) = (knee - hip, parts[self.foot].translation - knee);
        let axis = (thigh * Vec3::X).normalize_or(Vec3::X);
        let across = |v: Vec3| v - axis * v.dot(axis);
        let interior_now = across(-a).angle_between(across(b));
        let cos_goal = ((la * la + lb * lb - d * d) / (2.0 * la * lb)).clamp(-1.0, 1.0);
        let bend = Quat::from_axis_angle(axis, interior_now - cos_goal.acos());
        shank = (bend * shank).normalize();
        let ankle_now = knee + bend * b;
        // The whole leg: turn about the hip onto the goal.
        let swing = Quat::from_rotation_arc(
            (ankle_now - hip).normalize_or(Vec3::NEG_Y),
            to_goal.normalize_or(Vec3::NEG_Y),
        );
        thigh = (swing * thigh).normalize();
        shank = (swing * shank).normalize();
        let parent = model.parts()[self.upper]
            .parent
            .map_or(Quat::IDENTITY, |p| parts[p].rotation);
        let bones = model.parts();
        pose.rotations[bones[self.upper].bone.index()] = (parent.inverse() * thigh).normalize();
        pose.rotations[bones[self.lower].bone.index()] = (thigh.inverse() * shank).normalize();
        pose.rotations[bones[self.foot].bone.index()] =
            (shank.inverse() * foot_rotation).normalize();
    }

    /// How far (m) the hip at `hip` must come down for the ankle to reach `ankle` with the
    /// leg stretched no more than `stretch` (hip to ankle, m; zero when it reaches
    /// already).
    pub fn drop_to_reach(&self, hip: Vec3, ankle: Vec3, stretch: f32) -> f32 {
        let reach = stretch.min(0.999 * self.length());
        let flat = Vec3::new(ankle.x - hip.x, 0.0, ankle.z - hip.z).length();
        let height = (reach * reach - flat * flat).max(0.0).sqrt();
        (hip.y - ankle.y - height).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::BodyModel;
    use crate::config::BodyConfig;
    use crate::kinematics::DriveTargets;
    use pliant_avatar::{PoseVelocity, mannequin};

    fn transforms(model: &BodyModel, pose: &Pose) -> Vec<RigidTransform> {
        DriveTargets::from_pose(model, pose, &PoseVelocity::default()).part_transforms(model)
    }

    #[test]
    fn the_solved_leg_puts_the_ankle_and_the_foot_where_asked() {
        let skeleton = mannequin::skeleton();
        let model = BodyModel::build(&skeleton, None, &BodyConfig::default()).expect("model");
        let mut pose = skeleton.rest_pose();
        for left in [true, false] {
            let leg = Leg::of(&model, left).expect("a leg");
            let parts = transforms(&model, &pose);
            let start = parts[leg.foot].translation;
            for offset in [
                Vec3::new(0.0, 0.1, 0.0),
                Vec3::new(0.15, 0.05, 0.2),
                Vec3::new(-0.1, 0.2, -0.25),
            ] {
                let goal = start + offset;
                let turn = Quat::from_rotation_y(0.3);
                let parts = transforms(&model, &pose);
                leg.solve(&model, &parts, goal, turn, &mut pose);
                let after = transforms(&model, &pose);
                let miss = (after[leg.foot].translation - goal).length();
                assert!(miss < 2e-3, "ankle missed {goal} by {miss} m");
                assert!(after[leg.foot].rotation.angle_between(turn) < 1e-3);
                // The knee bends forward, as a knee does.
                let knee = after[leg.lower].translation;
                let mid = 0.5 * (after[leg.upper].translation + goal);
                assert!(
                    knee.z >= mid.z - 1e-3,
                    "knee bent backward: {knee} vs {mid}"
                );
            }
        }
    }

    #[test]
    fn a_far_ankle_asks_the_hip_to_come_down() {
        let skeleton = mannequin::skeleton();
        let model = BodyModel::build(&skeleton, None, &BodyConfig::default()).expect("model");
        let leg = Leg::of(&model, true).expect("a leg");
        let hip = Vec3::new(0.0, 1.0, 0.0);
        let below = Vec3::new(0.0, 1.0 - 0.9 * leg.length(), 0.0);
        let stretch = 0.97 * leg.length();
        assert_eq!(leg.drop_to_reach(hip, below, stretch), 0.0);
        let far = below + Vec3::new(0.5 * leg.length(), 0.0, 0.0);
        let drop = leg.drop_to_reach(hip, far, stretch);
        assert!(drop > 0.0);
        let lowered = hip - Vec3::new(0.0, drop, 0.0);
        assert!(((far - lowered).length() - stretch).abs() < 1e-4);
    }
}
