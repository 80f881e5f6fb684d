//! One scene run headless: both avatars into a fresh world, warmed up in the scene's start
//! pose, the script played step by step, and every step measured: the deepest
//! interpenetration between the avatars and each probe's displacement from its input pose.

use glam::Vec3;
use pliant_avatar::{HumanoidBone, Pose, PoseVelocity, Skeleton};
use pliant_sim::{AvatarConfig, AvatarId, Controller, GiftInfo, World};

use pliant_scenes::{
    ActorBinding, ENTRANCE_S, FiredEvent, Role, SceneDriver, SceneScript, entrance_pose,
    waiting_place,
};

use super::{ProbeResult, SceneRun, ScenesOptions};
use crate::body::{bone_pose, shape_centre};
use crate::error::EvalError;
use crate::warmup::{self, Start};

/// One physics step of a scene.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneSample {
    /// Seconds from the scene's start (the end of the step).
    pub t: f64,
    /// Deepest interpenetration between the two avatars, m.
    pub penetration_m: f64,
    /// The bones it is between (subject's, partner's), when they overlap.
    pub penetration_bones: Option<(HumanoidBone, HumanoidBone)>,
    /// Each probe's displacement from its input pose, m (script order).
    pub probe_disp_m: Vec<f64>,
    /// The subject's k_stiff in force.
    pub subject_k_stiff: f64,
}

/// What the contact sheet draws at one moment.
#[derive(Clone, Debug)]
pub struct SceneFrame {
    /// Seconds from the scene's start.
    pub t: f64,
    /// Simulated poses, subject then partner (world frame).
    pub poses: [Pose; 2],
    /// The gift objects.
    pub gifts: Vec<GiftInfo>,
}

/// A recorded run.
pub struct SceneTrace {
    /// Every step.
    pub samples: Vec<SceneSample>,
    /// The contact sheet's moments.
    pub frames: Vec<SceneFrame>,
    /// The numbers.
    pub summary: SceneRun,
}

/// A probed point: which avatar, which bone, and where on it (bone frame).
struct ProbePoint {
    role: Role,
    bone: HumanoidBone,
    centre_in_bone: Vec3,
}

/// Runs one script headless.
pub fn record(script: &SceneScript, options: &ScenesOptions<'_>) -> Result<SceneTrace, EvalError> {
    let avatars = [options.subject, options.partner];
    let mut world = World::new(options.world.clone());
    let mut ids = Vec::with_capacity(2);
    for (actor, avatar) in script.actors.iter().zip(avatars) {
        let rest_hips = avatar
            .skeleton
            .rest_position(HumanoidBone::Hips)
            .ok_or(EvalError::MissingBone(HumanoidBone::Hips))?;
        let id = world.add_avatar(
            avatar.skeleton,
            avatar.vertices_by_bone,
            AvatarConfig {
                controller: Controller::Oneway,
                sim: options.sim.clone(),
                start_hips_position: Some(waiting_place(actor).transform_point(rest_hips)),
            },
        )?;
        world.set_k_stiff(id, actor.k_stiff)?;
        ids.push(id);
    }
    let (subject, partner) = (ids[0], ids[1]);
    let skeletons: [&Skeleton; 2] = [avatars[0].skeleton, avatars[1].skeleton];
    let mut driver = SceneDriver::new(
        script.clone(),
        [
            ActorBinding {
                id: subject,
                skeleton: skeletons[0],
                scripted: true,
            },
            ActorBinding {
                id: partner,
                skeleton: skeletons[1],
                scripted: true,
            },
        ],
        options.solver,
    );
    let start = [
        driver.solve(Role::Subject, 0.0),
        driver.solve(Role::Partner, 0.0),
    ];
    ease_into_start(
        &mut world,
        script,
        &ids,
        &start.clone().map(|(pose, _)| pose),
    )?;
    warmup::warm_up(
        &mut world,
        &[
            Start {
                id: subject,
                pose: &start[0].0,
                controller: script.actors[0].controller,
            },
            Start {
                id: partner,
                pose: &start[1].0,
                controller: script.actors[1].controller,
            },
        ],
        options.warm_up_s,
    )?;
    let resets_before = world.stats().resets;
    let points = probe_points(script, &world, &ids, &skeletons)?;
    let dt = f64::from(world.dt());
    let steps = warmup::steps_for(&world, script.duration_s);
    let mut samples = Vec::with_capacity(steps);
    let mut frames = Vec::new();
    let mut frame_times = script.frames_s.iter().copied().peekable();
    let mut fired: Vec<FiredEvent> = Vec::new();
    for k in 0..steps {
        let t_start = k as f64 * dt;
        fired.extend(driver.before_step(&mut world, t_start)?);
        world.step();
        let t = t_start + dt;
        let mut probe_disp_m = Vec::with_capacity(points.len());
        for p in &points {
            let id = ids[p.role.index()];
            let input = driver
                .input(p.role)
                .map(|(pose, _)| pose.clone())
                .ok_or(EvalError::InvalidOption("no input yet".into()))?;
            let wanted = skeletons[p.role.index()].world_transforms(&input)[p.bone.index()]
                .transform_point(p.centre_in_bone);
            let got = bone_pose(&world, id, p.bone)?.transform_point(p.centre_in_bone);
            probe_disp_m.push(f64::from((got - wanted).length()));
        }
        let deepest = world.deepest_contact_between(subject, partner);
        samples.push(SceneSample {
            t,
            penetration_m: deepest.map_or(0.0, |(depth, _, _)| f64::from(depth)),
            penetration_bones: deepest.map(|(_, a, b)| (a, b)),
            probe_disp_m,
            subject_k_stiff: f64::from(world.k_stiff(subject)?),
        });
        while frame_times.peek().is_some_and(|&ft| ft <= t + 1e-9) {
            frame_times.next();
            frames.push(SceneFrame {
                t,
                poses: [
                    world.simulated_pose(subject)?,
                    world.simulated_pose(partner)?,
                ],
                gifts: world.gifts(),
            });
        }
    }
    driver.finish(&mut world);
    let summary = summarize(
        script,
        &samples,
        fired,
        world.stats().resets - resets_before,
    );
    Ok(SceneTrace {
        samples,
        frames,
        summary,
    })
}

