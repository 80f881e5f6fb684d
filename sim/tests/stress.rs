//! Stress: 500 random gifts, 0.1–50 kg, up to 30 m/s, over 60 simulated seconds.

mod common;

use common::world_with;
use glam::Vec3;
use pliant_avatar::PoseVelocity;
use pliant_sim::{Controller, GiftCollider, GiftSpec, WorldConfig};

#[test]
fn five_hundred_random_gifts_in_a_minute_keep_everything_finite_and_bounded() {
    let cap = 120;
    let config = WorldConfig {
        max_gifts: cap,
        ..WorldConfig::default()
    };
    let (mut world, id, skeleton) = world_with(Controller::Pliant, config);
    let rest = skeleton.rest_pose();
    let still = PoseVelocity::default();
    let steps = (60.0 / world.dt()).round() as usize;
    let spawn_every = steps / 500;
    let mut rng = 0x9e37_79b9_7f4a_7c15_u64;
    let mut random = move || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        (rng >> 40) as f32 / (1u64 << 24) as f32
    };
    let (mut spawned, mut max_body_speed, mut max_gift_speed) = (0, 0.0_f32, 0.0_f32);
    for step in 0..steps {
        world.set_target(id, world.time(), &rest, &still);
        if step % spawn_every == 0 && spawned < 500 {
            // From a random point 1.5–3 m from the chest, aimed at the body.
            let dir = Vec3::new(random() - 0.5, random() - 0.3, random() - 0.5).normalize_or_zero();
            let from = Vec3::new(0.0, 1.1, 0.0) + dir * (1.5 + 1.5 * random());
            let speed = 30.0 * random();
            let size = 0.05 + 0.25 * random();
            let shape = match spawned % 3 {
                0 => GiftCollider::Box {
                    half_extents: Vec3::splat(size),
                },
                1 => GiftCollider::Ball { radius: size },
                _ => GiftCollider::Weight { size: 2.0 * size },
            };
            let spec = GiftSpec::new(shape, 0.1 + 49.9 * random(), from)
                .with_velocity((Vec3::new(0.0, 1.1, 0.0) - from).normalize_or_zero() * speed)
                .with_spin(Vec3::new(random(), random(), random()) * 10.0);
            world.spawn_gift(spec).expect("valid gift");
            spawned += 1;
        }
        world.step();
        let pose = world.simulated_pose(id).expect("avatar");
        assert!(pose.is_finite(), "non-finite pose at step {step}");
        for (_, linear, angular) in world.body_speeds(id).expect("avatar") {
            assert!(linear.is_finite() && angular.is_finite());
            max_body_speed = max_body_speed.max(linear);
        }
        for g in world.gifts() {
            assert!(g.transform.translation.is_finite() && g.linear_velocity.is_finite());
            max_gift_speed = max_gift_speed.max(g.linear_velocity.length());
        }
        assert!(
            world.stats().live_gifts <= cap,
            "cap exceeded at step {step}"
        );
    }
    let stats = world.stats();
    eprintln!(
        "spawned {spawned}, max body speed {max_body_speed:.1} m/s, max gift speed {max_gift_speed:.1} m/s, {stats:?}"
    );
    assert_eq!(spawned, 500);
    assert!(
        max_body_speed < 60.0,
        "avatar speeds bounded: {max_body_speed}"
    );
    assert!(
        max_gift_speed < 60.0,
        "gift speeds bounded: {max_gift_speed}"
    );
    assert!(stats.capped_gifts + stats.despawned_gifts + stats.live_gifts as u64 == 500);
    let _ = rest;
}
