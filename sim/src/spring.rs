//! Position springs between two bodies (the paper's hand-to-hand spring for the handshake
//! and pulling scenes, P = 100000, D = 10000), attached and detached at run time. Each is an
//! impulse joint with three implicit (ForceBased) linear motors, so the stiff spring is stable.

use glam::Vec3;
use pliant_avatar::HumanoidBone;
use rapier3d::prelude::{
    GenericJointBuilder, ImpulseJointHandle, JointAxesMask, JointAxis, MotorModel, PhysicsWorld,
    RigidBodyHandle,
};
use serde::{Deserialize, Serialize};

use crate::gift::GiftId;
use crate::world::AvatarId;

/// Identifies an attached spring.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct SpringId(pub u64);

/// One end of a spring.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum SpringEnd {
    /// A bone of an avatar, at the centre of mass of its body (the palm for a hand).
    Bone {
        /// The avatar.
        avatar: AvatarId,
        /// The bone (must have a body).
        bone: HumanoidBone,
    },
    /// A gift, at its origin.
    Gift(GiftId),
    /// A fixed point in the world, m.
    World(Vec3),
}

/// A spring to attach.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpringSpec {
    /// First end.
    pub a: SpringEnd,
    /// Second end.
    pub b: SpringEnd,
    /// Stiffness, N/m.
    pub stiffness: f32,
    /// Damping, N·s/m.
    pub damping: f32,
}

impl SpringSpec {
    /// The paper's spring (P 100000, D 10000) between two ends.
    pub fn new(a: SpringEnd, b: SpringEnd) -> Self {
        Self {
            a,
            b,
            stiffness: 100_000.0,
            damping: 10_000.0,
        }
    }

    /// Hand to hand (handshake, pulling by the hand) between two avatars.
    pub fn hand_to_hand(
        avatar_a: AvatarId,
        hand_a: HumanoidBone,
        avatar_b: AvatarId,
        hand_b: HumanoidBone,
    ) -> Self {
        Self::new(
            SpringEnd::Bone {
                avatar: avatar_a,
                bone: hand_a,
            },
            SpringEnd::Bone {
                avatar: avatar_b,
                bone: hand_b,
            },
        )
    }
}

/// Inserts the spring joint between two resolved ends (body, anchor in body frame).
pub(crate) fn insert(
    world: &mut PhysicsWorld,
    a: (RigidBodyHandle, Vec3),
    b: (RigidBodyHandle, Vec3),
    stiffness: f32,
    damping: f32,
) -> ImpulseJointHandle {
    let mut joint = GenericJointBuilder::new(JointAxesMask::empty())
        .local_anchor1(a.1)
        .local_anchor2(b.1)
        .contacts_enabled(true);
    for axis in [JointAxis::LinX, JointAxis::LinY, JointAxis::LinZ] {
        joint = joint
            .motor_model(axis, MotorModel::ForceBased)
            .set_motor(axis, 0.0, 0.0, stiffness, damping);
    }
    world.insert_impulse_joint(a.0, b.0, joint)
}