/// Eases every avatar from the pose it was added in into its start pose under ONEWAY (see
/// [`entrance_pose`]).
fn ease_into_start(
    world: &mut World,
    script: &SceneScript,
    ids: &[AvatarId],
    start: &[Pose; 2],
) -> Result<(), EvalError> {
    let still = PoseVelocity::default();
    let from: Vec<Pose> = ids
        .iter()
        .map(|&id| world.input_pose(id))
        .collect::<Result<_, _>>()?;
    let steps = warmup::steps_for(world, ENTRANCE_S);
    for k in 1..=steps {
        let t_s = ENTRANCE_S * k as f64 / steps as f64;
        for (i, role) in Role::BOTH.into_iter().enumerate() {
            let pose = entrance_pose(script.actor(role), &from[i], &start[i], t_s);
            world.set_live_target(ids[i], &pose, &still);
        }
        world.step();
    }
    Ok(())
}

fn probe_points(
    script: &SceneScript,
    world: &World,
    ids: &[AvatarId],
    skeletons: &[&Skeleton; 2],
) -> Result<Vec<ProbePoint>, EvalError> {
    let mut points = Vec::with_capacity(script.probes.len());
    for probe in &script.probes {
        let i = probe.role.index();
        if !skeletons[i].has(probe.bone) {
            return Err(EvalError::MissingBone(probe.bone));
        }
        let shapes = world.body_shapes(ids[i])?;
        let centre_in_bone = shapes
            .iter()
            .find(|(b, _)| *b == probe.bone)
            .map(|(_, s)| shape_centre(s))
            .ok_or(EvalError::MissingBone(probe.bone))?;
        points.push(ProbePoint {
            role: probe.role,
            bone: probe.bone,
            centre_in_bone,
        });
    }
    Ok(points)
}

fn summarize(
    script: &SceneScript,
    samples: &[SceneSample],
    events: Vec<FiredEvent>,
    resets: u64,
) -> SceneRun {
    let (pen_at, pen, pen_bones) = samples.iter().fold((0.0, 0.0_f64, None), |m, s| {
        if s.penetration_m > m.1 {
            (s.t, s.penetration_m, s.penetration_bones)
        } else {
            m
        }
    });
    let probes: Vec<ProbeResult> = script
        .probes
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let (peak_at_s, peak_disp_m) = samples
                .iter()
                .filter(|s| s.t >= p.from_s && s.t <= p.to_s)
                .fold((p.from_s, 0.0_f64), |m, s| {
                    let d = s.probe_disp_m.get(i).copied().unwrap_or(0.0);
                    if d > m.1 { (s.t, d) } else { m }
                });
            ProbeResult {
                name: p.name.clone(),
                role: p.role,
                bone: p.bone,
                peak_disp_m,
                peak_at_s,
            }
        })
        .collect();
    let winner = script.contest.as_ref().and_then(|c| {
        let a = probes.get(c.subject_probe)?;
        let b = probes.get(c.partner_probe)?;
        Some(if a.peak_disp_m <= b.peak_disp_m {
            Role::Subject
        } else {
            Role::Partner
        })
    });
    SceneRun {
        label: script.label.clone(),
        scene: script.scene,
        subject_k_stiff: script.actors[0].k_stiff,
        partner_k_stiff: script.actors[1].k_stiff,
        max_penetration_m: pen,
        max_penetration_at_s: pen_at,
        max_penetration_bones: pen_bones,
        probes,
        winner,
        events,
        sim_resets: resets,
        files: Vec::new(),
    }
}
