//! How the main world tells its colliders apart: the collision groups (the scene, the
//! gifts, one per avatar) and the deepest contact between two avatars.

use glam::Vec3;
use pliant_avatar::HumanoidBone;
use rapier3d::prelude::{Collider, Group, InteractionGroups, InteractionTestMode, PhysicsWorld};

use crate::hit::decode_avatar;

/// The most avatars: groups 1 and 2 are the scene and gifts, one group per avatar after.
pub const MAX_AVATARS: usize = 30;

const SCENE_GROUP: Group = Group::GROUP_1;
const GIFT_GROUP: Group = Group::GROUP_2;

fn avatar_group(slot: u32) -> Group {
    Group::from_bits_truncate(1 << (slot + 2))
}

/// The scene's static colliders: they touch everything.
pub(crate) fn scene_groups() -> InteractionGroups {
    InteractionGroups::new(SCENE_GROUP, Group::ALL, InteractionTestMode::And)
}

/// A gift's collider: it touches everything.
pub(crate) fn gift_groups() -> InteractionGroups {
    InteractionGroups::new(GIFT_GROUP, Group::ALL, InteractionTestMode::And)
}

/// The colliders of the avatar in `slot`: they touch everything, their own body only with
/// `self_collision`.
pub(crate) fn avatar_groups(slot: u32, self_collision: bool) -> InteractionGroups {
    let own = avatar_group(slot);
    let filter = if self_collision {
        Group::ALL
    } else {
        Group::ALL.difference(own)
    };
    InteractionGroups::new(own, filter, InteractionTestMode::And)
}

/// The slots of the avatars touching another avatar in `main`'s last contacts (sorted, one
/// entry per slot).
pub(crate) fn avatars_touching_others(main: &PhysicsWorld) -> Vec<u32> {
    let mut slots = Vec::new();
    for pair in main.narrow_phase.contact_pairs() {
        let owner = |h| {
            main.colliders
                .get(h)
                .and_then(|c| decode_avatar(c.user_data))
        };
        let (Some((s1, _)), Some((s2, _))) = (owner(pair.collider1), owner(pair.collider2)) else {
            continue;
        };
        if s1 != s2 && pair.has_any_active_contact() {
            slots.extend([s1, s2]);
        }
    }
    slots.sort_unstable();
    slots.dedup();
    slots
}

/// The deepest interpenetration between the avatars in slots `a` and `b` in `main`'s last
/// contacts and the two bones it is between (`a`'s first, named by `bone(slot, part)`);
/// `None` when nothing overlaps.
pub(crate) fn deepest_avatar_contact(
    main: &PhysicsWorld,
    a: u32,
    b: u32,
    bone: impl Fn(u32, usize) -> Option<HumanoidBone>,
) -> Option<(f32, HumanoidBone, HumanoidBone)> {
    let mut deepest: Option<(f32, HumanoidBone, HumanoidBone)> = None;
    for pair in main.narrow_phase.contact_pairs() {
        let owner = |h| {
            main.colliders
                .get(h)
                .and_then(|c| decode_avatar(c.user_data))
        };
        let (Some((s1, p1)), Some((s2, p2))) = (owner(pair.collider1), owner(pair.collider2))
        else {
            continue;
        };
        let (part_a, part_b) = if s1 == a && s2 == b {
            (p1, p2)
        } else if s1 == b && s2 == a {
            (p2, p1)
        } else {
            continue;
        };
        for manifold in pair.manifolds() {
            for point in &manifold.points {
                let depth = -point.dist;
                if depth > 0.0 && deepest.is_none_or(|d| depth > d.0) {
                    let (Some(bone_a), Some(bone_b)) = (bone(a, part_a), bone(b, part_b)) else {
                        continue;
                    };
                    deepest = Some((depth, bone_a, bone_b));
                }
            }
        }
    }
    deepest
}

/// The deepest interpenetration (m) of the avatar in `slot` into the scene's static boxes
/// (the floor, walls) now; 0 when none overlaps. The narrow phase's pairs are the
/// candidates; each is measured at the bodies' present poses (a manifold's points were
/// computed before the step moved them) by separating axes along the box's faces, with the
/// avatar shape's support points. (parry's general box–box query loses its precision against
/// a floor tens of metres wide.)
pub(crate) fn deepest_scene_contact(main: &PhysicsWorld, slot: u32) -> f32 {
    let mut deepest = 0.0_f32;
    for pair in main.narrow_phase.contact_pairs() {
        let collider = |h| main.colliders.get(h);
        let (Some(c1), Some(c2)) = (collider(pair.collider1), collider(pair.collider2)) else {
            continue;
        };
        let is_scene = |c: &Collider| c.collision_groups().memberships == SCENE_GROUP;
        let is_ours = |c: &Collider| decode_avatar(c.user_data).is_some_and(|(s, _)| s == slot);
        let depth = if is_scene(c1) && is_ours(c2) {
            box_penetration(c1, c2)
        } else if is_scene(c2) && is_ours(c1) {
            box_penetration(c2, c1)
        } else {
            continue;
        };
        deepest = deepest.max(depth);
    }
    deepest
}

/// How deep the convex `other` reaches into the box collider `scene` (0 when apart, or
/// when either is not of that kind).
fn box_penetration(scene: &Collider, other: &Collider) -> f32 {
    let (Some(cuboid), Some(support)) = (scene.shape().as_cuboid(), other.shape().as_support_map())
    else {
        return 0.0;
    };
    let (pose, at) = (scene.position(), other.position());
    let mut depth = f32::INFINITY;
    for (axis, half) in [Vec3::X, Vec3::Y, Vec3::Z]
        .into_iter()
        .zip(cuboid.half_extents.to_array())
    {
        let a = pose.rotation * axis;
        let centre = a.dot(pose.translation);
        let high = a.dot(support.support_point(at, a)) - centre;
        let low = a.dot(support.support_point(at, -a)) - centre;
        depth = depth.min((half - low).min(high + half));
    }
    depth.max(0.0)
}
