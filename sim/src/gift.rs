//! Gift objects viewers throw: boxes, balls, a "10 t" weight and arbitrary convex shapes,
//! with mass, velocity, spin, friction, restitution, CCD, lifetime and a hard cap.

use std::collections::VecDeque;

use glam::{Quat, Vec3};
use pliant_avatar::RigidTransform;
use rapier3d::prelude::{
    ColliderBuilder, ColliderHandle, InteractionGroups, PhysicsWorld, Pose, RigidBodyBuilder,
    RigidBodyHandle,
};
use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::ids::GiftId;

/// The collision shape of a gift body, in its own frame (centred on its origin).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum GiftCollider {
    /// A box.
    Box {
        /// Half extents, m.
        half_extents: Vec3,
    },
    /// A ball.
    Ball {
        /// Radius, m.
        radius: f32,
    },
    /// The cartoon "10 t" weight: a square frustum `size` wide at the base, 0.6 of it tall,
    /// 0.6 of it wide at the top.
    Weight {
        /// Base width, m.
        size: f32,
    },
    /// The convex hull of these points (m, gift frame).
    Convex {
        /// Hull points.
        points: Vec<Vec3>,
    },
}

impl GiftCollider {
    /// The hull points of a [`GiftCollider::Weight`] of base width `size`.
    pub fn weight_points(size: f32) -> Vec<Vec3> {
        let (b, t, h) = (0.5 * size, 0.3 * size, 0.3 * size);
        let mut points = Vec::with_capacity(8);
        for (y, w) in [(-h, b), (h, t)] {
            for (x, z) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                points.push(Vec3::new(x * w, y, z * w));
            }
        }
        points
    }

    /// Half extents of the shape's bounding box (its "size" for renderers).
    pub fn half_extents(&self) -> Vec3 {
        match self {
            GiftCollider::Box { half_extents } => *half_extents,
            GiftCollider::Ball { radius } => Vec3::splat(*radius),
            GiftCollider::Weight { size } => Vec3::new(0.5 * size, 0.3 * size, 0.5 * size),
            GiftCollider::Convex { points } => {
                points.iter().fold(Vec3::ZERO, |m, p| m.max(p.abs()))
            }
        }
    }

    fn collider(&self) -> Result<ColliderBuilder, SimError> {
        let finite_positive = |v: f32| v.is_finite() && v > 1e-4;
        match self {
            GiftCollider::Box { half_extents } => {
                if !half_extents.to_array().iter().all(|&v| finite_positive(v)) {
                    return Err(SimError::InvalidGift("box half extents must be positive"));
                }
                Ok(ColliderBuilder::cuboid(
                    half_extents.x,
                    half_extents.y,
                    half_extents.z,
                ))
            }
            GiftCollider::Ball { radius } => {
                if !finite_positive(*radius) {
                    return Err(SimError::InvalidGift("ball radius must be positive"));
                }
                Ok(ColliderBuilder::ball(*radius))
            }
            GiftCollider::Weight { size } => {
                if !finite_positive(*size) {
                    return Err(SimError::InvalidGift("weight size must be positive"));
                }
                ColliderBuilder::convex_hull(&GiftCollider::weight_points(*size))
                    .ok_or(SimError::InvalidGift("weight hull failed"))
            }
            GiftCollider::Convex { points } => {
                if points.len() < 4 || !points.iter().all(|p| p.is_finite()) {
                    return Err(SimError::InvalidGift(
                        "a convex gift needs ≥ 4 finite points",
                    ));
                }
                ColliderBuilder::convex_hull(points)
                    .ok_or(SimError::InvalidGift("the points' hull is flat"))
            }
        }
    }
}

