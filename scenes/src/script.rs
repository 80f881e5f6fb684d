//! What a scene is made of, as plain data: two actors placed facing each other, each with
//! timed head and hand paths (world frame), timed events (springs, gifts, k_stiff), and the
//! probes that say what to measure. Nothing here touches the simulation; the
//! [`SceneDriver`](crate::SceneDriver) plays a script into a `pliant_sim::World`, headless
//! or live in the app.

use glam::Vec3;
use pliant_avatar::{HumanoidBone, RigidTransform};
use pliant_ik::ThreePointTargets;
use pliant_sim::{Controller, GiftSpec};
use serde::{Deserialize, Serialize};

/// Which of the two avatars of a scene.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Role {
    /// The avatar the scene happens to (slapped, punched, hit by the objects): slot 0, at
    /// the origin facing +Z. In the app this may be the performer.
    Subject,
    /// The scripted partner: slot 1, facing the subject.
    Partner,
}

impl Role {
    /// Both, subject first (the order of [`SceneScript::actors`]).
    pub const BOTH: [Role; 2] = [Role::Subject, Role::Partner];

    /// 0 for the subject, 1 for the partner.
    pub const fn index(self) -> usize {
        match self {
            Role::Subject => 0,
            Role::Partner => 1,
        }
    }

    /// `"subject"` or `"partner"`.
    pub const fn name(self) -> &'static str {
        match self {
            Role::Subject => "subject",
            Role::Partner => "partner",
        }
    }
}

/// How a path moves into a key from the key before it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Ease {
    /// Cubic smoothstep: at rest at both keys (peak speed 1.5× the average).
    #[default]
    Smooth,
    /// Constant speed (a strike that does not slow before the target).
    Linear,
}

/// One key of an effector path: the target (world frame, the IK's joint convention of
/// [`ThreePointTargets`]) at a time.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Key {
    /// Seconds from the scene's start.
    pub at_s: f64,
    /// Joint position and bone world rotation.
    pub target_in_world: RigidTransform,
    /// How the path arrives here from the previous key.
    pub ease: Ease,
}

/// A timed path of one effector (head or a wrist). Before the first key it holds the first,
/// after the last it holds the last; keys are in time order.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct EffectorPath {
    /// The keys, by increasing time.
    pub keys: Vec<Key>,
}

impl EffectorPath {
    /// A path resting at `target` for the whole scene.
    pub fn hold(target: RigidTransform) -> Self {
        Self {
            keys: vec![Key {
                at_s: 0.0,
                target_in_world: target,
                ease: Ease::Smooth,
            }],
        }
    }

    /// Adds a key reached at `at_s` (keys must be added in time order).
    #[must_use]
    pub fn then(mut self, at_s: f64, target: RigidTransform, ease: Ease) -> Self {
        self.keys.push(Key {
            at_s,
            target_in_world: target,
            ease,
        });
        self
    }

    /// Holds the last key's target until `at_s`.
    #[must_use]
    pub fn wait_until(self, at_s: f64) -> Self {
        let last = self.last();
        self.then(at_s, last, Ease::Smooth)
    }

    /// The last key's target (identity for an empty path).
    pub fn last(&self) -> RigidTransform {
        self.keys
            .last()
            .map_or(RigidTransform::IDENTITY, |k| k.target_in_world)
    }

    /// The target at `t_s` (`None` for an empty path).
    pub fn sample(&self, t_s: f64) -> Option<RigidTransform> {
        let first = self.keys.first()?;
        // NaN times hold the first key too.
        if t_s.is_nan() || t_s <= first.at_s {
            return Some(first.target_in_world);
        }
        for pair in self.keys.windows(2) {
            let (a, b) = (&pair[0], &pair[1]);
            if t_s <= b.at_s {
                let span = b.at_s - a.at_s;
                let u = if span > 0.0 {
                    ((t_s - a.at_s) / span).clamp(0.0, 1.0) as f32
                } else {
                    1.0
                };
                let w = match b.ease {
                    Ease::Smooth => u * u * (3.0 - 2.0 * u),
                    Ease::Linear => u,
                };
                return Some(RigidTransform::new(
                    a.target_in_world
                        .translation
                        .lerp(b.target_in_world.translation, w),
                    a.target_in_world
                        .rotation
                        .slerp(b.target_in_world.rotation, w)
                        .normalize(),
                ));
            }
        }
        Some(self.last())
    }
}

/// One avatar of a scene: where it stands, how it is simulated, and what it does.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ActorScript {
    /// Subject or partner.
    pub role: Role,
    /// The actor's own frame (the IK solves in it: facing +Z, left at +X) placed in the
    /// world: the subject at the origin, the partner in front of it turned round.
    pub world_from_actor: RigidTransform,
    /// Its controller (the paper runs both avatars with PLIANT).
    pub controller: Controller,
    /// Its k_stiff at the start (1 relaxed .. 9 braced).
    pub k_stiff: f32,
    /// Head joint path, world frame.
    pub head: EffectorPath,
    /// Left wrist path, world frame.
    pub left_hand: EffectorPath,
    /// Right wrist path, world frame.
    pub right_hand: EffectorPath,
}

impl ActorScript {
    /// The three-point targets at `t_s` in the actor's own frame (what its IK solves).
    pub fn targets_at(&self, t_s: f64) -> ThreePointTargets {
        let actor_from_world = self.world_from_actor.inverse();
        let local = |path: &EffectorPath| {
            actor_from_world.mul(&path.sample(t_s).unwrap_or(RigidTransform::IDENTITY))
        };
        ThreePointTargets {
            head: local(&self.head),
            left_hand: local(&self.left_hand),
            right_hand: local(&self.right_hand),
            extras: Default::default(),
        }
    }

