//! Plays a [`SceneScript`] into a `pliant_sim::World`: before each physics step it fires
//! the events that came due and hands every scripted actor its target, solved by our IK in
//! the actor's own frame and placed in the world. The headless evaluation and the app's
//! live presets both use it; in the app the subject may be the performer instead
//! (`scripted: false`), and then only the partner and the events come from the script.

use glam::Vec3;
use pliant_avatar::{HumanoidBone, Pose, PoseVelocity, RigidTransform, Skeleton};
use pliant_ik::{BodySolver, SolverConfig};
use pliant_sim::{AvatarId, GiftId, SpringId, SpringSpec, World};
use serde::Serialize;

use crate::SceneError;
use crate::script::{ActorScript, Role, SceneEvent, SceneScript};

/// One avatar of the world bound to a role of the script.
#[derive(Clone, Copy, Debug)]
pub struct ActorBinding<'a> {
    /// The avatar in the world.
    pub id: AvatarId,
    /// Its skeleton (the IK solves for it).
    pub skeleton: &'a Skeleton,
    /// Whether the script drives it (false: someone else sets its targets, e.g. the
    /// performer's live input).
    pub scripted: bool,
}

/// What an event did when it fired.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FiredEvent {
    /// Seconds from the scene's start.
    pub at_s: f64,
    /// What happened, in words (`"spring attached"`, `"spring skipped: wrists 0.52 m apart"`).
    pub outcome: String,
    /// The gift it spawned, if it spawned one (the app gives it a catalogue item to draw).
    pub gift: Option<GiftId>,
}

struct ActorState {
    id: AvatarId,
    scripted: bool,
    solver: BodySolver,
    /// The newest input handed to the sim (world frame).
    input: Option<(Pose, PoseVelocity)>,
}

/// Plays one script; call [`before_step`](Self::before_step) before every physics step.
pub struct SceneDriver {
    script: SceneScript,
    actors: Vec<ActorState>,
    /// Scene time up to which events have fired.
    fired_until_s: f64,
    springs: Vec<SpringId>,
    gifts: Vec<GiftId>,
}

/// An own-frame pose and velocity placed in the world by `world_from_actor` (only the
/// hips carry the placement: every other rotation is relative to its parent).
pub fn place_pose(
    world_from_actor: &RigidTransform,
    pose: &Pose,
    velocity: &PoseVelocity,
) -> (Pose, PoseVelocity) {
    let turn = world_from_actor.rotation;
    let hips = HumanoidBone::Hips.index();
    let mut placed = pose.clone();
    placed.hips_position = world_from_actor.transform_point(pose.hips_position);
    placed.rotations[hips] = (turn * pose.rotations[hips]).normalize();
    let mut placed_velocity = velocity.clone();
    placed_velocity.hips_linear = turn * velocity.hips_linear;
    placed_velocity.angular[hips] = turn * velocity.angular[hips];
    (placed, placed_velocity)
}

/// Seconds of a scene's entrance: both avatars are eased, kinematically (ONEWAY), from
/// the rest pose they were added in (facing +Z) into the script's start pose, the partner
/// turning round at its waiting place in the first half and walking in during the second.
pub const ENTRANCE_S: f64 = 1.0;
/// How far behind its place (along its own −Z) the partner waits while it turns round, m.
const WAIT_BACK_M: f32 = 1.0;

/// Where to add an actor's avatar (its hips at `waiting_place · rest hips`): its place, the
/// partner moved back so that turning round (the arms sweep a circle) touches nobody.
pub fn waiting_place(actor: &ActorScript) -> RigidTransform {
    let mut place = actor.world_from_actor;
    if actor.role == Role::Partner {
        place.translation -= place.rotation * (Vec3::Z * WAIT_BACK_M);
    }
    place
}

