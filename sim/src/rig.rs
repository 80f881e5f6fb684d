//! One avatar's body instantiated in a rapier world: a dynamic rigid body per part, impulse
//! ball joints with implicit (ForceBased) angular motors, and the root PD as a 6-DoF motor
//! joint to a fixed anchor. Used by both the tracking and the main simulation.
//!
//! Full quaternion targets are driven by rewriting each joint's parent-side frame every step
//! to `anchor · R_goal`, so the motor's goal is always the identity (target 0) and its target
//! velocity is `R_goal⁻¹ · ω_goal` (physics-rapier.md, "Per-axis error and full 3-D targets").

use glam::Vec3;
use pliant_avatar::RigidTransform;
use rapier3d::prelude::{
    GenericJointBuilder, ImpulseJointHandle, InteractionGroups, JointAxesMask, JointAxis,
    MassProperties, MotorModel, PhysicsWorld, Pose, RigidBodyBuilder, RigidBodyHandle,
    RigidBodyType,
};

use crate::body::BodyModel;
#[cfg(test)]
use crate::body::gains::PdGains;
#[cfg(test)]
use crate::config::RootGains;
use crate::kinematics::DriveTargets;

/// A joint may always turn this many times as fast as the step's goal turns it
/// ([`Rig::limit_joint_speeds`]): room for the drives' own overshoot.
const GOAL_SPEED_MARGIN: f32 = 2.0;

const ANGULAR: [JointAxis; 3] = [JointAxis::AngX, JointAxis::AngY, JointAxis::AngZ];
const LINEAR: [JointAxis; 3] = [JointAxis::LinX, JointAxis::LinY, JointAxis::LinZ];

/// How the rig's colliders are set up (main simulation only).
#[derive(Clone, Copy, Debug)]
pub struct ColliderSetup {
    /// Collision groups of every part.
    pub groups: InteractionGroups,
    /// Friction coefficient.
    pub friction: f32,
    /// Restitution.
    pub restitution: f32,
    /// Tag stored in each collider's `user_data` (the part index is added in the low bits).
    pub user_data_base: u128,
}

/// Torques and forces a rig's drives exerted during the last step.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct DriveWrenches {
    /// Torque each joint's PD exerted on its child part, in the parent part's frame, N·m
    /// (the parent got the opposite). Entry 0 (hips) is zero.
    pub joint_torque_in_parent: Vec<Vec3>,
    /// Force the root PD exerted on the hips at the hips joint, world, N.
    pub root_force: Vec3,
    /// Torque the root PD exerted on the hips, world, N·m.
    pub root_torque: Vec3,
}

/// Handles of one avatar's bodies and joints in a world.
#[derive(Clone, Debug)]
pub struct Rig {
    /// Body per part.
    pub bodies: Vec<RigidBodyHandle>,
    /// Joint to the parent per part (`None` for the hips).
    pub joints: Vec<Option<ImpulseJointHandle>>,
    /// The fixed body the root PD pulls against.
    pub anchor: RigidBodyHandle,
    /// The root PD joint (anchor → hips).
    pub root_joint: ImpulseJointHandle,
}

