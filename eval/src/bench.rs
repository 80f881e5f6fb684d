//! `pliant bench sim [--json]`: whole-scene physics numbers: the dual step of one default
//! avatar under PLIANT during a scripted 10 s arm motion (no objects, the balance layer off
//! so the number keeps its meaning), the same dual step while the balance layer holds the
//! avatar after a heavy push, beside the balance-off step under the same push (the two
//! alternate in one run, so their ratio is fair), and the real-time factor of a 2-avatar +
//! 100-gift scene. Single thread, wall-clock timing of each step, medians. (Criterion
//! micro-benches of the same step live in `sim/benches/`.)

use std::fmt;
use std::time::Instant;

use glam::Vec3;
use pliant_avatar::{HumanoidBone, Pose, PoseVelocity, Skeleton, mannequin};
use pliant_ik::motions::arm_swing;
use pliant_sim::{
    AvatarConfig, Balance, Controller, GiftCollider, GiftSpec, SimConfig, World, WorldConfig,
};
use serde::{Deserialize, Serialize};

use crate::avatar_ref::EvalAvatar;
use crate::body::aim_point;
use crate::error::EvalError;
use crate::warmup;

/// The bones whose body centre the push aims at (the first the avatar has).
const PUSH_AIM: [HumanoidBone; 3] = [
    HumanoidBone::UpperChest,
    HumanoidBone::Chest,
    HumanoidBone::Spine,
];
/// Free flight before the push's cube reaches the body, m.
const PUSH_GAP_M: f32 = 0.05;
/// Seconds the avatar stands still before the push.
const PUSH_WARM_UP_S: f64 = 0.5;

/// What to run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BenchOptions {
    /// Simulated seconds of the single-avatar arm motion.
    pub dual_seconds: f32,
    /// Simulated seconds of the 2-avatar + 100-gift scene.
    pub scene2_seconds: f32,
    /// Gifts in the second scene.
    pub scene2_gifts: usize,
    /// Pushes with the balance on, each beside one with it off (which runs first
    /// alternates).
    pub pushes: usize,
    /// Simulated seconds after each push's launch.
    pub push_seconds: f32,
    /// Mass of the push's cube, kg.
    pub push_mass_kg: f32,
    /// Edge of the push's cube, m.
    pub push_edge_m: f32,
    /// Speed of the push's cube, m/s (from the front, into the chest).
    pub push_speed_m_s: f32,
    /// World settings (rate, solver iterations).
    pub world: WorldConfig,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            dual_seconds: 10.0,
            scene2_seconds: 5.0,
            scene2_gifts: 100,
            pushes: 6,
            push_seconds: 3.0,
            push_mass_kg: 40.0,
            push_edge_m: 0.3,
            push_speed_m_s: 4.0,
            world: WorldConfig::default(),
        }
    }
}

/// The measured numbers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BenchReport {
    /// Median wall time of one physics step of the whole dual sim (tracking + main), µs.
    pub dual_step_us: f64,
    /// 90th percentile of the same, µs.
    pub dual_step_p90_us: f64,
    /// Median wall time of one dual step of the same avatar while its balance layer holds
    /// it after a heavy push ([`BenchOptions::push_mass_kg`] into the chest), µs; only the
    /// steps after which the layer is active count. 0 when it never woke.
    pub dual_step_balance_us: f64,
    /// The reference: median wall time of the same steps (same push, same step numbers
    /// after the launch) with the balance off, µs.
    pub dual_step_pushed_us: f64,
    /// `dual_step_balance_us / dual_step_pushed_us`: what holding the balance costs per
    /// step (0 when either is missing).
    pub dual_step_balance_ratio: f64,
    /// Steps per push the balance layer was active (what the balance median is over).
    pub balance_active_steps: usize,
    /// Footsteps per push.
    pub balance_footsteps: u64,
    /// Pushes timed each way.
    pub pushes: usize,
    /// Resets (a blown-up body put back) in all pushes together, both ways; should be 0.
    pub push_resets: u64,
    /// The fixed physics rate, Hz.
    pub rate_hz: f32,
    /// Simulated seconds per wall second of the 2-avatar + gifts scene.
    pub scene2_realtime_factor: f64,
    /// Median wall time of one step of that scene, µs.
    pub scene2_step_us: f64,
    /// Gifts alive at the end of the scene.
    pub scene2_live_gifts: usize,
    /// Rigid bodies per avatar.
    pub bodies_per_avatar: usize,
    /// PGS iterations of the main world (the tracking sim is solved exactly).
    pub main_pgs_iterations: usize,
}

