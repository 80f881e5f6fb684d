//! The body solver on every scripted motion, measured by the `eval ik` evaluation: reach
//! errors, orientation errors, flips and continuity on the mannequin, on skeletons without
//! the optional bones or with fingers, and on a scaled avatar.

#![allow(clippy::unwrap_used, reason = "tests")]

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone as B, Skeleton, mannequin};
use pliant_eval::ik::{self, EVAL_RATE_HZ};
use pliant_ik::motions::Motion;
use pliant_ik::{BodySolver, SolverConfig};

/// Checks every scripted motion on a skeleton against the solver's acceptance numbers.
fn check_motions(skeleton: &Skeleton) {
    for motion in Motion::ALL {
        let (r, _) = ik::evaluate_motion(skeleton, SolverConfig::default(), motion, EVAL_RATE_HZ);
        assert_eq!(r.non_finite_frames, 0, "{}", r.name);
        assert!(
            r.hand_samples_in_reach > r.frames / 2,
            "{}: few in-reach samples {}",
            r.name,
            r.hand_samples_in_reach
        );
        assert!(
            r.hand_err_max_m <= 0.005,
            "{}: hand error {} m",
            r.name,
            r.hand_err_max_m
        );
        assert!(
            r.head_err_max_m <= 0.005,
            "{}: head error {} m",
            r.name,
            r.head_err_max_m
        );
        assert!(
            r.head_rot_err_max_deg <= 1.0,
            "{}: head rotation {}°",
            r.name,
            r.head_rot_err_max_deg
        );
        assert!(
            r.hand_rot_err_max_deg <= 1.0,
            "{}: hand rotation {}°",
            r.name,
            r.hand_rot_err_max_deg
        );
        assert_eq!(r.flips, 0, "{}", r.name);
        // Continuity: no bone turns anywhere near a flip (90°+) between frames and the hips
        // do not jump. The 5 m/s sweep legitimately turns the elbow ~25° in its first 11 ms
        // (a velocity step near full extension), so the real test is refinement: sampled 4×
        // finer, a continuous motion's largest step shrinks about 4×, a jump would not.
        assert!(
            r.max_joint_step_deg < 45.0,
            "{}: joint step {}°",
            r.name,
            r.max_joint_step_deg
        );
        assert!(
            r.max_hips_step_m < 0.05,
            "{}: hips step {} m",
            r.name,
            r.max_hips_step_m
        );
        let (fine, _) = ik::evaluate_motion(
            skeleton,
            SolverConfig::default(),
            motion,
            4.0 * EVAL_RATE_HZ,
        );
        assert!(
            fine.max_joint_step_deg < 0.5 * r.max_joint_step_deg + 0.5,
            "{}: largest step {}° at {} Hz but {}° at {} Hz ({} at {} s)",
            r.name,
            r.max_joint_step_deg,
            EVAL_RATE_HZ,
            fine.max_joint_step_deg,
            4.0 * EVAL_RATE_HZ,
            fine.max_joint_step_bone,
            fine.max_joint_step_time_s
        );
        assert!(
            fine.max_hips_step_m < 0.5 * r.max_hips_step_m + 1e-3,
            "{}: hips",
            r.name
        );
        assert_eq!(fine.flips, 0, "{} at 360 Hz", r.name);
    }
}

#[test]
fn scripted_motions_meet_the_targets_on_the_mannequin() {
    check_motions(&mannequin::skeleton());
}

fn minimal_skeleton() -> Skeleton {
    let full = mannequin::skeleton();
    let dropped = [
        B::Chest,
        B::UpperChest,
        B::Neck,
        B::LeftShoulder,
        B::RightShoulder,
        B::LeftToes,
        B::RightToes,
    ];
    Skeleton::from_rest_positions(
        full.bones()
            .filter(|b| !dropped.contains(b))
            .filter_map(|b| full.rest_position(b).map(|p| (b, p))),
    )
    .unwrap()
}

fn skeleton_with_fingers() -> Skeleton {
    let full = mannequin::skeleton();
    let mut positions: Vec<(B, Vec3)> = full
        .bones()
        .filter_map(|b| full.rest_position(b).map(|p| (b, p)))
        .collect();
    let fingers = [
        (B::LeftIndexProximal, Vec3::new(0.72, 1.33, 0.02)),
        (B::LeftIndexIntermediate, Vec3::new(0.76, 1.33, 0.02)),
        (B::LeftMiddleProximal, Vec3::new(0.72, 1.33, 0.0)),
        (B::LeftThumbMetacarpal, Vec3::new(0.66, 1.32, 0.03)),
    ];
    for (bone, p) in fingers {
        positions.push((bone, p));
        positions.push((bone.mirrored(), Vec3::new(-p.x, p.y, p.z)));
    }
    Skeleton::from_rest_positions(positions).unwrap()
}

#[test]
fn scripted_motions_work_without_optional_bones() {
    check_motions(&minimal_skeleton());
}

#[test]
fn scripted_motions_work_with_fingers_and_leave_them_at_rest() {
    let skeleton = skeleton_with_fingers();
    check_motions(&skeleton);
    let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
    let solved = solver.solve(0.0, &Motion::Wave.targets(&skeleton, 1.5));
    for bone in skeleton.bones().filter(|b| b.is_finger()) {
        assert_eq!(solved.pose.rotation(bone), Quat::IDENTITY, "{bone}");
    }
}

#[test]
fn scaled_avatar_tracks_its_scaled_motions() {
    check_motions(&mannequin::skeleton().scaled(1.2));
}
