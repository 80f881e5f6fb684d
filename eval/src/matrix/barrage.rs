//! The barrage case: hundreds of gifts of the kinds a stream throws — boxes and balls of 0.1–10 kg at 2–15 m/s from every side, spinning, and every tenth a 20–50 kg
//! weight dropped onto the head — over a minute, as a generous chat would. (What no stream
//! throws, a 50 kg weight at 30 m/s into a hand, is the sim's own stress test; there the
//! blow-up reset is the designed answer.)

use glam::Vec3;
use pliant_sim::{AvatarConfig, Controller, GiftCollider, GiftSpec, World};
use serde_json::json;

use super::verdict::{Verdict, fields};
use super::{MatrixCase, MatrixOptions};
use crate::avatar_ref::EvalAvatar;
use crate::error::EvalError;

/// Seconds the barrage lasts.
const BARRAGE_S: f64 = 60.0;
/// Fastest believable body speed during the barrage, m/s (the blow-up limit is 60).
const MAX_BODY_SPEED: f64 = 40.0;

/// A small xorshift generator: the same barrage every run, no dependency.
struct Random(u64);

impl Random {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// The `n`-th gift of the barrage.
fn next_gift(random: &mut Random, n: usize, centre: Vec3, head: Vec3) -> GiftSpec {
    if n % 10 == 9 {
        let size = 0.2 + 0.2 * random.next();
        let above = head + Vec3::new(0.2 * random.next() - 0.1, 1.0, 0.2 * random.next() - 0.1);
        return GiftSpec::new(
            GiftCollider::Weight { size },
            20.0 + 30.0 * random.next(),
            above,
        );
    }
    let dir = Vec3::new(
        random.next() - 0.5,
        random.next() - 0.3,
        random.next() - 0.5,
    )
    .normalize_or_zero();
    let from = centre + dir * (1.5 + 1.5 * random.next());
    let size = 0.05 + 0.15 * random.next();
    let shape = match n % 2 {
        0 => GiftCollider::Box {
            half_extents: Vec3::splat(size),
        },
        _ => GiftCollider::Ball { radius: size },
    };
    let speed = 2.0 + 13.0 * random.next();
    let spin = Vec3::new(random.next(), random.next(), random.next()) * 10.0;
    GiftSpec::new(shape, 0.1 + 9.9 * random.next(), from)
        .with_velocity((centre - from).normalize_or_zero() * speed)
        .with_spin(spin)
}

/// Runs the barrage on one avatar (PLIANT, its rest pose held).
pub fn case(
    options: &MatrixOptions,
    name: &str,
    avatar: EvalAvatar<'_>,
) -> Result<MatrixCase, EvalError> {
    let mut world = World::new(options.world.clone());
    let id = world.add_avatar(
        avatar.skeleton,
        avatar.vertices_by_bone,
        AvatarConfig {
            controller: Controller::Pliant,
            sim: options.sim.clone(),
            start_hips_position: None,
        },
    )?;
    let rest = avatar.skeleton.rest_pose();
    let still = pliant_avatar::PoseVelocity::default();
    let height = avatar.skeleton.height();
    let centre = rest.hips_position + Vec3::new(0.0, 0.3 * height, 0.0);
    let head = avatar
        .skeleton
        .rest_position(pliant_avatar::HumanoidBone::Head)
        .unwrap_or(centre);
    let steps = (BARRAGE_S / f64::from(world.dt())).round() as usize;
    let gifts = options.barrage_gifts.max(1);
    let spawn_every = (steps / gifts).max(1);
    let mut random = Random(0x9e37_79b9_7f4a_7c15);
    let (mut spawned, mut max_speed, mut finite) = (0usize, 0.0_f64, true);
    for step in 0..steps {
        world.set_live_target(id, &rest, &still);
        if step % spawn_every == 0 && spawned < gifts {
            world.spawn_gift(next_gift(&mut random, spawned, centre, head))?;
            spawned += 1;
        }
        world.step();
        finite &= world.simulated_pose(id)?.is_finite();
        for (_, linear, angular) in world.body_speeds(id)? {
            finite &= linear.is_finite() && angular.is_finite();
            max_speed = max_speed.max(f64::from(linear));
        }
    }
    let stats = world.stats();
    let mut v = Verdict::default();
    v.at_most("resets", stats.resets as f64, 0.0);
    v.at_most("body speed", max_speed, MAX_BODY_SPEED);
    if !finite {
        v.fail("non-finite state");
    }
    let f = fields(json!({
        "gifts": spawned,
        "resets": stats.resets,
        "max_body_speed_m_s": max_speed,
        "finite": finite,
    }));
    Ok(v.case(name, format!("barrage-{spawned}"), f))
}
