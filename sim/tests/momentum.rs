//! Momentum through contact: a free-floating avatar (every gain and the feedforward zero)
//! hit by a ball keeps the linear momentum of avatar + ball. The projection of the main
//! world's contacts onto the tree keeps it within a step; the drive's momentum bookkeeping
//! keeps the first-order step from adding any afterwards (`sim/src/articulated/momentum.rs`;
//! `SimConfig::momentum_bookkeeping`, on by default).

mod common;

use glam::Vec3;
use pliant_avatar::{HumanoidBone, PoseVelocity};
use pliant_sim::{
    AvatarConfig, Controller, GainRule, GiftCollider, GiftSpec, RootGains, SimConfig,
    TargetOutcome, World, WorldConfig,
};

fn free_floating(bookkeeping: bool) -> SimConfig {
    let zero = GainRule {
        p_ratio: 0.0,
        p_min: 0.0,
    };
    SimConfig {
        weak: zero,
        strong: zero,
        root: RootGains {
            linear_p: 0.0,
            linear_d: 0.0,
            angular_p: 0.0,
            angular_d: 0.0,
        },
        load_reflex: None,
        momentum_bookkeeping: bookkeeping,
        ..SimConfig::default()
    }
}

/// Over 1 s after a 2 kg ball at 5 m/s hits the chest of a free-floating avatar under
/// `controller`: (total momentum before, largest deviation from it, avatar's momentum at the
/// end), kg·m/s.
fn momentum_through_a_hit(
    controller: Controller,
    pgs: usize,
    bookkeeping: bool,
) -> (Vec3, f32, Vec3) {
    let (mut world, id, skeleton) = common::avatar_world(
        AvatarConfig {
            controller,
            sim: free_floating(bookkeeping),
            start_hips_position: Some(Vec3::new(0.0, 1.0, 0.0)),
        },
        WorldConfig {
            gravity: Vec3::ZERO,
            floor: false,
            main_pgs_iterations: pgs,
            ..WorldConfig::default()
        },
    );
    let rest = skeleton.rest_pose();
    let chest = skeleton.world_transforms(&rest)[HumanoidBone::Chest.index()].translation;
    let aim = chest + Vec3::new(0.0, 0.1, 0.0);
    let ball = GiftSpec::new(GiftCollider::Ball { radius: 0.1 }, 2.0, aim + Vec3::Z * 0.6)
        .with_velocity(Vec3::new(0.0, 0.0, -5.0));
    world.spawn_gift(ball).expect("ball");
    let still = PoseVelocity::default();
    let total = |world: &World| -> Vec3 {
        let gifts: Vec3 = world
            .gifts()
            .iter()
            .map(|g| g.linear_velocity * g.mass_kg)
            .sum();
        world.linear_momentum(id).expect("avatar") + gifts
    };
    let before = total(&world);
    let mut worst = 0.0_f32;
    let steps = (1.0 / world.dt()).round() as usize;
    for _ in 0..steps {
        let outcome = world.set_live_target(id, &rest, &still);
        assert_eq!(outcome, TargetOutcome::Accepted);
        world.step();
        worst = worst.max((total(&world) - before).length());
    }
    let avatar = world.linear_momentum(id).expect("avatar");
    eprintln!(
        "{controller:?} PGS {pgs} bookkeeping {bookkeeping}: before {before:?}, avatar after {avatar:?}, \
         worst deviation {worst:.4} kg·m/s"
    );
    (before, worst, avatar)
}

#[test]
fn a_free_floating_avatar_hit_by_a_ball_keeps_the_linear_momentum_within_two_percent() {
    let bookkeeping = SimConfig::default().momentum_bookkeeping;
    for controller in [Controller::PdWeak, Controller::Pliant] {
        for pgs in [8, 16, 32] {
            let (before, worst, avatar) = momentum_through_a_hit(controller, pgs, bookkeeping);
            assert!(
                avatar.length() > 0.2 * before.length(),
                "{controller:?} PGS {pgs}: the ball did not reach the avatar ({avatar:?})"
            );
            assert!(
                worst <= 0.02 * before.length(),
                "{controller:?} PGS {pgs}: momentum deviates by {worst} of {}",
                before.length()
            );
        }
    }
}

/// What the bookkeeping is for: without it the first-order step adds momentum after the hit
/// (measured ~3.9 kg·m/s of 10 at PGS 8), so this guards that the test above can fail.
#[test]
fn without_momentum_bookkeeping_the_same_hit_gains_momentum() {
    let (before, worst, _) = momentum_through_a_hit(Controller::PdWeak, 8, false);
    assert!(
        worst > 0.1 * before.length(),
        "momentum deviates by only {worst} of {}",
        before.length()
    );
}
