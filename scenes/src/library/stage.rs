//! The stage every scene is written on: the two avatars placed facing each other, their
//! neutral stances, the hand rotations the scenes use, and small builders for probes and
//! scripts.

use std::f32::consts::PI;

use glam::{Mat3, Quat, Vec3};
use pliant_avatar::{HumanoidBone, RigidTransform, Skeleton};
use pliant_ik::ThreePointTargets;
use pliant_ik::motions::neutral_targets;
use pliant_sim::Controller;

use super::SceneId;
use crate::script::{ActorScript, EffectorPath, Probe, Role, SceneScript};

/// How far the scenes' resting hands sit from the tracking stance's (`neutral_targets`),
/// own frame, mannequin metres: lower and closer to the body.
const NEUTRAL_HANDS_BACK: Vec3 = Vec3::new(0.0, -0.05, -0.14);

/// One avatar on the stage while its script is written.
pub(super) struct Placed<'a> {
    pub(super) skeleton: &'a Skeleton,
    pub(super) world_from_actor: RigidTransform,
    /// Height relative to the 1.6 m mannequin.
    pub(super) s: f32,
    /// The neutral stance, world frame.
    pub(super) neutral: ThreePointTargets,
}

impl<'a> Placed<'a> {
    pub(super) fn new(skeleton: &'a Skeleton, world_from_actor: RigidTransform) -> Self {
        let h = skeleton.height();
        let s = if h.is_finite() && h > 0.1 {
            h / 1.6
        } else {
            1.0
        };
        let mut local = neutral_targets(skeleton);
        // The hands nearer the body than the tracking stance (which holds them 25 cm in
        // front, as a performer holds controllers): two avatars 0.6–0.75 m apart would
        // otherwise stand with their fingers inside each other's.
        for hand in [&mut local.left_hand, &mut local.right_hand] {
            hand.translation += NEUTRAL_HANDS_BACK * s;
        }
        let neutral = ThreePointTargets {
            head: world_from_actor.mul(&local.head),
            left_hand: world_from_actor.mul(&local.left_hand),
            right_hand: world_from_actor.mul(&local.right_hand),
            extras: Default::default(),
        };
        Self {
            skeleton,
            world_from_actor,
            s,
            neutral,
        }
    }

    /// A rest joint, world frame.
    pub(super) fn rest(&self, bone: HumanoidBone) -> Vec3 {
        self.to_world(self.skeleton.rest_position(bone).unwrap_or(Vec3::ZERO))
    }

    /// A point of the actor's own frame (mannequin metres, scaled), world frame.
    pub(super) fn to_world(&self, point_in_actor: Vec3) -> Vec3 {
        self.world_from_actor.transform_point(point_in_actor)
    }

    /// An own-frame offset (mannequin metres, scaled) from a rest joint, world frame.
    pub(super) fn near(&self, bone: HumanoidBone, offset_in_actor: Vec3) -> Vec3 {
        self.rest(bone) + self.world_from_actor.rotation * (offset_in_actor * self.s)
    }

    /// A wrist target for `hand` (left or right) hanging beside the thigh, fingers down,
    /// palm in.
    pub(super) fn hanging(&self, hand: HumanoidBone) -> RigidTransform {
        let (shoulder, side, rotation) = if hand == HumanoidBone::LeftHand {
            let left = Mat3::from_cols(Vec3::NEG_Y, Vec3::X, Vec3::Z);
            (HumanoidBone::LeftUpperArm, 1.0, Quat::from_mat3(&left))
        } else {
            let right = Mat3::from_cols(Vec3::Y, Vec3::NEG_X, Vec3::Z);
            (HumanoidBone::RightUpperArm, -1.0, Quat::from_mat3(&right))
        };
        let point = self.near(shoulder, Vec3::new(side * 0.07, -0.42, 0.02));
        self.at(point, rotation)
    }

    /// A target at `point` (world) with an own-frame hand rotation.
    pub(super) fn at(&self, point: Vec3, rotation_in_actor: Quat) -> RigidTransform {
        RigidTransform::new(point, self.world_from_actor.rotation * rotation_in_actor)
    }

    pub(super) fn actor(&self, role: Role) -> ActorScript {
        ActorScript {
            role,
            world_from_actor: self.world_from_actor,
            controller: Controller::Pliant,
            k_stiff: 1.0,
            head: EffectorPath::hold(self.neutral.head),
            left_hand: EffectorPath::hold(self.neutral.left_hand),
            right_hand: EffectorPath::hold(self.neutral.right_hand),
        }
    }
}

/// Right hand: fingers up, palm forward (the high five).
pub(super) fn right_palm_forward() -> Quat {
    Quat::from_mat3(&Mat3::from_cols(Vec3::NEG_Y, Vec3::NEG_Z, Vec3::X))
}

/// Left hand: fingers up, palm forward.
pub(super) fn left_palm_forward() -> Quat {
    Quat::from_mat3(&Mat3::from_cols(Vec3::Y, Vec3::NEG_Z, Vec3::NEG_X))
}

/// Right hand: fingers forward, palm toward the body's mid-plane, thumb up (a handshake,
/// the slap's flat hand).
pub(super) fn right_hand_edge_on() -> Quat {
    Quat::from_mat3(&Mat3::from_cols(Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y))
}

/// Right hand: fingers forward, palm down (the punch).
pub(super) fn right_palm_down_forward() -> Quat {
    Quat::from_rotation_y(0.5 * PI)
}

/// The subject at the origin facing +Z and the partner `gap_m` (scaled) in front, turned
/// to face it.
pub(super) fn stage<'a>(
    subject: &'a Skeleton,
    partner: &'a Skeleton,
    gap_m: f32,
) -> (Placed<'a>, Placed<'a>) {
    let a = Placed::new(subject, RigidTransform::IDENTITY);
    let gap = gap_m * 0.5 * (a.s + Placed::new(partner, RigidTransform::IDENTITY).s);
    let b = Placed::new(
        partner,
        RigidTransform::new(Vec3::new(0.0, 0.0, gap), Quat::from_rotation_y(PI)),
    );
    (a, b)
}

pub(super) fn probe(name: &str, role: Role, bone: HumanoidBone, from_s: f64, to_s: f64) -> Probe {
    Probe {
        name: name.to_string(),
        role,
        bone,
        from_s,
        to_s,
    }
}

/// The chest bone to probe: the upper chest, else the chest, else the spine.
pub(super) fn chest_bone(skeleton: &Skeleton) -> HumanoidBone {
    [HumanoidBone::UpperChest, HumanoidBone::Chest]
        .into_iter()
        .find(|&b| skeleton.has(b))
        .unwrap_or(HumanoidBone::Spine)
}

pub(super) fn script(
    scene: SceneId,
    description: &str,
    duration_s: f64,
    actors: [ActorScript; 2],
    frames_s: &[f64],
) -> SceneScript {
    SceneScript {
        scene,
        label: scene.name().to_string(),
        description: description.to_string(),
        duration_s,
        actors,
        events: Vec::new(),
        probes: Vec::new(),
        contest: None,
        frames_s: frames_s.to_vec(),
    }
}
