//! The simulation world: one main rapier world shared by every avatar, gift, spring and the
//! scene, plus one tracking world per avatar. [`World::step`] is a list of named stages.

mod queries;

use std::collections::BTreeMap;

use glam::{Quat, Vec3};
use pliant_avatar::{Pose, PoseVelocity, Skeleton};
use rapier3d::prelude::{
    ColliderBuilder, ImpulseJointHandle, IntegrationParameters, PhysicsWorld, Pose as RapierPose,
    RigidBodyBuilder, RigidBodyHandle,
};

use crate::avatar::AvatarSim;
use crate::collision::{self, MAX_AVATARS};
use crate::config::{AvatarConfig, Controller, WorldConfig};
use crate::error::SimError;
use crate::gift::{GiftInfo, GiftSet, GiftSpec};
use crate::hit::{HitEvent, HitTracker, avatar_user_data};
use crate::ids::{AvatarId, GiftId, SpringId, StaticId};
use crate::rig::ColliderSetup;
use crate::robustness::TargetOutcome;
use crate::spring::{self, SpringEnd, SpringSpec};

/// The simulation world.
pub struct World {
    config: WorldConfig,
    dt: f32,
    main: PhysicsWorld,
    avatars: Vec<Option<AvatarSim>>,
    gifts: GiftSet,
    hits: HitTracker,
    springs: BTreeMap<SpringId, ImpulseJointHandle>,
    next_spring: u64,
    statics: Vec<RigidBodyHandle>,
    world_anchor: RigidBodyHandle,
    steps: u64,
    accumulator: f32,
    despawned: u64,
    capped: u64,
}

impl World {
    /// An empty world (floor if configured).
    ///
    /// # Example
    /// ```
    /// use pliant_sim::{AvatarConfig, World, WorldConfig};
    /// let mut world = World::new(WorldConfig::default());
    /// let skeleton = pliant_avatar::mannequin::skeleton();
    /// let id = world.add_avatar(&skeleton, None, AvatarConfig::default()).unwrap();
    /// world.set_target(id, 0.0, &skeleton.rest_pose(), &Default::default());
    /// world.step();
    /// assert_eq!(world.stats().steps, 1);
    /// ```
    pub fn new(config: WorldConfig) -> World {
        let rate = if config.rate_hz.is_finite() {
            config.rate_hz.clamp(10.0, 2000.0)
        } else {
            120.0
        };
        let dt = 1.0 / rate;
        let mut main = PhysicsWorld::new();
        main.gravity = if config.gravity.is_finite() {
            config.gravity
        } else {
            Vec3::new(0.0, -9.81, 0.0)
        };
        main.integration_parameters = IntegrationParameters {
            dt,
            // One substep: the drives set the avatar's velocities for the whole step.
            num_solver_iterations: 1,
            num_internal_pgs_iterations: config.main_pgs_iterations.max(1),
            ..IntegrationParameters::default()
        };
        // Warm-start the joint rows from the last step's impulses: with 16 PGS sweeps a cold
        // start leaves a stiff (k_stiff 9) chain stuck a few cm off its goal for good after a
        // hit (README, "Contact"); warm-started, the impulses converge across steps.
        main.integration_parameters.warmstart_joints = true;
        let world_anchor = main.insert_body(RigidBodyBuilder::fixed());
        let mut world = World {
            config,
            dt,
            main,
            avatars: Vec::new(),
            gifts: GiftSet::new(),
            hits: HitTracker::default(),
            springs: BTreeMap::new(),
            next_spring: 1,
            statics: Vec::new(),
            world_anchor,
            steps: 0,
            accumulator: 0.0,
            despawned: 0,
            capped: 0,
        };
        if world.config.floor {
            world.add_static_box(
                Vec3::new(0.0, -0.5, 0.0),
                Vec3::new(50.0, 0.5, 50.0),
                Quat::IDENTITY,
            );
        }
        world
    }

    /// The fixed step length, s.
    pub fn dt(&self) -> f32 {
        self.dt
    }

    /// Simulated time, s (steps × dt).
    pub fn time(&self) -> f64 {
        self.steps as f64 * f64::from(self.dt)
    }

    /// The configuration.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }

