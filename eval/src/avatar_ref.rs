//! The avatar an evaluation runs on, as the simulation takes it.

use glam::Vec3;
use pliant_avatar::Skeleton;

/// A borrowed avatar: its normalized skeleton and, optionally, its skinned rest vertices per
/// humanoid bone (what [`pliant_sim::World::add_avatar`] fits the collision shapes to).
#[derive(Clone, Copy, Debug)]
pub struct EvalAvatar<'a> {
    /// The normalized skeleton.
    pub skeleton: &'a Skeleton,
    /// Skinned rest vertices per bone (`HumanoidBone::index`), world; `None` = shapes from
    /// bone lengths.
    pub vertices_by_bone: Option<&'a [Vec<Vec3>]>,
}

impl<'a> EvalAvatar<'a> {
    /// An avatar from its skeleton and optional vertices.
    pub fn new(skeleton: &'a Skeleton, vertices_by_bone: Option<&'a [Vec<Vec3>]>) -> Self {
        Self {
            skeleton,
            vertices_by_bone,
        }
    }
}
