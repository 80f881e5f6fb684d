//! The gift director: turns throw orders (the app's button, the gift API, the falling-object
//! scene, the Scenes panel's shove) into timed spawns at every body, keeps the live objects
//! under the cap, gives the gifts a scene spawns a catalogue item, and reports each hit to
//! the API.

use std::collections::HashSet;
use std::sync::Arc;

use glam::Vec3;
use pliant_avatar::HumanoidBone;
use pliant_sim::body::PartShape;
use pliant_sim::{AvatarId, GiftCollider, GiftId, GiftSpec, World};

use super::command::{Command, FallingObject};
use super::gifts::{GiftQueue, SHOVE_MASS_KG, SHOVE_SIZE_M, shove_spec};
use super::notice::Notices;
use super::snapshot::GiftView;
use super::stage::Stage;
use crate::api::{
    ApiCommand, GiftItem, GiftTrigger, HitEvent, RuntimeEnd, SharedCatalogue, ThrowFrom, ThrowOrder,
};
use crate::sync::RwLockExt as _;

/// Seed of the queue's side picks (`ThrowFrom::Random`), fixed so runs repeat.
const QUEUE_SEED: u64 = 0x9e37_79b9;
/// The bones whose body the shove aims at, the first the avatar has.
const SHOVE_AIM: [HumanoidBone; 3] = [
    HumanoidBone::UpperChest,
    HumanoidBone::Chest,
    HumanoidBone::Spine,
];

/// The gift queue and the catalogue it takes items from.
pub(crate) struct GiftDirector {
    queue: GiftQueue,
    catalogue: SharedCatalogue,
}

impl GiftDirector {
    /// An empty queue capped at `cap` live objects.
    pub(crate) fn new(cap: u32, catalogue: SharedCatalogue) -> Self {
        GiftDirector {
            queue: GiftQueue::new(cap, QUEUE_SEED),
            catalogue,
        }
    }

    /// Forgets every queued throw and spawned item (a fresh world), keeping the cap.
    pub(crate) fn reset(&mut self) {
        self.queue = GiftQueue::new(self.queue.cap, QUEUE_SEED);
    }

    /// The catalogue the items come from.
    pub(crate) fn catalogue(&self) -> &SharedCatalogue {
        &self.catalogue
    }

    /// The cap on live objects.
    pub(crate) fn cap(&self) -> u32 {
        self.queue.cap
    }

    /// Gifts received but not spawned yet, counting one per body.
    pub(crate) fn queued(&self, stage: &Stage) -> u32 {
        self.queue.queued() * stage.bodies_per_throw()
    }

    /// Applies a command about gifts (other commands change nothing here).
    pub(crate) fn apply(
        &mut self,
        command: Command,
        world: &mut World,
        stage: &Stage,
        notices: &Notices,
    ) {
        match command {
            Command::Throw(order) => {
                let accepted = self.enqueue(&order, None, world, stage);
                if accepted < order.count {
                    notices.info(format!(
                        "{} of {} gifts fit under the cap of {}",
                        accepted, order.count, self.queue.cap
                    ));
                }
            }
            Command::Api(ApiCommand::Clear) | Command::ClearGifts => {
                world.clear_gifts();
                self.queue.clear();
            }
            Command::Api(api) => {
                for order in api.orders() {
                    self.enqueue(order, api.trigger(), world, stage);
                }
            }
            Command::SetObjectCap(cap) => {
                self.queue.cap = cap.max(1);
                self.trim_to_cap(world);
            }
            Command::DropObject(kind) => self.drop_object(kind, world, stage, notices),
            _ => {}
        }
    }

    fn enqueue(
        &mut self,
        order: &ThrowOrder,
        trigger: Option<&Arc<GiftTrigger>>,
        world: &World,
        stage: &Stage,
    ) -> u32 {
        let live = world.stats().live_gifts as u32;
        let per = stage.bodies_per_throw();
        self.queue.enqueue(order, trigger, world.time(), live, per)
    }