    /// Adds a static box (a wall, a table) to the scene.
    pub fn add_static_box(&mut self, center: Vec3, half_extents: Vec3, rotation: Quat) -> StaticId {
        let rotation = crate::gift::normalized(rotation).unwrap_or(Quat::IDENTITY);
        let half = half_extents.abs().max(Vec3::splat(1e-3));
        let body = self
            .main
            .insert_body(RigidBodyBuilder::fixed().pose(RapierPose::from_parts(center, rotation)));
        self.main.insert_collider(
            ColliderBuilder::cuboid(half.x, half.y, half.z)
                .collision_groups(collision::scene_groups())
                .friction(0.8),
            Some(body),
        );
        self.statics.push(body);
        StaticId(self.statics.len() as u32 - 1)
    }

    /// Adds an avatar: its body model (shapes fitted to `vertices_by_bone` when given:
    /// skinned rest vertices per humanoid bone, world, indexed by `HumanoidBone::index`),
    /// in the main world and its own tracking world, at rest at the current time.
    pub fn add_avatar(
        &mut self,
        skeleton: &Skeleton,
        vertices_by_bone: Option<&[Vec<Vec3>]>,
        config: AvatarConfig,
    ) -> Result<AvatarId, SimError> {
        let slot = match self.avatars.iter().position(Option::is_none) {
            Some(free) => free,
            None if self.avatars.len() < MAX_AVATARS => {
                self.avatars.push(None);
                self.avatars.len() - 1
            }
            None => return Err(SimError::TooManyAvatars(MAX_AVATARS)),
        };
        let slot_u32 = slot as u32;
        let setup = ColliderSetup {
            groups: collision::avatar_groups(slot_u32, config.sim.self_collision),
            friction: config.sim.body.friction,
            restitution: config.sim.body.restitution,
            user_data_base: avatar_user_data(slot_u32),
        };
        let now = self.time();
        let avatar = AvatarSim::new(
            &mut self.main,
            skeleton,
            vertices_by_bone,
            config.sim,
            config.controller,
            config.start_hips_position,
            setup,
            now,
            self.dt,
        )?;
        self.avatars[slot] = Some(avatar);
        Ok(AvatarId(slot_u32))
    }

    /// Removes an avatar (its springs go with it).
    pub fn remove_avatar(&mut self, id: AvatarId) -> bool {
        let Some(avatar) = self.avatars.get_mut(id.0 as usize).and_then(Option::take) else {
            return false;
        };
        avatar.remove(&mut self.main);
        self.forget_removed_springs();
        true
    }

    /// The ids of the avatars in the world.
    pub fn avatar_ids(&self) -> Vec<AvatarId> {
        (0..self.avatars.len())
            .filter(|&i| self.avatars[i].is_some())
            .map(|i| AvatarId(i as u32))
            .collect()
    }

    fn avatar(&self, id: AvatarId) -> Result<&AvatarSim, SimError> {
        self.avatars
            .get(id.0 as usize)
            .and_then(Option::as_ref)
            .ok_or(SimError::UnknownAvatar(id.0))
    }

    fn avatar_mut(&mut self, id: AvatarId) -> Result<&mut AvatarSim, SimError> {
        self.avatars
            .get_mut(id.0 as usize)
            .and_then(Option::as_mut)
            .ok_or(SimError::UnknownAvatar(id.0))
    }

    /// Gives an avatar its target pose for world time `time_s` (normally the caller's
    /// current time on the world clock, [`World::time`]). Targets may come at any rate; the
    /// simulation interpolates between them and extrapolates briefly past the newest.
    /// NaN/infinite/degenerate targets are rejected and teleports clamped (both counted).
    pub fn set_target(
        &mut self,
        id: AvatarId,
        time_s: f64,
        pose: &Pose,
        velocity: &PoseVelocity,
    ) -> TargetOutcome {
        match self.avatar_mut(id) {
            Ok(a) => a.set_target(time_s, pose, velocity),
            Err(_) => TargetOutcome::Rejected,
        }
    }

