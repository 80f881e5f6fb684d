//! A pose of the normalized humanoid and its velocities.

use glam::{Quat, Vec3};

use crate::HumanoidBone;

/// A pose in normalized humanoid space.
///
/// `rotations[b]` is bone `b`'s rotation relative to its parent's frame (for hips: the world
/// rotation); in the rest T-pose every entry is the identity. Entries of bones the avatar
/// lacks are ignored and should stay the identity.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Pose {
    /// World position of the hips joint, metres.
    pub hips_position: Vec3,
    /// Local rotation per bone, indexed by [`HumanoidBone::index`].
    #[serde(with = "rotation_array")]
    pub rotations: [Quat; HumanoidBone::COUNT],
}

impl Pose {
    /// The local rotation of one bone.
    pub fn rotation(&self, bone: HumanoidBone) -> Quat {
        self.rotations[bone.index()]
    }

    /// Sets the local rotation of one bone.
    pub fn set_rotation(&mut self, bone: HumanoidBone, rotation: Quat) {
        self.rotations[bone.index()] = rotation;
    }

    /// Whether every number in the pose is finite.
    pub fn is_finite(&self) -> bool {
        self.hips_position.is_finite() && self.rotations.iter().all(|q| q.is_finite())
    }
}

/// Velocities that go with a [`Pose`] (what the physics needs as ω_goal).
///
/// `angular[b]` is the angular velocity of bone `b` relative to its parent, expressed in the
/// parent's frame (for hips: the world angular velocity), in rad/s; with `q` the local
/// rotation, `dq/dt = ½·ω·q`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PoseVelocity {
    /// Linear velocity of the hips joint, m/s.
    pub hips_linear: Vec3,
    /// Local angular velocity per bone, rad/s.
    #[serde(with = "vector_array")]
    pub angular: [Vec3; HumanoidBone::COUNT],
}

impl Default for PoseVelocity {
    fn default() -> Self {
        Self {
            hips_linear: Vec3::ZERO,
            angular: [Vec3::ZERO; HumanoidBone::COUNT],
        }
    }
}

/// Serde for fixed arrays longer than 32 (serde only derives up to 32).
macro_rules! array_serde {
    ($module:ident, $ty:ty) => {
        mod $module {
            use super::*;
            use serde::{Deserialize, Deserializer, Serialize, Serializer};

            pub fn serialize<S: Serializer>(
                values: &[$ty; HumanoidBone::COUNT],
                s: S,
            ) -> Result<S::Ok, S::Error> {
                values.as_slice().serialize(s)
            }

            pub fn deserialize<'de, D: Deserializer<'de>>(
                d: D,
            ) -> Result<[$ty; HumanoidBone::COUNT], D::Error> {
                let v = Vec::<$ty>::deserialize(d)?;
                let len = v.len();
                v.try_into().map_err(|_| {
                    serde::de::Error::invalid_length(len, &"one entry per humanoid bone (55)")
                })
            }
        }
    };
}

array_serde!(rotation_array, Quat);
array_serde!(vector_array, Vec3);
