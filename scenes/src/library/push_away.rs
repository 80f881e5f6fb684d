//! Pushing away: the subject brushes off the partner's stroking hand (§4.2 scene 7, the
//! stiffer avatar wins) and refuses the partner's hug by pushing it away (scene 8, several
//! contacts at once, the pushed body sliding on its feet).

use glam::{Mat3, Quat, Vec3};
use pliant_avatar::{HumanoidBone, RigidTransform, Skeleton};

use super::SceneId;
use super::stage::{
    chest_bone, left_palm_forward, probe, right_hand_edge_on, right_palm_forward, script, stage,
};
use crate::script::{Contest, Ease, EffectorPath, Role, SceneScript};

/// Left hand: fingers forward, palm toward the body's mid-plane (the mirror of
/// [`right_hand_edge_on`]).
fn left_hand_edge_on() -> Quat {
    Quat::from_mat3(&Mat3::from_cols(Vec3::Z, Vec3::X, Vec3::Y))
}

/// When the stroking partner gives up and takes its hand back, s (the brush-away).
const GIVE_UP_S: f64 = 3.2;

/// Right hand: fingers up, palm toward the avatar's left (a sideways brush).
fn right_palm_left_fingers_up() -> Quat {
    Quat::from_mat3(&Mat3::from_cols(Vec3::NEG_Y, Vec3::NEG_X, Vec3::NEG_Z))
}

