//! `pliant eval ik`: runs every built-in motion through the body solver on the default
//! avatar and reports reach errors, elbow/knee flips, continuity and solve times.
//!
//! Errors are measured on the solved pose by the avatar crate's own forward kinematics, not
//! on the solver's internal state. Hand errors count only targets within
//! [`REACH_FRACTION`] of the arm's reach from the solved upper-arm joint: beyond it soft IK
//! deliberately falls short.

use std::time::Instant;

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, RigidTransform, Skeleton, mannequin};
use pliant_ik::motions::Motion;
use pliant_ik::{BodySolver, SolverConfig, ThreePointTargets};

/// Input rate the motions are sampled at (a VR headset's 90 Hz).
pub const EVAL_RATE_HZ: f64 = 90.0;
/// Hand targets farther than this share of the arm's reach are left out of the hand error.
pub const REACH_FRACTION: f32 = 0.95;
/// A limb's bend direction turning more than this between frames counts as a flip.
pub const FLIP_ANGLE_DEG: f32 = 90.0;

/// The whole evaluation (what `pliant eval ik --json` prints).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct IkEvalReport {
    /// Largest hand position error over targets inside [`REACH_FRACTION`] of reach (m).
    pub hand_err_max_m: f32,
    /// Mean of those hand errors (m).
    pub hand_err_mean_m: f32,
    /// Largest head position error (m).
    pub head_err_max_m: f32,
    /// Median wall time of one full 3-point solve (µs), in this build.
    pub solve_us_median: f64,
    /// Frames in which an elbow or knee bend direction jumped by more than 90°.
    pub flips: u32,
    /// Frames solved, over all motions.
    pub frames: u32,
    /// Sampling rate (Hz).
    pub rate_hz: f64,
    /// The reach fraction used for hand errors.
    pub reach_fraction: f32,
    /// Per-motion details.
    pub motions: Vec<MotionReport>,
}

/// The evaluation of one motion.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MotionReport {
    /// Motion name.
    pub name: String,
    /// Duration (s).
    pub duration_s: f64,
    /// Frames solved.
    pub frames: u32,
    /// Largest hand error over in-reach targets (m).
    pub hand_err_max_m: f32,
    /// Mean hand error over in-reach targets (m).
    pub hand_err_mean_m: f32,
    /// Hand samples (two per frame) inside the reach fraction.
    pub hand_samples_in_reach: u32,
    /// Largest hand error over all targets, out-of-reach ones included (m).
    pub hand_err_max_all_m: f32,
    /// Largest head position error (m).
    pub head_err_max_m: f32,
    /// Largest head orientation error (degrees).
    pub head_rot_err_max_deg: f32,
    /// Largest hand orientation error (degrees).
    pub hand_rot_err_max_deg: f32,
    /// Frames with an elbow or knee flip.
    pub flips: u32,
    /// Largest change of any bone's local rotation between consecutive frames (degrees).
    pub max_joint_step_deg: f32,
    /// The bone with that largest change, and the time it happened (s).
    pub max_joint_step_bone: String,
    /// When the largest joint step happened (s from the motion's start).
    pub max_joint_step_time_s: f64,
    /// Largest hips movement between consecutive frames (m).
    pub max_hips_step_m: f32,
    /// Frames whose pose or velocity had a non-finite number.
    pub non_finite_frames: u32,
    /// Median solve time (µs).
    pub solve_us_median: f64,
}

/// Runs the evaluation on the default avatar with the default solver settings.
pub fn run() -> IkEvalReport {
    run_with(
        &mannequin::skeleton(),
        SolverConfig::default(),
        EVAL_RATE_HZ,
    )
}

/// Runs the evaluation on any skeleton and settings at `rate_hz`.
pub fn run_with(skeleton: &Skeleton, config: SolverConfig, rate_hz: f64) -> IkEvalReport {
    let mut motions = Vec::new();
    let mut all_times = Vec::new();
    for motion in Motion::ALL {
        let (report, times) = evaluate_motion(skeleton, config, motion, rate_hz);
        all_times.extend(times);
        motions.push(report);
    }
    let in_reach: u32 = motions.iter().map(|m| m.hand_samples_in_reach).sum();
    let weighted: f32 = motions
        .iter()
        .map(|m| m.hand_err_mean_m * m.hand_samples_in_reach as f32)
        .sum();
    IkEvalReport {
        hand_err_max_m: motions.iter().map(|m| m.hand_err_max_m).fold(0.0, f32::max),
        hand_err_mean_m: if in_reach > 0 {
            weighted / in_reach as f32
        } else {
            0.0
        },
        head_err_max_m: motions.iter().map(|m| m.head_err_max_m).fold(0.0, f32::max),
        solve_us_median: median(&mut all_times),
        flips: motions.iter().map(|m| m.flips).sum(),
        frames: motions.iter().map(|m| m.frames).sum(),
        rate_hz,
        reach_fraction: REACH_FRACTION,
        motions,
    }
}

/// The bend direction of a limb: the middle joint's offset from the root→end line.
fn bend_direction(
    world: &[RigidTransform],
    root: HumanoidBone,
    mid: HumanoidBone,
    end: HumanoidBone,
) -> Option<Vec3> {
    let r = world[root.index()].translation;
    let axis = (world[end.index()].translation - r).normalize_or_zero();
    let v = world[mid.index()].translation - r;
    let offset = v - axis * v.dot(axis);
    (offset.length() > 1e-4).then(|| offset / offset.length())
}

const LIMBS: [[HumanoidBone; 3]; 4] = {
    use HumanoidBone as B;
    [
        [B::LeftUpperArm, B::LeftLowerArm, B::LeftHand],
        [B::RightUpperArm, B::RightLowerArm, B::RightHand],
        [B::LeftUpperLeg, B::LeftLowerLeg, B::LeftFoot],
        [B::RightUpperLeg, B::RightLowerLeg, B::RightFoot],
    ]
};

