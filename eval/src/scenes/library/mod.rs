//! The paper's §4.2 scenes as scripts: two avatars facing each other 0.6–0.9 m apart, the
//! partner's (and the subject's) head and hand paths built from their skeletons, so every
//! scene fits any avatar. All distances below are for the 1.6 m mannequin and scale with
//! each avatar's height.

use std::f32::consts::PI;

use glam::{Mat3, Quat, Vec3};
use pliant_avatar::{HumanoidBone, RigidTransform, Skeleton};
use pliant_ik::ThreePointTargets;
use pliant_ik::motions::neutral_targets;
use pliant_sim::{Controller, GiftShape, GiftSpec};
use serde::{Deserialize, Serialize};

use super::script::{
    ActorScript, Contest, Ease, EffectorPath, Probe, Role, SceneEvent, SceneScript, TimedEvent,
};

/// The scenes of the paper's §4.2 that the library plays.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum SceneId {
    /// 1. High five: the subject's right and the partner's left palm meet; both move.
    HighFive,
    /// 2. Weak slap on the subject's left cheek (subject k_stiff 1 and 9).
    SlapWeak,
    /// 3. Strong slap, the same path 2.5× faster (subject k_stiff 1 and 9).
    SlapStrong,
    /// 4. Handshake: right hands joined by the paper's spring; the partner shakes, the
    ///    subject's hand is dragged along.
    Handshake,
    /// 5. Pulling by the hand: joined right hands, both pull back; the braced subject
    ///    (k_stiff 9) against the relaxed partner (k_stiff 1).
    Pull,
    /// 6. A weak punch into the subject's chest.
    Punch,
    /// 9. Falling objects on the subject's head: a 1 kg ball, a 3 kg cube, the 10 kg
    ///    weight, then k_stiff raised to 9 and the weight again.
    FallingObjects,
}

impl SceneId {
    /// Every scene, in the paper's order.
    pub const ALL: [SceneId; 7] = [
        SceneId::HighFive,
        SceneId::SlapWeak,
        SceneId::SlapStrong,
        SceneId::Handshake,
        SceneId::Pull,
        SceneId::Punch,
        SceneId::FallingObjects,
    ];

    /// The command-line name (`high-five`).
    pub const fn name(self) -> &'static str {
        match self {
            SceneId::HighFive => "high-five",
            SceneId::SlapWeak => "slap-weak",
            SceneId::SlapStrong => "slap-strong",
            SceneId::Handshake => "handshake",
            SceneId::Pull => "pull",
            SceneId::Punch => "punch",
            SceneId::FallingObjects => "falling-objects",
        }
    }

    /// A title for menus.
    pub const fn title(self) -> &'static str {
        match self {
            SceneId::HighFive => "High five",
            SceneId::SlapWeak => "Weak slap",
            SceneId::SlapStrong => "Strong slap",
            SceneId::Handshake => "Handshake",
            SceneId::Pull => "Pulling by the hand",
            SceneId::Punch => "Punch (weak)",
            SceneId::FallingObjects => "Falling objects",
        }
    }

    /// Parses a command-line name (case-insensitive).
    ///
    /// # Example
    /// ```
    /// use pliant_eval::scenes::SceneId;
    /// assert_eq!(SceneId::parse("handshake"), Some(SceneId::Handshake));
    /// assert_eq!(SceneId::parse("hug"), None);
    /// ```
    pub fn parse(name: &str) -> Option<SceneId> {
        Self::ALL
            .into_iter()
            .find(|s| s.name().eq_ignore_ascii_case(name))
    }

    /// The subject k_stiff values the headless run plays this scene with (the slaps are
    /// played relaxed and braced).
    pub fn subject_k_stiffs(self) -> &'static [f32] {
        match self {
            SceneId::SlapWeak | SceneId::SlapStrong => &[1.0, 9.0],
            SceneId::Pull => &[9.0],
            _ => &[1.0],
        }
    }

    /// The scene's script for these two avatars with the subject at `subject_k_stiff`.
    pub fn script(
        self,
        subject: &Skeleton,
        partner: &Skeleton,
        subject_k_stiff: f32,
    ) -> SceneScript {
        let mut script = match self {
            SceneId::HighFive => high_five(subject, partner),
            SceneId::SlapWeak => slap(subject, partner, 1.0),
            SceneId::SlapStrong => slap(subject, partner, 2.5),
            SceneId::Handshake => joined_hands(subject, partner, JoinedHands::Shake),
            SceneId::Pull => joined_hands(subject, partner, JoinedHands::Pull),
            SceneId::Punch => punch(subject, partner),
            SceneId::FallingObjects => falling_objects(subject, partner),
        };
        script.actors[0].k_stiff = subject_k_stiff;
        script.label = if self.subject_k_stiffs().len() > 1 {
            format!("{}-k{}", self.name(), subject_k_stiff).replace('.', "p")
        } else {
            self.name().to_string()
        };
        script
    }

    /// Every variant the headless run plays (one per [`subject_k_stiffs`](Self::subject_k_stiffs)).
    pub fn scripts(self, subject: &Skeleton, partner: &Skeleton) -> Vec<SceneScript> {
        self.subject_k_stiffs()
            .iter()
            .map(|&k| self.script(subject, partner, k))
            .collect()
    }
}

