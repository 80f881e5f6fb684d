//! `pliant bench sim [--json]`: whole-scene physics numbers: the dual step of one default
//! avatar under PLIANT during a scripted 10 s arm motion (no objects), and the real-time
//! factor of a 2-avatar + 100-gift scene. Single thread, wall-clock timing of each step.
//! (Criterion micro-benches of the same step live in `sim/benches/`.)

use std::time::Instant;

use glam::Vec3;
use pliant_avatar::{HumanoidBone, mannequin};
use pliant_ik::motions::arm_swing;
use pliant_sim::{AvatarConfig, Controller, GiftCollider, GiftSpec, World, WorldConfig};
use serde::{Deserialize, Serialize};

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
    /// World settings (rate, solver iterations).
    pub world: WorldConfig,
}

impl Default for BenchOptions {
    fn default() -> Self {
        Self {
            dual_seconds: 10.0,
            scene2_seconds: 5.0,
            scene2_gifts: 100,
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

/// Runs both scenes and reports.
pub fn run(options: &BenchOptions) -> BenchReport {
    let skeleton = mannequin::skeleton();
    // Scene 1: one PLIANT avatar, arm motion, no objects.
    let mut world = World::new(options.world.clone());
    let mut bodies = 0;
    let mut dual = Vec::new();
    if let Ok(id) = world.add_avatar(&skeleton, None, AvatarConfig::default()) {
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
