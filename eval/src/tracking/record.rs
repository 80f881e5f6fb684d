//! Running one controller through the sweep and recording every physics step.

use std::path::Path;

use glam::{EulerRot, Quat};
use pliant_avatar::{HumanoidBone, Pose, Skeleton};
use pliant_ik::BodySolver;
use pliant_ik::motions::Sweep;
use pliant_sim::Controller;
use serde::Serialize;

use super::metrics::{self, HandSample, MotionWindow};
use super::{JointPeak, MethodTracking, TrackingOptions};
use crate::body::bone_pose;
use crate::csv;
use crate::error::EvalError;
use crate::warmup;

/// The joints Fig. 8 shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackedJoint {
    /// The right shoulder (upper-arm bone).
    RightShoulder,
    /// The right elbow (lower-arm bone).
    RightElbow,
    /// The chest (chest bone, or the spine when the avatar has no chest).
    Chest,
}

impl TrackedJoint {
    /// The three, in column order.
    pub const ALL: [TrackedJoint; 3] = [
        TrackedJoint::RightShoulder,
        TrackedJoint::RightElbow,
        TrackedJoint::Chest,
    ];

    /// Column-name stem.
    pub const fn name(self) -> &'static str {
        match self {
            TrackedJoint::RightShoulder => "shoulder",
            TrackedJoint::RightElbow => "elbow",
            TrackedJoint::Chest => "chest",
        }
    }

    /// The bone measured on `skeleton`.
    pub fn bone(self, skeleton: &Skeleton) -> HumanoidBone {
        match self {
            TrackedJoint::RightShoulder => HumanoidBone::RightUpperArm,
            TrackedJoint::RightElbow => HumanoidBone::RightLowerArm,
            TrackedJoint::Chest if skeleton.has(HumanoidBone::Chest) => HumanoidBone::Chest,
            TrackedJoint::Chest => HumanoidBone::Spine,
        }
    }
}

/// One joint at one step: reference and simulated vertical-axis Euler angle (the Y of a
/// Y-X-Z decomposition of the bone's local rotation, Fig. 8) and the full rotation angle
/// between the two.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct JointSample {
    /// Reference (IK) vertical-axis angle, degrees.
    pub ref_yaw_deg: f64,
    /// Simulated vertical-axis angle, degrees.
    pub sim_yaw_deg: f64,
    /// Angle of the rotation from reference to simulated, degrees.
    pub err_deg: f64,
}

impl JointSample {
    fn between(reference: Quat, simulated: Quat) -> Self {
        let yaw = |q: Quat| f64::from(q.to_euler(EulerRot::YXZ).0.to_degrees());
        Self {
            ref_yaw_deg: yaw(reference),
            sim_yaw_deg: yaw(simulated),
            err_deg: f64::from(reference.angle_between(simulated).to_degrees()),
        }
    }
}

/// Everything recorded for one controller.
pub struct MethodRun {
    /// The controller.
    pub method: Controller,
    /// The hand at every physics step.
    pub hands: Vec<HandSample>,
    /// The three joints at every physics step.
    pub joints: Vec<[JointSample; 3]>,
}

/// The sweep's moving window.
pub fn window(sweep: &Sweep) -> MotionWindow {
    let (move_start_s, move_stop_s) = sweep.constant_speed_interval();
    MotionWindow {
        move_start_s,
        move_stop_s,
        direction: (sweep.stop - sweep.start).normalize_or_zero(),
    }
}

/// The right wrist of `pose` (FK).
fn wrist(skeleton: &Skeleton, pose: &Pose) -> glam::Vec3 {
    skeleton.world_transforms(pose)[HumanoidBone::RightHand.index()].translation
}

