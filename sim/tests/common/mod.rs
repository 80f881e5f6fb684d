//! Shared scripted motions and measurements for the sim integration tests.
#![allow(dead_code, reason = "each test binary uses a different subset")]

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, PoseVelocity, Skeleton, mannequin};
use pliant_sim::{AvatarConfig, AvatarId, Controller, World, WorldConfig};

/// A fast joint-space arm motion: the right shoulder swings ±1 rad about the body's forward
/// axis at 1.5 Hz (peak 9.4 rad/s, hand ≈ 4.6 m/s) while the elbow flexes 0..1.6 rad, with
/// exact angular velocities.
pub fn fast_arm(skeleton: &Skeleton, t: f64) -> (Pose, PoseVelocity) {
    let w = std::f64::consts::TAU * 1.5;
    let (s, c) = ((w * t).sin() as f32, (w * t).cos() as f32);
    let shoulder = 1.0 * s;
    let shoulder_rate = 1.0 * w as f32 * c;
    let elbow = 0.8 * (1.0 - c);
    let elbow_rate = 0.8 * w as f32 * s;
    let mut pose = skeleton.rest_pose();
    let mut velocity = PoseVelocity::default();
    pose.set_rotation(HumanoidBone::RightUpperArm, Quat::from_rotation_z(shoulder));
    velocity.angular[HumanoidBone::RightUpperArm.index()] = Vec3::Z * shoulder_rate;
    pose.set_rotation(HumanoidBone::RightLowerArm, Quat::from_rotation_y(-elbow));
    velocity.angular[HumanoidBone::RightLowerArm.index()] = Vec3::Y * -elbow_rate;
    (pose, velocity)
}

/// Rotation-angle error of every simulated joint between two poses, rad.
pub fn joint_errors(world: &World, id: AvatarId, a: &Pose, b: &Pose) -> Vec<f32> {
    world
        .body_poses(id)
        .expect("avatar")
        .iter()
        .map(|(bone, _)| a.rotation(*bone).angle_between(b.rotation(*bone)))
        .collect()
}

/// A world with the mannequin at rest under `controller`.
pub fn world_with(controller: Controller, config: WorldConfig) -> (World, AvatarId, Skeleton) {
    avatar_world(
        AvatarConfig {
            controller,
            ..AvatarConfig::default()
        },
        config,
    )
}

/// A world with the mannequin added with `avatar`.
pub fn avatar_world(avatar: AvatarConfig, config: WorldConfig) -> (World, AvatarId, Skeleton) {
    let skeleton = mannequin::skeleton();
    let mut world = World::new(config);
    let id = world
        .add_avatar(&skeleton, None, avatar)
        .expect("add avatar");
    (world, id, skeleton)
}

/// Runs `motion` for `seconds` with the target for each step's end given before it;
/// returns the rms joint error over all simulated joints and steps.
pub fn rms_tracking_error(
    controller: Controller,
    seconds: f64,
    motion: impl Fn(&Skeleton, f64) -> (Pose, PoseVelocity),
) -> f32 {
    let (mut world, id, skeleton) = world_with(controller, WorldConfig::default());
    let steps = (seconds / f64::from(world.dt())).round() as usize;
    let (mut sum, mut n) = (0.0_f64, 0usize);
    for _ in 0..steps {
        // The sample for the step's end, before the step: what the body should reach (the
        // simulation's tracking, not the input's latency, is measured).
        let due = world.time() + f64::from(world.dt());
        let (pose, velocity) = motion(&skeleton, due);
        world.set_target(id, due, &pose, &velocity);
        world.step();
        let (reached, _) = motion(&skeleton, world.time());
        let simulated = world.simulated_pose(id).expect("avatar");
        for e in joint_errors(&world, id, &simulated, &reached) {
            sum += f64::from(e * e);
            n += 1;
        }
    }
    (sum / n.max(1) as f64).sqrt() as f32
}

/// A world with two mannequins at rest (default controller), the second with its hips at
/// `second_hips`.
pub fn two_avatars(
    config: WorldConfig,
    second_hips: Vec3,
) -> (World, AvatarId, AvatarId, Skeleton) {
    let skeleton = mannequin::skeleton();
    let mut world = World::new(config);
    let a = world
        .add_avatar(&skeleton, None, AvatarConfig::default())
        .expect("a");
    let b = world
        .add_avatar(
            &skeleton,
            None,
            AvatarConfig {
                start_hips_position: Some(second_hips),
                ..AvatarConfig::default()
            },
        )
        .expect("b");
    (world, a, b, skeleton)
}
