//! The world's run-time API: controller switching, robustness, determinism, gifts, hit
//! events and springs.

mod common;

use common::{fast_arm, two_avatars, world_with};
use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, PoseVelocity};
use pliant_sim::{
    Controller, GiftCollider, GiftSpec, SpringSpec, TargetOutcome, World, WorldConfig,
};

fn hand(world: &World, id: pliant_sim::AvatarId) -> Vec3 {
    world
        .body_pose(id, HumanoidBone::RightHand)
        .expect("bone has a body")
        .translation
}

/// Largest per-step hand movement over 3 s of the fast arm motion, switching controllers
/// every 0.5 s when `switch` is set.
fn max_hand_step(switch: bool) -> f32 {
    let (mut world, id, skeleton) = world_with(Controller::Pliant, WorldConfig::default());
    let order = [
        Controller::PdWeak,
        Controller::Oneway,
        Controller::Pliant,
        Controller::Oneway,
        Controller::PdStrong,
        Controller::Pliant,
    ];
    let steps = (3.0 / world.dt()).round() as usize;
    let every = steps / order.len();
    let mut last = hand(&world, id);
    let mut max_step = 0.0_f32;
    for step in 0..steps {
        if switch && step % every == every / 2 {
            world
                .set_controller(id, order[step / every])
                .expect("avatar");
        }
        let t = world.time();
        let (pose, velocity) = fast_arm(&skeleton, t);
        world.set_target(id, t, &pose, &velocity);
        world.step();
        let now = hand(&world, id);
        max_step = max_step.max((now - last).length());
        last = now;
    }
    max_step
}

#[test]
fn switching_controllers_mid_motion_does_not_jump() {
    let steady = max_hand_step(false);
    let switching = max_hand_step(true);
    eprintln!("max hand step: steady {steady:.4} m, switching {switching:.4} m");
    // The hand moves up to ~4.6 m/s (3.8 cm per step); a jump would add a pose error of
    // 10+ cm in one step.
    // Measured 1.66× (the tracking sim restarting on each switch into PLIANT moves the hand
    // a little faster for a step); a jump would be several times the steady step.
    assert!(switching <= 1.75 * steady, "{switching} vs {steady}");
}

#[test]
fn bad_targets_are_rejected_or_clamped_counted_and_never_propagate() {
    let (mut world, id, skeleton) = world_with(Controller::Pliant, WorldConfig::default());
    let still = PoseVelocity::default();
    let mut nan = skeleton.rest_pose();
    nan.rotations[HumanoidBone::Head.index()] = Quat::from_xyzw(f32::NAN, 0.0, 0.0, 1.0);
    let mut teleport = skeleton.rest_pose();
    teleport.hips_position += Vec3::new(500.0, 0.0, 0.0);
    let mut fast = PoseVelocity::default();
    fast.angular[HumanoidBone::LeftHand.index()] = Vec3::X * 1e9;
    for step in 0..240 {
        let t = world.time();
        let outcome = match step % 4 {
            0 => world.set_target(id, t, &nan, &still),
            1 => world.set_target(id, t, &teleport, &still),
            2 => world.set_target(id, t, &skeleton.rest_pose(), &fast),
            _ => world.set_target(id, f64::INFINITY, &skeleton.rest_pose(), &still),
        };
        if step % 4 == 0 || step % 4 == 3 {
            assert_eq!(outcome, TargetOutcome::Rejected);
        }
        world.step();
        assert!(world.simulated_pose(id).expect("avatar").is_finite());
    }
    let stats = world.stats();
    assert_eq!(stats.rejected_targets, 120);
    assert!(stats.clamped_targets >= 60, "{stats:?}");
    // Clamped to 15 m/s the hips glide toward the teleport target instead of jumping.
    let hips = world.simulated_pose(id).expect("avatar").hips_position;
    assert!(hips.x < 15.0 * 2.0 + 1.0, "{hips}");
}

