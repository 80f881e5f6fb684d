//! Which rest the sent bone rotations are relative to, and each bone's local transform for
//! one frame.
//!
//! The VMC protocol sends every bone's local rotation as the receiver's model holds it: for a
//! VRM 1.0 file that is the file's own rest (a rest rotation per node), the normalized rig
//! (every rest rotation identity) only as an option. VRM 0.x files are normalized when
//! exported, so both spaces agree for them; a plain glTF has no VMC model on the other side.

use std::sync::Arc;

use glam::Mat4;
use pliant_avatar::{Avatar, AvatarFormat, HumanoidBone, Pose, RigidTransform, Skeleton};

/// The rest the sent bone rotations are relative to.
#[derive(
    Clone, Copy, Debug, Default, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "snake_case")]
pub enum BoneSpace {
    /// The avatar file's own rest rotations (the VMC protocol's default): a receiver that
    /// loaded the same VRM 1.0 file shows the same pose.
    #[default]
    FileRest,
    /// The normalized humanoid rig (identity rest rotations), for receivers set to expect it.
    Normalized,
}

impl BoneSpace {
    /// `"file_rest"` or `"normalized"` (the settings' spelling).
    pub fn as_str(self) -> &'static str {
        match self {
            BoneSpace::FileRest => "file_rest",
            BoneSpace::Normalized => "normalized",
        }
    }
}

/// What the sender needs of the avatar to turn a normalized [`Pose`] into sent bones.
#[derive(Clone, Debug)]
pub struct SendRig {
    skeleton: Skeleton,
    file: Option<FileRig>,
}

/// The file's own rest, for [`BoneSpace::FileRest`] on a VRM 1.0 avatar.
#[derive(Clone, Debug)]
struct FileRig {
    avatar: Arc<Avatar>,
    /// The inverse rest world matrix of the hips node's parent: takes the hips' world
    /// position into the frame its local translation is written in (an armature node's
    /// scale or offset included).
    hips_parent_from_world: Mat4,
}

impl SendRig {
    /// Bones in the normalized rig of `skeleton`.
    pub fn normalized(skeleton: Skeleton) -> Self {
        SendRig {
            skeleton,
            file: None,
        }
    }

    /// Bones of `avatar` in `space`. [`BoneSpace::FileRest`] takes effect for VRM 1.0 files
    /// with a hips node; any other avatar is sent normalized (see the module docs).
    pub fn for_avatar(avatar: Arc<Avatar>, space: BoneSpace) -> Self {
        let skeleton = avatar.skeleton.clone();
        let hips = avatar.humanoid.node(HumanoidBone::Hips);
        let file = match (space, avatar.format, hips) {
            (BoneSpace::FileRest, AvatarFormat::Vrm1, Some(hips)) => {
                let parent_world = avatar
                    .nodes
                    .get(hips)
                    .and_then(|node| node.parent)
                    .and_then(|p| avatar.rest_node_world_matrices().get(p).copied())
                    .unwrap_or_else(|| avatar.world_from_file());
                let hips_parent_from_world = if parent_world.determinant().abs() > 1e-12 {
                    parent_world.inverse()
                } else {
                    Mat4::IDENTITY
                };
                Some(FileRig {
                    avatar,
                    hips_parent_from_world,
                })
            }
            _ => None,
        };
        SendRig { skeleton, file }
    }

    /// The skeleton whose bones are sent.
    pub fn skeleton(&self) -> &Skeleton {
        &self.skeleton
    }

    /// The space the bones are actually sent in.
    pub fn space(&self) -> BoneSpace {
        if self.file.is_some() {
            BoneSpace::FileRest
        } else {
            BoneSpace::Normalized
        }
    }

    /// Each bone's local transform (position and rotation relative to its parent) for
    /// `pose`, in our world's axes, in skeleton order. The hips' translation is its position
    /// in its parent's frame (the world for the normalized rig).
    pub fn locals(&self, pose: &Pose) -> Vec<(HumanoidBone, RigidTransform)> {
        match &self.file {
            None => normalized_locals(&self.skeleton, pose),
            Some(file) => file.locals(&self.skeleton, pose),
        }
    }
}

/// Local transforms in the normalized rig: rest offsets and the pose's local rotations.
pub(super) fn normalized_locals(
    skeleton: &Skeleton,
    pose: &Pose,
) -> Vec<(HumanoidBone, RigidTransform)> {
    skeleton
        .bones()
        .map(|bone| {
            let translation = if bone == HumanoidBone::Hips {
                pose.hips_position
            } else {
                skeleton.offset_from_parent(bone)
            };
            (bone, RigidTransform::new(translation, pose.rotation(bone)))
        })
        .collect()
}

impl FileRig {
    /// The file's raw local rotations for the pose (the avatar crate's conversion that
    /// skinning uses), with each node's own rest translation.
    fn locals(&self, skeleton: &Skeleton, pose: &Pose) -> Vec<(HumanoidBone, RigidTransform)> {
        let raw = self.avatar.raw_from_normalized(pose);
        skeleton
            .bones()
            .filter_map(|bone| {
                let node = self.avatar.nodes.get(self.avatar.humanoid.node(bone)?)?;
                let rotation = raw.get(bone.index()).copied()?;
                let translation = if bone == HumanoidBone::Hips {
                    self.hips_parent_from_world
                        .transform_point3(pose.hips_position)
                } else {
                    node.translation
                };
                Some((bone, RigidTransform::new(translation, rotation)))
            })
            .collect()
    }
}
