//! What the body solver is asked to reach: the three tracked points and optional extras.

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, RigidTransform, Skeleton};

/// The tracked head and hands, in our world frame (metres, +Y up, the avatar faces +Z, its
/// left hand at +X).
///
/// # Orientation convention
/// Each target is the **world transform the bone should have**: `translation` is the
/// bone's joint (the head joint, the wrist joints), and `rotation` is the bone's world
/// rotation in the normalized rig, so the identity is the bone's rest orientation in the
/// T-pose:
/// - head: identity = upright, looking along +Z;
/// - left hand: identity = palm down (−Y), fingers along +X, thumb toward +Z;
/// - right hand: identity = palm down (−Y), fingers along −X, thumb toward +Z.
///
/// So a hand held in front with the palm down and the fingers forward is
/// `Quat::from_rotation_y(-FRAC_PI_2)` for the left hand and `Quat::from_rotation_y(FRAC_PI_2)`
/// for the right. Callers that track a headset or controllers convert their device poses to
/// these joints (the device-to-joint offsets belong to the input side).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ThreePointTargets {
    /// Head joint and head rotation.
    pub head: RigidTransform,
    /// Left wrist joint and left hand rotation.
    pub left_hand: RigidTransform,
    /// Right wrist joint and right hand rotation.
    pub right_hand: RigidTransform,
    /// Optional extra trackers and hints.
    #[serde(default)]
    pub extras: ExtraTargets,
}

impl ThreePointTargets {
    /// The targets a skeleton's rest T-pose satisfies (identity rotations at the rest joints).
    pub fn rest(skeleton: &Skeleton) -> Self {
        let at = |bone| {
            RigidTransform::new(
                skeleton.rest_position(bone).unwrap_or(Vec3::ZERO),
                Quat::IDENTITY,
            )
        };
        Self {
            head: at(HumanoidBone::Head),
            left_hand: at(HumanoidBone::LeftHand),
            right_hand: at(HumanoidBone::RightHand),
            extras: ExtraTargets::default(),
        }
    }
}

/// Extra targets some setups have. Every field is optional; `None` leaves the solver's own
/// heuristics in charge.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ExtraTargets {
    /// Hips tracker: the hips joint's world transform (same convention as the head). When
    /// present the hips follow it exactly and the head is reached only as far as the spine
    /// allows.
    pub hips: Option<RigidTransform>,
    /// Left foot tracker: the left ankle joint and foot rotation (identity = rest, toes
    /// toward +Z). Replaces the planted foot.
    pub left_foot: Option<RigidTransform>,
    /// Right foot tracker, as the left.
    pub right_foot: Option<RigidTransform>,
    /// A world point the left elbow should point toward.
    pub left_elbow_hint: Option<Vec3>,
    /// A world point the right elbow should point toward.
    pub right_elbow_hint: Option<Vec3>,
    /// A world point the left knee should point toward.
    pub left_knee_hint: Option<Vec3>,
    /// A world point the right knee should point toward.
    pub right_knee_hint: Option<Vec3>,
}

/// A transform with every number finite, or `None`.
pub(crate) fn finite_transform(t: &RigidTransform) -> Option<RigidTransform> {
    let length = t.rotation.length();
    (t.translation.is_finite() && t.rotation.is_finite() && length > 1e-6)
        .then(|| RigidTransform::new(t.translation, t.rotation / length))
}

/// A point with every number finite, or `None`.
pub(crate) fn finite_point(p: Option<Vec3>) -> Option<Vec3> {
    p.filter(|p| p.is_finite())
}