fn median_and_p90(mut v: Vec<f64>) -> (f64, f64) {
    if v.is_empty() {
        return (0.0, 0.0);
    }
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((v.len() - 1) as f64 * q).round() as usize];
    (at(0.5), at(0.9))
}

/// One push's timings: every step's wall time after the launch and whether the balance
/// was active after it, the footsteps taken and the resets.
struct PushRun {
    step_us: Vec<f64>,
    active: Vec<bool>,
    footsteps: u64,
    resets: u64,
}

/// The avatar standing still in the IK's neutral stance for [`PUSH_WARM_UP_S`], then the
/// push's cube thrown into its chest from the front; every step after the launch timed.
fn push_run(
    options: &BenchOptions,
    skeleton: &Skeleton,
    pose: &Pose,
    balance: Option<Balance>,
) -> Result<PushRun, EvalError> {
    let sim = SimConfig {
        balance,
        ..SimConfig::default()
    };
    let (mut world, id, _) = warmup::lone_avatar(
        &options.world,
        EvalAvatar::new(skeleton, None),
        &sim,
        sim.k_stiff,
        (pose, Controller::Pliant),
        PUSH_WARM_UP_S,
    )?;
    let (_, aim) = aim_point(&world, id, &PUSH_AIM)?;
    // Start in front of whatever sticks out furthest (the hands), flying along −Z.
    let reach = world
        .body_poses(id)?
        .iter()
        .map(|(_, t)| t.translation.z - aim.z)
        .fold(0.0_f32, f32::max);
    let distance = reach + 0.1 + 0.5 * options.push_edge_m + PUSH_GAP_M;
    let speed = options.push_speed_m_s.max(0.1);
    let flight_s = distance / speed;
    let launch = aim + Vec3::Z * distance;
    // Aimed so that gravity brings it in at the chest's height.
    let velocity = (aim - launch - 0.5 * options.world.gravity * flight_s * flight_s) / flight_s;
    world.spawn_gift(
        GiftSpec::cube(options.push_edge_m, options.push_mass_kg, launch)
            .with_velocity(velocity)
            .with_material(0.5, 0.0),
    )?;
    let resets_before = world.stats().resets;
    let steps_before = world.balance_status(id)?.map_or(0, |s| s.steps);
    let still = PoseVelocity::default();
    let steps = warmup::steps_for(&world, f64::from(options.push_seconds));
    let mut run = PushRun {
        step_us: Vec::with_capacity(steps),
        active: Vec::with_capacity(steps),
        footsteps: 0,
        resets: 0,
    };
    for _ in 0..steps {
        world.set_live_target(id, pose, &still);
        let start = Instant::now();
        world.step();
        run.step_us.push(start.elapsed().as_secs_f64() * 1e6);
        run.active
            .push(world.balance_status(id)?.is_some_and(|s| s.active));
    }
    run.footsteps = world.balance_status(id)?.map_or(0, |s| s.steps) - steps_before;
    run.resets = world.stats().resets - resets_before;
    Ok(run)
}

/// The balance's numbers: [`BenchOptions::pushes`] pushes with the balance on and as many
/// with it off, alternating which runs first; the balance-off run times the steps the
/// balance was active in the nearest balance-on run.
struct PushNumbers {
    balance_us: f64,
    pushed_us: f64,
    active_steps: usize,
    footsteps: u64,
    pushes: usize,
    resets: u64,
}