#[test]
fn a_blown_up_avatar_is_reset_to_the_input_pose() {
    let (mut world, id, skeleton) = world_with(Controller::PdWeak, WorldConfig::default());
    let rest = skeleton.rest_pose();
    let still = PoseVelocity::default();
    // A 100 t ball at 150 m/s through the chest: no avatar survives that in range.
    world
        .spawn_gift(
            GiftSpec::new(
                GiftCollider::Ball { radius: 0.3 },
                100_000.0,
                Vec3::new(0.0, 1.1, -2.0),
            )
            .with_velocity(Vec3::new(0.0, 0.0, 150.0)),
        )
        .expect("spawn");
    for _ in 0..120 {
        world.set_target(id, world.time(), &rest, &still);
        world.step();
    }
    let stats = world.stats();
    assert!(stats.resets >= 1, "{stats:?}");
    let pose = world.simulated_pose(id).expect("avatar");
    assert!(pose.is_finite());
    assert!((pose.hips_position - rest.hips_position).length() < 0.5);
}

/// Runs a scene with an avatar, gifts and a spring; returns every pose's bits.
fn scene_bits() -> Vec<u32> {
    let (mut world, a, b, skeleton) = two_avatars(WorldConfig::default(), Vec3::new(1.4, 0.9, 0.0));
    world
        .attach_spring(SpringSpec::hand_to_hand(
            a,
            HumanoidBone::LeftHand,
            b,
            HumanoidBone::RightHand,
        ))
        .expect("spring");
    let mut bits = Vec::new();
    for step in 0..240 {
        let t = world.time();
        let (pose, velocity) = fast_arm(&skeleton, t);
        world.set_target(a, t, &pose, &velocity);
        let mut pose_b = skeleton.rest_pose();
        pose_b.hips_position = Vec3::new(1.4, 0.9, 0.0);
        world.set_target(b, t, &pose_b, &PoseVelocity::default());
        if step % 30 == 0 {
            world
                .spawn_gift(
                    GiftSpec::cube(0.15, 3.0, Vec3::new(0.1, 2.5, 0.05))
                        .with_spin(Vec3::new(1.0, 2.0, 3.0)),
                )
                .expect("spawn");
        }
        world.step();
        for id in [a, b] {
            let p = world.simulated_pose(id).expect("avatar");
            bits.extend(p.hips_position.to_array().map(f32::to_bits));
            bits.extend(
                p.rotations
                    .iter()
                    .flat_map(|q| q.to_array().map(f32::to_bits)),
            );
        }
        for g in world.gifts() {
            bits.extend(g.transform.translation.to_array().map(f32::to_bits));
        }
    }
    bits
}

#[test]
fn the_same_inputs_give_bit_identical_outputs() {
    let first = scene_bits();
    let second = scene_bits();
    assert_eq!(first.len(), second.len());
    assert!(first == second, "runs differ");
}

#[test]
fn the_gift_cap_removes_the_oldest_and_lifetimes_expire() {
    let config = WorldConfig {
        max_gifts: 3,
        ..WorldConfig::default()
    };
    let mut world = World::new(config);
    let ids: Vec<_> = (0..5)
        .map(|i| {
            world
                .spawn_gift(GiftSpec::cube(0.1, 1.0, Vec3::new(i as f32, 0.5, 3.0)))
                .expect("spawn")
        })
        .collect();
    let live: Vec<_> = world.gifts().into_iter().map(|g| g.id).collect();
    assert_eq!(live, ids[2..].to_vec(), "oldest removed first");
    assert_eq!(world.stats().capped_gifts, 2);
    world.clear_gifts();
    assert_eq!(world.stats().live_gifts, 0);
    world
        .spawn_gift(GiftSpec::ten_ton_weight(Vec3::new(0.0, 0.5, 3.0)).with_lifetime(0.25))
        .expect("spawn");
    world
        .spawn_gift(
            GiftSpec::cube(0.1, 1.0, Vec3::new(60.0, 0.5, 80.0)).with_velocity(Vec3::Z * 30.0),
        )
        .expect("spawn");
    for _ in 0..(1.0 / world.dt()) as usize {
        world.step();
    }
    assert_eq!(world.stats().live_gifts, 0, "{:?}", world.stats());
    assert!(
        world
            .spawn_gift(GiftSpec::cube(f32::NAN, 1.0, Vec3::ZERO))
            .is_err()
    );
    assert!(
        world
            .spawn_gift(GiftSpec::new(
                GiftCollider::Convex {
                    points: vec![Vec3::ZERO; 4]
                },
                1.0,
                Vec3::Y
            ))
            .is_err()
    );
}