impl Rig {
    /// Inserts the avatar's bodies at the given part transforms and velocities.
    pub fn insert(
        world: &mut PhysicsWorld,
        model: &BodyModel,
        transforms: &[RigidTransform],
        velocities: &[(Vec3, Vec3)],
        colliders: Option<ColliderSetup>,
    ) -> Rig {
        let mut bodies = Vec::with_capacity(model.parts().len());
        for (k, part) in model.parts().iter().enumerate() {
            let mass = MassProperties::with_inertia_matrix(
                part.inertia.com,
                part.mass,
                part.inertia.inertia,
            );
            let t = transforms[k];
            let body = RigidBodyBuilder::dynamic()
                .pose(Pose::from_parts(t.translation, t.rotation))
                .additional_mass_properties(mass)
                .gravity_scale(0.0)
                .can_sleep(false)
                .gyroscopic_forces_enabled(false)
                .allow_fast_rotation(true)
                .build();
            let handle = world.insert_body(body);
            bodies.push(handle);
            if let Some(setup) = colliders {
                let collider = part
                    .shape
                    .collider()
                    .collision_groups(setup.groups)
                    .friction(setup.friction)
                    .restitution(setup.restitution)
                    .user_data(setup.user_data_base | k as u128);
                world.insert_collider(collider, Some(handle));
            }
        }
        let mut joints = Vec::with_capacity(model.parts().len());
        for (k, part) in model.parts().iter().enumerate() {
            joints.push(part.parent.map(|p| {
                let anchor = part.joint_in_world - model.parts()[p].joint_in_world;
                let mut joint = GenericJointBuilder::new(JointAxesMask::LOCKED_SPHERICAL_AXES)
                    .local_anchor1(anchor)
                    .local_anchor2(Vec3::ZERO)
                    .contacts_enabled(false);
                for axis in ANGULAR {
                    joint = joint
                        .motor_model(axis, MotorModel::ForceBased)
                        .set_motor(axis, 0.0, 0.0, 0.0, 0.0);
                }
                world.insert_impulse_joint(bodies[p], bodies[k], joint)
            }));
        }
        let anchor = world.insert_body(RigidBodyBuilder::fixed());
        let mut root = GenericJointBuilder::new(JointAxesMask::empty())
            .local_frame1(Pose::from_parts(
                transforms[0].translation,
                transforms[0].rotation,
            ))
            .contacts_enabled(false);
        for axis in LINEAR.into_iter().chain(ANGULAR) {
            root = root
                .motor_model(axis, MotorModel::ForceBased)
                .set_motor(axis, 0.0, 0.0, 0.0, 0.0);
        }
        let root_joint = world.insert_impulse_joint(anchor, bodies[0], root);
        let mut rig = Rig {
            bodies,
            joints,
            anchor,
            root_joint,
        };
        rig.teleport(world, model, transforms, velocities);
        rig
    }

    /// Puts every part at a transform with a velocity (joint linear velocity, angular).
    pub fn teleport(
        &mut self,
        world: &mut PhysicsWorld,
        model: &BodyModel,
        transforms: &[RigidTransform],
        velocities: &[(Vec3, Vec3)],
    ) {
        for (k, part) in model.parts().iter().enumerate() {
            let Some(body) = world.bodies.get_mut(self.bodies[k]) else {
                continue;
            };
            let t = transforms[k];
            let (linear, angular) = velocities[k];
            body.set_position(Pose::from_parts(t.translation, t.rotation), true);
            body.set_linvel(linear + angular.cross(t.rotation * part.inertia.com), true);
            body.set_angvel(angular, true);
            body.reset_forces(false);
            body.reset_torques(false);
        }
    }

    /// Rewrites every joint's frame and motor to drive toward `targets` with the implicit PD
    /// `gains[k] · factor` (joints) and `root` (hips to the world), rapier's own way (the
    /// tests compare the articulated-body solver with it).
    #[cfg(test)]
    pub fn drive(
        &mut self,
        world: &mut PhysicsWorld,
        targets: &DriveTargets,
        gains: &[PdGains],
        factor: f32,
        root: RootGains,
    ) {
        for (k, joint) in self.joints.iter().enumerate() {
            let Some(handle) = joint else { continue };
            let Some(joint) = world.impulse_joints.get_mut(*handle, false) else {
                continue;
            };
            let goal = targets.rotation[k];
            let anchor = joint.data.local_frame1.translation;
            joint.data.set_local_frame1(Pose::from_parts(anchor, goal));
            let velocity_in_frame = goal.inverse() * targets.angular_velocity[k];
            let g = gains[k].scaled(factor);
            for (a, axis) in ANGULAR.into_iter().enumerate() {
                let m = &mut joint.data.motors[axis as usize];
                m.target_pos = 0.0;
                m.target_vel = velocity_in_frame[a];
                m.stiffness = g.stiffness;
                m.damping = g.damping;
            }
        }
        if let Some(joint) = world.impulse_joints.get_mut(self.root_joint, false) {
            let goal = targets.rotation[0];
            joint
                .data
                .set_local_frame1(Pose::from_parts(targets.hips_position, goal));
            let linear = goal.inverse() * targets.hips_velocity;
            let angular = goal.inverse() * targets.angular_velocity[0];
            for a in 0..3 {
                let m = &mut joint.data.motors[LINEAR[a] as usize];
                m.target_pos = 0.0;
                m.target_vel = linear[a];
                m.stiffness = root.linear_p;
                m.damping = root.linear_d;
                let m = &mut joint.data.motors[ANGULAR[a] as usize];
                m.target_pos = 0.0;
                m.target_vel = angular[a];
                m.stiffness = root.angular_p;
                m.damping = root.angular_d;
            }
        }
    }

