//! The normalized humanoid skeleton: rest positions of the present bones in our world frame,
//! their resolved parents, and forward kinematics.
//!
//! Normalized means every bone's rest rotation is the identity and its axes are the world
//! axes in the rest T-pose, so a bone's local offset from its parent is just the difference
//! of their rest positions. IK, physics, recordings and VMC all speak this space.

use glam::{Quat, Vec3};

use crate::{HumanoidBone, Pose};

/// A rigid transform (rotation then translation), `world_from_local`.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RigidTransform {
    /// Translation in metres.
    pub translation: Vec3,
    /// Rotation (unit quaternion).
    pub rotation: Quat,
}

impl RigidTransform {
    /// The identity transform.
    pub const IDENTITY: RigidTransform = RigidTransform {
        translation: Vec3::ZERO,
        rotation: Quat::IDENTITY,
    };

    /// Builds a transform from its parts.
    pub fn new(translation: Vec3, rotation: Quat) -> Self {
        Self {
            translation,
            rotation,
        }
    }

    /// Maps a point from local to world.
    pub fn transform_point(&self, point: Vec3) -> Vec3 {
        self.translation + self.rotation * point
    }

    /// The inverse transform (`local_from_world`).
    pub fn inverse(&self) -> Self {
        let rotation = self.rotation.inverse();
        Self {
            translation: rotation * -self.translation,
            rotation,
        }
    }

    /// Composition `self * rhs` (apply `rhs` first).
    pub fn mul(&self, rhs: &RigidTransform) -> Self {
        Self {
            translation: self.transform_point(rhs.translation),
            rotation: self.rotation * rhs.rotation,
        }
    }
}

impl Default for RigidTransform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

/// Why a [`Skeleton`] could not be built.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SkeletonError {
    /// Required humanoid bones are absent.
    #[error("the humanoid lacks required bones: {}", names(.0))]
    MissingRequired(Vec<HumanoidBone>),
    /// A rest position is NaN or infinite.
    #[error("bone {0} has a non-finite rest position")]
    NonFinite(HumanoidBone),
}

