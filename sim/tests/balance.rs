//! The balance layer ([`pliant_sim::Balance`]) at the simulation's level: idle it changes
//! nothing, a light push leaves the paper's root to absorb it, a heavy one makes the body
//! step and come back; and the floor penetration the evaluations read is measured.

mod common;

use common::{avatar_world, fast_arm};
use glam::Vec3;
use pliant_avatar::{HumanoidBone, PoseVelocity};
use pliant_sim::{AvatarConfig, Controller, GiftSpec, WorldConfig};

/// The body poses after `seconds` of the fast arm motion, with and without the balance.
fn arm_motion_poses(balance: bool) -> Vec<(HumanoidBone, pliant_avatar::RigidTransform)> {
    let mut config = AvatarConfig {
        controller: Controller::Pliant,
        ..AvatarConfig::default()
    };
    if !balance {
        config.sim.balance = None;
    }
    let (mut world, id, skeleton) = avatar_world(config, WorldConfig::default());
    for _ in 0..240 {
        let due = world.time() + f64::from(world.dt());
        let (pose, velocity) = fast_arm(&skeleton, due);
        world.set_target(id, due, &pose, &velocity);
        world.step();
    }
    world.body_poses(id).expect("avatar")
}

#[test]
fn an_idle_balance_changes_nothing() {
    let with = arm_motion_poses(true);
    let without = arm_motion_poses(false);
    assert_eq!(
        with, without,
        "free of pushes the goal is the input, bit for bit"
    );
}

/// Throws a cube of `mass` kg at 4 m/s into the chest of the rest pose from the front;
/// returns (steps taken, farthest the hips went, whether the layer was ever active, and
/// whether it is idle again at the end).
fn push(mass: f32) -> (u64, f32, bool, bool) {
    let (mut world, id, skeleton) = avatar_world(
        AvatarConfig {
            controller: Controller::Pliant,
            ..AvatarConfig::default()
        },
        WorldConfig::default(),
    );
    let rest = skeleton.rest_pose();
    let still = PoseVelocity::default();
    for _ in 0..60 {
        world.set_live_target(id, &rest, &still);
        world.step();
    }
    let chest = world
        .body_pose(id, HumanoidBone::Chest)
        .expect("chest")
        .translation;
    let hips_rest = world
        .body_pose(id, HumanoidBone::Hips)
        .expect("hips")
        .translation;
    world
        .spawn_gift(
            GiftSpec::cube(0.25, mass, chest + Vec3::new(0.0, 0.05, 0.45))
                .with_velocity(Vec3::new(0.0, 0.0, -4.0)),
        )
        .expect("spawn");
    let (mut farthest, mut ever_active) = (0.0_f32, false);
    for _ in 0..(4.0 / world.dt()) as usize {
        world.set_live_target(id, &rest, &still);
        world.step();
        let hips = world
            .body_pose(id, HumanoidBone::Hips)
            .expect("hips")
            .translation;
        farthest = farthest.max((hips - hips_rest).length());
        let status = world.balance_status(id).expect("avatar").expect("balance");
        ever_active |= status.active;
    }
    let status = world.balance_status(id).expect("avatar").expect("balance");
    assert_eq!(world.stats().resets, 0);
    (status.steps, farthest, ever_active, !status.active)
}

#[test]
fn a_light_push_is_the_papers_and_a_heavy_one_makes_the_body_step_and_come_back() {
    let (steps, farthest, active, _) = push(1.0);
    eprintln!("1 kg: {steps} steps, hips {farthest:.4} m, active {active}");
    assert_eq!(steps, 0);
    assert!(!active, "a light push does not wake the balance");
    assert!(farthest < 0.01);
    let (steps, farthest, active, idle) = push(30.0);
    eprintln!("30 kg: {steps} steps, hips {farthest:.4} m, idle at the end {idle}");
    assert!(active && steps >= 1, "a heavy push makes the body step");
    assert!(farthest > 0.05, "the compliant root yields: {farthest}");
    assert!(idle, "the body comes back and the layer lets go");
}

#[test]
fn the_floor_penetration_is_measured_at_the_bodies_present_poses() {
    let depth = |sink: f32| {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let start = skeleton.rest_pose().hips_position - Vec3::new(0.0, sink, 0.0);
        let (mut world, id, _) = avatar_world(
            AvatarConfig {
                // Dynamic: rapier pairs no kinematic body with the fixed floor.
                controller: Controller::PdWeak,
                start_hips_position: Some(start),
                ..AvatarConfig::default()
            },
            WorldConfig::default(),
        );
        let mut pose = skeleton.rest_pose();
        pose.hips_position = start;
        world.set_target(id, 0.0, &pose, &PoseVelocity::default());
        world.step();
        world.max_scene_penetration(id)
    };
    let (standing, sunk) = (depth(0.0), depth(0.05));
    eprintln!("standing {standing:.4} m, sunk 5 cm {sunk:.4} m");
    assert!(standing < 0.005);
    assert!(sunk > 0.02, "a body 5 cm into the floor: {sunk}");
}