#[test]
fn a_cube_dropped_on_the_head_reports_one_hit_on_the_head() {
    let (mut world, id, skeleton) = world_with(Controller::Pliant, WorldConfig::default());
    let rest = skeleton.rest_pose();
    let top = skeleton.rest_position(HumanoidBone::Head).expect("head") + Vec3::Y * 0.5;
    let gift = world
        .spawn_gift(GiftSpec::cube(0.15, 2.0, top))
        .expect("spawn");
    let mut hits = Vec::new();
    for _ in 0..(0.6 / world.dt()) as usize {
        world.set_target(id, world.time(), &rest, &PoseVelocity::default());
        world.step();
        hits.extend(world.drain_hit_events());
    }
    let first = hits.first().expect("a hit");
    assert_eq!(
        (first.avatar, first.bone, first.gift),
        (id, HumanoidBone::Head, gift)
    );
    assert!(first.impulse > 1.0, "{first:?}");
    assert!(first.direction.y < -0.8, "pushed down: {first:?}");
    let head_hits = hits.iter().filter(|h| h.bone == HumanoidBone::Head).count();
    assert!(
        head_hits <= 2,
        "one touch is one hit, not one per step: {hits:?}"
    );
}

#[test]
fn a_hand_to_hand_spring_pulls_the_hands_together_and_detaches() {
    let at = Vec3::new(1.6, 0.9, 0.0);
    let (mut world, a, b, skeleton) = two_avatars(WorldConfig::default(), at);
    let palm = |world: &World, id, bone| {
        world
            .body_pose(id, bone)
            .expect("bone has a body")
            .transform_point(
                Vec3::X
                    * if bone == HumanoidBone::LeftHand {
                        0.05
                    } else {
                        -0.05
                    },
            )
    };
    let gap = |world: &World| {
        (palm(world, a, HumanoidBone::LeftHand) - palm(world, b, HumanoidBone::RightHand)).length()
    };
    let run = |world: &mut World, seconds: f32| {
        for _ in 0..(seconds / world.dt()) as usize {
            let t = world.time();
            world.set_target(a, t, &skeleton.rest_pose(), &PoseVelocity::default());
            let mut pose_b = skeleton.rest_pose();
            pose_b.hips_position = at;
            world.set_target(b, t, &pose_b, &PoseVelocity::default());
            world.step();
        }
    };
    run(&mut world, 0.1);
    let apart = gap(&world);
    let spring = world
        .attach_spring(SpringSpec::hand_to_hand(
            a,
            HumanoidBone::LeftHand,
            b,
            HumanoidBone::RightHand,
        ))
        .expect("spring");
    run(&mut world, 1.0);
    let joined = gap(&world);
    assert!(world.detach_spring(spring));
    assert!(!world.detach_spring(spring));
    run(&mut world, 2.0);
    let released = gap(&world);
    eprintln!("palm gap: apart {apart:.3}, joined {joined:.3}, released {released:.3}");
    // The spring's pull now reaches the whole body through the mass matrix (momentum is
    // kept), so the arms' PDs and the root resist it and the palms close from 22 to 13 cm
    // instead of touching; the scenes join hands with anchors on the palm surfaces.
    assert!(joined < 0.7 * apart, "the spring pulls the hands together");
    assert!(
        released > 0.8 * apart,
        "after detaching they return to their poses"
    );
    assert_eq!(world.stats().springs, 0);
}