/// The entrance pose at `t_s` (0..[`ENTRANCE_S`]) from `added` (the pose the avatar was
/// added in) to `start` (the script's first input, world frame). Feed it with ONEWAY:
/// jumping there in one kinematic step trips the simulation's blow-up check (the body
/// "moved" at tens of m/s), and kinematic bodies sweeping through each other leave contacts
/// that read as interpenetration later.
pub fn entrance_pose(actor: &ActorScript, added: &Pose, start: &Pose, t_s: f64) -> Pose {
    let back = waiting_place(actor).translation - actor.world_from_actor.translation;
    let mut waiting = start.clone();
    waiting.hips_position += back;
    let half = 0.5 * ENTRANCE_S;
    let (a, b, u) = if t_s < half {
        (added, &waiting, t_s / half)
    } else {
        (&waiting, start, (t_s - half) / half)
    };
    let u = u.clamp(0.0, 1.0) as f32;
    let w = u * u * (3.0 - 2.0 * u);
    let mut pose = b.clone();
    pose.hips_position = a.hips_position.lerp(b.hips_position, w);
    for (q, (qa, qb)) in pose
        .rotations
        .iter_mut()
        .zip(a.rotations.iter().zip(&b.rotations))
    {
        *q = qa.slerp(*qb, w).normalize();
    }
    pose
}

