//! Gifts between the API and the physics: throws are queued with their due times (barrages
//! keep their rhythm), turned into bodies aimed at a bone when due, counted against the
//! global cap on live objects, and remembered per sim id so hits name their item and the
//! trigger that threw it.

use std::collections::{HashMap, VecDeque};
use std::sync::Arc;

use glam::{Quat, Vec3};
use pliant_avatar::HumanoidBone;
use pliant_sim::{GiftCollider, GiftId, GiftSpec};

use crate::api::{GiftItem, GiftShape, GiftTrigger, ThrowFrom, ThrowOrder};

/// How long a thrown object takes from the screen edge to its target, s.
const FLIGHT_S: f32 = 0.45;
/// Drop height above the target bone, m.
const DROP_HEIGHT_M: f32 = 1.0;
/// Throw start distance from the target, m (beyond the stream view's edge).
const THROW_DISTANCE_M: f32 = 2.2;
/// Seconds a gift stays before it despawns by itself.
const LIFETIME_S: f32 = 30.0;
/// Gravity on objects (the sim's default), m/s².
const GRAVITY: Vec3 = Vec3::new(0.0, -9.81, 0.0);
/// The shove's cube: mass, kg.
pub(crate) const SHOVE_MASS_KG: f32 = 20.0;
/// The shove's cube: edge, m.
pub(crate) const SHOVE_SIZE_M: f32 = 0.3;
/// The shove's horizontal speed, m/s.
const SHOVE_SPEED_M_S: f32 = 4.0;
/// How far in front of the chest the shove starts, m.
const SHOVE_START_M: f32 = 0.5;

/// A throw waiting for its time.
#[derive(Clone, Debug)]
pub(crate) struct PendingThrow {
    /// Sim time it is due, s.
    pub due_s: f64,
    /// What.
    pub item: Arc<GiftItem>,
    /// At which bone.
    pub target: HumanoidBone,
    /// From where.
    pub from: ThrowFrom,
    /// The trigger that threw it, if one did.
    pub trigger: Option<Arc<GiftTrigger>>,
}

/// What a live object is: its item, and the trigger that threw it (if one did).
#[derive(Clone, Debug)]
struct LiveGift {
    item: Arc<GiftItem>,
    trigger: Option<Arc<GiftTrigger>>,
}

/// The queue and the live-object book.
#[derive(Debug)]
pub(crate) struct GiftQueue {
    pending: Vec<PendingThrow>,
    live: HashMap<GiftId, LiveGift>,
    spawn_order: VecDeque<GiftId>,
    /// Most live objects.
    pub cap: u32,
    rng: fastrand::Rng,
}

impl GiftQueue {
    /// An empty queue with this cap.
    pub(crate) fn new(cap: u32, seed: u64) -> Self {
        GiftQueue {
            pending: Vec::new(),
            live: HashMap::new(),
            spawn_order: VecDeque::new(),
            cap: cap.max(1),
            rng: fastrand::Rng::with_seed(seed),
        }
    }

    /// Gifts queued but not spawned.
    pub(crate) fn queued(&self) -> u32 {
        self.pending.len() as u32
    }

    /// Queues an order's throws (thrown by `trigger`, if one) from sim time `now_s`, each
    /// spawning `bodies_per_throw` objects (one per avatar shown); accepts only what fits
    /// under the cap with the `live` objects and those already queued. Returns how many
    /// throws were accepted.
    pub(crate) fn enqueue(
        &mut self,
        order: &ThrowOrder,
        trigger: Option<&Arc<GiftTrigger>>,
        now_s: f64,
        live: u32,
        bodies_per_throw: u32,
    ) -> u32 {
        let per = bodies_per_throw.max(1);
        let room = self
            .cap
            .saturating_sub(live)
            .saturating_sub(self.queued() * per)
            / per;
        let accepted = order.count.min(room);
        let interval = if order.interval_s.is_finite() {
            order.interval_s.max(0.0)
        } else {
            0.0
        };
        let delay = if order.delay_s.is_finite() {
            order.delay_s.max(0.0)
        } else {
            0.0
        };
        for k in 0..accepted {
            self.pending.push(PendingThrow {
                due_s: now_s + f64::from(delay) + f64::from(k) * f64::from(interval),
                item: Arc::clone(&order.item),
                target: order.target,
                from: order.from,
                trigger: trigger.cloned(),
            });
        }
        accepted
    }