    fn trim_to_cap(&mut self, world: &mut World) {
        let live = live_gift_ids(world);
        while let Some(oldest) = self.queue.over_cap(|id| live.contains(&id)) {
            world.remove_gift(oldest);
            if world.stats().live_gifts < self.queue.cap as usize {
                break;
            }
        }
    }

    /// Spawns the throws that are due, before a step.
    pub(crate) fn spawn_due(&mut self, world: &mut World, stage: &Stage, notices: &Notices) {
        for throw in self.queue.take_due(world.time()) {
            let aim = (throw.target, throw.from);
            self.spawn_everywhere(&throw.item, throw.trigger, aim, world, stage, notices);
        }
    }

    /// Spawns `item` (thrown by `trigger`, if one) at every body, aimed at the bone
    /// `aim.0` from the side `aim.1`.
    fn spawn_everywhere(
        &mut self,
        item: &Arc<GiftItem>,
        trigger: Option<Arc<GiftTrigger>>,
        (target, from): (HumanoidBone, ThrowFrom),
        world: &mut World,
        stage: &Stage,
        notices: &Notices,
    ) {
        let from = self.queue.resolve_from(from);
        for target_in_world in stage.targets(target) {
            let spec = self.queue.spec_for(item, target_in_world, from);
            self.spawn_one(item, trigger.clone(), spec, world, notices);
        }
    }

    /// Spawns one body of `item` (thrown by `trigger`, if one), making room under the cap
    /// first; returns its id.
    fn spawn_one(
        &mut self,
        item: &Arc<GiftItem>,
        trigger: Option<Arc<GiftTrigger>>,
        spec: GiftSpec,
        world: &mut World,
        notices: &Notices,
    ) -> Option<GiftId> {
        let live = live_gift_ids(world);
        if let Some(oldest) = self.queue.over_cap(|id| live.contains(&id)) {
            world.remove_gift(oldest);
        }
        match world.spawn_gift(spec) {
            Ok(id) => {
                self.queue.spawned(id, Arc::clone(item), trigger);
                Some(id)
            }
            Err(e) => {
                notices.error(format!("cannot spawn {}: {e}", item.name));
                None
            }
        }
    }

    /// The Scenes panel's shove ([`Command::Shove`]): the heavy cube thrown into `body`'s
    /// chest from the front, aimed at where its chest is now. Returns the gift's id.
    pub(crate) fn shove(
        &mut self,
        body: AvatarId,
        world: &mut World,
        notices: &Notices,
    ) -> Option<GiftId> {
        let Some((chest_in_world, forward)) = chest_and_facing(world, body) else {
            notices.error("cannot shove: the avatar has no simulated chest".to_owned());
            return None;
        };
        let item = self.item_like("box", |item| {
            item.mass_kg = SHOVE_MASS_KG;
            item.size_m = SHOVE_SIZE_M;
            item.bounciness = 0.0;
            item.name = format!("{SHOVE_MASS_KG:.0} kg shove");
        })?;
        let spec = shove_spec(&item, chest_in_world, forward);
        self.spawn_one(&item, None, spec, world, notices)
    }

    /// The paper's falling-object scene: `kind` dropped on every head.
    fn drop_object(
        &mut self,
        kind: FallingObject,
        world: &mut World,
        stage: &Stage,
        notices: &Notices,
    ) {
        let (base, mass_kg, size_m, name) = match kind {
            FallingObject::Weight10Kg => ("weight-10t", 10.0, 0.3, "10 kg weight"),
            FallingObject::Ball1Kg => ("ball", 1.0, 0.22, "1 kg ball"),
            FallingObject::Cube3Kg => ("box", 3.0, 0.25, "3 kg cube"),
        };
        let Some(item) = self.item_like(base, |item| {
            item.mass_kg = mass_kg;
            item.size_m = size_m;
            item.name = name.into();
        }) else {
            return;
        };
        self.spawn_everywhere(
            &item,
            None,
            (HumanoidBone::Head, ThrowFrom::Above),
            world,
            stage,
            notices,
        );
    }

