//! Behaviour of the simulation on the built-in mannequin's ponytail.

use glam::{Mat4, Vec3};

use super::SpringBoneSim;
use super::collider::world_shape;
use crate::{Avatar, HumanoidBone, Pose};

fn mannequin(gravity_power: f32) -> Avatar {
    let mut avatar = Avatar::builtin_default().expect("built-in avatar loads");
    for joint in avatar
        .spring_chains
        .iter_mut()
        .flat_map(|c| c.joints.iter_mut())
    {
        joint.gravity_power = gravity_power;
    }
    avatar
}

fn head_node(avatar: &Avatar) -> usize {
    avatar.humanoid.node(HumanoidBone::Head).expect("head")
}

/// The ponytail tip relative to the head, in the head's frame.
fn tip_in_head(sim: &SpringBoneSim, world: &[Mat4], head: usize) -> Vec3 {
    let tip = *sim.tails_in_world().last().expect("tails");
    world[head].inverse().transform_point3(tip)
}

/// Runs `seconds` of caller frames at `rate` Hz, posing with `pose_at(t)`; calls `each`
/// with the time, the sim and the rewritten matrices after every frame.
fn run(
    avatar: &Avatar,
    sim: &mut SpringBoneSim,
    rate: u32,
    seconds: f32,
    pose_at: impl Fn(f32) -> Pose,
    mut each: impl FnMut(f32, &SpringBoneSim, &[Mat4]),
) {
    let frames = (seconds * rate as f32).round() as u32;
    // Frame 0 starts the clock (the first call only initialises the tails).
    for frame in 0..=frames {
        let t = frame as f32 / rate as f32;
        let mut world = avatar.node_world_matrices(&pose_at(t));
        sim.step(1.0 / rate as f32, &mut world);
        each(t, sim, &world);
    }
}

fn rest(avatar: &Avatar) -> impl Fn(f32) -> Pose + '_ {
    move |_| avatar.skeleton.rest_pose()
}

#[test]
fn chain_at_rest_stays_at_rest() {
    let avatar = mannequin(0.0);
    let mut sim = SpringBoneSim::new(&avatar);
    assert_eq!(sim.joint_count(), 3);
    let mut world = avatar.node_world_matrices(&avatar.skeleton.rest_pose());
    sim.step(0.0, &mut world);
    let start = sim.tails_in_world();
    let mut worst = 0.0_f32;
    run(&avatar, &mut sim, 60, 2.0, rest(&avatar), |_, sim, _| {
        for (a, b) in sim.tails_in_world().iter().zip(&start) {
            worst = worst.max((*a - *b).length());
        }
    });
    assert!(worst < 1e-4, "tails drifted {worst} m at rest");
    // The rewritten matrices equal the rest pose too.
    let rest_world = avatar.node_world_matrices(&avatar.skeleton.rest_pose());
    let mut world = rest_world.clone();
    sim.step(1.0 / 60.0, &mut world);
    for (a, b) in world.iter().zip(&rest_world) {
        assert!(a.abs_diff_eq(*b, 1e-4));
    }
}

/// The body moves 0.3 m along +X in 0.1 s at t = 0.5 s.
fn shove(avatar: &Avatar) -> impl Fn(f32) -> Pose + '_ {
    move |t| {
        let mut pose = avatar.skeleton.rest_pose();
        pose.hips_position.x += 0.3 * ((t - 0.5) / 0.1).clamp(0.0, 1.0);
        pose
    }
}

#[test]
fn moved_root_makes_the_tail_lag_then_settle() {
    let avatar = mannequin(0.0);
    let head = head_node(&avatar);
    let mut sim = SpringBoneSim::new(&avatar);
    let rest_world = avatar.node_world_matrices(&avatar.skeleton.rest_pose());
    let mut w = rest_world.clone();
    sim.step(0.0, &mut w);
    let at_rest = tip_in_head(&sim, &w, head);
    let mut max_lag = 0.0_f32;
    let mut last_unsettled = 0.0_f32;
    run(
        &avatar,
        &mut sim,
        60,
        4.0,
        shove(&avatar),
        |t, sim, world| {
            let deviation = (tip_in_head(sim, world, head) - at_rest).length();
            max_lag = max_lag.max(deviation);
            if deviation > 1e-3 {
                last_unsettled = t;
            }
        },
    );
    eprintln!(
        "ponytail tip: max lag {max_lag:.4} m, settled (< 1 mm) {:.2} s after the shove started",
        last_unsettled - 0.5
    );
    assert!(max_lag > 0.02, "the tail barely lagged: {max_lag} m");
    assert!(last_unsettled > 0.55, "lag vanished too early");
    assert!(last_unsettled < 3.0, "still swinging at {last_unsettled} s");
}