/// Runs `method` through the sweep.
pub fn record(
    options: &TrackingOptions<'_>,
    sweep: &Sweep,
    method: Controller,
) -> Result<MethodRun, EvalError> {
    let skeleton = options.avatar.skeleton;
    for bone in [HumanoidBone::RightHand, HumanoidBone::RightLowerArm] {
        if !skeleton.has(bone) {
            return Err(EvalError::MissingBone(bone));
        }
    }
    let start = BodySolver::new(skeleton, options.solver)
        .solve(0.0, &sweep.targets(skeleton, 0.0))
        .pose;
    let (mut world, id, origin) = warmup::lone_avatar(
        &options.world,
        options.avatar,
        &options.sim,
        options.k_stiff,
        (&start, method),
        options.warm_up_s,
    )?;
    // The input solver runs at the input rate and feeds the simulation; the reference
    // solver runs at every physics step and is what the body is compared with.
    let mut input_solver = BodySolver::new(skeleton, options.solver);
    let mut reference_solver = BodySolver::new(skeleton, options.solver);
    let dt = f64::from(world.dt());
    let input_dt = 1.0 / options.input_rate_hz.unwrap_or(1.0 / dt);
    let mut next_input = 0_u64;
    let steps = warmup::steps_for(&world, sweep.duration_s);
    let bones = TrackedJoint::ALL.map(|j| j.bone(skeleton));
    let mut run = MethodRun {
        method,
        hands: Vec::with_capacity(steps + 1),
        joints: Vec::with_capacity(steps + 1),
    };
    for k in 0..=steps {
        let t = k as f64 * dt;
        let reference = reference_solver.solve(t, &sweep.targets(skeleton, t)).pose;
        let simulated = world.simulated_pose(id)?;
        let hand_sim = bone_pose(&world, id, HumanoidBone::RightHand)?.translation;
        run.hands.push(HandSample {
            t,
            hand_sim,
            hand_ref: wrist(skeleton, &reference),
        });
        run.joints.push(
            bones.map(|b| JointSample::between(reference.rotation(b), simulated.rotation(b))),
        );
        if k == steps {
            break;
        }
        // Feed every input sample due before this step (taken by its start when causal, by
        // its end with lookahead), each solved by the IK at its own time.
        let due = options.input.due(t, dt) + 1e-9;
        loop {
            let s = next_input as f64 * input_dt;
            if s > due {
                break;
            }
            let solved = input_solver.solve(s, &sweep.targets(skeleton, s));
            options
                .input
                .feed(&mut world, id, origin, s, &solved.pose, &solved.velocity);
            next_input += 1;
        }
        world.step();
    }
    Ok(run)
}

impl MethodRun {
    /// The JSON summary.
    pub fn summary(&self, window: &MotionWindow) -> MethodTracking {
        let joint_peak_err_deg = TrackedJoint::ALL
            .iter()
            .enumerate()
            .map(|(i, &joint)| JointPeak {
                joint,
                peak_err_deg: self.joints.iter().map(|j| j[i].err_deg).fold(0.0, f64::max),
            })
            .collect();
        MethodTracking {
            method: self.method,
            peak_err_m: metrics::peak_error(&self.hands),
            moving_err_m: metrics::moving_error(&self.hands, window),
            overshoot_m: metrics::overshoot(&self.hands, window),
            settle_s: metrics::settle_time(&self.hands, window),
            lag_s: metrics::lag(&self.hands, window),
            joint_peak_err_deg,
        }
    }

    /// The CSV header (documented in `eval/README.md`).
    pub fn csv_header() -> Vec<String> {
        let mut header: Vec<String> = [
            "time_s",
            "hand_err_m",
            "hand_sim_x_m",
            "hand_sim_y_m",
            "hand_sim_z_m",
            "hand_ref_x_m",
            "hand_ref_y_m",
            "hand_ref_z_m",
        ]
        .iter()
        .map(|s| (*s).to_string())
        .collect();
        for joint in TrackedJoint::ALL {
            let n = joint.name();
            header.push(format!("{n}_ref_yaw_deg"));
            header.push(format!("{n}_sim_yaw_deg"));
            header.push(format!("{n}_err_deg"));
        }
        header
    }

    /// Writes `tracking_<method>.csv`.
    pub fn write_csv(&self, path: &Path) -> Result<(), EvalError> {
        let rows: Vec<Vec<f64>> = self
            .hands
            .iter()
            .zip(&self.joints)
            .map(|(h, joints)| {
                let mut row = vec![h.t, h.error()];
                row.extend(h.hand_sim.to_array().map(f64::from));
                row.extend(h.hand_ref.to_array().map(f64::from));
                for j in joints {
                    row.extend([j.ref_yaw_deg, j.sim_yaw_deg, j.err_deg]);
                }
                row
            })
            .collect();
        csv::write_numeric(path, &Self::csv_header(), &rows)
    }
}