    /// Gives an avatar a live input sample that has just arrived: the goal for the end of
    /// the coming step (the newest input is where the body should be when the step ends; it
    /// is held until the next sample, see [`crate::Limits::max_extrapolation_s`]). This is
    /// the one way live input enters the simulation, in the app and in every evaluation
    /// that runs causally; several samples in one step: the last wins.
    pub fn set_live_target(
        &mut self,
        id: AvatarId,
        pose: &Pose,
        velocity: &PoseVelocity,
    ) -> TargetOutcome {
        let due = self.time() + f64::from(self.dt);
        self.set_target(id, due, pose, velocity)
    }

    /// Restarts an avatar's tracking simulation at its input pose and velocity at the next
    /// step: call it when its input source is replaced or comes back after being lost.
    pub fn resync_tracking(&mut self, id: AvatarId) -> Result<(), SimError> {
        self.avatar_mut(id)?.resync_tracking();
        Ok(())
    }

    /// Switches an avatar's controller at run time, without a jump.
    pub fn set_controller(&mut self, id: AvatarId, controller: Controller) -> Result<(), SimError> {
        let dt = self.dt;
        let slot = id.0 as usize;
        let avatar = self
            .avatars
            .get_mut(slot)
            .and_then(Option::as_mut)
            .ok_or(SimError::UnknownAvatar(id.0))?;
        avatar.set_controller(&mut self.main, controller, dt);
        Ok(())
    }

    /// An avatar's controller.
    pub fn controller(&self, id: AvatarId) -> Result<Controller, SimError> {
        Ok(self.avatar(id)?.controller())
    }

    /// Sets an avatar's k_stiff (the paper maps 1..9 from a trigger); settable every step.
    pub fn set_k_stiff(&mut self, id: AvatarId, k_stiff: f32) -> Result<(), SimError> {
        if self.avatar_mut(id)?.set_k_stiff(k_stiff) {
            Ok(())
        } else {
            Err(SimError::InvalidConfig("k_stiff must be finite"))
        }
    }

    /// An avatar's k_stiff.
    pub fn k_stiff(&self, id: AvatarId) -> Result<f32, SimError> {
        Ok(self.avatar(id)?.k_stiff())
    }

    /// The load reflex's stiffening of an avatar's joints now (1 = relaxed; see
    /// [`crate::LoadReflex`]).
    pub fn load_stiffening(&self, id: AvatarId) -> Result<f32, SimError> {
        Ok(self.avatar(id)?.load_stiffening())
    }

    /// Runs one fixed step of every simulation.
    pub fn step(&mut self) {
        let t = self.time();
        self.drive_avatars(t);
        self.step_main_world();
        self.read_back_avatars();
        self.collect_hit_events();
        self.despawn_gifts();
        self.steps += 1;
    }

    /// Runs as many fixed steps as fit in `dt` plus the remainder of earlier calls (at most
    /// `max_steps_per_advance`); returns how many ran.
    pub fn advance(&mut self, dt: f32) -> usize {
        if dt.is_finite() && dt > 0.0 {
            self.accumulator += dt.min(1.0);
        }
        let mut steps = 0;
        while self.accumulator >= self.dt && steps < self.config.max_steps_per_advance {
            self.step();
            self.accumulator -= self.dt;
            steps += 1;
        }
        // Drop time that did not fit so a stall cannot snowball.
        self.accumulator = self.accumulator.min(self.dt);
        steps
    }

    /// How far the remainder of [`World::advance`] is into the next step (0..1): the blend
    /// factor for [`World::interpolated_body_poses`].
    pub fn render_alpha(&self) -> f32 {
        (self.accumulator / self.dt).clamp(0.0, 1.0)
    }

    fn drive_avatars(&mut self, t: f64) {
        let dt = self.dt;
        let with_partner = collision::avatars_touching_others(&self.main);
        for (slot, avatar) in self.avatars.iter_mut().enumerate() {
            let Some(avatar) = avatar else { continue };
            let slot = slot as u32;
            avatar.set_contact(self.hits.touches(slot), with_partner.contains(&slot));
            avatar.add_push(self.hits.push_on(slot));
            let hits = &self.hits;
            avatar.set_gift_touch(|part| hits.impulse_on(slot, part) > 0.0);
            avatar.drive(&mut self.main, t, dt);
        }
    }

    fn step_main_world(&mut self) {
        self.main.step();
    }