#[test]
fn colliders_push_tails_out() {
    // Gravity pulling the ponytail forward and down into the head and upper back.
    let mut avatar = mannequin(3.0);
    for joint in avatar
        .spring_chains
        .iter_mut()
        .flat_map(|c| c.joints.iter_mut())
    {
        joint.gravity_dir = Vec3::new(0.0, -0.3, 1.0).normalize_or_zero();
    }
    let chain = &avatar.spring_chains[0];
    let hit_radius = chain.joints[0].hit_radius;
    let colliders = avatar.spring_colliders.clone();
    let mut sim = SpringBoneSim::new(&avatar);
    let mut closest = f32::MAX;
    run(
        &avatar,
        &mut sim,
        60,
        2.0,
        rest(&avatar),
        |_, sim, world| {
            for tail in sim.tails_in_world() {
                for collider in &colliders {
                    let shape = world_shape(collider, &world[collider.node]);
                    let clearance = shape.clearance(tail, hit_radius);
                    assert!(
                        clearance > -1e-4,
                        "tail {tail} is {clearance} m inside {shape:?}"
                    );
                    closest = closest.min(clearance);
                }
            }
        },
    );
    assert!(
        closest < 1e-3,
        "no tail touched a collider (closest {closest} m)"
    );

    // Without colliders the same gravity pulls tails inside the head sphere.
    let mut free = avatar.clone();
    free.spring_chains[0].collider_groups.clear();
    let mut sim = SpringBoneSim::new(&free);
    let mut deepest = f32::MAX;
    run(&free, &mut sim, 60, 2.0, rest(&free), |_, sim, world| {
        for tail in sim.tails_in_world() {
            let shape = world_shape(&colliders[0], &world[colliders[0].node]);
            deepest = deepest.min(shape.clearance(tail, hit_radius));
        }
    });
    assert!(
        deepest < -0.01,
        "the test's gravity does not reach the head ({deepest})"
    );
}

/// A smooth sway of the body: 0.2 m amplitude at 0.8 Hz.
fn sway(avatar: &Avatar) -> impl Fn(f32) -> Pose + '_ {
    move |t| {
        let mut pose = avatar.skeleton.rest_pose();
        pose.hips_position.x += 0.2 * (std::f32::consts::TAU * 0.8 * t).sin();
        pose
    }
}

fn tails_after(avatar: &Avatar, rate: u32) -> Vec<Vec3> {
    let mut sim = SpringBoneSim::new(avatar);
    run(avatar, &mut sim, rate, 2.0, sway(avatar), |_, _, _| {});
    sim.tails_in_world()
}

#[test]
fn result_does_not_depend_on_the_callers_frame_rate() {
    let avatar = mannequin(0.15);
    let at_30 = tails_after(&avatar, 30);
    let at_144 = tails_after(&avatar, 144);
    let at_60 = tails_after(&avatar, 60);
    let mut worst = 0.0_f32;
    for ((a, b), c) in at_30.iter().zip(&at_144).zip(&at_60) {
        worst = worst.max((*a - *b).length()).max((*c - *b).length());
    }
    eprintln!("30 / 60 / 144 Hz callers: tails differ by at most {worst:.5} m");
    assert!(worst < 2e-3, "{worst} m apart");
    // The sway does move the tails, so agreement is not trivial.
    let still = {
        let mut sim = SpringBoneSim::new(&avatar);
        run(&avatar, &mut sim, 60, 2.0, rest(&avatar), |_, _, _| {});
        sim.tails_in_world()
    };
    let sway_offset = at_60
        .iter()
        .zip(&still)
        .map(|(a, b)| (*a - *b).length())
        .fold(0.0, f32::max);
    assert!(sway_offset > 0.05);
}