/// The partner strokes the outside of the subject's left upper arm with its right hand; the
/// subject sweeps its right hand across its chest and brushes the stroking arm off. The
/// partner's k_stiff is the subject's mirror (10 − k), so one variant has a braced subject
/// against a relaxed partner and the other the reverse: the stiffer one should win.
pub(super) fn brush_away(subject: &Skeleton, partner: &Skeleton) -> SceneScript {
    let (a, b) = stage(subject, partner, 0.46);
    let mut sa = a.actor(Role::Subject);
    let mut sb = b.actor(Role::Partner);
    // Standing this close, the hands held in front (the neutral stance) would touch: the
    // hands hang at the sides when they do not stroke or brush.
    sa.left_hand = EffectorPath::hold(a.hanging(HumanoidBone::LeftHand));
    sa.right_hand = EffectorPath::hold(a.hanging(HumanoidBone::RightHand));
    sb.left_hand = EffectorPath::hold(b.hanging(HumanoidBone::LeftHand));
    let partner_rest = b.hanging(HumanoidBone::RightHand);
    // The stroking palm on the outside of the upper arm (the arm hangs ~4.5 cm thick
    // beside the chest), pressing it lightly; its wrist 5 cm behind the palm's centre
    // (the partner's fingers point at the subject, along −Z).
    let shoulder = a.rest(HumanoidBone::LeftUpperArm);
    let wrist_back = Vec3::Z * 0.05 * a.s;
    let stroke_high = shoulder + Vec3::new(0.068, -0.06, 0.0) * a.s + wrist_back;
    let stroke_low = shoulder + Vec3::new(0.075, -0.20, 0.0) * a.s + wrist_back;
    let approach = shoulder + Vec3::new(0.17, -0.08, 0.16) * a.s;
    let edge = right_hand_edge_on();
    let mut stroke = EffectorPath::hold(partner_rest)
        .wait_until(0.3)
        .then(1.0, b.at(approach, edge), Ease::Smooth)
        .then(1.3, b.at(stroke_high, edge), Ease::Smooth);
    for (k, at_s) in [1.65, 2.0, 2.35, 2.7].into_iter().enumerate() {
        let to = if k % 2 == 0 { stroke_low } else { stroke_high };
        stroke = stroke.then(at_s, b.at(to, edge), Ease::Smooth);
    }
    // It keeps stroking (its input stays on the arm) while the brush pushes it off, then
    // gives up: the hand rises from where it was pushed, clear of the brushing hand that
    // holds it off, and goes back to its side.
    let lift = Vec3::new(0.42 * a.s, shoulder.y + 0.11 * a.s, 0.08 * a.s);
    let back = Vec3::new(0.30 * a.s, shoulder.y + 0.07 * a.s, 0.32 * a.s);
    sb.right_hand = stroke
        .wait_until(GIVE_UP_S)
        .then(3.45, b.at(lift, edge), Ease::Smooth)
        .then(3.75, b.at(back, edge), Ease::Smooth)
        .then(4.3, partner_rest, Ease::Smooth);
    let lean = b.near(HumanoidBone::Head, Vec3::new(0.02, -0.02, 0.05));
    sb.head = EffectorPath::hold(b.neutral.head)
        .wait_until(0.3)
        .then(
            1.0,
            RigidTransform::new(lean, b.neutral.head.rotation),
            Ease::Smooth,
        )
        .wait_until(GIVE_UP_S)
        .then(4.0, b.neutral.head, Ease::Smooth);
    // The brush: the right hand, fingers up and palm leading, from in front of the chest
    // out past the left arm, through where the partner's forearm is near its wrist (higher
    // or farther out it meets the elbow and upper arm, which the partner's shoulder holds
    // firm). Then the hand draws back in, away from the forearm it pushed (dropped while
    // pressed against a braced forearm, friction dragged the two into each other) once the
    // partner has lifted its arm off (withdrawn together, the braced forearm chased the
    // retreating hand), and goes to rest once the partner's arm has gone.
    let brush = right_palm_left_fingers_up();
    let ready = Vec3::new(0.0, shoulder.y - 0.21 * a.s, 0.16 * a.s);
    let out = Vec3::new(0.31 * a.s, shoulder.y - 0.21 * a.s, 0.16 * a.s);
    let pulled_in = Vec3::new(0.16 * a.s, shoulder.y - 0.24 * a.s, 0.20 * a.s);
    let (t_brush, t_out) = (2.3, 3.1);
    sa.right_hand = EffectorPath::hold(sa.right_hand.last())
        .wait_until(1.8)
        .then(t_brush, a.at(ready, brush), Ease::Smooth)
        .then(t_out, a.at(out, brush), Ease::Smooth)
        .wait_until(GIVE_UP_S + 0.2)
        .then(3.7, a.at(pulled_in, brush), Ease::Smooth)
        .wait_until(4.0)
        .then(4.7, sa.right_hand.last(), Ease::Smooth);
    let mut s = script(
        SceneId::BrushAway,
        "The partner strokes the subject's left arm; the subject brushes the stroking arm away with its right hand. The partner's k_stiff mirrors the subject's (10 − k): the stiffer one wins.",
        5.0,
        [sa, sb],
        &[1.5, 2.3, 2.6, 2.9, 3.2, 3.7],
    );
    s.probes = vec![
        probe(
            "subject_right_hand",
            Role::Subject,
            HumanoidBone::RightHand,
            t_brush,
            GIVE_UP_S,
        ),
        probe(
            "partner_right_hand",
            Role::Partner,
            HumanoidBone::RightHand,
            t_brush,
            GIVE_UP_S,
        ),
        probe(
            "partner_right_lower_arm",
            Role::Partner,
            HumanoidBone::RightLowerArm,
            t_brush,
            GIVE_UP_S,
        ),
        probe(
            "subject_left_upper_arm",
            Role::Subject,
            HumanoidBone::LeftUpperArm,
            1.3,
            t_brush,
        ),
    ];
    // The two bodies in contact: the brushing hand and the forearm it pushes.
    s.contest = Some(Contest {
        subject_probe: 0,
        partner_probe: 2,
    });
    s
}

