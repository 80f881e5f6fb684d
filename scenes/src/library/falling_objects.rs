//! Falling objects: a ball, a cube and the 10 kg weight dropped on the subject's head, then
//! k_stiff raised and the weight dropped again.

use glam::Vec3;
use pliant_avatar::{HumanoidBone, Skeleton};
use pliant_sim::{GiftCollider, GiftSpec};

use super::SceneId;
use super::stage::{probe, script, stage};
use crate::script::{Role, SceneEvent, SceneScript, TimedEvent};

/// Seconds a dropped object stays before it is removed (so the phases do not mix).
const OBJECT_LIFETIME_S: f32 = 2.2;

pub(super) fn falling_objects(subject: &Skeleton, partner: &Skeleton) -> SceneScript {
    let (a, b) = stage(subject, partner, 0.9);
    let sa = a.actor(Role::Subject);
    let sb = b.actor(Role::Partner);
    // Released 0.55 m (scaled) above the head joint plus the object's half height: a fall
    // of ~0.3 m onto the crown.
    let above =
        |half_height: f32| a.rest(HumanoidBone::Head) + Vec3::Y * (0.55 * a.s + half_height);
    let ball = GiftSpec::new(GiftCollider::Ball { radius: 0.11 }, 1.0, above(0.11));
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