    /// A point given in the actor's own frame, in the world.
    pub fn to_world(&self, point_in_actor: Vec3) -> Vec3 {
        self.world_from_actor.transform_point(point_in_actor)
    }
}

/// Something that happens at a moment of a scene.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SceneEvent {
    /// Joins a hand of the subject and a hand of the partner with the paper's position
    /// spring (P 100000 N/m, D 10000 N·s/m). Skipped when the two wrists are further
    /// apart than [`SceneEvent::MAX_SPRING_GAP_M`] (a live performer missed the hand).
    AttachHandSpring {
        /// The subject's hand bone.
        subject_hand: HumanoidBone,
        /// The partner's hand bone.
        partner_hand: HumanoidBone,
    },
    /// Detaches every spring the scene attached.
    DetachSprings,
    /// Spawns a gift object (world frame).
    SpawnGift(GiftSpec),
    /// Sets an actor's k_stiff.
    SetKStiff {
        /// Whose.
        role: Role,
        /// The new value (1..9).
        k_stiff: f32,
    },
}

impl SceneEvent {
    /// Wrists further apart than this are not joined by a spring: its 100 kN/m would
    /// yank them together.
    pub const MAX_SPRING_GAP_M: f32 = 0.35;
}

/// An event and when it happens.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimedEvent {
    /// Seconds from the scene's start.
    pub at_s: f64,
    /// What happens.
    pub event: SceneEvent,
}

/// A measurement: the peak displacement of one bone of one actor from its input pose
/// within a time window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    /// Short name (also the CSV column stem), e.g. `subject_head`.
    pub name: String,
    /// Whose bone.
    pub role: Role,
    /// The bone (its collision shape's centre is measured).
    pub bone: HumanoidBone,
    /// Window start, s from the scene's start.
    pub from_s: f64,
    /// Window end, s.
    pub to_s: f64,
}

/// A push or pull between the two actors: the one whose probed bone moved less from its
/// input pose wins (it moved the other).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Contest {
    /// Index into [`SceneScript::probes`] of the subject's bone.
    pub subject_probe: usize,
    /// Index of the partner's bone.
    pub partner_probe: usize,
}

/// A whole scene: who, what, when, and what to measure.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneScript {
    /// Which scene of the library.
    pub scene: crate::SceneId,
    /// Unique label of this variant (`slap-weak-k9`), also the file stem.
    pub label: String,
    /// One sentence for people.
    pub description: String,
    /// Length, s.
    pub duration_s: f64,
    /// Subject then partner.
    pub actors: [ActorScript; 2],
    /// Events in time order.
    pub events: Vec<TimedEvent>,
    /// What to measure.
    pub probes: Vec<Probe>,
    /// Who wins, for pushes and pulls.
    pub contest: Option<Contest>,
    /// When to take the contact sheet's frames, s from the start.
    pub frames_s: Vec<f64>,
}

impl SceneScript {
    /// The actor of a role.
    pub fn actor(&self, role: Role) -> &ActorScript {
        &self.actors[role.index()]
    }

    /// The events with `after_s < at_s ≤ until_s` (what is due over one step).
    pub fn events_between(
        &self,
        after_s: f64,
        until_s: f64,
    ) -> impl Iterator<Item = &TimedEvent> + '_ {
        self.events
            .iter()
            .filter(move |e| e.at_s > after_s && e.at_s <= until_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    #[test]
    fn paths_hold_before_and_after_and_ease_between() {
        let a = RigidTransform::new(Vec3::ZERO, Quat::IDENTITY);
        let b = RigidTransform::new(Vec3::X, Quat::IDENTITY);
        let path = EffectorPath::hold(a)
            .wait_until(1.0)
            .then(2.0, b, Ease::Linear);
        assert_eq!(path.sample(-1.0).unwrap().translation, Vec3::ZERO);
        assert_eq!(path.sample(0.5).unwrap().translation, Vec3::ZERO);
        assert!((path.sample(1.5).unwrap().translation.x - 0.5).abs() < 1e-6);
        assert_eq!(path.sample(9.0).unwrap().translation, Vec3::X);
        let smooth = EffectorPath::hold(a).then(1.0, b, Ease::Smooth);
        // Smoothstep is slower than linear early on.
        assert!(smooth.sample(0.25).unwrap().translation.x < 0.25);
        assert!(EffectorPath::default().sample(0.0).is_none());
    }

    #[test]
    fn targets_come_back_in_the_actors_own_frame() {
        let turned = RigidTransform::new(
            Vec3::new(0.0, 0.0, 0.7),
            Quat::from_rotation_y(std::f32::consts::PI),
        );
        let point = Vec3::new(0.0, 1.4, 0.2);
        let actor = ActorScript {
            role: Role::Partner,
            world_from_actor: turned,
            controller: Controller::Pliant,
            k_stiff: 1.0,
            head: EffectorPath::hold(RigidTransform::new(point, Quat::IDENTITY)),
            left_hand: EffectorPath::hold(RigidTransform::IDENTITY),
            right_hand: EffectorPath::hold(RigidTransform::IDENTITY),
        };
        let local = actor.targets_at(0.0).head.translation;
        // 0.5 m in front of the partner, who faces −Z from z = 0.7.
        assert!(
            (local - Vec3::new(0.0, 1.4, 0.5)).length() < 1e-4,
            "{local:?}"
        );
        assert!((actor.to_world(local) - point).length() < 1e-4);
    }
}