/// Everything needed to spawn a gift.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GiftSpec {
    /// Shape and size.
    pub shape: GiftCollider,
    /// Mass, kg (clamped to 0.01..100 000).
    pub mass_kg: f32,
    /// Spawn position, m.
    pub position: Vec3,
    /// Spawn orientation.
    pub rotation: Quat,
    /// Initial velocity, m/s.
    pub linear_velocity: Vec3,
    /// Initial spin, rad/s.
    pub angular_velocity: Vec3,
    /// Friction coefficient.
    pub friction: f32,
    /// Restitution (bounciness) 0..1.
    pub restitution: f32,
    /// Seconds until it despawns by itself (`None`: until it falls away or the cap bites).
    pub lifetime_s: Option<f32>,
}

impl GiftSpec {
    /// A gift of `shape` and `mass_kg` at rest at `position`, friction 0.5, restitution 0.3.
    pub fn new(shape: GiftCollider, mass_kg: f32, position: Vec3) -> Self {
        Self {
            shape,
            mass_kg,
            position,
            rotation: Quat::IDENTITY,
            linear_velocity: Vec3::ZERO,
            angular_velocity: Vec3::ZERO,
            friction: 0.5,
            restitution: 0.3,
            lifetime_s: None,
        }
    }

    /// A cube of edge `edge` m.
    pub fn cube(edge: f32, mass_kg: f32, position: Vec3) -> Self {
        Self::new(
            GiftCollider::Box {
                half_extents: Vec3::splat(0.5 * edge),
            },
            mass_kg,
            position,
        )
    }

    /// The paper's falling 10 kg weight, drawn as a cartoon "10 t" weight of 0.3 m.
    pub fn ten_ton_weight(position: Vec3) -> Self {
        Self::new(GiftCollider::Weight { size: 0.3 }, 10.0, position)
    }

    /// Sets the initial velocity.
    #[must_use]
    pub fn with_velocity(mut self, linear: Vec3) -> Self {
        self.linear_velocity = linear;
        self
    }

    /// Sets the initial spin.
    #[must_use]
    pub fn with_spin(mut self, angular: Vec3) -> Self {
        self.angular_velocity = angular;
        self
    }

    /// Sets friction and restitution.
    #[must_use]
    pub fn with_material(mut self, friction: f32, restitution: f32) -> Self {
        self.friction = friction;
        self.restitution = restitution;
        self
    }

    /// Sets the lifetime.
    #[must_use]
    pub fn with_lifetime(mut self, seconds: f32) -> Self {
        self.lifetime_s = Some(seconds);
        self
    }
}

/// A live gift as the renderer and the app see it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GiftInfo {
    /// Its id.
    pub id: GiftId,
    /// Its shape.
    pub shape: GiftCollider,
    /// Its pose.
    pub transform: RigidTransform,
    /// Half extents of its bounding box, m.
    pub half_extents: Vec3,
    /// Its mass, kg.
    pub mass_kg: f32,
    /// Its velocity, m/s.
    pub linear_velocity: Vec3,
}

pub(crate) struct Gift {
    pub id: GiftId,
    pub body: RigidBodyHandle,
    pub collider: ColliderHandle,
    pub shape: GiftCollider,
    pub mass_kg: f32,
    pub despawn_at: Option<f64>,
}

/// The live gifts, oldest first.
pub(crate) struct GiftSet {
    pub live: VecDeque<Gift>,
    next_id: u64,
}

/// Tag of a gift collider's `user_data` (bits 120..128).
pub(crate) const GIFT_TAG: u128 = 2 << 120;

impl GiftSet {
    pub fn new() -> Self {
        Self {
            live: VecDeque::new(),
            next_id: 1,
        }
    }

