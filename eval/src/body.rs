//! Where an evaluation measures a simulated bone: its collision shape's centre and the
//! bone's world transform after the last step.

use glam::Vec3;
use pliant_avatar::{HumanoidBone, RigidTransform};
use pliant_sim::body::PartShape;
use pliant_sim::{AvatarId, World};

use crate::error::EvalError;

/// The centre of a part's collision shape in its bone frame.
pub fn shape_centre(shape: &PartShape) -> Vec3 {
    match *shape {
        PartShape::RoundCone { a, b, .. } => 0.5 * (a + b),
        PartShape::Ellipsoid { center, .. } | PartShape::Box { center, .. } => center,
    }
}

/// The world transform of `bone` after the last step ([`World::body_pose`]); an error
/// names the bone when the avatar has no body for it.
pub fn bone_pose(
    world: &World,
    id: AvatarId,
    bone: HumanoidBone,
) -> Result<RigidTransform, EvalError> {
    world
        .body_pose(id, bone)
        .ok_or(EvalError::MissingBone(bone))
}

/// The collision-shape centre of the first of `bones` that avatar `id` has a body for, world
/// (where a thrown cube is aimed; an upper chest falls back to the chest and the spine).
pub fn aim_point(
    world: &World,
    id: AvatarId,
    bones: &[HumanoidBone],
) -> Result<(HumanoidBone, Vec3), EvalError> {
    let shapes = world.body_shapes(id)?;
    let (bone, shape) = bones
        .iter()
        .find_map(|&b| shapes.iter().find(|(s, _)| *s == b).copied())
        .ok_or(EvalError::MissingBone(
            bones.first().copied().unwrap_or(HumanoidBone::Hips),
        ))?;
    Ok((
        bone,
        bone_pose(world, id, bone)?.transform_point(shape_centre(&shape)),
    ))
}

/// The first hit of `gift` on avatar `id` among the world's pending hit events (drained):
/// (seconds after `since`, the bone it struck).
pub fn first_hit(
    world: &mut World,
    id: AvatarId,
    gift: pliant_sim::GiftId,
    since: f64,
) -> Option<(f64, HumanoidBone)> {
    world
        .drain_hit_events()
        .into_iter()
        .find(|h| h.gift == gift && h.avatar == id)
        .map(|h| ((h.time_s - since).max(0.0), h.bone))
}
