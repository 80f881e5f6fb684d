//! Joined hands: the handshake and the pull, right hands held together by the paper's
//! hand spring while the partner shakes or both pull back.

use glam::Vec3;
use pliant_avatar::{HumanoidBone, Skeleton};

use super::SceneId;
use super::stage::{Placed, probe, right_hand_edge_on, script, stage};
use crate::script::{Contest, Ease, EffectorPath, Role, SceneEvent, SceneScript, TimedEvent};

/// What the joined right hands do.
#[derive(Clone, Copy, PartialEq)]
pub(super) enum JoinedHands {
    /// The partner shakes, the subject holds still.
    Shake,
    /// Both pull their hand back toward themselves.
    Pull,
}

pub(super) fn joined_hands(
    subject: &Skeleton,
    partner: &Skeleton,
    what: JoinedHands,
) -> SceneScript {
    let gap = if what == JoinedHands::Pull { 0.75 } else { 0.7 };
    let (a, b) = stage(subject, partner, gap);
    let mut sa = a.actor(Role::Subject);
    let mut sb = b.actor(Role::Partner);
    let mid_z = 0.5 * b.world_from_actor.translation.z;
    let y = a.rest(HumanoidBone::Hips).y + 0.12 * a.s;
    // Wrists 6 cm before the middle and 2 cm to the side: the palms (3 cm thick) face each
    // other 1 cm apart, so they do not push each other away before the spring joins them,
    // and it joins them where they touch without a yank.
    let a_grip = Vec3::new(-0.02 * a.s, y, mid_z - 0.06 * a.s);
    let b_grip = Vec3::new(0.02 * b.s, y, mid_z + 0.06 * b.s);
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
