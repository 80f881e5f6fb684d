//! Momentum through contact: a free-floating avatar (every gain and the feedforward zero)
//! hit by a ball keeps the linear momentum of avatar + ball. Whatever the contact solver
//! leaves in a part's velocity that the joints do not allow is handed to the whole tree
//! (the articulated solver projects the main world's velocities with the mass matrix), so
//! nothing is lost between steps.

use glam::Vec3;
use pliant_avatar::{PoseVelocity, mannequin};
use pliant_sim::{
    AvatarConfig, Controller, GainRule, GiftShape, GiftSpec, RootGains, SimConfig, World,
    WorldConfig,
};

fn free_floating() -> SimConfig {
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
        ..SimConfig::default()
    }
}

/// Total momentum of the avatar and the ball over 1 s after a 2 kg ball at 5 m/s hits the
/// chest; returns (before, largest deviation from it).
fn momentum_through_a_hit(pgs: usize) -> (Vec3, f32) {
    let skeleton = mannequin::skeleton();
    let mut world = World::new(WorldConfig {
        gravity: Vec3::ZERO,
        floor: false,
        main_pgs_iterations: pgs,
        ..WorldConfig::default()
    });
    let id = world
        .add_avatar(
            &skeleton,
            None,
            AvatarConfig {
                controller: Controller::PdWeak,
                sim: free_floating(),
                start_hips_position: Some(Vec3::new(0.0, 1.0, 0.0)),
            },
        )
        .expect("avatar");
    let chest = skeleton
        .world_transforms(&skeleton.rest_pose())
        .iter()
        .map(|t| t.translation)
        .nth(pliant_avatar::HumanoidBone::Chest.index())
        .expect("chest");
    let aim = chest + Vec3::new(0.0, 0.1, 0.0);
    let ball = GiftSpec::new(GiftShape::Ball { radius: 0.1 }, 2.0, aim + Vec3::Z * 0.6)
        .with_velocity(Vec3::new(0.0, 0.0, -5.0));
    world.spawn_gift(ball).expect("ball");
    let rest = skeleton.rest_pose();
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
        world.set_live_target(id, &rest, &still);
        world.step();
        worst = worst.max((total(&world) - before).length());
    }
    let avatar = world.linear_momentum(id).expect("avatar");
    eprintln!(
        "PGS {pgs}: before {before:?}, avatar after {avatar:?}, worst deviation {worst:.4} kg·m/s"
    );
    assert!(avatar.length() > 1.0, "the ball reached the avatar");
    (before, worst)
}

#[test]
fn a_free_floating_avatar_hit_by_a_ball_keeps_the_linear_momentum_within_two_percent() {
    for pgs in [8, 16, 32] {
        let (before, worst) = momentum_through_a_hit(pgs);
        assert!(
            worst <= 0.02 * before.length(),
            "PGS {pgs}: momentum deviates by {worst} of {}",
            before.length()
        );
    }
}