    /// Spawns a gift; removes the oldest first while the cap is reached. Returns the id and
    /// how many were removed to make room.
    pub fn spawn(
        &mut self,
        world: &mut PhysicsWorld,
        spec: &GiftSpec,
        groups: InteractionGroups,
        now: f64,
        cap: usize,
    ) -> Result<(GiftId, usize), SimError> {
        let finite = spec.position.is_finite()
            && spec.rotation.is_finite()
            && spec.linear_velocity.is_finite()
            && spec.angular_velocity.is_finite()
            && spec.mass_kg.is_finite()
            && spec.friction.is_finite()
            && spec.restitution.is_finite();
        if !finite {
            return Err(SimError::InvalidGift("non-finite number"));
        }
        let rotation = normalized(spec.rotation).ok_or(SimError::InvalidGift("zero rotation"))?;
        let mass = spec.mass_kg.clamp(0.01, 100_000.0);
        let id = GiftId(self.next_id);
        let collider = spec
            .shape
            .collider()?
            .mass(mass)
            .friction(spec.friction.clamp(0.0, 10.0))
            .restitution(spec.restitution.clamp(0.0, 1.0))
            .collision_groups(groups)
            .user_data(GIFT_TAG | u128::from(id.0));
        let mut removed = 0;
        while cap > 0 && self.live.len() >= cap {
            if let Some(old) = self.live.pop_front() {
                world.remove_body(old.body);
                removed += 1;
            }
        }
        if cap == 0 {
            return Err(SimError::InvalidGift("the gift cap is 0"));
        }
        self.next_id += 1;
        let body = RigidBodyBuilder::dynamic()
            .pose(Pose::from_parts(spec.position, rotation))
            .linvel(spec.linear_velocity)
            .angvel(spec.angular_velocity)
            .ccd_enabled(true)
            .build();
        let body = world.insert_body(body);
        let collider = world.insert_collider(collider, Some(body));
        let despawn_at = spec
            .lifetime_s
            .filter(|l| l.is_finite() && *l >= 0.0)
            .map(|l| now + f64::from(l));
        self.live.push_back(Gift {
            id,
            body,
            collider,
            shape: spec.shape.clone(),
            mass_kg: mass,
            despawn_at,
        });
        Ok((id, removed))
    }

    /// Removes expired gifts and those that fell or flew away (or went non-finite). Returns
    /// how many were removed.
    pub fn despawn(&mut self, world: &mut PhysicsWorld, now: f64, below_y: f32, far: f32) -> usize {
        let before = self.live.len();
        self.live.retain(|g| {
            let gone = match world.bodies.get(g.body) {
                None => true,
                Some(b) => {
                    let p = b.translation();
                    !p.is_finite()
                        || !b.linvel().is_finite()
                        || p.y < below_y
                        || p.length() > far
                        || g.despawn_at.is_some_and(|t| now >= t)
                }
            };
            if gone {
                world.remove_body(g.body);
            }
            !gone
        });
        before - self.live.len()
    }

    /// Removes one gift.
    pub fn remove(&mut self, world: &mut PhysicsWorld, id: GiftId) -> bool {
        let Some(i) = self.live.iter().position(|g| g.id == id) else {
            return false;
        };
        if let Some(g) = self.live.remove(i) {
            world.remove_body(g.body);
        }
        true
    }

    /// Removes all gifts.
    pub fn clear(&mut self, world: &mut PhysicsWorld) {
        for g in self.live.drain(..) {
            world.remove_body(g.body);
        }
    }

    /// The body of a live gift.
    pub fn body(&self, id: GiftId) -> Option<RigidBodyHandle> {
        self.live.iter().find(|g| g.id == id).map(|g| g.body)
    }

    /// Renderer view of every live gift.
    pub fn infos(&self, world: &PhysicsWorld) -> Vec<GiftInfo> {
        self.live
            .iter()
            .filter_map(|g| {
                let b = world.bodies.get(g.body)?;
                Some(GiftInfo {
                    id: g.id,
                    shape: g.shape.clone(),
                    transform: RigidTransform::new(b.translation(), *b.rotation()),
                    half_extents: g.shape.half_extents(),
                    mass_kg: g.mass_kg,
                    linear_velocity: b.linvel(),
                })
            })
            .collect()
    }
}

/// `q` normalised, or `None` if it is (near) zero or not finite.
pub(crate) fn normalized(q: Quat) -> Option<Quat> {
    let len = q.length();
    (len.is_finite() && len > 1e-6).then(|| q / len)
}
