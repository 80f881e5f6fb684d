//! Targets in body-part terms and their forward kinematics (poses and velocities).

use glam::{Quat, Vec3};
use pliant_avatar::{Pose, PoseVelocity, RigidTransform};

use crate::body::BodyModel;

/// The goal of every drive of one avatar for one step, in part order.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveTargets {
    /// Goal local rotation per part (parent frame; for the hips part: world).
    pub rotation: Vec<Quat>,
    /// Goal angular velocity per part relative to its parent, in the parent frame (for the
    /// hips part: world), rad/s.
    pub angular_velocity: Vec<Vec3>,
    /// Goal world position of the hips joint, m.
    pub hips_position: Vec3,
    /// Goal velocity of the hips joint, m/s.
    pub hips_velocity: Vec3,
}

impl DriveTargets {
    /// Picks the simulated bones' entries out of a pose and its velocity.
    pub fn from_pose(model: &BodyModel, pose: &Pose, velocity: &PoseVelocity) -> Self {
        Self {
            rotation: model
                .parts()
                .iter()
                .map(|p| pose.rotations[p.bone.index()])
                .collect(),
            angular_velocity: model
                .parts()
                .iter()
                .map(|p| velocity.angular[p.bone.index()])
                .collect(),
            hips_position: pose.hips_position,
            hips_velocity: velocity.hips_linear,
        }
    }

    /// World transform of every part (its joint and bone rotation) for these targets.
    pub fn part_transforms(&self, model: &BodyModel) -> Vec<RigidTransform> {
        let mut world: Vec<RigidTransform> = Vec::with_capacity(model.parts().len());
        for (k, part) in model.parts().iter().enumerate() {
            let t = match part.parent {
                None => RigidTransform::new(self.hips_position, self.rotation[k]),
                Some(p) => {
                    let parent = world[p];
                    let offset = part.joint_in_world - model.parts()[p].joint_in_world;
                    RigidTransform::new(
                        parent.transform_point(offset),
                        parent.rotation * self.rotation[k],
                    )
                }
            };
            world.push(t);
        }
        world
    }

    /// World velocity of every part: (linear velocity of its joint, angular velocity).
    pub fn part_velocities(
        &self,
        model: &BodyModel,
        transforms: &[RigidTransform],
    ) -> Vec<(Vec3, Vec3)> {
        let mut out: Vec<(Vec3, Vec3)> = Vec::with_capacity(model.parts().len());
        for (k, part) in model.parts().iter().enumerate() {
            let v = match part.parent {
                None => (self.hips_velocity, self.angular_velocity[k]),
                Some(p) => {
                    let (parent_linear, parent_angular) = out[p];
                    let lever = transforms[k].translation - transforms[p].translation;
                    (
                        parent_linear + parent_angular.cross(lever),
                        parent_angular + transforms[p].rotation * self.angular_velocity[k],
                    )
                }
            };
            out.push(v);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::BodyModel;
    use crate::config::BodyConfig;
    use pliant_avatar::{HumanoidBone, mannequin};

    #[test]
    fn part_transforms_agree_with_skeleton_forward_kinematics() {
        let s = mannequin::skeleton();
        let model = BodyModel::build(&s, None, &BodyConfig::default()).expect("build");
        let mut pose = s.rest_pose();
        pose.set_rotation(HumanoidBone::Spine, Quat::from_rotation_x(0.3));
        pose.set_rotation(HumanoidBone::LeftUpperArm, Quat::from_rotation_z(-1.0));
        pose.set_rotation(HumanoidBone::Hips, Quat::from_rotation_y(0.5));
        let targets = DriveTargets::from_pose(&model, &pose, &PoseVelocity::default());
        let parts = targets.part_transforms(&model);
        let skeleton = s.world_transforms(&pose);
        for (k, part) in model.parts().iter().enumerate() {
            let expected = skeleton[part.bone.index()];
            assert!((parts[k].translation - expected.translation).length() < 1e-5);
            assert!(parts[k].rotation.angle_between(expected.rotation) < 1e-4);
        }
    }
}