#[test]
fn centre_space_removes_inertia_of_the_centre() {
    let mut avatar = mannequin(0.0);
    let hips = avatar.humanoid.node(HumanoidBone::Hips).expect("hips");
    avatar.spring_chains[0].center = Some(hips);
    let head = head_node(&avatar);
    let mut sim = SpringBoneSim::new(&avatar);
    let mut w = avatar.node_world_matrices(&avatar.skeleton.rest_pose());
    sim.step(0.0, &mut w);
    let at_rest = tip_in_head(&sim, &w, head);
    let mut max_lag = 0.0_f32;
    run(
        &avatar,
        &mut sim,
        60,
        2.0,
        shove(&avatar),
        |_, sim, world| {
            max_lag = max_lag.max((tip_in_head(sim, world, head) - at_rest).length());
        },
    );
    assert!(
        max_lag < 1e-3,
        "moving the centre whipped the chain by {max_lag} m"
    );
}

#[test]
fn a_scaled_avatar_behaves_like_a_scaled_copy() {
    let avatar = mannequin(0.5);
    let scale = Mat4::from_scale(Vec3::splat(2.0));
    let mut plain = SpringBoneSim::new(&avatar);
    let mut scaled = SpringBoneSim::new(&avatar);
    let motion = sway(&avatar);
    for frame in 1..=90 {
        let t = frame as f32 / 60.0;
        let mut world = avatar.node_world_matrices(&motion(t));
        let mut world2: Vec<Mat4> = world.iter().map(|m| scale * *m).collect();
        plain.step(1.0 / 60.0, &mut world);
        scaled.step(1.0 / 60.0, &mut world2);
        for (a, b) in plain.tails_in_world().iter().zip(scaled.tails_in_world()) {
            assert!(
                (*a * 2.0 - b).length() < 1e-4,
                "frame {frame}: {a} ×2 vs {b}"
            );
        }
    }
}

#[test]
fn teleport_resets_instead_of_whipping() {
    let avatar = mannequin(0.0);
    let head = head_node(&avatar);
    let mut sim = SpringBoneSim::new(&avatar);
    let mut pose = avatar.skeleton.rest_pose();
    let mut world = avatar.node_world_matrices(&pose);
    sim.step(1.0 / 60.0, &mut world);
    let at_rest = tip_in_head(&sim, &world, head);
    pose.hips_position.z += 10.0;
    let mut world = avatar.node_world_matrices(&pose);
    sim.step(1.0 / 60.0, &mut world);
    assert!((tip_in_head(&sim, &world, head) - at_rest).length() < 1e-4);
    // An explicit reset after swinging puts the tails back at rest too.
    run(&avatar, &mut sim, 60, 0.7, shove(&avatar), |_, _, _| {});
    sim.reset();
    let mut world = avatar.node_world_matrices(&shove(&avatar)(0.7));
    sim.step(1.0 / 60.0, &mut world);
    assert!((tip_in_head(&sim, &world, head) - at_rest).length() < 1e-4);
}

#[test]
fn bad_input_does_not_panic_or_poison_the_state() {
    let avatar = mannequin(0.15);
    let mut sim = SpringBoneSim::new(&avatar);
    let mut short = vec![Mat4::IDENTITY; 3];
    sim.step(1.0 / 60.0, &mut short);
    assert!(short.iter().all(|m| *m == Mat4::IDENTITY));
    let mut world = avatar.node_world_matrices(&avatar.skeleton.rest_pose());
    for dt in [f32::NAN, -1.0, 0.0, 5.0, f32::INFINITY] {
        sim.step(dt, &mut world);
    }
    assert!(sim.tails_in_world().iter().all(|t| t.is_finite()));
    assert!(world.iter().all(|m| m.is_finite()));
}

#[test]
fn a_fast_caller_sees_motion_every_frame() {
    let avatar = mannequin(0.15);
    let tip_joint = avatar.spring_chains[0].joints[2].node;
    let mut sim = SpringBoneSim::new(&avatar);
    let mut previous: Option<Mat4> = None;
    let mut frozen_frames = 0;
    let mut worst_jump = 0.0_f32;
    run(&avatar, &mut sim, 144, 1.5, sway(&avatar), |t, _, world| {
        let node = world[tip_joint];
        if let Some(p) = previous
            && t > 0.5
        {
            let (_, r0, _) = p.to_scale_rotation_translation();
            let (_, r1, _) = node.to_scale_rotation_translation();
            let turn = r0.angle_between(r1);
            if turn < 1e-6 {
                frozen_frames += 1;
            }
            worst_jump = worst_jump.max(turn);
        }
        previous = Some(node);
    });
    // Without extrapolation 58 of the 144 frames in that second repeat the previous rotation.
    assert!(
        frozen_frames < 5,
        "{frozen_frames} frames without motion at 144 Hz"
    );
    assert!(worst_jump < 0.2, "a frame jumped {worst_jump} rad");
}