    /// Takes the throws due at sim time `now_s`, oldest first.
    pub(crate) fn take_due(&mut self, now_s: f64) -> Vec<PendingThrow> {
        let (mut due, rest): (Vec<_>, Vec<_>) =
            self.pending.drain(..).partition(|p| p.due_s <= now_s);
        self.pending = rest;
        due.sort_by(|a, b| a.due_s.total_cmp(&b.due_s));
        due
    }

    /// Drops every queued throw and forgets live objects (after the sim cleared them).
    pub(crate) fn clear(&mut self) {
        self.pending.clear();
        self.live.clear();
        self.spawn_order.clear();
    }

    /// Records a spawned object (thrown by `trigger`, if one).
    pub(crate) fn spawned(
        &mut self,
        id: GiftId,
        item: Arc<GiftItem>,
        trigger: Option<Arc<GiftTrigger>>,
    ) {
        self.live.insert(id, LiveGift { item, trigger });
        self.spawn_order.push_back(id);
    }

    /// The oldest live object when the cap is reached (the caller removes it), forgetting
    /// ids the sim despawned by itself (`alive` says which still exist).
    pub(crate) fn over_cap(&mut self, alive: impl Fn(GiftId) -> bool) -> Option<GiftId> {
        self.spawn_order.retain(|id| alive(*id));
        let order = &self.spawn_order;
        self.live.retain(|id, _| order.contains(id));
        if self.spawn_order.len() as u32 >= self.cap {
            let oldest = self.spawn_order.pop_front()?;
            self.live.remove(&oldest);
            return Some(oldest);
        }
        None
    }

    /// The item of a live object.
    pub(crate) fn item_of(&self, id: GiftId) -> Option<&Arc<GiftItem>> {
        self.live.get(&id).map(|g| &g.item)
    }

    /// The trigger that threw a live object, if one did.
    pub(crate) fn trigger_of(&self, id: GiftId) -> Option<&Arc<GiftTrigger>> {
        self.live.get(&id).and_then(|g| g.trigger.as_ref())
    }

    /// A concrete side for `from` (random picks one).
    pub(crate) fn resolve_from(&mut self, from: ThrowFrom) -> ThrowFrom {
        match from {
            ThrowFrom::Random => match self.rng.u8(0..4) {
                0 => ThrowFrom::Above,
                1 => ThrowFrom::Left,
                2 => ThrowFrom::Right,
                _ => ThrowFrom::Front,
            },
            other => other,
        }
    }

    /// The body for `item` thrown from `from` (not random) so that it reaches
    /// `target_in_world`: dropped from above, or thrown on a ballistic arc from the
    /// screen's left or right edge (the camera looks along −Z, so screen left is −X) or
    /// from the camera.
    pub(crate) fn spec_for(
        &mut self,
        item: &GiftItem,
        target_in_world: Vec3,
        from: ThrowFrom,
    ) -> GiftSpec {
        let jitter = Vec3::new(self.rng.f32() - 0.5, 0.0, self.rng.f32() - 0.5) * 0.08;
        let start = match from {
            ThrowFrom::Above | ThrowFrom::Random => {
                target_in_world + Vec3::new(0.0, DROP_HEIGHT_M + item.size_m, 0.0) + jitter
            }
            ThrowFrom::Left => target_in_world + Vec3::new(-THROW_DISTANCE_M, 0.4, 0.3),
            ThrowFrom::Right => target_in_world + Vec3::new(THROW_DISTANCE_M, 0.4, 0.3),
            ThrowFrom::Front => target_in_world + Vec3::new(0.0, 0.3, THROW_DISTANCE_M),
        };
        let velocity = match from {
            ThrowFrom::Above | ThrowFrom::Random => Vec3::ZERO,
            _ => ballistic_velocity(start, target_in_world, FLIGHT_S),
        };
        let spin = Vec3::new(
            self.rng.f32() - 0.5,
            self.rng.f32() - 0.5,
            self.rng.f32() - 0.5,
        ) * 6.0;
        let rotation = Quat::from_euler(
            glam::EulerRot::YXZ,
            self.rng.f32() * std::f32::consts::TAU,
            0.0,
            0.0,
        );
        let mut spec = GiftSpec::new(sim_shape(item), item.mass_kg, start)
            .with_velocity(velocity)
            .with_spin(if from == ThrowFrom::Above {
                Vec3::ZERO
            } else {
                spin
            })
            .with_material(0.5, item.bounciness.clamp(0.0, 1.0))
            .with_lifetime(LIFETIME_S);
        spec.rotation = rotation;
        spec
    }
}