    /// Turns every drive motor off: the main world's PDs are solved by the articulated-body
    /// solver and applied as torques. (A motor axis with zero gains would be a rigid
    /// velocity lock, so the axes are cleared, not zeroed.)
    pub fn release_motors(&self, world: &mut PhysicsWorld) {
        for handle in self.joints.iter().flatten().chain([&self.root_joint]) {
            if let Some(joint) = world.impulse_joints.get_mut(*handle, false) {
                joint.data.motor_axes = JointAxesMask::empty();
            }
        }
    }

    /// Every part's (joint-point linear velocity, angular velocity), world.
    pub fn velocities(&self, world: &PhysicsWorld, model: &BodyModel, out: &mut Vec<(Vec3, Vec3)>) {
        out.clear();
        out.extend(self.bodies.iter().zip(model.parts()).map(|(&h, part)| {
            world
                .bodies
                .get(h)
                .map(|b| {
                    let angular = b.angvel();
                    // rapier's linvel is the centre of mass's.
                    let com = *b.rotation() * part.inertia.com;
                    (b.linvel() - angular.cross(com), angular)
                })
                .unwrap_or_default()
        }));
    }

    /// Part `k`'s joint (position, linear velocity), world; `None` if its body is gone.
    pub fn joint_state(
        &self,
        world: &PhysicsWorld,
        model: &BodyModel,
        k: usize,
    ) -> Option<(Vec3, Vec3)> {
        let body = world.bodies.get(*self.bodies.get(k)?)?;
        let com = *body.rotation() * model.parts().get(k)?.inertia.com;
        Some((body.translation(), body.linvel() - body.angvel().cross(com)))
    }

    /// Limits every joint's angular speed relative to its parent to `max` rad/s (root to
    /// leaves, so a child is limited against its parent's limited motion). A light part
    /// struck off centre — a hand grazed by a spinning ball — would otherwise spin at
    /// hundreds of rad/s, faster than any human joint; the limit stands for the joint's
    /// range and tissue, which the model does not have. A joint whose `goal` (the step's
    /// targets) turns fast may turn up to [`GOAL_SPEED_MARGIN`] times as fast as the goal.
    pub fn limit_joint_speeds(
        &self,
        world: &mut PhysicsWorld,
        model: &BodyModel,
        max: f32,
        goal: &DriveTargets,
    ) {
        if !(max.is_finite() && max > 0.0) {
            return;
        }
        for (k, part) in model.parts().iter().enumerate() {
            let Some(p) = part.parent else { continue };
            // The performer's own motion is never clipped: a held 60 Hz sample turns a joint
            // by a whole input interval's angle in one physics step (150 rad/s at the elbow
            // at 240 Hz physics), and the drives follow it.
            let goal_speed = goal.angular_velocity.get(k).map_or(0.0, |w| w.length());
            let max = max.max(GOAL_SPEED_MARGIN * goal_speed);
            let (Some(&child), Some(&parent)) = (self.bodies.get(k), self.bodies.get(p)) else {
                continue;
            };
            let Some(parent_w) = world.bodies.get(parent).map(|b| b.angvel()) else {
                continue;
            };
            let Some(body) = world.bodies.get_mut(child) else {
                continue;
            };
            let relative = body.angvel() - parent_w;
            let speed = relative.length();
            if speed > max && speed.is_finite() {
                body.set_angvel(parent_w + relative * (max / speed), true);
            }
        }
    }