/// One avatar on the stage while its script is written.
struct Placed<'a> {
    skeleton: &'a Skeleton,
    world_from_actor: RigidTransform,
    /// Height relative to the 1.6 m mannequin.
    s: f32,
    /// The neutral stance, world frame.
    neutral: ThreePointTargets,
}

impl<'a> Placed<'a> {
    fn new(skeleton: &'a Skeleton, world_from_actor: RigidTransform) -> Self {
        let h = skeleton.height();
        let s = if h.is_finite() && h > 0.1 {
            h / 1.6
        } else {
            1.0
        };
        let local = neutral_targets(skeleton);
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
    fn rest(&self, bone: HumanoidBone) -> Vec3 {
        self.to_world(self.skeleton.rest_position(bone).unwrap_or(Vec3::ZERO))
    }

    /// A point of the actor's own frame (mannequin metres, scaled), world frame.
    fn to_world(&self, point_in_actor: Vec3) -> Vec3 {
        self.world_from_actor.transform_point(point_in_actor)
    }

    /// An own-frame offset (mannequin metres, scaled) from a rest joint, world frame.
    fn near(&self, bone: HumanoidBone, offset_in_actor: Vec3) -> Vec3 {
        self.rest(bone) + self.world_from_actor.rotation * (offset_in_actor * self.s)
    }

    /// A target at `point` (world) with an own-frame hand rotation.
    fn at(&self, point: Vec3, rotation_in_actor: Quat) -> RigidTransform {
        RigidTransform::new(point, self.world_from_actor.rotation * rotation_in_actor)
    }

    fn actor(&self, role: Role) -> ActorScript {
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
fn right_palm_forward() -> Quat {
    Quat::from_mat3(&Mat3::from_cols(Vec3::NEG_Y, Vec3::NEG_Z, Vec3::X))
}

/// Left hand: fingers up, palm forward.
fn left_palm_forward() -> Quat {
    Quat::from_mat3(&Mat3::from_cols(Vec3::Y, Vec3::NEG_Z, Vec3::NEG_X))
}

/// Right hand: fingers forward, palm toward the body's mid-plane, thumb up (a handshake,
/// the slap's flat hand).
fn right_hand_edge_on() -> Quat {
    Quat::from_mat3(&Mat3::from_cols(Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y))
}

/// Right hand: fingers forward, palm down (the punch).
fn right_palm_down_forward() -> Quat {
    Quat::from_rotation_y(0.5 * PI)
}

/// The subject at the origin facing +Z and the partner `gap_m` (scaled) in front, turned
/// to face it.
fn stage<'a>(subject: &'a Skeleton, partner: &'a Skeleton, gap_m: f32) -> (Placed<'a>, Placed<'a>) {
    let a = Placed::new(subject, RigidTransform::IDENTITY);
    let gap = gap_m * 0.5 * (a.s + Placed::new(partner, RigidTransform::IDENTITY).s);
    let b = Placed::new(
        partner,
        RigidTransform::new(Vec3::new(0.0, 0.0, gap), Quat::from_rotation_y(PI)),
    );
    (a, b)
}

fn probe(name: &str, role: Role, bone: HumanoidBone, from_s: f64, to_s: f64) -> Probe {
    Probe {
        name: name.to_string(),
        role,
        bone,
        from_s,
        to_s,
    }
}

/// The chest bone to probe: the upper chest, else the chest, else the spine.
fn chest_bone(skeleton: &Skeleton) -> HumanoidBone {
    [HumanoidBone::UpperChest, HumanoidBone::Chest]
        .into_iter()
        .find(|&b| skeleton.has(b))
        .unwrap_or(HumanoidBone::Spine)
}

fn script(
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

fn high_five(subject: &Skeleton, partner: &Skeleton) -> SceneScript {
    let (a, b) = stage(subject, partner, 0.75);
    let meet_z = 0.5 * b.world_from_actor.translation.z;
    let mut sa = a.actor(Role::Subject);
    let mut sb = b.actor(Role::Partner);
    // Raise the hand beside the head, then strike to 3 cm past the meeting plane (the
    // palms touch before the wrists get there), hold, and come back.
    let a_ready = a.near(HumanoidBone::RightUpperArm, Vec3::new(-0.08, 0.17, 0.12));
    let a_hit = Vec3::new(a_ready.x, a_ready.y + 0.03 * a.s, meet_z + 0.01);
    sa.right_hand = EffectorPath::hold(a.neutral.right_hand)
        .wait_until(0.4)
        .then(1.2, a.at(a_ready, right_palm_forward()), Ease::Smooth)
        .then(1.55, a.at(a_hit, right_palm_forward()), Ease::Linear)
        .wait_until(1.85)
        .then(2.4, a.at(a_ready, right_palm_forward()), Ease::Smooth)
        .then(3.2, a.neutral.right_hand, Ease::Smooth);
    let b_ready = b.near(HumanoidBone::LeftUpperArm, Vec3::new(0.08, 0.17, 0.12));
    let b_hit = Vec3::new(b_ready.x, b_ready.y + 0.03 * b.s, meet_z - 0.01);
    sb.left_hand = EffectorPath::hold(b.neutral.left_hand)
        .wait_until(0.4)
        .then(1.2, b.at(b_ready, left_palm_forward()), Ease::Smooth)
        .then(1.55, b.at(b_hit, left_palm_forward()), Ease::Linear)
        .wait_until(1.85)
        .then(2.4, b.at(b_ready, left_palm_forward()), Ease::Smooth)
        .then(3.2, b.neutral.left_hand, Ease::Smooth);
    let mut s = script(
        SceneId::HighFive,
        "The subject's right and the partner's left palm meet in front of them; both hands are pushed back on contact.",
        3.6,
        [sa, sb],
        &[1.0, 1.45, 1.6, 1.8, 2.2, 3.0],
    );
    s.probes = vec![
        probe(
            "subject_right_hand",
            Role::Subject,
            HumanoidBone::RightHand,
            1.2,
            2.4,
        ),
        probe(
            "partner_left_hand",
            Role::Partner,
            HumanoidBone::LeftHand,
            1.2,
            2.4,
        ),
    ];
    s
}

/// The partner slaps the subject's left cheek with its right hand; `speed` scales the
/// swing's pace (1 = weak: the palm sweeps ~0.7 m in 0.37 s).
fn slap(subject: &Skeleton, partner: &Skeleton, speed: f64) -> SceneScript {
    let (a, b) = stage(subject, partner, 0.6);
    let sa = a.actor(Role::Subject);
    let mut sb = b.actor(Role::Partner);
    let head = a.rest(HumanoidBone::Head);
    let wind = Vec3::new(0.42 * a.s, head.y + 0.05 * a.s, 0.30 * a.s);
    let through = Vec3::new(-0.02 * a.s, head.y + 0.07 * a.s, 0.16 * a.s);
    let follow = Vec3::new(-0.25 * a.s, head.y, 0.28 * a.s);
    let (t_wind, t_hit) = (1.2, 1.2 + 0.22 / speed);
    let t_follow = t_hit + 0.15 / speed;
    let edge = right_hand_edge_on();
    sb.right_hand = EffectorPath::hold(b.neutral.right_hand)
        .wait_until(0.4)
        .then(t_wind, b.at(wind, edge), Ease::Smooth)
        .then(t_hit, b.at(through, edge), Ease::Linear)
        .then(t_follow, b.at(follow, edge), Ease::Linear)
        .wait_until(t_follow + 0.2)
        .then(t_follow + 1.2, b.neutral.right_hand, Ease::Smooth);
    // Lean in for the reach.
    let lean = b.near(HumanoidBone::Head, Vec3::new(0.03, -0.03, 0.10));
    sb.head = EffectorPath::hold(b.neutral.head)
        .wait_until(0.4)
        .then(
            t_wind,
            RigidTransform::new(lean, b.neutral.head.rotation),
            Ease::Smooth,
        )
        .wait_until(t_follow + 0.2)
        .then(t_follow + 1.2, b.neutral.head, Ease::Smooth);
    let scene = if speed > 1.5 {
        SceneId::SlapStrong
    } else {
        SceneId::SlapWeak
    };
    let mut s = script(
        scene,
        "The partner's flat right hand sweeps across the subject's left cheek; the subject's k_stiff sets how far the head gives.",
        4.2,
        [sa, sb],
        &[
            t_wind,
            t_hit - 0.04,
            t_hit,
            t_follow,
            t_follow + 0.25,
            t_follow + 0.8,
        ],
    );
    s.probes = vec![
        probe(
            "subject_head",
            Role::Subject,
            HumanoidBone::Head,
            t_wind,
            t_wind + 2.0,
        ),
        probe(
            "partner_right_hand",
            Role::Partner,
            HumanoidBone::RightHand,
            t_wind,
            t_follow + 0.3,
        ),
    ];
    s
}

/// What the joined right hands do.
#[derive(Clone, Copy, PartialEq)]
enum JoinedHands {
    /// The partner shakes, the subject holds still.
    Shake,
    /// Both pull their hand back toward themselves.
    Pull,
}

fn joined_hands(subject: &Skeleton, partner: &Skeleton, what: JoinedHands) -> SceneScript {
    let gap = if what == JoinedHands::Pull { 0.75 } else { 0.7 };
    let (a, b) = stage(subject, partner, gap);
    let mut sa = a.actor(Role::Subject);
    let mut sb = b.actor(Role::Partner);
    let mid_z = 0.5 * b.world_from_actor.translation.z;
    let y = a.rest(HumanoidBone::Hips).y + 0.12 * a.s;
    // Wrists 6 cm before the middle and 5 cm to the side: the palms face each other a
    // finger's width apart, so they do not push each other away before the spring joins
    // them (it then pulls their centres together and the palms press).
    let a_grip = Vec3::new(-0.05 * a.s, y, mid_z - 0.06 * a.s);
    let b_grip = Vec3::new(0.05 * b.s, y, mid_z + 0.06 * b.s);
    let edge = right_hand_edge_on();
    let (t_reach, t_join) = (1.1, 1.35);
    let a_path = EffectorPath::hold(a.neutral.right_hand)
        .wait_until(0.3)
        .then(t_reach, a.at(a_grip, edge), Ease::Smooth);
    let b_path = EffectorPath::hold(b.neutral.right_hand)
        .wait_until(0.3)
        .then(t_reach, b.at(b_grip, edge), Ease::Smooth);
    let (description, duration_s, end_s, frames, a_path, b_path) = match what {
        JoinedHands::Shake => {
            // The partner shakes ±5 cm at 2 Hz for 1.5 s; the subject only holds on.
            let mut b_path = b_path.wait_until(1.5);
            let mut t = 1.5;
            for k in 0..6 {
                let dy = if k % 2 == 0 { 0.05 } else { -0.05 } * b.s;
                t += 0.25;
                b_path = b_path.then(t, b.at(b_grip + Vec3::Y * dy, edge), Ease::Smooth);
            }
            let b_path = b_path.then(t + 0.25, b.at(b_grip, edge), Ease::Smooth);
            (
                "Right hands joined by the paper's spring (P 100000, D 10000); the partner shakes, the subject's hand is dragged along.",
                4.6,
                t + 0.3,
                vec![1.0, 1.6, 1.85, 2.1, 2.35, 3.6],
                a_path.wait_until(t + 0.5),
                b_path.wait_until(t + 0.5),
            )
        }
        JoinedHands::Pull => {
            let back = |p: &Placed<'_>, grip: Vec3| {
                p.at(
                    grip - p.world_from_actor.rotation * (Vec3::Z * 0.25 * p.s),
                    edge,
                )
            };
            (
                "Right hands joined by the spring, both pull back 25 cm; the braced subject (k_stiff 9) drags the relaxed partner (k_stiff 1).",
                4.8,
                3.7,
                vec![1.0, 1.6, 2.1, 2.6, 3.2, 4.2],
                a_path
                    .wait_until(1.6)
                    .then(2.6, back(&a, a_grip), Ease::Smooth)
                    .wait_until(3.8),
                b_path
                    .wait_until(1.6)
                    .then(2.6, back(&b, b_grip), Ease::Smooth)
                    .wait_until(3.8),
            )
        }
    };
    let release = end_s + 0.9;
    sa.right_hand = a_path.then(release, a.neutral.right_hand, Ease::Smooth);
    sb.right_hand = b_path.then(release, b.neutral.right_hand, Ease::Smooth);
    let scene = match what {
        JoinedHands::Shake => SceneId::Handshake,
        JoinedHands::Pull => SceneId::Pull,
    };
    if what == JoinedHands::Pull {
        sb.k_stiff = 1.0;
    }
    let mut s = script(scene, description, duration_s, [sa, sb], &frames);
    s.events = vec![
        TimedEvent {
            at_s: t_join,
            event: SceneEvent::AttachHandSpring {
                subject_hand: HumanoidBone::RightHand,
                partner_hand: HumanoidBone::RightHand,
            },
        },
        TimedEvent {
            at_s: end_s,
            event: SceneEvent::DetachSprings,
        },
    ];
    let from = if what == JoinedHands::Pull { 1.6 } else { 1.5 };
    s.probes = vec![
        probe(
            "subject_right_hand",
            Role::Subject,
            HumanoidBone::RightHand,
            from,
            end_s,
        ),
        probe(
            "partner_right_hand",
            Role::Partner,
            HumanoidBone::RightHand,
            from,
            end_s,
        ),
    ];
    if what == JoinedHands::Pull {
        s.contest = Some(Contest {
            subject_probe: 0,
            partner_probe: 1,
        });
    }
    s
}

fn punch(subject: &Skeleton, partner: &Skeleton) -> SceneScript {
    let (a, b) = stage(subject, partner, 0.65);
    let sa = a.actor(Role::Subject);
    let mut sb = b.actor(Role::Partner);
    let fist = right_palm_down_forward();
    let chamber = b.near(HumanoidBone::RightUpperArm, Vec3::new(-0.02, -0.18, 0.12));
    // The wrist stops 16 cm in front of the subject's chest joint line: the hand reaches
    // ~8 cm into the chest, which pushes it back.
    let chest = a.rest(chest_bone(subject));
    let strike = Vec3::new(0.0, chest.y, chest.z + 0.16 * a.s);
    let (t_chamber, t_hit) = (1.0, 1.22);
    sb.right_hand = EffectorPath::hold(b.neutral.right_hand)
        .wait_until(0.3)
        .then(t_chamber, b.at(chamber, fist), Ease::Smooth)
        .then(t_hit, b.at(strike, fist), Ease::Linear)
        .wait_until(t_hit + 0.15)
        .then(t_hit + 0.7, b.at(chamber, fist), Ease::Smooth)
        .then(t_hit + 1.4, b.neutral.right_hand, Ease::Smooth);
    let mut s = script(
        SceneId::Punch,
        "The partner's right fist pushes into the subject's chest at about 2–3 m/s; the upper body gives and comes back.",
        3.4,
        [sa, sb],
        &[
            t_chamber,
            t_hit - 0.06,
            t_hit,
            t_hit + 0.15,
            t_hit + 0.5,
            t_hit + 1.4,
        ],
    );
    s.probes = vec![
        probe(
            "subject_chest",
            Role::Subject,
            chest_bone(subject),
            t_chamber,
            t_hit + 2.0,
        ),
        probe(
            "subject_head",
            Role::Subject,
            HumanoidBone::Head,
            t_chamber,
            t_hit + 2.0,
        ),
        probe(
            "partner_right_hand",
            Role::Partner,
            HumanoidBone::RightHand,
            t_chamber,
            t_hit + 0.5,
        ),
    ];
    s
}

/// Seconds a dropped object stays before it is removed (so the phases do not mix).
const OBJECT_LIFETIME_S: f32 = 2.2;

fn falling_objects(subject: &Skeleton, partner: &Skeleton) -> SceneScript {
    let (a, b) = stage(subject, partner, 0.9);
    let sa = a.actor(Role::Subject);
    let sb = b.actor(Role::Partner);
    // Released 0.55 m (scaled) above the head joint plus the object's half height: a fall
    // of ~0.3 m onto the crown.
    let above =
        |half_height: f32| a.rest(HumanoidBone::Head) + Vec3::Y * (0.55 * a.s + half_height);
    let ball = GiftSpec::new(GiftShape::Ball { radius: 0.11 }, 1.0, above(0.11));
    let cube = GiftSpec::cube(0.25, 3.0, above(0.125));
    let weight = GiftSpec::ten_ton_weight(above(0.09));
    let drops: [(f64, &str, GiftSpec); 4] = [
        (0.5, "head_ball_1kg_k1", ball),
        (3.0, "head_cube_3kg_k1", cube),
        (5.5, "head_weight_10kg_k1", weight.clone()),
        (8.5, "head_weight_10kg_k9", weight),
    ];
    let mut s = script(
        SceneId::FallingObjects,
        "A 1 kg ball, a 3 kg cube and the 10 kg weight fall on the subject's head; then k_stiff goes to 9 and the weight falls again.",
        11.0,
        [sa, sb],
        &[0.95, 3.45, 5.9, 6.2, 8.9, 9.2],
    );
    for (at_s, name, spec) in drops {
        s.events.push(TimedEvent {
            at_s,
            event: SceneEvent::SpawnGift(spec.with_lifetime(OBJECT_LIFETIME_S)),
        });
        s.probes.push(probe(
            name,
            Role::Subject,
            HumanoidBone::Head,
            at_s,
            at_s + f64::from(OBJECT_LIFETIME_S),
        ));
    }
    s.events.push(TimedEvent {
        at_s: 8.0,
        event: SceneEvent::SetKStiff {
            role: Role::Subject,
            k_stiff: 9.0,
        },
    });
    s.events.sort_by(|x, y| x.at_s.total_cmp(&y.at_s));
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_scene_builds_finite_targets_in_time_order() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        for id in SceneId::ALL {
            assert_eq!(SceneId::parse(id.name()), Some(id));
            for script in id.scripts(&skeleton, &skeleton) {
                assert!(script.duration_s > 2.0);
                assert!(!script.probes.is_empty(), "{}", script.label);
                assert!(script.events.windows(2).all(|w| w[0].at_s <= w[1].at_s));
                for actor in &script.actors {
                    for path in [&actor.head, &actor.left_hand, &actor.right_hand] {
                        assert!(path.keys.windows(2).all(|w| w[0].at_s <= w[1].at_s));
                    }
                    for i in 0..=100 {
                        let t = script.duration_s * f64::from(i) / 100.0;
                        let targets = actor.targets_at(t);
                        for p in [targets.head, targets.left_hand, targets.right_hand] {
                            assert!(p.translation.is_finite() && p.rotation.is_finite());
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn the_partner_faces_the_subject_and_slap_variants_differ_in_k_stiff() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let scripts = SceneId::SlapWeak.scripts(&skeleton, &skeleton);
        assert_eq!(scripts.len(), 2);
        assert_eq!(scripts[0].actors[0].k_stiff, 1.0);
        assert_eq!(scripts[1].actors[0].k_stiff, 9.0);
        assert_ne!(scripts[0].label, scripts[1].label);
        let partner = &scripts[0].actors[1];
        let facing = partner.world_from_actor.rotation * Vec3::Z;
        assert!(facing.z < -0.99, "{facing:?}");
        assert!(partner.world_from_actor.translation.z > 0.5);
    }
}