/// The partner opens its arms, steps in and wraps them round the subject's back; the
/// braced subject (k_stiff 9) puts both hands on the relaxed partner's chest and pushes it
/// away, and the partner gives up. Contacts: the subject's palms on the partner's chest,
/// the partner's forearms on the subject's arms and flanks. The pushed partner's root moves
/// and its feet slide on the floor (the paper notes the feet skating in this scene).
pub(super) fn hug(subject: &Skeleton, partner: &Skeleton) -> SceneScript {
    let (a, b) = stage(subject, partner, 0.72);
    let mut sa = a.actor(Role::Subject);
    let mut sb = b.actor(Role::Partner);
    let chest = a.rest(chest_bone(subject));
    // The partner, own frame: arms open wide in front, then round the subject's back
    // (world: beside the flanks, outside the arms, then closing behind).
    let open_left = b.at(
        b.near(HumanoidBone::LeftUpperArm, Vec3::new(0.28, -0.06, 0.24)),
        left_hand_edge_on(),
    );
    let open_right = b.at(
        b.near(HumanoidBone::RightUpperArm, Vec3::new(-0.28, -0.06, 0.24)),
        right_hand_edge_on(),
    );
    // The partner's left hand is on the world's −X side (it faces −Z).
    let wrap = |side: f32, x: f32, z: f32, rotation: Quat| {
        b.at(
            Vec3::new(side * x * a.s, chest.y - 0.04 * a.s, z * a.s),
            rotation,
        )
    };
    let arm = |open: RigidTransform, side: f32, rotation: Quat, rest: RigidTransform| {
        EffectorPath::hold(rest)
            .wait_until(0.3)
            .then(1.1, open, Ease::Smooth)
            .then(2.0, wrap(side, 0.24, 0.02, rotation), Ease::Smooth)
            .then(2.4, wrap(side, 0.18, -0.06, rotation), Ease::Smooth)
            .wait_until(2.9)
            .then(3.5, open, Ease::Smooth)
            .then(4.2, rest, Ease::Smooth)
    };
    sb.left_hand = arm(open_left, -1.0, left_hand_edge_on(), b.neutral.left_hand);
    sb.right_hand = arm(open_right, 1.0, right_hand_edge_on(), b.neutral.right_hand);
    // Stepping in: the head target moves 30 cm toward the subject; the IK's hips follow it
    // and its feet step.
    let step_in = b.neutral.head.translation + b.world_from_actor.rotation * (Vec3::Z * 0.30 * b.s);
    sb.head = EffectorPath::hold(b.neutral.head)
        .wait_until(1.0)
        .then(
            2.2,
            RigidTransform::new(step_in, b.neutral.head.rotation),
            Ease::Smooth,
        )
        .wait_until(3.0)
        .then(4.0, b.neutral.head, Ease::Smooth);
    sb.k_stiff = 1.0;
    // The subject: palms forward on the partner's breastbone (nearer its shoulders, the
    // partner's arms swinging open again hit them), then a push ~6 cm past where its chest
    // would be, held until the partner's arms have let go (lowered through them, the hands
    // would be caught in the hug).
    let hands = |x: f32, z: f32, y: f32| Vec3::new(x * a.s, chest.y + y * a.s, z * a.s);
    let push = |side: f32, rotation: Quat, rest: RigidTransform| {
        EffectorPath::hold(rest)
            .wait_until(1.3)
            .then(
                1.8,
                a.at(hands(side * 0.08, 0.24, 0.03), rotation),
                Ease::Smooth,
            )
            .then(
                2.6,
                a.at(hands(side * 0.08, 0.40, 0.05), rotation),
                Ease::Smooth,
            )
            .wait_until(3.4)
            .then(4.1, rest, Ease::Smooth)
    };
    sa.left_hand = push(1.0, left_palm_forward(), a.neutral.left_hand);
    sa.right_hand = push(-1.0, right_palm_forward(), a.neutral.right_hand);
    let mut s = script(
        SceneId::Hug,
        "The partner steps in to hug the subject and wraps its arms round its back; the braced subject (k_stiff 9) pushes the relaxed partner (k_stiff 1) away by the chest, and the partner's feet slide.",
        4.6,
        [sa, sb],
        &[1.2, 1.9, 2.3, 2.6, 3.0, 3.8],
    );
    let chest_partner = chest_bone(partner);
    s.probes = vec![
        probe(
            "subject_chest",
            Role::Subject,
            chest_bone(subject),
            1.0,
            3.2,
        ),
        probe("partner_chest", Role::Partner, chest_partner, 1.8, 3.2),
        probe(
            "partner_right_hand",
            Role::Partner,
            HumanoidBone::RightHand,
            1.8,
            3.2,
        ),
        probe(
            "partner_left_foot",
            Role::Partner,
            HumanoidBone::LeftFoot,
            1.0,
            4.6,
        ),
        probe(
            "partner_right_foot",
            Role::Partner,
            HumanoidBone::RightFoot,
            1.0,
            4.6,
        ),
    ];
    s.contest = Some(Contest {
        subject_probe: 0,
        partner_probe: 1,
    });
    s
}