/// The initial velocity that carries a body from `start` to `target` in `flight_s` under
/// gravity.
pub(crate) fn ballistic_velocity(start: Vec3, target: Vec3, flight_s: f32) -> Vec3 {
    let t = flight_s.max(0.05);
    (target - start - 0.5 * GRAVITY * t * t) / t
}

/// The shove's body: `item` (the heavy cube) starting [`SHOVE_START_M`] in front of
/// `chest_in_world` along `forward` (where the body faces; only its horizontal part
/// counts) and flying back at it at [`SHOVE_SPEED_M_S`], aimed so that gravity brings it
/// in at the chest's height. It neither spins nor bounces more than its item does.
pub(crate) fn shove_spec(item: &GiftItem, chest_in_world: Vec3, forward: Vec3) -> GiftSpec {
    let forward = Vec3::new(forward.x, 0.0, forward.z).normalize_or(Vec3::Z);
    let start = chest_in_world + forward * SHOVE_START_M;
    let velocity = ballistic_velocity(start, chest_in_world, SHOVE_START_M / SHOVE_SPEED_M_S);
    GiftSpec::new(sim_shape(item), item.mass_kg, start)
        .with_velocity(velocity)
        .with_material(0.5, item.bounciness.clamp(0.0, 1.0))
        .with_lifetime(LIFETIME_S)
}