    fn read_back_avatars(&mut self) {
        for avatar in self.avatars.iter_mut().flatten() {
            avatar.read_back(&mut self.main);
        }
    }

    fn collect_hit_events(&mut self) {
        let now = self.time() + f64::from(self.dt);
        let avatars = &self.avatars;
        self.hits.collect(
            &self.main,
            &self.gifts,
            |slot, part| {
                let a = avatars.get(slot as usize)?.as_ref()?;
                Some((AvatarId(slot), a.model.parts().get(part)?.bone))
            },
            self.config.hit_min_impulse,
            now,
        );
    }

    fn despawn_gifts(&mut self) {
        let now = self.time() + f64::from(self.dt);
        let removed = self.gifts.despawn(
            &mut self.main,
            now,
            self.config.despawn_below_y,
            self.config.despawn_distance,
        );
        if removed > 0 {
            self.despawned += removed as u64;
            self.forget_removed_springs();
        }
    }

    /// Spawns a gift object (removing the oldest while the cap is reached).
    pub fn spawn_gift(&mut self, spec: GiftSpec) -> Result<GiftId, SimError> {
        let now = self.time();
        let groups = collision::gift_groups();
        let (id, removed) =
            self.gifts
                .spawn(&mut self.main, &spec, groups, now, self.config.max_gifts)?;
        if removed > 0 {
            self.capped += removed as u64;
            self.forget_removed_springs();
        }
        Ok(id)
    }

    /// Every live gift: shape, transform, size.
    pub fn gifts(&self) -> Vec<GiftInfo> {
        self.gifts.infos(&self.main)
    }

    /// Removes one gift.
    pub fn remove_gift(&mut self, id: GiftId) -> bool {
        let removed = self.gifts.remove(&mut self.main, id);
        self.forget_removed_springs();
        removed
    }

    /// Removes every gift.
    pub fn clear_gifts(&mut self) {
        self.gifts.clear(&mut self.main);
        self.forget_removed_springs();
    }

    /// Takes the hit events since the last call.
    pub fn drain_hit_events(&mut self) -> Vec<HitEvent> {
        std::mem::take(&mut self.hits.events)
    }

    /// Attaches a position spring (implicit, so the paper's P 100000 / D 10000 is stable).
    pub fn attach_spring(&mut self, spec: SpringSpec) -> Result<SpringId, SimError> {
        spec.check_gains()?;
        let a = self.resolve_spring_end(spec.a)?;
        let b = self.resolve_spring_end(spec.b)?;
        let (a, b) = spring::place_anchors(&self.main, a, b, spec.anchors);
        if a.0 == b.0 {
            return Err(SimError::InvalidSpring("both ends are the same body"));
        }
        let joint = spring::insert(&mut self.main, a, b, spec.stiffness, spec.damping);
        let id = SpringId(self.next_spring);
        self.next_spring += 1;
        self.springs.insert(id, joint);
        Ok(id)
    }

    /// Detaches a spring; false if it is not attached (any more).
    pub fn detach_spring(&mut self, id: SpringId) -> bool {
        match self.springs.remove(&id) {
            Some(joint) => self.main.remove_impulse_joint(joint).is_some(),
            None => false,
        }
    }

    fn resolve_spring_end(&self, end: SpringEnd) -> Result<(RigidBodyHandle, Vec3), SimError> {
        match end {
            SpringEnd::Bone { avatar, bone } => {
                let a = self.avatar(avatar)?;
                let k = a
                    .model
                    .part_of(bone)
                    .ok_or(SimError::InvalidSpring("the bone has no body"))?;
                Ok((a.rig.bodies[k], a.model.parts()[k].inertia.com))
            }
            SpringEnd::Gift(gift) => Ok((
                self.gifts.body(gift).ok_or(SimError::UnknownGift(gift.0))?,
                Vec3::ZERO,
            )),
            SpringEnd::World(point) if point.is_finite() => Ok((self.world_anchor, point)),
            SpringEnd::World(_) => Err(SimError::InvalidSpring("non-finite world point")),
        }
    }

    /// Drops springs whose joint rapier removed with a body.
    fn forget_removed_springs(&mut self) {
        let joints = &self.main.impulse_joints;
        self.springs.retain(|_, j| joints.get(*j).is_some());
    }
}
