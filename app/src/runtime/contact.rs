//! What the stage reports about contact between performers: how far each body was pushed
//! from its tracked pose, and which bodies touch. `/api/state` shows both, and a collab host
//! sends them to its guest, so a bot or the other PC can tell a touch happened.

use glam::Vec3;
use pliant_avatar::{Pose, Skeleton};
use pliant_sim::{AvatarId, World};

use super::snapshot::AvatarView;

/// The largest distance between a joint of the simulated `pose` and the same joint of the
/// tracked `target` placed at `placement`, m.
pub(crate) fn displacement_m(
    skeleton: &Skeleton,
    pose: &Pose,
    target: &Pose,
    placement: Vec3,
) -> f32 {
    let mut placed = target.clone();
    placed.hips_position += placement;
    let simulated = skeleton.world_transforms(pose);
    let tracked = skeleton.world_transforms(&placed);
    simulated
        .iter()
        .zip(&tracked)
        .map(|(a, b)| a.translation.distance(b.translation))
        .filter(|d| d.is_finite())
        .fold(0.0, f32::max)
}

/// Fills each view's `touching` with the slots of the other performers' main bodies its
/// own main body is in contact with in the last step. `bodies` pairs each view (by index)
/// with its body's id.
pub(crate) fn mark_touching(world: &World, views: &mut [AvatarView], bodies: &[AvatarId]) {
    for i in 0..views.len().min(bodies.len()) {
        if views[i].twin {
            continue;
        }
        let mut touching = Vec::new();
        for j in 0..views.len().min(bodies.len()) {
            if i != j
                && !views[j].twin
                && views[j].slot != views[i].slot
                && world
                    .deepest_contact_between(bodies[i], bodies[j])
                    .is_some()
            {
                touching.push(views[j].slot);
            }
        }
        views[i].touching = touching;
    }
}