    /// Every body's (centre-of-mass linear velocity, angular velocity) as rapier has it.
    pub fn com_velocities(&self, world: &PhysicsWorld, out: &mut Vec<(Vec3, Vec3)>) {
        out.clear();
        out.extend(self.bodies.iter().map(|&h| {
            world
                .bodies
                .get(h)
                .map(|b| (b.linvel(), b.angvel()))
                .unwrap_or_default()
        }));
    }

    /// Puts every part's joint back where its parent's pose says it is (positions only;
    /// rotations and velocities stay). rapier integrates each body along its own velocity,
    /// so a turning limb drifts off its joint by `r·θ²/2` per step until the constraint
    /// pulls it back: at 16 rad/s and 120 Hz that is millimetres per joint per step, and an
    /// integrator unlike the tracking sim's, which keeps the chain exact. Projecting the
    /// positions after each step makes the main world integrate the chain the same way.
    pub fn snap_joints(&self, world: &mut PhysicsWorld, model: &BodyModel) {
        for (k, part) in model.parts().iter().enumerate() {
            let Some(p) = part.parent else { continue };
            let Some(parent) = world.bodies.get(self.bodies[p]) else {
                continue;
            };
            if !parent.is_dynamic() {
                return;
            }
            let offset = part.joint_in_world - model.parts()[p].joint_in_world;
            let joint = parent.translation() + *parent.rotation() * offset;
            if let Some(body) = world.bodies.get_mut(self.bodies[k]) {
                let rotation = *body.rotation();
                body.set_position(Pose::from_parts(joint, rotation), false);
            }
        }
    }

    /// Sets every part's (centre-of-mass linear, angular) velocity.
    pub fn set_velocities(&self, world: &mut PhysicsWorld, velocities: &[(Vec3, Vec3)]) {
        for (&h, &(linear, angular)) in self.bodies.iter().zip(velocities) {
            if let Some(body) = world.bodies.get_mut(h) {
                body.set_linvel(linear, true);
                body.set_angvel(angular, true);
            }
        }
    }

    /// Clears the explicit forces and torques of every part (rapier accumulates them).
    pub fn clear_forces(&self, world: &mut PhysicsWorld) {
        for &h in &self.bodies {
            if let Some(body) = world.bodies.get_mut(h) {
                body.reset_forces(false);
                body.reset_torques(false);
            }
        }
    }

    /// Switches every part between dynamic and kinematic (position based).
    pub fn set_kinematic(&self, world: &mut PhysicsWorld, kinematic: bool) {
        let kind = if kinematic {
            RigidBodyType::KinematicPositionBased
        } else {
            RigidBodyType::Dynamic
        };
        for &h in &self.bodies {
            if let Some(body) = world.bodies.get_mut(h)
                && body.body_type() != kind
            {
                body.set_body_type(kind, true);
            }
        }
    }

    /// Sets where the kinematic parts will be at the end of the next step.
    pub fn set_next_kinematic(&self, world: &mut PhysicsWorld, transforms: &[RigidTransform]) {
        for (k, &h) in self.bodies.iter().enumerate() {
            if let Some(body) = world.bodies.get_mut(h) {
                let t = transforms[k];
                body.set_next_kinematic_position(Pose::from_parts(t.translation, t.rotation));
            }
        }
    }

    /// Current world transform of every part.
    pub fn transforms(&self, world: &PhysicsWorld, out: &mut Vec<RigidTransform>) {
        out.clear();
        out.extend(self.bodies.iter().map(|&h| {
            world
                .bodies
                .get(h)
                .map(|b| RigidTransform::new(b.translation(), *b.rotation()))
                .unwrap_or_default()
        }));
    }

    /// Removes everything this rig inserted.
    pub fn remove(&self, world: &mut PhysicsWorld) {
        for &h in self.bodies.iter().rev() {
            world.remove_body(h);
        }
        world.remove_body(self.anchor);
    }
}