fn push_numbers(options: &BenchOptions, skeleton: &Skeleton) -> PushNumbers {
    let pose = warmup::neutral_stance(skeleton);
    let mut numbers = PushNumbers {
        balance_us: 0.0,
        pushed_us: 0.0,
        active_steps: 0,
        footsteps: 0,
        pushes: 0,
        resets: 0,
    };
    let (mut with, mut without) = (Vec::new(), Vec::new());
    let mut mask: Option<Vec<bool>> = None;
    for round in 0..options.pushes {
        let on = || push_run(options, skeleton, &pose, Some(Balance::default())).ok();
        let off = || push_run(options, skeleton, &pose, None).ok();
        // Odd rounds run the balance-off push first, timed on the last round's active steps.
        let off_first = round % 2 == 1 && mask.is_some();
        let (on_run, off_run) = if off_first {
            let off_run = off();
            (on(), off_run)
        } else {
            let on_run = on();
            (on_run, off())
        };
        let (Some(on_run), Some(off_run)) = (on_run, off_run) else {
            continue;
        };
        let used = match mask.take() {
            Some(last) if off_first => last,
            _ => on_run.active.clone(),
        };
        let pick = |run: &PushRun, mask: &[bool]| {
            run.step_us
                .iter()
                .zip(mask)
                .filter(|(_, active)| **active)
                .map(|(us, _)| *us)
                .collect::<Vec<f64>>()
        };
        with.extend(pick(&on_run, &on_run.active));
        without.extend(pick(&off_run, &used));
        numbers.active_steps = on_run.active.iter().filter(|a| **a).count();
        numbers.footsteps = on_run.footsteps;
        numbers.resets += on_run.resets + off_run.resets;
        numbers.pushes += 1;
        mask = Some(on_run.active);
    }
    numbers.balance_us = median_and_p90(with).0;
    numbers.pushed_us = median_and_p90(without).0;
    numbers
}

/// Runs both scenes and the pushes, and reports.
pub fn run(options: &BenchOptions) -> BenchReport {
    let skeleton = mannequin::skeleton();
    // Scene 1: one PLIANT avatar, arm motion, no objects, the balance off (the number
    // means what it meant before the balance layer).
    let mut world = World::new(options.world.clone());
    let mut bodies = 0;
    let mut dual = Vec::new();
    let config = AvatarConfig {
        sim: SimConfig {
            balance: None,
            ..SimConfig::default()
        },
        ..AvatarConfig::default()
    };
    if let Ok(id) = world.add_avatar(&skeleton, None, config) {
        bodies = world.body_poses(id).map(|b| b.len()).unwrap_or(0);
        let steps = (f64::from(options.dual_seconds) / f64::from(world.dt())).ceil() as usize;
        dual.reserve(steps);
        for _ in 0..steps {
            let t = world.time();
            let (pose, velocity) = arm_swing(&skeleton, t);
            world.set_target(id, t, &pose, &velocity);
            let start = Instant::now();
            world.step();
            dual.push(start.elapsed().as_secs_f64() * 1e6);
        }
    }
    let (dual_step_us, dual_step_p90_us) = median_and_p90(dual);
    let push = push_numbers(options, &skeleton);

    // Scene 2: two avatars facing each other, gifts rained on them.
    let mut world = World::new(options.world.clone());
    let mut ids = Vec::new();
    for (x, controller) in [(-0.6_f32, Controller::Pliant), (0.6, Controller::Pliant)] {
        let config = AvatarConfig {
            controller,
            start_hips_position: skeleton
                .rest_position(HumanoidBone::Hips)
                .map(|h| h + Vec3::new(x, 0.0, 0.0)),
            ..AvatarConfig::default()
        };
        if let Ok(id) = world.add_avatar(&skeleton, None, config) {
            ids.push((id, x));
        }
    }
    let steps = (f64::from(options.scene2_seconds) / f64::from(world.dt())).ceil() as usize;
    let spawn_every = (steps / options.scene2_gifts.max(1)).max(1);
    let mut rng = 0x2545_f491_4f6c_dd1d_u64;
    let mut scene = Vec::with_capacity(steps);
    let wall = Instant::now();
    for step in 0..steps {
        let t = world.time();
        for &(id, x) in &ids {
            let (mut pose, velocity) = arm_swing(&skeleton, t);
            pose.hips_position.x += x;
            world.set_target(id, t, &pose, &velocity);
        }
        if step % spawn_every == 0 && world.stats().live_gifts < options.scene2_gifts {
            let r = |rng: &mut u64| {
                *rng ^= *rng << 13;
                *rng ^= *rng >> 7;
                *rng ^= *rng << 17;
                (*rng >> 40) as f32 / (1u64 << 24) as f32
            };
            let position = Vec3::new(
                r(&mut rng) * 2.0 - 1.0,
                2.0 + r(&mut rng),
                r(&mut rng) - 0.5,
            );
            let shape = if r(&mut rng) < 0.5 {
                GiftCollider::Box {
                    half_extents: Vec3::splat(0.05 + 0.1 * r(&mut rng)),
                }
            } else {
                GiftCollider::Ball {
                    radius: 0.05 + 0.1 * r(&mut rng),
                }
            };
            let spec = GiftSpec::new(shape, 0.5 + 5.0 * r(&mut rng), position)
                .with_velocity(Vec3::new(0.0, -2.0, 0.0));
            let _ = world.spawn_gift(spec);
        }
        let start = Instant::now();
        world.step();
        scene.push(start.elapsed().as_secs_f64() * 1e6);
    }
    let elapsed = wall.elapsed().as_secs_f64();
    let simulated = steps as f64 * f64::from(world.dt());
    let (scene2_step_us, _) = median_and_p90(scene);
    BenchReport {
        dual_step_us,
        dual_step_p90_us,
        dual_step_balance_us: push.balance_us,
        dual_step_pushed_us: push.pushed_us,
        dual_step_balance_ratio: if push.balance_us > 0.0 && push.pushed_us > 0.0 {
            push.balance_us / push.pushed_us
        } else {
            0.0
        },
        balance_active_steps: push.active_steps,
        balance_footsteps: push.footsteps,
        pushes: push.pushes,
        push_resets: push.resets,
        rate_hz: 1.0 / world.dt(),
        scene2_realtime_factor: if elapsed > 0.0 {
            simulated / elapsed
        } else {
            0.0
        },
        scene2_step_us,
        scene2_live_gifts: world.stats().live_gifts,
        bodies_per_avatar: bodies,
        main_pgs_iterations: options.world.main_pgs_iterations,
    }
}

