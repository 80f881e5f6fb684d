//! Foot pinning (paper §5, the hug scene): an extra implicit position/orientation PD from
//! the world to a foot or shank, toward its input pose, so a moving root does not make the
//! feet skate.

use glam::Vec3;
use pliant_avatar::RigidTransform;
use rapier3d::prelude::{
    GenericJointBuilder, ImpulseJointHandle, JointAxesMask, JointAxis, MotorModel, PhysicsWorld,
    Pose,
};

use crate::config::RootGains;
use crate::rig::Rig;

const AXES: [JointAxis; 6] = [
    JointAxis::LinX,
    JointAxis::LinY,
    JointAxis::LinZ,
    JointAxis::AngX,
    JointAxis::AngY,
    JointAxis::AngZ,
];

/// Adds a pin from the rig's anchor to part `k`, currently at `at`; `max_force`, when given,
/// caps what it may exert (N on each linear axis; N·m on each angular axis, a tenth of
/// it): a foot held against a gift wedged under it gives way instead of launching it.
pub fn insert(
    world: &mut PhysicsWorld,
    rig: &Rig,
    k: usize,
    at: RigidTransform,
    gains: RootGains,
    max_force: Option<f32>,
) -> ImpulseJointHandle {
    let mut joint = GenericJointBuilder::new(JointAxesMask::empty())
        .local_frame1(Pose::from_parts(at.translation, at.rotation))
        .contacts_enabled(false);
    for (i, axis) in AXES.into_iter().enumerate() {
        let (p, d) = if i < 3 {
            (gains.linear_p, gains.linear_d)
        } else {
            (gains.angular_p, gains.angular_d)
        };
        joint = joint
            .motor_model(axis, MotorModel::ForceBased)
            .set_motor(axis, 0.0, 0.0, p, d);
        if let Some(cap) = max_force.filter(|f| f.is_finite() && *f > 0.0) {
            let cap = if i < 3 { cap } else { 0.1 * cap };
            joint = joint.motor_max_force(axis, cap);
        }
    }
    world.insert_impulse_joint(rig.anchor, rig.bodies[k], joint)
}

/// Turns the pin on (all six motor axes, as [`insert`] made it) or off (no axes: a pin
/// with zero gains would still be a rigid velocity lock, so the axes are cleared).
pub fn set_enabled(world: &mut PhysicsWorld, joint: ImpulseJointHandle, enabled: bool) {
    let Some(joint) = world.impulse_joints.get_mut(joint, false) else {
        return;
    };
    let axes = if enabled {
        JointAxesMask::all()
    } else {
        JointAxesMask::empty()
    };
    if joint.data.motor_axes != axes {
        joint.data.motor_axes = axes;
    }
}

/// Moves the pin's goal to `goal` with the goal's (joint linear, angular) velocity.
pub fn drive(
    world: &mut PhysicsWorld,
    joint: ImpulseJointHandle,
    goal: RigidTransform,
    velocity: (Vec3, Vec3),
    gains: RootGains,
) {
    let Some(joint) = world.impulse_joints.get_mut(joint, false) else {
        return;
    };
    joint
        .data
        .set_local_frame1(Pose::from_parts(goal.translation, goal.rotation));
    let inv = goal.rotation.inverse();
    let (linear, angular) = (inv * velocity.0, inv * velocity.1);
    for a in 0..3 {
        let m = &mut joint.data.motors[AXES[a] as usize];
        m.target_vel = linear[a];
        m.stiffness = gains.linear_p;
        m.damping = gains.linear_d;
        let m = &mut joint.data.motors[AXES[a + 3] as usize];
        m.target_vel = angular[a];
        m.stiffness = gains.angular_p;
        m.damping = gains.angular_d;
    }
}