/// The sim's shape for a catalogue item.
pub(crate) fn sim_shape(item: &GiftItem) -> GiftCollider {
    let size = if item.size_m.is_finite() {
        item.size_m.clamp(0.02, 10.0)
    } else {
        0.25
    };
    match item.shape {
        GiftShape::Box => GiftCollider::Box {
            half_extents: Vec3::splat(0.5 * size),
        },
        GiftShape::Ball | GiftShape::Plushie => GiftCollider::Ball { radius: 0.5 * size },
        GiftShape::Weight => GiftCollider::Weight { size },
        GiftShape::PngBox => GiftCollider::Box {
            half_extents: Vec3::new(0.5 * size, 0.5 * size, 0.1 * size),
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::GiftCatalogue;

    fn order(count: u32, interval_s: f32) -> ThrowOrder {
        let catalogue = GiftCatalogue::builtin().expect("builtins");
        ThrowOrder {
            item: Arc::clone(catalogue.find_item("box").expect("box")),
            count,
            interval_s,
            delay_s: 0.5,
            target: HumanoidBone::Head,
            from: ThrowFrom::Left,
        }
    }

    #[test]
    fn barrages_keep_their_rhythm_and_respect_the_cap() {
        let mut queue = GiftQueue::new(10, 1);
        assert_eq!(queue.enqueue(&order(4, 0.1), None, 2.0, 3, 1), 4);
        assert_eq!(queue.queued(), 4);
        // 3 live + 4 queued: 3 more fit under 10.
        assert_eq!(queue.enqueue(&order(50, 0.1), None, 2.0, 3, 1), 3);
        // Mirrored on two avatars every throw takes two places.
        let mut twin = GiftQueue::new(10, 1);
        assert_eq!(twin.enqueue(&order(50, 0.1), None, 0.0, 0, 2), 5);
        assert!(queue.take_due(2.49).is_empty());
        assert_eq!(queue.take_due(2.5).len(), 2, "the first of each order");
        assert_eq!(queue.take_due(2.65).len(), 2);
        queue.clear();
        assert_eq!(queue.queued(), 0);
    }

    #[test]
    fn thrown_objects_reach_their_target() {
        let target = Vec3::new(0.3, 1.5, 0.0);
        for from in [ThrowFrom::Left, ThrowFrom::Right, ThrowFrom::Front] {
            let mut queue = GiftQueue::new(10, 2);
            let item = order(1, 0.0).item;
            let spec = queue.spec_for(&item, target, from);
            // Integrate the free flight: position after FLIGHT_S.
            let t = FLIGHT_S;
            let at = spec.position + spec.linear_velocity * t + 0.5 * GRAVITY * t * t;
            assert!((at - target).length() < 1e-3, "{from:?} lands at {at}");
            assert!((spec.position - target).length() > 2.0);
        }
        let mut queue = GiftQueue::new(10, 3);
        let spec = queue.spec_for(&order(1, 0.0).item, target, ThrowFrom::Above);
        assert!(spec.position.y > target.y + 0.9);
        assert_eq!(spec.linear_velocity, Vec3::ZERO);
        assert_eq!(queue.resolve_from(ThrowFrom::Left), ThrowFrom::Left);
        assert_ne!(queue.resolve_from(ThrowFrom::Random), ThrowFrom::Random);
    }

    #[test]
    fn the_shove_flies_from_half_a_metre_in_front_into_the_chest() {
        let mut item = GiftItem::clone(&order(1, 0.0).item);
        item.mass_kg = SHOVE_MASS_KG;
        item.size_m = SHOVE_SIZE_M;
        item.bounciness = 0.0;
        let chest = Vec3::new(0.4, 1.3, -0.1);
        // A body turned to face +X (and a forward that leans down: only its level part counts).
        let spec = shove_spec(&item, chest, Vec3::new(2.0, -0.5, 0.0));
        assert!((spec.position - (chest + Vec3::X * SHOVE_START_M)).length() < 1e-5);
        assert!((spec.linear_velocity.x + SHOVE_SPEED_M_S).abs() < 1e-4);
        assert!(spec.linear_velocity.z.abs() < 1e-6);
        let t = SHOVE_START_M / SHOVE_SPEED_M_S;
        let at = spec.position + spec.linear_velocity * t + 0.5 * GRAVITY * t * t;
        assert!((at - chest).length() < 1e-4, "arrives at {at}");
        assert_eq!(spec.mass_kg, SHOVE_MASS_KG);
        assert_eq!(
            spec.shape,
            GiftCollider::Box {
                half_extents: Vec3::splat(0.5 * SHOVE_SIZE_M)
            }
        );
        assert_eq!((spec.restitution, spec.angular_velocity), (0.0, Vec3::ZERO));
        // No facing at all: thrown from +Z, the way every avatar faces.
        let spec = shove_spec(&item, chest, Vec3::Y);
        assert!((spec.position - (chest + Vec3::Z * SHOVE_START_M)).length() < 1e-5);
    }

    #[test]
    fn spawned_gifts_remember_their_trigger() {
        let mut queue = GiftQueue::new(10, 5);
        let trigger = Arc::new(GiftTrigger::new("Rain", &["box"], 2, 0.1, ThrowFrom::Above));
        assert_eq!(queue.enqueue(&order(2, 0.1), Some(&trigger), 0.0, 0, 1), 2);
        let due = queue.take_due(1.0);
        assert!(due.iter().all(|t| t.trigger.as_ref() == Some(&trigger)));
        queue.spawned(GiftId(7), Arc::clone(&due[0].item), due[0].trigger.clone());
        queue.spawned(GiftId(8), Arc::clone(&due[1].item), None);
        assert_eq!(
            queue.trigger_of(GiftId(7)).map(|t| t.name.as_str()),
            Some("Rain")
        );
        assert!(queue.trigger_of(GiftId(8)).is_none());
        assert!(queue.item_of(GiftId(8)).is_some());
    }

    #[test]
    fn the_oldest_goes_when_the_cap_is_reached() {
        let mut queue = GiftQueue::new(2, 4);
        let item = order(1, 0.0).item;
        queue.spawned(GiftId(1), Arc::clone(&item), None);
        assert_eq!(queue.over_cap(|_| true), None);
        queue.spawned(GiftId(2), Arc::clone(&item), None);
        assert_eq!(queue.over_cap(|_| true), Some(GiftId(1)));
        assert!(queue.item_of(GiftId(1)).is_none());
        assert!(queue.item_of(GiftId(2)).is_some());
        // A despawned object frees its place.
        assert_eq!(queue.over_cap(|id| id != GiftId(2)), None);
    }
}