    /// A copy of the catalogue item `base`, changed by `edit`.
    fn item_like(&self, base: &str, edit: impl FnOnce(&mut GiftItem)) -> Option<Arc<GiftItem>> {
        let catalogue = self.catalogue.read_unpoisoned();
        catalogue.find_item(base).map(|i| {
            let mut item = GiftItem::clone(i);
            edit(&mut item);
            Arc::new(item)
        })
    }

    /// Gives a gift a scene spawned a catalogue item, so it is drawn and counted.
    pub(crate) fn adopt_scene_gift(&mut self, id: GiftId, world: &World) {
        let Some(info) = world.gifts().into_iter().find(|g| g.id == id) else {
            return;
        };
        let (base, name) = match info.shape {
            GiftCollider::Ball { .. } => ("ball", "ball"),
            GiftCollider::Weight { .. } => ("weight-10t", "weight"),
            GiftCollider::Box { .. } | GiftCollider::Convex { .. } => ("box", "cube"),
        };
        let Some(item) = self.item_like(base, |item| {
            item.mass_kg = info.mass_kg;
            item.size_m = 2.0 * info.half_extents.max_element();
            item.name = format!("{:.0} kg {name}", info.mass_kg);
        }) else {
            return;
        };
        self.queue.spawned(id, item, None);
    }

    /// Reports the step's hits on performers to the API (a head hit makes the performer
    /// flinch); returns how many there were.
    pub(crate) fn report_hits(
        &self,
        world: &mut World,
        stage: &mut Stage,
        api: &RuntimeEnd,
        now_s: f64,
    ) -> u64 {
        let mut hits = 0;
        for hit in world.drain_hit_events() {
            let Some(name) = stage.take_hit(hit.avatar, hit.bone, now_s) else {
                continue;
            };
            hits += 1;
            if let Some(item) = self.queue.item_of(hit.gift) {
                let impulse = (hit.direction * hit.impulse).to_array();
                let event = HitEvent::new(name, hit.bone, item, impulse);
                api.publish_hit(match self.queue.trigger_of(hit.gift) {
                    Some(trigger) => event.with_trigger(trigger),
                    None => event,
                });
            }
        }
        hits
    }

    /// Views of the live gifts for the snapshot (those the queue knows an item for).
    pub(crate) fn views(&self, world: &World) -> Vec<GiftView> {
        world
            .gifts()
            .into_iter()
            .filter_map(|g| {
                let item = self.queue.item_of(g.id)?;
                Some(GiftView {
                    id: g.id.0,
                    item_id: item.id.clone(),
                    shape: item.shape,
                    png: Arc::clone(&item.png),
                    transform: g.transform,
                    half_extents: g.half_extents,
                })
            })
            .collect()
    }
}

/// The centre of `body`'s chest (its upper chest, chest or spine body, the first it has) and
/// the way its hips face, world.
fn chest_and_facing(world: &World, body: AvatarId) -> Option<(Vec3, Vec3)> {
    let shapes = world.body_shapes(body).ok()?;
    let (bone, shape) = SHOVE_AIM
        .iter()
        .find_map(|&b| shapes.iter().find(|(s, _)| *s == b))?;
    let centre_in_bone = match *shape {
        PartShape::RoundCone { a, b, .. } => 0.5 * (a + b),
        PartShape::Ellipsoid { center, .. } | PartShape::Box { center, .. } => center,
    };
    let chest_in_world = world
        .body_pose(body, *bone)?
        .transform_point(centre_in_bone);
    let forward = world
        .body_pose(body, HumanoidBone::Hips)
        .map_or(Vec3::Z, |hips| hips.rotation * Vec3::Z);
    chest_in_world
        .is_finite()
        .then_some((chest_in_world, forward))
}

fn live_gift_ids(world: &World) -> HashSet<GiftId> {
    world.gifts().iter().map(|g| g.id).collect()
}
