//! Linear momentum through the solver's steps: contacts projected onto the tree with the
//! mass matrix, and the first-order step's momentum defect.
//!
//! The solver steps to first order: it reads a step's new joint velocities as a velocity
//! field at the step's *starting* configuration. That field's momentum is
//! `p + h(F_root − Σ mᵢ J̇ᵢ q̇)`: the velocity-product (centripetal) part of every part's
//! acceleration, which the configuration's own motion should supply, is missing, and the
//! same joint velocities at the new configuration carry yet another momentum. Right after a
//! hit a light part spins fast, `ω²r` is large, and a free body's centre of mass is thrown:
//! a 2 kg ball at 5 m/s gave a free-floating avatar about 4 kg·m/s over 1 s.
//!
//! The momentum the step should leave is known exactly — the start momentum plus the root
//! wrench's impulse, `p + h·F_root` (joint torques are internal) — and a common velocity is
//! a motion every joint allows, so the main world's drive restores it: on the velocities it
//! sets at the start configuration, and when it reads the world back at the new one.
//!
//! The tracking sim does *not* correct its own step: it records the defect
//! ([`MomentumDefect`]) and the main world's drive is allowed the same one. The feedforward
//! is what the tracking body needed to follow the input *with* its defect, so the main body
//! means the same motion only if it keeps the same defect; correcting one and not the other
//! makes the two disagree on every fast motion. What differs between them — contacts — is
//! conserved. With no tracking sim (PD-WEAK, PD-STRONG) the allowed defect is zero.

use glam::{DVec3, Vec3};

use super::spatial::Motion;
use super::{ArticulatedBody, d3};
use crate::kinematics::DriveTargets;

/// A common velocity (m/s) below which the bookkeeping leaves the body alone: rounding,
/// which must not wake a resting body.
const MOMENTUM_EPSILON: f64 = 1e-9;

/// The linear momentum (kg·m/s) one first-order step left out, against what its drives and
/// root wrench give: read at the step's start configuration (with the new velocities) and
/// at its new configuration.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MomentumDefect {
    /// Expected minus actual, new velocities at the start configuration.
    pub at_start: DVec3,
    /// Expected minus actual, new velocities at the new configuration.
    pub at_end: DVec3,
}

impl ArticulatedBody {
    /// The last [`ArticulatedBody::step`]'s momentum defect: what the main world's drive of
    /// the same step is allowed ([`ArticulatedBody::drive_velocities`]).
    pub fn momentum_defect(&self) -> MomentumDefect {
        self.step_defect
    }

    /// Turns momentum bookkeeping in [`ArticulatedBody::drive_velocities`] on (with the
    /// defect the body may keep: the tracking sim's of the same step, or zero) or off.
    pub fn set_momentum_bookkeeping(&mut self, allowed: Option<MomentumDefect>) {
        self.allowed_defect = allowed;
    }

    /// Linear momentum of the present state (kg·m/s): every part's centre-of-mass velocity
    /// through the tree's joints from the hips.
    pub fn linear_momentum(&mut self) -> DVec3 {
        let mut total = DVec3::ZERO;
        for k in 0..self.parts.len() {
            let part = &self.parts[k];
            let (joint, joint_velocity) = match part.parent {
                None => (self.hips, self.hips_velocity),
                Some(p) => {
                    let parent = self.scratch[p];
                    let joint = parent.joint + self.rotation[p] * part.offset_in_parent;
                    let v = parent.joint_velocity + self.angular[p].cross(joint - parent.joint);
                    (joint, v)
                }
            };
            let com_offset = self.rotation[k] * part.com_local;
            total += part.mass * (joint_velocity + self.angular[k].cross(com_offset));
            let s = &mut self.scratch[k];
            s.joint = joint;
            s.joint_velocity = joint_velocity;
        }
        total
    }

    /// The linear momentum the body must have at the end of a solved step: its momentum now
    /// (the forward pass left each part's velocity in the scratch) plus the impulse of the
    /// root's drive over the step.
    pub(super) fn momentum_after(&self, root_acceleration: (DVec3, DVec3), h: f64) -> DVec3 {
        let now: DVec3 = self
            .scratch
            .iter()
            .zip(&self.parts)
            .zip(&self.rotation)
            .map(|((s, part), r)| part.mass * s.velocity.velocity_at(s.joint + *r * part.com_local))
            .sum();
        let root_force = self.root_wrench0.1 - self.root_armature.1 * root_acceleration.1;
        now + h * root_force
    }

    /// Gives the present state the linear momentum `goal` with a common velocity.
    pub(super) fn restore_momentum(&mut self, goal: DVec3) {
        let error = goal - self.linear_momentum();
        self.hips_velocity += self.common_velocity_for(error);
    }

    /// The common velocity (m/s) that adds `momentum` to the body; zero below rounding.
    pub(super) fn common_velocity_for(&self, momentum: DVec3) -> DVec3 {
        if self.total_mass <= 0.0 || !momentum.is_finite() {
            return DVec3::ZERO;
        }
        let v = momentum / self.total_mass;
        if v.length_squared() < MOMENTUM_EPSILON * MOMENTUM_EPSILON {
            DVec3::ZERO
        } else {
            v
        }
    }

    /// Adds `H⁻¹ Jᵀ M Δv` at the present configuration to the state (each part's angular
    /// velocity, the hips' linear velocity); leaves the state as it was if the solve was not
    /// finite.
    pub(super) fn project(&mut self, impulses: &[(Vec3, Vec3)], targets: &DriveTargets) {
        let n = self.parts.len();
        let saved_hips = self.hips_velocity;
        let mut zero = std::mem::take(&mut self.momentum_angular);
        zero.clear();
        zero.resize(n, DVec3::ZERO);
        let saved_angular = std::mem::replace(&mut self.angular, zero);
        self.hips_velocity = DVec3::ZERO;
        // Positions and rigid inertias at rest (no velocity products, no PD terms).
        self.forward_pass(targets, &[], 0.0);
        let mut subtree = std::mem::take(&mut self.momentum);
        subtree.clear();
        subtree.extend((0..n).map(|k| {
            let (dv, dw) = impulses[k];
            let com = self.scratch[k].joint + self.rotation[k] * self.parts[k].com_local;
            let motion = Motion::of_point(d3(dw), com, d3(dv));
            self.scratch[k].articulated.mul_motion(motion)
        }));
        for k in (1..n).rev() {
            if let Some(p) = self.parts[k].parent {
                let child = subtree[k];
                subtree[p] = subtree[p] + child;
            }
        }
        // Generalized momentum: each ball joint's share is its subtree's angular momentum
        // about the joint (Sᵀh), the root's the whole momentum about the hips.
        for (scratch, momentum) in self.scratch.iter_mut().zip(&subtree).skip(1) {
            scratch.tau0 = momentum.moment_about(scratch.joint);
        }
        self.root_wrench0 = (subtree[0].moment_about(self.hips), subtree[0].force);
        self.root_armature = (0.0, DVec3::ZERO);
        self.momentum = subtree;
        // H q̇ = p is forward dynamics at zero velocity with p as the force: one ABA sweep.
        self.backward_pass();
        let root = self.solve_root();
        self.distribute(root);
        self.momentum_angular = std::mem::replace(&mut self.angular, saved_angular);
        self.hips_velocity = saved_hips;
        let finite = root.1.is_finite()
            && self
                .scratch
                .iter()
                .all(|s| s.acceleration.angular.is_finite());
        if finite {
            for (w, s) in self.angular.iter_mut().zip(&self.scratch) {
                *w += s.acceleration.angular;
            }
            self.hips_velocity += root.1;
        }
    }
}