fn names(bones: &[HumanoidBone]) -> String {
    bones
        .iter()
        .map(|b| b.vrm1_name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// The normalized humanoid skeleton of one avatar in its rest T-pose.
///
/// World convention (all of pliant): metres, right-handed, +Y up, the avatar faces +Z, so
/// its left hand is at +X. Rest positions are the bones' rotation centres.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Skeleton {
    rest_in_world: Vec<Option<Vec3>>,
    parent: Vec<Option<HumanoidBone>>,
}

impl Skeleton {
    /// Builds a skeleton from the rest positions of the bones the avatar has.
    ///
    /// Each bone's parent becomes its nearest present canonical ancestor. Fails if a required
    /// bone is missing or a position is not finite.
    ///
    /// # Example
    /// ```
    /// let skeleton = pliant_avatar::mannequin::skeleton();
    /// assert!(skeleton.height() > 1.5);
    /// ```
    pub fn from_rest_positions(
        positions: impl IntoIterator<Item = (HumanoidBone, Vec3)>,
    ) -> Result<Self, SkeletonError> {
        let mut rest_in_world = vec![None; HumanoidBone::COUNT];
        for (bone, p) in positions {
            if !p.is_finite() {
                return Err(SkeletonError::NonFinite(bone));
            }
            rest_in_world[bone.index()] = Some(p);
        }
        let missing: Vec<_> = HumanoidBone::required()
            .filter(|b| rest_in_world[b.index()].is_none())
            .collect();
        if !missing.is_empty() {
            return Err(SkeletonError::MissingRequired(missing));
        }
        let parent = HumanoidBone::ALL
            .iter()
            .map(|&bone| {
                let mut p = bone.canonical_parent();
                while let Some(candidate) = p {
                    if rest_in_world[candidate.index()].is_some() {
                        break;
                    }
                    p = candidate.canonical_parent();
                }
                p
            })
            .collect();
        Ok(Self {
            rest_in_world,
            parent,
        })
    }

    /// Whether the avatar has this bone.
    pub fn has(&self, bone: HumanoidBone) -> bool {
        self.rest_in_world[bone.index()].is_some()
    }

    /// The bones present, parents before children.
    pub fn bones(&self) -> impl Iterator<Item = HumanoidBone> + '_ {
        HumanoidBone::ALL.iter().copied().filter(|&b| self.has(b))
    }

    /// Rest position in the world (normalized T-pose), if the bone is present.
    pub fn rest_position(&self, bone: HumanoidBone) -> Option<Vec3> {
        self.rest_in_world[bone.index()]
    }

    /// The nearest present ancestor of a present bone (`None` for hips).
    pub fn parent(&self, bone: HumanoidBone) -> Option<HumanoidBone> {
        self.parent[bone.index()]
    }

    /// The present bones whose parent is `bone`.
    pub fn children(&self, bone: HumanoidBone) -> impl Iterator<Item = HumanoidBone> + '_ {
        self.bones().filter(move |&b| self.parent(b) == Some(bone))
    }

    /// Rest offset of a bone from its parent (zero for hips or a missing bone).
    pub fn offset_from_parent(&self, bone: HumanoidBone) -> Vec3 {
        match (self.rest_position(bone), self.parent(bone)) {
            (Some(p), Some(parent)) => p - self.rest_position(parent).unwrap_or(p),
            _ => Vec3::ZERO,
        }
    }

    /// Length of a bone: the distance to the child that continues its chain (for hips the
    /// spine, for upper arm the lower arm, ...), or 0 for a leaf.
    pub fn bone_length(&self, bone: HumanoidBone) -> f32 {
        self.chain_child(bone)
            .map(|c| self.offset_from_parent(c).length())
            .unwrap_or(0.0)
    }

    /// The child that continues the bone's own chain: the first present child in canonical
    /// order (spine for hips, neck for the upper chest, the middle finger's parent hand ...).
    pub fn chain_child(&self, bone: HumanoidBone) -> Option<HumanoidBone> {
        use HumanoidBone as B;
        let preferred: &[HumanoidBone] = match bone {
            B::Hips => &[B::Spine],
            B::Spine | B::Chest | B::UpperChest => &[B::Chest, B::UpperChest, B::Neck, B::Head],
            B::LeftHand => &[B::LeftMiddleProximal, B::LeftIndexProximal],
            B::RightHand => &[B::RightMiddleProximal, B::RightIndexProximal],
            _ => &[],
        };
        preferred
            .iter()
            .copied()
            .find(|&c| self.parent(c) == Some(bone) && self.has(c))
            .or_else(|| self.children(bone).next())
    }

    /// Height: from the floor (y = 0, or the lowest rest joint if one is below it) to the top
    /// of the head, estimated as the head joint plus twice the neck-to-head distance (0.2 m
    /// without a neck).
    pub fn height(&self) -> f32 {
        let lowest = self
            .bones()
            .filter_map(|b| self.rest_position(b))
            .map(|p| p.y)
            .fold(0.0_f32, f32::min);
        let head = self.rest_position(HumanoidBone::Head).unwrap_or(Vec3::ZERO);
        let head_size = self
            .rest_position(HumanoidBone::Neck)
            .map(|n| (head - n).length() * 2.0)
            .unwrap_or(0.2)
            .max(0.1);
        head.y + head_size - lowest
    }

    /// Distance between the two hand joints in the rest T-pose (wrist to wrist).
    pub fn wrist_span(&self) -> f32 {
        match (
            self.rest_position(HumanoidBone::LeftHand),
            self.rest_position(HumanoidBone::RightHand),
        ) {
            (Some(l), Some(r)) => (l - r).length(),
            _ => 0.0,
        }
    }

    /// Forward kinematics: the world transform of every bone for a pose (normalized space).
    ///
    /// Entries for bones the avatar lacks are left at their parent's transform.
    pub fn world_transforms(&self, pose: &Pose) -> Vec<RigidTransform> {
        let mut world = vec![RigidTransform::IDENTITY; HumanoidBone::COUNT];
        for bone in HumanoidBone::ALL {
            let i = bone.index();
            let local_rotation = pose.rotations[i];
            world[i] = match self.parent(bone) {
                None if bone == HumanoidBone::Hips => {
                    RigidTransform::new(pose.hips_position, local_rotation)
                }
                Some(parent) if self.has(bone) => {
                    let p = world[parent.index()];
                    RigidTransform::new(
                        p.transform_point(self.offset_from_parent(bone)),
                        p.rotation * local_rotation,
                    )
                }
                Some(parent) => world[parent.index()],
                None => world[HumanoidBone::Hips.index()],
            };
        }
        world
    }

    /// The rest pose of this skeleton (identity rotations, hips at its rest position).
    pub fn rest_pose(&self) -> Pose {
        Pose {
            hips_position: self.rest_position(HumanoidBone::Hips).unwrap_or(Vec3::ZERO),
            rotations: [Quat::IDENTITY; HumanoidBone::COUNT],
        }
    }

    /// A copy with every rest position multiplied by `factor` about the origin (calibration).
    pub fn scaled(&self, factor: f32) -> Self {
        Self {
            rest_in_world: self
                .rest_in_world
                .iter()
                .map(|p| p.map(|p| p * factor))
                .collect(),
            parent: self.parent.clone(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mannequin;

    #[test]
    fn missing_required_bones_are_named() {
        let err = Skeleton::from_rest_positions([(HumanoidBone::Hips, Vec3::Y)]);
        let Err(SkeletonError::MissingRequired(missing)) = err else {
            panic!("expected a missing-bone error, got {err:?}");
        };
        assert_eq!(missing.len(), 14);
        let message = SkeletonError::MissingRequired(missing).to_string();
        assert!(message.contains("leftUpperArm"), "{message}");
    }

    #[test]
    fn parents_skip_missing_optional_bones() {
        let full = mannequin::skeleton();
        let without_chest = Skeleton::from_rest_positions(
            full.bones()
                .filter(|&b| b != HumanoidBone::Chest && b != HumanoidBone::UpperChest)
                .filter_map(|b| full.rest_position(b).map(|p| (b, p))),
        )
        .expect("still has the required bones");
        assert_eq!(
            without_chest.parent(HumanoidBone::Neck),
            Some(HumanoidBone::Spine)
        );
        assert_eq!(
            without_chest.parent(HumanoidBone::LeftShoulder),
            Some(HumanoidBone::Spine)
        );
    }

    #[test]
    fn rest_pose_reproduces_rest_positions() {
        let s = mannequin::skeleton();
        let world = s.world_transforms(&s.rest_pose());
        for bone in s.bones() {
            let expected = s.rest_position(bone).expect("present");
            assert!((world[bone.index()].translation - expected).length() < 1e-6);
        }
    }

    #[test]
    fn rotating_the_shoulder_swings_the_hand() {
        let s = mannequin::skeleton();
        let mut pose = s.rest_pose();
        // Left arm points along +X; rotating -90° about Z brings it down to -Y.
        pose.rotations[HumanoidBone::LeftUpperArm.index()] =
            Quat::from_rotation_z(-std::f32::consts::FRAC_PI_2);
        let world = s.world_transforms(&pose);
        let shoulder = world[HumanoidBone::LeftUpperArm.index()].translation;
        let hand = world[HumanoidBone::LeftHand.index()].translation;
        let arm = s.rest_position(HumanoidBone::LeftHand).unwrap_or_default()
            - s.rest_position(HumanoidBone::LeftUpperArm)
                .unwrap_or_default();
        assert!((hand - (shoulder - Vec3::Y * arm.length())).length() < 1e-5);
    }

    #[test]
    fn rigid_transform_inverse_round_trips() {
        let t = RigidTransform::new(Vec3::new(1.0, 2.0, 3.0), Quat::from_rotation_y(0.7));
        let p = Vec3::new(-0.3, 0.5, 2.0);
        let back = t.inverse().transform_point(t.transform_point(p));
        assert!((back - p).length() < 1e-6);
    }
}
