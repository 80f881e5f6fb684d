//! One push: warm up in the static stance, throw the cube, record every physics step.

use glam::Vec3;
use pliant_avatar::{HumanoidBone, PoseVelocity};
use pliant_sim::GiftSpec;

use super::{BalanceOptions, BalanceRun, PushDirection};
use crate::body::{aim_point, bone_pose, first_hit};
use crate::error::EvalError;
use crate::warmup;

/// The root counts as back within this distance of the tracked root, m.
const BACK_WITHIN_M: f64 = 0.02;
/// Seconds after the impact the cube is taken away, before it reaches the floor: what is
/// measured is the push and the recovery, not a 40 kg block lying against a foot (which
/// pushes that foot for as long as it lies there, and with which the balance does not
/// step).
const CUBE_KEPT_S: f64 = 0.3;
/// Free flight before the cube reaches the body, m.
const LAUNCH_GAP_M: f32 = 0.05;
/// The bones whose body centre is aimed at (the first the avatar has).
const AIM: [HumanoidBone; 3] = [
    HumanoidBone::UpperChest,
    HumanoidBone::Chest,
    HumanoidBone::Spine,
];

/// One physics step of a push.
#[derive(Clone, Debug, PartialEq)]
pub struct BalanceSample {
    /// Seconds since the launch.
    pub t: f64,
    /// The main body's hips joint from the tracked root, m.
    pub root_disp_m: f64,
    /// Head height over the standing head height.
    pub head_height_ratio: f64,
    /// Hips height over the standing hips height.
    pub hips_height_ratio: f64,
    /// Each foot's joint (ankle), world (left, right).
    pub feet: [Vec3; 2],
    /// Whether each foot stands: not swinging in a step (left, right).
    pub planted: [bool; 2],
    /// Where the balance layer holds each foot's joint (its input place while idle).
    pub goals: [Vec3; 2],
    /// Whether the balance layer holds the body.
    pub active: bool,
    /// Deepest interpenetration into the floor, m.
    pub floor_penetration_m: f64,
    /// Every simulated bone's joint, world (for the contact sheet).
    pub joints: Vec<(HumanoidBone, Vec3)>,
    /// The cube's centre, when it is still there.
    pub cube: Option<Vec3>,
}

/// A recorded push and its numbers.
pub struct BalanceTrace {
    /// Every step.
    pub samples: Vec<BalanceSample>,
    /// The numbers.
    pub summary: BalanceRun,
    /// The simulated bones' parents, for drawing (bone, parent).
    pub bones: Vec<(HumanoidBone, Option<HumanoidBone>)>,
}

/// Runs one push of `mass_kg` from `direction`.
pub fn record(
    options: &BalanceOptions<'_>,
    direction: PushDirection,
    mass_kg: f32,
) -> Result<BalanceTrace, EvalError> {
    let skeleton = options.avatar.skeleton;
    let pose = warmup::neutral_stance(skeleton);
    let (mut world, id, _) = warmup::lone_avatar(
        &options.world,
        options.avatar,
        &options.sim,
        options.k_stiff,
        (&pose, pliant_sim::Controller::Pliant),
        options.warm_up_s,
    )?;
    let (_, aim) = aim_point(&world, id, &AIM)?;
    let flight = direction.flight();
    let half_edge = 0.5 * options.cube_edge_m;
    // Start just outside the body: the widest part of the trunk or arms along the flight.
    let reach = world
        .body_poses(id)?
        .iter()
        .map(|(_, t)| (t.translation - aim).dot(-flight))
        .fold(0.0_f32, f32::max);
    let launch = aim - flight * (reach + 0.12 + half_edge + LAUNCH_GAP_M);
    let gift = world.spawn_gift(
        GiftSpec::cube(options.cube_edge_m, mass_kg, launch)
            .with_velocity(flight * options.speed_m_s)
            .with_material(0.5, 0.3),
    )?;
    let _ = world.drain_hit_events();
    let parents = skeleton_parents(&world, id, skeleton)?;
    let feet_bones = [HumanoidBone::LeftFoot, HumanoidBone::RightFoot];
    let standing_head = bone_pose(&world, id, HumanoidBone::Head)?.translation.y;
    let standing_hips = bone_pose(&world, id, HumanoidBone::Hips)?.translation.y;
    let steps_before = world.balance_status(id)?.map_or(0, |s| s.steps);
    let still = PoseVelocity::default();
    let launched_at = world.time();
    let mut impact: Option<(f64, HumanoidBone)> = None;
    let mut samples = Vec::new();
    for _ in 0..warmup::steps_for(&world, options.duration_s) {
        world.set_live_target(id, &pose, &still);
        world.step();
        let t = world.time() - launched_at;
        if impact.is_none() {
            impact = first_hit(&mut world, id, gift, launched_at);
        }
        if impact.is_some_and(|(at, _)| t >= at + CUBE_KEPT_S) {
            world.remove_gift(gift);
        }
        let hips = bone_pose(&world, id, HumanoidBone::Hips)?.translation;
        let tracked = world.input_pose(id)?.hips_position;
        let head = bone_pose(&world, id, HumanoidBone::Head)?.translation.y;
        let status = world.balance_status(id)?;
        let feet = [
            bone_pose(&world, id, feet_bones[0])?.translation,
            bone_pose(&world, id, feet_bones[1])?.translation,
        ];
        let input_world = skeleton.world_transforms(&world.input_pose(id)?);
        let input_feet = feet_bones.map(|b| input_world[b.index()].translation);
        let planted = std::array::from_fn(|i| {
            status
                .as_ref()
                .is_none_or(|s| s.feet[i].planted || !s.active)
        });
        samples.push(BalanceSample {
            t,
            root_disp_m: f64::from((hips - tracked).length()),
            head_height_ratio: f64::from(head / standing_head.max(1e-3)),
            hips_height_ratio: f64::from(hips.y / standing_hips.max(1e-3)),
            feet,
            planted,
            goals: std::array::from_fn(|i| {
                status
                    .as_ref()
                    .filter(|s| s.active)
                    .map_or(input_feet[i], |s| s.feet[i].goal)
            }),
            active: status.as_ref().is_some_and(|s| s.active),
            floor_penetration_m: f64::from(world.max_scene_penetration(id)),
            joints: world
                .body_poses(id)?
                .into_iter()
                .map(|(b, t)| (b, t.translation))
                .collect(),
            cube: world
                .gifts()
                .into_iter()
                .find(|g| g.id == gift)
                .map(|g| g.transform.translation),
        });
    }
    let steps = world.balance_status(id)?.map_or(0, |s| s.steps) - steps_before;
    let mut summary = summarize(&samples, impact, direction, mass_kg);
    summary.steps = steps;
    summary.resets = world.stats().resets;
    Ok(BalanceTrace {
        samples,
        summary,
        bones: parents,
    })
}

