//! One hit run: warm up in the static pose, launch the cube, record every physics step.

use glam::Vec3;
use pliant_avatar::{HumanoidBone, PoseVelocity};
use pliant_sim::body::PartShape;
use pliant_sim::{Controller, GiftSpec};

use super::{HitOptions, HitRun};
use crate::body::{bone_pose, first_hit, shape_centre};
use crate::error::EvalError;
use crate::warmup;

/// Head displacement below which the head counts as recovered, m.
const RECOVERED_M: f64 = 0.02;
/// Seconds after the impact at which the residual displacement is read.
const RESIDUAL_AFTER_S: f64 = 1.5;
/// Seconds after the impact in which the cube's rebound is looked for.
const REBOUND_WINDOW_S: f64 = 0.5;
/// Free flight before the cube reaches the surface, m.
const LAUNCH_GAP_M: f32 = 0.05;

/// One physics step of a hit run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HitSample {
    /// Seconds since the launch.
    pub t: f64,
    /// Head (body centre) displacement from the input pose, m.
    pub head_disp_m: f64,
    /// The cube's velocity along the flight direction, m/s (NaN once it despawned).
    pub cube_v_along_m_s: f64,
}

/// A recorded run and its summary.
pub struct HitTrace {
    /// Every step.
    pub samples: Vec<HitSample>,
    /// The numbers.
    pub summary: HitRun,
}

/// How far a shape reaches from its centre along `direction` (bone frame ≈ world at rest).
fn shape_extent(shape: &PartShape, direction: Vec3) -> f32 {
    match *shape {
        PartShape::RoundCone {
            a,
            b,
            radius_a,
            radius_b,
        } => 0.5 * (b - a).dot(direction).abs() + radius_a.max(radius_b),
        PartShape::Ellipsoid { radii, .. } => (radii * direction).length(),
        PartShape::Box { half_extents, .. } => (half_extents * direction).abs().element_sum(),
    }
}

/// Runs one method × mass × k_stiff.
pub fn record(
    options: &HitOptions<'_>,
    method: Controller,
    mass_kg: f32,
    k_stiff: f32,
) -> Result<HitTrace, EvalError> {
    let skeleton = options.avatar.skeleton;
    let pose = warmup::neutral_stance(skeleton);
    let (mut world, id, _) = warmup::lone_avatar(
        &options.world,
        options.avatar,
        &options.sim,
        k_stiff,
        (&pose, method),
        options.warm_up_s,
    )?;
    let shapes = world.body_shapes(id)?;
    let shape_of = |bone| shapes.iter().find(|(b, _)| *b == bone).map(|(_, s)| *s);
    let head_shape =
        shape_of(HumanoidBone::Head).ok_or(EvalError::MissingBone(HumanoidBone::Head))?;
    let head_centre = shape_centre(&head_shape);
    let input_world = skeleton.world_transforms(&pose);
    let input_head = input_world[HumanoidBone::Head.index()].transform_point(head_centre);
    let (aim_bone, aim_shape) = options
        .target
        .bones()
        .iter()
        .find_map(|&b| shape_of(b).map(|s| (b, s)))
        .ok_or(EvalError::MissingBone(options.target.bones()[0]))?;
    let direction = options.target.direction();
    let aim = bone_pose(&world, id, aim_bone)?.transform_point(shape_centre(&aim_shape));
    let half_edge = 0.5 * options.cube_edge_m;
    let launch = aim - direction * (shape_extent(&aim_shape, direction) + half_edge + LAUNCH_GAP_M);
    let _ = world.drain_hit_events();
    let gift = world.spawn_gift(
        GiftSpec::cube(options.cube_edge_m, mass_kg, launch)
            .with_velocity(direction * options.speed_m_s)
            .with_material(0.5, 0.5),
    )?;
    let still = PoseVelocity::default();
    let launched_at = world.time();
    let steps = warmup::steps_for(&world, options.duration_s);
    let mut samples = Vec::with_capacity(steps);
    let mut impact: Option<(f64, HumanoidBone)> = None;
    for _ in 0..steps {
        world.set_live_target(id, &pose, &still);
        world.step();
        let since = world.time() - launched_at;
        if impact.is_none() {
            impact = first_hit(&mut world, id, gift, launched_at);
        }
        let head = bone_pose(&world, id, HumanoidBone::Head)?.transform_point(head_centre);
        let cube_v = world
            .gifts()
            .into_iter()
            .find(|g| g.id == gift)
            .map_or(f64::NAN, |g| f64::from(g.linear_velocity.dot(direction)));
        samples.push(HitSample {
            t: since,
            head_disp_m: f64::from((head - input_head).length()),
            cube_v_along_m_s: cube_v,
        });
    }
    let mut summary = summarize(&samples, impact, method, mass_kg, k_stiff);
    summary.resets = world.stats().resets;
    Ok(HitTrace { samples, summary })
}

/// The run's numbers from its samples; times are counted from the impact (from the launch
/// if the cube missed).
fn summarize(
    samples: &[HitSample],
    impact: Option<(f64, HumanoidBone)>,
    method: Controller,
    mass_kg: f32,
    k_stiff: f32,
) -> HitRun {
    let t_impact = impact.map_or(0.0, |(t, _)| t);
    let (peak_at, peak) = samples.iter().fold((0.0, 0.0_f64), |m, s| {
        if s.head_disp_m > m.1 {
            (s.t, s.head_disp_m)
        } else {
            m
        }
    });
    let after: Vec<&HitSample> = samples.iter().filter(|s| s.t >= t_impact).collect();
    let recover_s = match after.iter().rposition(|s| s.head_disp_m >= RECOVERED_M) {
        None => Some(0.0),
        Some(last) => after.get(last + 1).map(|s| (s.t - t_impact).max(0.0)),
    };
    let residual_at = t_impact + RESIDUAL_AFTER_S;
    let disp_after_1_5s_m = samples
        .iter()
        .find(|s| s.t >= residual_at - 1e-9)
        .map(|s| s.head_disp_m);
    let object_rebound_m_s = samples
        .iter()
        .filter(|s| s.t >= t_impact && s.t <= t_impact + REBOUND_WINDOW_S)
        .filter(|s| s.cube_v_along_m_s.is_finite())
        .map(|s| -s.cube_v_along_m_s)
        .fold(f64::NEG_INFINITY, f64::max);
    HitRun {
        method,
        mass_kg,
        k_stiff,
        head_peak_disp_m: peak,
        peak_after_s: peak_at - t_impact,
        recover_s,
        disp_after_1_5s_m,
        object_rebound_m_s: if object_rebound_m_s.is_finite() {
            object_rebound_m_s
        } else {
            0.0
        },
        impact_s: impact.map(|(t, _)| t),
        impact_bone: impact.map(|(_, b)| b),
        resets: 0,
        finite: samples.iter().all(|s| s.head_disp_m.is_finite()),
    }
}
