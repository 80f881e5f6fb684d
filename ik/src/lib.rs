//! Inverse kinematics for pliant: turns the performer's tracked head and hands into a full
//! normalized humanoid [`Pose`](pliant_avatar::Pose) with joint velocities, the input the
//! physics follows. Owns the analytic [`two_bone`] solver, [`fabrik`] with cone and twist
//! limits, the VRIK-like 3-point [`BodySolver`], [`calibrate`] (avatar scale from a T-pose),
//! pose [`velocity`] estimation and the scripted test [`motions`] (measured by
//! `pliant-eval`'s `eval ik`). Depends only on `pliant-avatar`; it must not depend on the
//! sim, input, render, eval or app crates.
//!
//! World convention (all of pliant): metres, right-handed, +Y up, the avatar faces +Z and
//! its left hand is at +X. Target orientations are bone world rotations in the normalized
//! rig, identity = the rest T-pose (see [`ThreePointTargets`]).
//!
//! # Quick start
//! ```
//! use pliant_ik::{BodySolver, SolverConfig, motions::Motion};
//! let skeleton = pliant_avatar::mannequin::skeleton();
//! let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
//! for frame in 0..10 {
//!     let t = frame as f64 / 90.0;
//!     let targets = Motion::Wave.targets(&skeleton, t);
//!     let solved = solver.solve(t, &targets);
//!     assert!(solved.pose.is_finite());
//! }
//! ```

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod body;
mod calibration;
pub mod fabrik;
mod geometry;
pub mod motions;
pub mod two_bone;
pub mod velocity;

pub use body::{
    BodySolver, ExtraTargets, SolvedPose, SolverConfig, SteppingConfig, ThreePointTargets,
};
pub use calibration::{CalibrationError, TPoseSample, calibrate};