/// Every simulated bone and the simulated bone it hangs from.
fn skeleton_parents(
    world: &pliant_sim::World,
    id: pliant_sim::AvatarId,
    skeleton: &pliant_avatar::Skeleton,
) -> Result<Vec<(HumanoidBone, Option<HumanoidBone>)>, EvalError> {
    let simulated: Vec<HumanoidBone> = world.body_poses(id)?.iter().map(|(b, _)| *b).collect();
    Ok(simulated
        .iter()
        .map(|&b| {
            let mut parent = skeleton.parent(b);
            while let Some(p) = parent {
                if simulated.contains(&p) {
                    break;
                }
                parent = skeleton.parent(p);
            }
            (b, parent)
        })
        .collect())
}

/// The push's numbers from its samples; times count from the impact (from the launch if
/// the cube missed).
fn summarize(
    samples: &[BalanceSample],
    impact: Option<(f64, HumanoidBone)>,
    direction: PushDirection,
    mass_kg: f32,
) -> BalanceRun {
    let t_impact = impact.map_or(0.0, |(t, _)| t);
    let mut slip = 0.0_f64;
    for foot in 0..2 {
        let mut since: Option<Vec3> = None;
        for s in samples {
            if !s.planted[foot] {
                since = None;
                continue;
            }
            let start = *since.get_or_insert(s.feet[foot]);
            let moved = Vec3::new(s.feet[foot].x - start.x, 0.0, s.feet[foot].z - start.z);
            slip = slip.max(f64::from(moved.length()));
        }
    }
    let after: Vec<&BalanceSample> = samples.iter().filter(|s| s.t >= t_impact).collect();
    let back_within_2cm_s = match after.iter().rposition(|s| s.root_disp_m >= BACK_WITHIN_M) {
        None => Some(0.0),
        Some(last) => after.get(last + 1).map(|s| (s.t - t_impact).max(0.0)),
    };
    let fold = |f: fn(&BalanceSample) -> f64, init: f64, pick: fn(f64, f64) -> f64| {
        samples.iter().map(f).fold(init, pick)
    };
    BalanceRun {
        direction,
        mass_kg,
        steps: 0,
        max_planted_foot_slip_m: slip,
        max_root_disp_m: fold(|s| s.root_disp_m, 0.0, f64::max),
        back_within_2cm_s,
        min_head_height_ratio: fold(|s| s.head_height_ratio, f64::INFINITY, f64::min),
        max_floor_penetration_m: fold(|s| s.floor_penetration_m, 0.0, f64::max),
        impact_s: impact.map(|(t, _)| t),
        impact_bone: impact.map(|(_, b)| b),
        resets: 0,
        finite: samples
            .iter()
            .all(|s| s.root_disp_m.is_finite() && s.head_height_ratio.is_finite()),
    }
}
