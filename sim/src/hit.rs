//! Hit events: a gift starts pressing on an avatar bone with a noticeable impulse.

use std::collections::BTreeSet;

use glam::Vec3;
use pliant_avatar::HumanoidBone;
use rapier3d::prelude::PhysicsWorld;
use serde::Serialize;

use crate::gift::GiftSet;
use crate::ids::{AvatarId, GiftId};

/// Tag of an avatar collider's `user_data` (bits 120..128); bits 32..64 hold the avatar
/// slot, bits 0..32 the part index.
pub(crate) const AVATAR_TAG: u128 = 1 << 120;
const TAG_MASK: u128 = 0xff << 120;

/// `user_data` base of an avatar's colliders.
pub(crate) fn avatar_user_data(slot: u32) -> u128 {
    AVATAR_TAG | (u128::from(slot) << 32)
}

/// (avatar slot, part index) of an avatar collider's `user_data`.
pub(crate) fn decode_avatar(user_data: u128) -> Option<(u32, usize)> {
    (user_data & TAG_MASK == AVATAR_TAG).then_some((
        ((user_data >> 32) & 0xffff_ffff) as u32,
        (user_data & 0xffff_ffff) as usize,
    ))
}

/// A gift hitting an avatar bone.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HitEvent {
    /// The avatar hit.
    pub avatar: AvatarId,
    /// Its bone that was hit.
    pub bone: HumanoidBone,
    /// The gift.
    pub gift: GiftId,
    /// Contact impulse of the hit's first step, N·s.
    pub impulse: f32,
    /// Direction of that impulse on the avatar bone (unit; zero if none).
    pub direction: Vec3,
    /// World time of the step, s.
    pub time_s: f64,
}

/// Tracks which gift–bone pairs are pressing, to report each hit once.
#[derive(Default)]
pub(crate) struct HitTracker {
    pressing: BTreeSet<(u64, u32, usize)>,
    /// Impulse every gift contact gave each avatar slot in the last collected step, N·s.
    pushes: Vec<Vec3>,
    /// Impulse (N·s) gifts gave every (slot, part) they touched in the last collected step.
    touched: std::collections::BTreeMap<(u32, usize), f32>,
    pub events: Vec<HitEvent>,
}

/// Events kept before the oldest are dropped (the app drains them every frame).
const MAX_QUEUED: usize = 4096;

impl HitTracker {
    /// Whether a gift pressed on the avatar in `slot` in the last collected step (with at
    /// least the hit impulse): what the load reflex counts as carrying a load.
    pub fn touches(&self, slot: u32) -> bool {
        self.pressing.iter().any(|&(_, s, _)| s == slot)
    }

    /// The impulse gifts gave the avatar in `slot` in the last collected step (every
    /// contact, however light), N·s, world.
    pub fn push_on(&self, slot: u32) -> Vec3 {
        self.pushes
            .get(slot as usize)
            .copied()
            .unwrap_or(Vec3::ZERO)
    }

    /// The impulse (N·s) gifts gave part `part` of the avatar in `slot` in the last collected
    /// step (0 when none touched it).
    pub fn impulse_on(&self, slot: u32, part: usize) -> f32 {
        self.touched.get(&(slot, part)).copied().unwrap_or(0.0)
    }

    /// Scans the contacts of every gift after a step.
    pub fn collect(
        &mut self,
        world: &PhysicsWorld,
        gifts: &GiftSet,
        bone_of: impl Fn(u32, usize) -> Option<(AvatarId, HumanoidBone)>,
        min_impulse: f32,
        now: f64,
    ) {
        let mut still_pressing = BTreeSet::new();
        self.pushes.iter_mut().for_each(|p| *p = Vec3::ZERO);
        self.touched.clear();
        for gift in &gifts.live {
            for pair in world.narrow_phase.contact_pairs_with(gift.collider) {
                let (other, sign) = if pair.collider1 == gift.collider {
                    (pair.collider2, 1.0)
                } else {
                    (pair.collider1, -1.0)
                };
                let Some(collider) = world.colliders.get(other) else {
                    continue;
                };
                let Some((slot, part)) = decode_avatar(collider.user_data) else {
                    continue;
                };
                // The pair's impulse pushes collider2 along the normal from collider1.
                let impulse_on_avatar = pair.total_impulse() * sign;
                let magnitude = pair.total_impulse_magnitude();
                if let Some(push) = usize::try_from(slot).ok().map(|s| {
                    if self.pushes.len() <= s {
                        self.pushes.resize(s + 1, Vec3::ZERO);
                    }
                    &mut self.pushes[s]
                }) && impulse_on_avatar.is_finite()
                {
                    *push += impulse_on_avatar;
                }
                *self.touched.entry((slot, part)).or_default() += magnitude;
                if magnitude < min_impulse {
                    continue;
                }
                let key = (gift.id.0, slot, part);
                still_pressing.insert(key);
                if self.pressing.contains(&key) {
                    continue;
                }
                if let Some((avatar, bone)) = bone_of(slot, part) {
                    self.events.push(HitEvent {
                        avatar,
                        bone,
                        gift: gift.id,
                        impulse: magnitude,
                        direction: impulse_on_avatar.normalize_or_zero(),
                        time_s: now,
                    });
                }
            }
        }
        self.pressing = still_pressing;
        if self.events.len() > MAX_QUEUED {
            let excess = self.events.len() - MAX_QUEUED;
            self.events.drain(..excess);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::gift::GIFT_TAG;

    #[test]
    fn avatar_user_data_round_trips_and_gifts_are_not_avatars() {
        assert_eq!(decode_avatar(avatar_user_data(7) | 13), Some((7, 13)));
        assert_eq!(decode_avatar(GIFT_TAG | 99), None);
    }
}
