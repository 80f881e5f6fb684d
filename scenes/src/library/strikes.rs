//! Strikes: the high five, the slaps and the punch — one hand driven into the other avatar
//! along a timed path, contact alone deciding how far each body gives.

use glam::Vec3;
use pliant_avatar::{HumanoidBone, RigidTransform, Skeleton};

use super::SceneId;
use super::stage::{
    chest_bone, left_palm_forward, probe, right_hand_edge_on, right_palm_down_forward,
    right_palm_forward, script, stage,
};
use crate::script::{Ease, EffectorPath, Role, SceneScript};

pub(super) fn high_five(subject: &Skeleton, partner: &Skeleton) -> SceneScript {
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
/// swing's pace (1 = weak: the palm sweeps ~0.6 m in 0.37 s).
pub(super) fn slap(subject: &Skeleton, partner: &Skeleton, speed: f64) -> SceneScript {
    let (a, b) = stage(subject, partner, 0.6);
    let sa = a.actor(Role::Subject);
    let mut sb = b.actor(Role::Partner);
    let head = a.rest(HumanoidBone::Head);
    let wind = Vec3::new(0.42 * a.s, head.y + 0.05 * a.s, 0.30 * a.s);
    // The flat hand strikes the cheek (wrist 4 cm left of the mid-plane: the palm ~5 cm
    // into the cheek) and glances off forward across the face. Driven on through the head
    // to the far side (wrist past the mid-plane) it pressed into a braced head that does not
    // give way, and the soft contact yielded 2–3 cm.
    let through = Vec3::new(0.04 * a.s, head.y + 0.07 * a.s, 0.16 * a.s);
    let follow = Vec3::new(-0.12 * a.s, head.y, 0.28 * a.s);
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

pub(super) fn punch(subject: &Skeleton, partner: &Skeleton) -> SceneScript {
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
