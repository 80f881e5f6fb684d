//! What the world tells about its avatars after a step: body poses, shapes, masses, gains,
//! speeds and momentum, contacts, the balance, the counters.

use glam::Vec3;
use pliant_avatar::{HumanoidBone, Pose, RigidTransform};

use super::World;
use crate::avatar::AvatarCounters;
use crate::balance::BalanceStatus;
use crate::body::PartShape;
use crate::body::gains::PdGains;
use crate::collision;
use crate::error::SimError;
use crate::ids::AvatarId;
use crate::stats::WorldStats;

impl World {
    /// World transform of every simulated bone after the last step: `(bone, transform)`
    /// with the transform at the bone's joint, rotated as the bone.
    pub fn body_poses(
        &self,
        id: AvatarId,
    ) -> Result<Vec<(HumanoidBone, RigidTransform)>, SimError> {
        Ok(self.avatar(id)?.bone_transforms().collect())
    }

    /// World transform of one simulated bone after the last step (at the bone's joint,
    /// rotated as the bone), or `None` when the avatar is unknown or the bone has no body
    /// (fingers, toes).
    pub fn body_pose(&self, id: AvatarId, bone: HumanoidBone) -> Option<RigidTransform> {
        self.avatar(id)
            .ok()?
            .bone_transforms()
            .find(|(b, _)| *b == bone)
            .map(|(_, t)| t)
    }

    /// Like [`World::body_poses`] but blended between the last two steps by
    /// [`World::render_alpha`], for smooth rendering at any frame rate.
    pub fn interpolated_body_poses(
        &self,
        id: AvatarId,
    ) -> Result<Vec<(HumanoidBone, RigidTransform)>, SimError> {
        let a = self.avatar(id)?;
        Ok(a.model
            .parts()
            .iter()
            .zip(a.interpolated(self.render_alpha()))
            .map(|(p, t)| (p.bone, t))
            .collect())
    }

    /// The collision shape of every simulated bone (bone frame: origin at the joint).
    pub fn body_shapes(&self, id: AvatarId) -> Result<Vec<(HumanoidBone, PartShape)>, SimError> {
        Ok(self.avatar(id)?.shapes())
    }

    /// The simulated body as a normalized pose (local rotations; bones without a body, such
    /// as fingers and toes, copy the input). What the renderer and the VMC sender use.
    pub fn simulated_pose(&self, id: AvatarId) -> Result<Pose, SimError> {
        Ok(self.avatar(id)?.simulated_pose())
    }

    /// The input pose at the current time (what [`World::simulated_pose`] tracks).
    pub fn input_pose(&self, id: AvatarId) -> Result<Pose, SimError> {
        Ok(self.avatar(id)?.input_pose().clone())
    }

    /// Mass of every simulated bone, kg.
    pub fn body_masses(&self, id: AvatarId) -> Result<Vec<(HumanoidBone, f32)>, SimError> {
        Ok(self
            .avatar(id)?
            .model
            .parts()
            .iter()
            .map(|p| (p.bone, p.mass))
            .collect())
    }

    /// The weak (PD-WEAK, PLIANT) and strong (PD-STRONG) joint gains per simulated bone.
    pub fn joint_gains(
        &self,
        id: AvatarId,
    ) -> Result<Vec<(HumanoidBone, PdGains, PdGains)>, SimError> {
        let a = self.avatar(id)?;
        Ok(a.model
            .parts()
            .iter()
            .enumerate()
            .map(|(k, p)| (p.bone, a.weak_gains()[k], a.strong_gains()[k]))
            .collect())
    }

    /// Counters for status displays and tests.
    pub fn stats(&self) -> WorldStats {
        let mut c = AvatarCounters::default();
        for a in self.avatars.iter().flatten() {
            c.rejected_targets += a.counters.rejected_targets;
            c.clamped_targets += a.counters.clamped_targets;
            c.resets += a.counters.resets;
        }
        WorldStats {
            steps: self.steps,
            time_s: self.time(),
            avatars: self.avatars.iter().flatten().count(),
            rejected_targets: c.rejected_targets,
            clamped_targets: c.clamped_targets,
            resets: c.resets,
            live_gifts: self.gifts.live.len(),
            despawned_gifts: self.despawned,
            capped_gifts: self.capped,
            springs: self.springs.len(),
        }
    }

    /// Linear and angular speed of every body of an avatar in the main world (m/s, rad/s).
    pub fn body_speeds(&self, id: AvatarId) -> Result<Vec<(HumanoidBone, f32, f32)>, SimError> {
        let a = self.avatar(id)?;
        Ok(a.model
            .parts()
            .iter()
            .zip(&a.rig.bodies)
            .filter_map(|(p, &h)| {
                let b = self.main.bodies.get(h)?;
                Some((p.bone, b.linvel().length(), b.angvel().length()))
            })
            .collect())
    }

    /// Linear momentum (kg·m/s) of avatar `id`'s bodies in the main world.
    pub fn linear_momentum(&self, id: AvatarId) -> Result<Vec3, SimError> {
        let a = self.avatar(id)?;
        let bodies = a.rig.bodies.iter().filter_map(|&h| self.main.bodies.get(h));
        Ok(bodies.map(|b| b.linvel() * b.mass()).sum())
    }

    /// Deepest interpenetration (m) between any collider of avatar `a` and any of avatar
    /// `b` in the last step's contacts (0 when they do not touch).
    pub fn max_penetration_between(&self, a: AvatarId, b: AvatarId) -> f32 {
        self.deepest_contact_between(a, b).map_or(0.0, |c| c.0)
    }

    /// The deepest interpenetration between avatars `a` and `b` in the last step's contacts
    /// and the two bones it is between (`a`'s first); `None` when nothing overlaps.
    pub fn deepest_contact_between(
        &self,
        a: AvatarId,
        b: AvatarId,
    ) -> Option<(f32, HumanoidBone, HumanoidBone)> {
        let bone = |slot: u32, part: usize| {
            let avatar = self.avatar(AvatarId(slot)).ok()?;
            avatar.model.parts().get(part).map(|p| p.bone)
        };
        collision::deepest_avatar_contact(&self.main, a.0, b.0, bone)
    }

    /// What avatar `id`'s balance layer is doing ([`crate::Balance`]); `None` when it has
    /// none (switched off, or the avatar lacks a leg).
    pub fn balance_status(&self, id: AvatarId) -> Result<Option<BalanceStatus>, SimError> {
        Ok(self.avatar(id)?.balance_status())
    }

    /// Deepest interpenetration (m) of avatar `id`'s colliders into the scene's static
    /// ones (the floor, walls) in the last step's contacts; 0 when none overlaps.
    pub fn max_scene_penetration(&self, id: AvatarId) -> f32 {
        collision::deepest_scene_contact(&self.main, id.0)
    }
}