impl SceneDriver {
    /// A driver for `script` with the subject and partner bound to these avatars.
    pub fn new(script: SceneScript, bindings: [ActorBinding<'_>; 2], solver: SolverConfig) -> Self {
        let actors = bindings
            .iter()
            .map(|b| ActorState {
                id: b.id,
                scripted: b.scripted,
                solver: BodySolver::new(b.skeleton, solver),
                input: None,
            })
            .collect();
        Self {
            script,
            actors,
            fired_until_s: f64::NEG_INFINITY,
            springs: Vec::new(),
            gifts: Vec::new(),
        }
    }

    /// The script being played.
    pub fn script(&self) -> &SceneScript {
        &self.script
    }

    /// The avatar bound to a role.
    pub fn avatar(&self, role: Role) -> AvatarId {
        self.actors[role.index()].id
    }

    /// The newest input the driver handed the sim for a scripted role (world frame).
    pub fn input(&self, role: Role) -> Option<&(Pose, PoseVelocity)> {
        self.actors[role.index()].input.as_ref()
    }

    /// The scripted input of `role` at scene time `t_s`, world frame, solved by the role's
    /// IK (call with increasing times; it keeps the solver's continuity).
    pub fn solve(&mut self, role: Role, t_s: f64) -> (Pose, PoseVelocity) {
        let actor_script: &ActorScript = &self.script.actors[role.index()];
        let targets = actor_script.targets_at(t_s);
        let world_from_actor = actor_script.world_from_actor;
        let state = &mut self.actors[role.index()];
        let solved = state.solver.solve(t_s, &targets);
        place_pose(&world_from_actor, &solved.pose, &solved.velocity)
    }

    /// Before one physics step that starts at scene time `t_s`: fires the events due by
    /// `t_s` and gives every scripted actor its input for the time the step reaches
    /// (`t_s + dt`, stamped `world.time() + dt`: the evaluations' input convention).
    pub fn before_step(
        &mut self,
        world: &mut World,
        t_s: f64,
    ) -> Result<Vec<FiredEvent>, SceneError> {
        let fired = self.fire_events(world, t_s)?;
        let dt = f64::from(world.dt());
        let stamp = world.time() + dt;
        for role in Role::BOTH {
            if !self.actors[role.index()].scripted {
                continue;
            }
            let (pose, velocity) = self.solve(role, t_s + dt);
            let id = self.actors[role.index()].id;
            world.set_target(id, stamp, &pose, &velocity);
            self.actors[role.index()].input = Some((pose, velocity));
        }
        Ok(fired)
    }

    /// Fires the events with times up to `t_s` that have not fired yet.
    pub fn fire_events(
        &mut self,
        world: &mut World,
        t_s: f64,
    ) -> Result<Vec<FiredEvent>, SceneError> {
        let due: Vec<_> = self
            .script
            .events_between(self.fired_until_s, t_s)
            .cloned()
            .collect();
        self.fired_until_s = self.fired_until_s.max(t_s);
        let mut fired = Vec::with_capacity(due.len());
        for timed in due {
            let gifts_before = self.gifts.len();
            let outcome = self.apply(world, &timed.event)?;
            fired.push(FiredEvent {
                at_s: timed.at_s,
                outcome,
                gift: self.gifts.get(gifts_before).copied(),
            });
        }
        Ok(fired)
    }

    fn apply(&mut self, world: &mut World, event: &SceneEvent) -> Result<String, SceneError> {
        let subject = self.avatar(Role::Subject);
        let partner = self.avatar(Role::Partner);
        match event {
            SceneEvent::AttachHandSpring {
                subject_hand,
                partner_hand,
            } => {
                let wrist = |id: AvatarId, bone: &HumanoidBone| -> Result<Vec3, SceneError> {
                    world
                        .body_pose(id, *bone)
                        .map(|p| p.translation)
                        .ok_or(SceneError::MissingBone(*bone))
                };
                let gap = (wrist(subject, subject_hand)? - wrist(partner, partner_hand)?).length();
                if gap > SceneEvent::MAX_SPRING_GAP_M {
                    return Ok(format!("spring skipped: wrists {gap:.2} m apart"));
                }
                // Anchored where the palms touch: at the palms' centres the spring's rest
                // state has the hands inside each other and it presses them together.
                let id = world.attach_spring(
                    SpringSpec::hand_to_hand(subject, *subject_hand, partner, *partner_hand)
                        .touching(),
                )?;
                self.springs.push(id);
                Ok(format!("spring attached (wrists {gap:.2} m apart)"))
            }
            SceneEvent::DetachSprings => {
                let n = self.springs.len();
                for id in self.springs.drain(..) {
                    world.detach_spring(id);
                }
                Ok(format!("{n} spring(s) detached"))
            }
            SceneEvent::SpawnGift(spec) => {
                let id = world.spawn_gift(spec.clone())?;
                self.gifts.push(id);
                Ok(format!("{:.0} kg object spawned", spec.mass_kg))
            }
            SceneEvent::SetKStiff { role, k_stiff } => {
                world.set_k_stiff(self.avatar(*role), *k_stiff)?;
                Ok(format!("{} k_stiff {k_stiff}", role.name()))
            }
        }
    }

    /// Ends the scene: detaches its springs and removes its gifts (the avatars stay).
    pub fn finish(&mut self, world: &mut World) {
        for id in self.springs.drain(..) {
            world.detach_spring(id);
        }
        for id in self.gifts.drain(..) {
            world.remove_gift(id);
        }
    }

    /// Starts the script over at time 0 (springs detached, gifts removed, IK kept so the
    /// motion stays continuous: scripts start and end in the neutral stance).
    pub fn restart(&mut self, world: &mut World) {
        self.finish(world);
        self.fired_until_s = f64::NEG_INFINITY;
        for actor in &mut self.actors {
            actor.solver.reset();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    #[test]
    fn placing_a_pose_moves_and_turns_the_whole_body() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let pose = skeleton.rest_pose();
        let turned = RigidTransform::new(
            Vec3::new(0.0, 0.0, 0.7),
            Quat::from_rotation_y(std::f32::consts::PI),
        );
        let (placed, _) = place_pose(&turned, &pose, &PoseVelocity::default());
        let world = skeleton.world_transforms(&placed);
        let local = skeleton.world_transforms(&pose);
        for bone in [
            HumanoidBone::RightHand,
            HumanoidBone::Head,
            HumanoidBone::LeftFoot,
        ] {
            let expected = turned.transform_point(local[bone.index()].translation);
            assert!(
                (world[bone.index()].translation - expected).length() < 1e-4,
                "{bone}"
            );
        }
        // The partner's right hand (own −X) ends up on the world's +X side.
        assert!(world[HumanoidBone::RightHand.index()].translation.x > 0.5);
    }
}