impl fmt::Display for BenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "dual step (tracking + main), default avatar, arm motion, balance off: \
             {:.1} µs median, {:.1} µs p90 ({} bodies, {:.0} Hz, {} PGS iterations)",
            self.dual_step_us,
            self.dual_step_p90_us,
            self.bodies_per_avatar,
            self.rate_hz,
            self.main_pgs_iterations
        )?;
        writeln!(
            f,
            "dual step while the balance holds a pushed avatar: {:.1} µs median, against \
             {:.1} µs on the same steps with the balance off ({:.2}×; {} pushes each way, \
             {} active steps and {} footsteps per push, {} resets)",
            self.dual_step_balance_us,
            self.dual_step_pushed_us,
            self.dual_step_balance_ratio,
            self.pushes,
            self.balance_active_steps,
            self.balance_footsteps,
            self.push_resets
        )?;
        write!(
            f,
            "2 avatars + gifts: {:.1}× real time, {:.1} µs per step, {} gifts alive at the end",
            self.scene2_realtime_factor, self.scene2_step_us, self.scene2_live_gifts
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_balance_is_timed_only_while_it_holds_and_beside_the_same_push_without_it() {
        let options = BenchOptions {
            dual_seconds: 0.2,
            scene2_seconds: 0.2,
            scene2_gifts: 4,
            pushes: 2,
            push_seconds: 1.5,
            ..BenchOptions::default()
        };
        let report = run(&options);
        assert!(report.dual_step_us > 0.0, "{report:?}");
        assert_eq!(report.pushes, 2, "{report:?}");
        assert!(
            report.balance_active_steps > 0,
            "a 40 kg push wakes the balance: {report:?}"
        );
        let push_steps = warmup::steps_for(&World::new(options.world.clone()), 1.5);
        assert!(report.balance_active_steps <= push_steps, "{report:?}");
        assert!(report.dual_step_balance_us > 0.0 && report.dual_step_pushed_us > 0.0);
        let ratio = report.dual_step_balance_us / report.dual_step_pushed_us;
        assert!((report.dual_step_balance_ratio - ratio).abs() < 1e-12);
        let text = report.to_string();
        assert!(text.contains("balance holds"), "{text}");
        let json = serde_json::to_value(&report).expect("serialises");
        for key in [
            "dual_step_us",
            "dual_step_balance_us",
            "dual_step_balance_ratio",
        ] {
            assert!(
                json.get(key).is_some_and(serde_json::Value::is_number),
                "{key}"
            );
        }
    }
}
