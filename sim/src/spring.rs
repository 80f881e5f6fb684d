//! Position springs between two bodies (the paper's hand-to-hand spring for the handshake
//! and pulling scenes, P = 100000, D = 10000), attached and detached at run time. Each is an
//! impulse joint with three implicit (ForceBased) linear motors, so the stiff spring is stable.
//!
//! Where the spring grips matters as much as how hard. Anchored at the two palms' centres
//! of mass, the spring's rest state has the palms *inside* each other (their centres are
//! a hand's thickness apart when they touch), so 100 kN/m presses them together against
//! the contact that keeps them apart: 3.7–4 cm of interpenetration in the handshake and
//! the pull. [`SpringAnchors::Touching`] anchors each end where the two shapes touch (or
//! are nearest) at the moment the spring is attached, so at rest the palms just touch and
//! the spring only resists them sliding or parting.

use glam::Vec3;
use pliant_avatar::HumanoidBone;
use rapier3d::parry::query;
use rapier3d::prelude::{
    GenericJointBuilder, ImpulseJointHandle, JointAxesMask, JointAxis, MotorModel, PhysicsWorld,
    RigidBodyHandle,
};
use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::ids::{AvatarId, GiftId};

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

/// Where on its two bodies a spring is anchored.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SpringAnchors {
    /// Each end's own point: a bone's centre of mass, a gift's origin, the world point. The
    /// spring pulls these together, through the bodies if they are in the way.
    #[default]
    Centres,
    /// Where the two ends' collision shapes touch, or are nearest, when the spring is
    /// attached (a point on each surface): at rest the bodies just touch, so the spring
    /// does not press them into each other. Ends without a shape (a world point) keep
    /// their own point.
    Touching,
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
    /// Where the ends are anchored on their bodies.
    #[serde(default)]
    pub anchors: SpringAnchors,
}

impl SpringSpec {
    /// The paper's spring (P 100000, D 10000) between two ends.
    pub fn new(a: SpringEnd, b: SpringEnd) -> Self {
        Self {
            a,
            b,
            stiffness: 100_000.0,
            damping: 10_000.0,
            anchors: SpringAnchors::Centres,
        }
    }

    /// Refuses gains that are not finite, negative, or both zero.
    pub(crate) fn check_gains(&self) -> Result<(), SimError> {
        if !(self.stiffness.is_finite() && self.damping.is_finite())
            || self.stiffness < 0.0
            || self.damping < 0.0
            || self.stiffness + self.damping <= 0.0
        {
            return Err(SimError::InvalidSpring(
                "gains must be finite, ≥ 0, not both 0",
            ));
        }
        Ok(())
    }

    /// The same spring anchored where the two bodies touch (see [`SpringAnchors::Touching`]).
    ///
    /// # Example
    /// ```
    /// use pliant_avatar::HumanoidBone;
    /// use pliant_sim::{AvatarId, SpringAnchors, SpringSpec};
    /// let grip = SpringSpec::hand_to_hand(AvatarId(0), HumanoidBone::RightHand, AvatarId(1), HumanoidBone::RightHand)
    ///     .touching();
    /// assert_eq!(grip.anchors, SpringAnchors::Touching);
    /// ```
    #[must_use]
    pub fn touching(mut self) -> Self {
        self.anchors = SpringAnchors::Touching;
        self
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

/// Farthest apart two shapes may be for [`SpringAnchors::Touching`] to look for their
/// nearest points, m; beyond it the ends keep their own points.
const TOUCH_SEARCH_M: f32 = 1.0;

/// The anchors (body, point in body frame) for `anchors`, from the ends' own points `a`
/// and `b`. For [`SpringAnchors::Touching`] each becomes the point of its body's first
/// collider nearest the other (the deepest point when they overlap): joining those two
/// points leaves the shapes just touching.
pub(crate) fn place_anchors(
    world: &PhysicsWorld,
    a: (RigidBodyHandle, Vec3),
    b: (RigidBodyHandle, Vec3),
    anchors: SpringAnchors,
) -> ((RigidBodyHandle, Vec3), (RigidBodyHandle, Vec3)) {
    if anchors == SpringAnchors::Centres {
        return (a, b);
    }
    let shape_of = |h: RigidBodyHandle| {
        let body = world.bodies.get(h)?;
        let collider = world.colliders.get(*body.colliders().first()?)?;
        Some((body, collider))
    };
    let (Some((body_a, collider_a)), Some((body_b, collider_b))) = (shape_of(a.0), shape_of(b.0))
    else {
        return (a, b);
    };
    match query::contact(
        collider_a.position(),
        collider_a.shape(),
        collider_b.position(),
        collider_b.shape(),
        TOUCH_SEARCH_M,
    ) {
        Ok(Some(touch)) if touch.point1.is_finite() && touch.point2.is_finite() => (
            (a.0, body_a.position().inverse_transform_point(touch.point1)),
            (b.0, body_b.position().inverse_transform_point(touch.point2)),
        ),
        _ => (a, b),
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