/// Evaluates one motion; also returns each frame's solve time (µs).
pub fn evaluate_motion(
    skeleton: &Skeleton,
    config: SolverConfig,
    motion: Motion,
    rate_hz: f64,
) -> (MotionReport, Vec<f64>) {
    let rate_hz = if rate_hz.is_finite() && rate_hz > 1.0 {
        rate_hz
    } else {
        EVAL_RATE_HZ
    };
    let mut solver = BodySolver::new(skeleton, config);
    let duration = motion.duration_s();
    let frames = (duration * rate_hz).floor() as u32 + 1;
    let reaches = [
        skeleton.bone_length(HumanoidBone::LeftUpperArm)
            + skeleton.bone_length(HumanoidBone::LeftLowerArm),
        skeleton.bone_length(HumanoidBone::RightUpperArm)
            + skeleton.bone_length(HumanoidBone::RightLowerArm),
    ];
    let mut report = MotionReport {
        name: motion.name().to_owned(),
        duration_s: duration,
        frames,
        hand_err_max_m: 0.0,
        hand_err_mean_m: 0.0,
        hand_samples_in_reach: 0,
        hand_err_max_all_m: 0.0,
        head_err_max_m: 0.0,
        head_rot_err_max_deg: 0.0,
        hand_rot_err_max_deg: 0.0,
        flips: 0,
        max_joint_step_deg: 0.0,
        max_joint_step_bone: String::new(),
        max_joint_step_time_s: 0.0,
        max_hips_step_m: 0.0,
        non_finite_frames: 0,
        solve_us_median: 0.0,
    };
    let mut times = Vec::with_capacity(frames as usize);
    let mut hand_error_sum = 0.0_f64;
    let mut previous: Option<(Pose, [Option<Vec3>; 4])> = None;
    for frame in 0..frames {
        let t = f64::from(frame) / rate_hz;
        let targets: ThreePointTargets = motion.targets(skeleton, t);
        let started = Instant::now();
        let solved = solver.solve(t, &targets);
        times.push(started.elapsed().as_secs_f64() * 1e6);
        let pose = solved.pose;
        let finite = pose.is_finite()
            && solved.velocity.hips_linear.is_finite()
            && solved.velocity.angular.iter().all(|w| w.is_finite());
        if !finite {
            report.non_finite_frames += 1;
        }
        let world = skeleton.world_transforms(&pose);

        let head = world[HumanoidBone::Head.index()];
        report.head_err_max_m = report
            .head_err_max_m
            .max((head.translation - targets.head.translation).length());
        report.head_rot_err_max_deg = report
            .head_rot_err_max_deg
            .max(rotation_angle(head.rotation * targets.head.rotation.inverse()).to_degrees());
        let hands = [
            (
                HumanoidBone::LeftUpperArm,
                HumanoidBone::LeftHand,
                targets.left_hand,
                reaches[0],
            ),
            (
                HumanoidBone::RightUpperArm,
                HumanoidBone::RightHand,
                targets.right_hand,
                reaches[1],
            ),
        ];
        for (root, hand, target, reach) in hands {
            let solved_hand = world[hand.index()];
            let error = (solved_hand.translation - target.translation).length();
            report.hand_err_max_all_m = report.hand_err_max_all_m.max(error);
            report.hand_rot_err_max_deg = report
                .hand_rot_err_max_deg
                .max(rotation_angle(solved_hand.rotation * target.rotation.inverse()).to_degrees());
            let distance = (target.translation - world[root.index()].translation).length();
            if distance <= REACH_FRACTION * reach {
                report.hand_samples_in_reach += 1;
                report.hand_err_max_m = report.hand_err_max_m.max(error);
                hand_error_sum += f64::from(error);
            }
        }
        let bends = LIMBS.map(|[r, m, e]| bend_direction(&world, r, m, e));
        if let Some((previous_pose, previous_bends)) = &previous {
            let flipped =
                bends
                    .iter()
                    .zip(previous_bends)
                    .any(|(now, before)| match (now, before) {
                        (Some(a), Some(b)) => {
                            a.dot(*b).clamp(-1.0, 1.0).acos().to_degrees() > FLIP_ANGLE_DEG
                        }
                        _ => false,
                    });
            if flipped {
                report.flips += 1;
            }
            for bone in skeleton.bones() {
                let change = pose.rotation(bone) * previous_pose.rotation(bone).inverse();
                let step = rotation_angle(change).to_degrees();
                if step > report.max_joint_step_deg {
                    report.max_joint_step_deg = step;
                    report.max_joint_step_bone = bone.vrm1_name().to_owned();
                    report.max_joint_step_time_s = t;
                }
            }
            report.max_hips_step_m = report
                .max_hips_step_m
                .max((pose.hips_position - previous_pose.hips_position).length());
        }
        previous = Some((pose, bends));
    }
    if report.hand_samples_in_reach > 0 {
        report.hand_err_mean_m = (hand_error_sum / f64::from(report.hand_samples_in_reach)) as f32;
    }
    report.solve_us_median = median(&mut times.clone());
    (report, times)
}

/// The rotation angle of a unit quaternion, in `[0, π]`.
fn rotation_angle(q: Quat) -> f32 {
    2.0 * q.w.abs().clamp(0.0, 1.0).acos()
}

/// Median of the values (0 for none).
fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let middle = values.len() / 2;
    if values.len().is_multiple_of(2) {
        0.5 * (values[middle - 1] + values[middle])
    } else {
        values[middle]
    }
}
