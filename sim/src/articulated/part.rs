//! The per-part data of the articulated-body solver: what never changes (tree, offsets,
//! mass properties) and the working values one step fills in.

use glam::{DMat3, DVec3};

use super::spatial::{Force, Inertia, Motion};

/// The constant data of one part.
#[derive(Clone, Debug)]
pub(super) struct PartConstants {
    pub(super) parent: Option<usize>,
    /// Joint position in the parent's frame (normalized rig: rest rotations are identity).
    pub(super) offset_in_parent: DVec3,
    pub(super) mass: f64,
    pub(super) com_local: DVec3,
    pub(super) inertia_local: DMat3,
}

/// Per-step working values of one part (kept to avoid allocating every step).
#[derive(Clone, Copy, Debug)]
pub(super) struct PartScratch {
    /// Joint (body origin) position, world.
    pub(super) joint: DVec3,
    /// Classical velocity of the joint point, world.
    pub(super) joint_velocity: DVec3,
    /// Spatial velocity.
    pub(super) velocity: Motion,
    /// Velocity-product acceleration of the joint (`Ṡ q̇`).
    pub(super) bias_acceleration: Motion,
    /// Articulated inertia and bias force.
    pub(super) articulated: Inertia,
    pub(super) bias_force: Force,
    /// `U = I^A S` (force columns for the three joint axes: moment and force parts).
    pub(super) u_moment: DMat3,
    pub(super) u_force: DMat3,
    /// `D⁻¹` (3×3) and `u = τ₀ − Sᵀ p^A`.
    pub(super) d_inv: DMat3,
    pub(super) u: DVec3,
    /// Explicit part of the PD torque and its armature `h(hP + D)`.
    pub(super) tau0: DVec3,
    pub(super) armature: f64,
    /// Spatial acceleration.
    pub(super) acceleration: Motion,
    /// Joint acceleration `q̈` (relative angular acceleration, world axes).
    pub(super) joint_acceleration: DVec3,
    /// End-of-step angular velocity and joint-point velocity (the tree's velocity field at
    /// the present configuration), filled by
    /// [`super::ArticulatedBody::drive_velocities`].
    pub(super) end_angular: DVec3,
    pub(super) end_joint_velocity: DVec3,
}

impl Default for PartScratch {
    fn default() -> Self {
        Self {
            joint: DVec3::ZERO,
            joint_velocity: DVec3::ZERO,
            velocity: Motion::default(),
            bias_acceleration: Motion::default(),
            articulated: Inertia::ZERO,
            bias_force: Force::default(),
            u_moment: DMat3::ZERO,
            u_force: DMat3::ZERO,
            d_inv: DMat3::ZERO,
            u: DVec3::ZERO,
            tau0: DVec3::ZERO,
            armature: 0.0,
            acceleration: Motion::default(),
            joint_acceleration: DVec3::ZERO,
            end_angular: DVec3::ZERO,
            end_joint_velocity: DVec3::ZERO,
        }
    }
}
