//! An O(n) articulated-body solver (Featherstone's ABA) for one avatar's tree of ball
//! joints on a floating hips, with every joint PD and the root PD integrated implicitly.
//!
//! Why: the tracking simulation has no contacts, only stiff (×1000) PDs on a chain. An
//! iterative joint solver (rapier's PGS) never quite converges such a chain, so the torques
//! it reads back are off and the main simulation lags (sim/README.md). In reduced
//! coordinates the joints cannot drift apart, and the implicit PD is exact: the PD's
//! dependence on the end-of-step velocity, `−h(hP + D)·q̈`, is a joint-space "armature" that
//! ABA folds into each joint's 3×3 inertia, so the step solves
//! `(M + h(hP + D))·q̈ = τ₀ − C` exactly, in one sweep, and the torque each PD exerted is
//! known exactly: `τ = τ₀ − h(hP + D)·q̈`.
//!
//! The PD law is the one rapier's ForceBased motors use, so both simulations mean the same
//! thing by a gain: `τ = P(e + h·ω_goal) + D·ω_goal − (hP + D)·ω⁺` (spring at the predicted
//! pose, target advanced by `h·ω_goal`, damper on the end-of-step velocity). Gyroscopic
//! torques are left out, as in the main simulation (its rigid bodies are built with gyroscopic
//! forces disabled), so a torque means the same acceleration in both.

mod momentum;
mod part;
mod spatial;

use glam::{DMat3, DQuat, DVec3, Quat, Vec3};
use pliant_avatar::RigidTransform;

use crate::body::BodyModel;
use crate::body::gains::PdGains;
use crate::config::RootGains;
use crate::kinematics::DriveTargets;
use crate::rig::DriveWrenches;
pub use momentum::MomentumDefect;
use part::{PartConstants, PartScratch};
use spatial::{Force, Inertia, Motion, skew, solve6};

/// The root PD as the solver applies it: linear gains per world axis (the balance's
/// compliant root is soft horizontally and keeps the paper's stiffness vertically),
/// angular gains as [`RootGains`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootPd {
    /// Linear P per world axis, N/m.
    pub linear_p: Vec3,
    /// Linear D per world axis, N·s/m.
    pub linear_d: Vec3,
    /// Angular P, N·m/rad.
    pub angular_p: f32,
    /// Angular D, N·m·s/rad.
    pub angular_d: f32,
}

impl From<RootGains> for RootPd {
    fn from(g: RootGains) -> Self {
        Self {
            linear_p: Vec3::splat(g.linear_p),
            linear_d: Vec3::splat(g.linear_d),
            angular_p: g.angular_p,
            angular_d: g.angular_d,
        }
    }
}

/// One avatar's body as an articulated tree (floating hips, ball joints), in f64.
#[derive(Clone, Debug)]
pub struct ArticulatedBody {
    parts: Vec<PartConstants>,
    /// World rotation of every part.
    rotation: Vec<DQuat>,
    /// World angular velocity of every part.
    angular: Vec<DVec3>,
    /// Hips joint position and velocity, world.
    hips: DVec3,
    hips_velocity: DVec3,
    scratch: Vec<PartScratch>,
    /// Explicit root PD wrench of this step: (moment about the hips, force).
    root_wrench0: (DVec3, DVec3),
    /// Root armatures `h(hP + D)`: (angular, linear per world axis).
    root_armature: (f64, DVec3),
    /// Subtree momenta and a zero velocity field for [`ArticulatedBody::set_state`]'s
    /// projection (kept to avoid allocating).
    momentum: Vec<Force>,
    momentum_angular: Vec<DVec3>,
    total_mass: f64,
    /// The linear momentum [`ArticulatedBody::set_state`] restores when it next reads the
    /// world back (set by [`ArticulatedBody::drive_velocities`]); `None` after a reset.
    momentum_goal: Option<DVec3>,
    /// What the last [`ArticulatedBody::step`]'s first-order integration left out of the
    /// linear momentum.
    step_defect: MomentumDefect,
    /// Momentum bookkeeping in [`ArticulatedBody::drive_velocities`]: the defect it allows,
    /// or `None` for none.
    allowed_defect: Option<MomentumDefect>,
}

/// Velocity changes (squared, (m/s)² and (rad/s)²) below which [`ArticulatedBody::set_state`]
/// does not project: the joint solver's rounding-level corrections, not a contact.
const IMPULSE_EPSILON: f32 = 1e-10;

fn d3(v: Vec3) -> DVec3 {
    v.as_dvec3()
}

fn dq(q: Quat) -> DQuat {
    q.as_dquat().normalize()
}

/// The rotation vector (axis × angle, short arc) of a unit quaternion.
fn rotation_vector(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let s = q.xyz().length();
    if s < 1e-12 {
        return q.xyz() * 2.0;
    }
    q.xyz() * (2.0 * s.atan2(q.w) / s)
}

impl ArticulatedBody {
    /// The body of `model`, at the pose and velocity of `targets`.
    pub fn new(model: &BodyModel, targets: &DriveTargets) -> Self {
        let parts: Vec<PartConstants> = model
            .parts()
            .iter()
            .map(|p| PartConstants {
                parent: p.parent,
                offset_in_parent: p
                    .parent
                    .map(|q| d3(p.joint_in_world - model.parts()[q].joint_in_world))
                    .unwrap_or(DVec3::ZERO),
                mass: f64::from(p.mass),
                com_local: d3(p.inertia.com),
                inertia_local: p.inertia.inertia.as_dmat3(),
            })
            .collect();
        let n = parts.len();
        let mut body = Self {
            parts,
            rotation: vec![DQuat::IDENTITY; n],
            angular: vec![DVec3::ZERO; n],
            hips: DVec3::ZERO,
            hips_velocity: DVec3::ZERO,
            scratch: vec![PartScratch::default(); n],
            root_wrench0: (DVec3::ZERO, DVec3::ZERO),
            root_armature: (0.0, DVec3::ZERO),
            momentum: Vec::with_capacity(n),
            momentum_angular: Vec::with_capacity(n),
            total_mass: 0.0,
            momentum_goal: None,
            step_defect: MomentumDefect::default(),
            allowed_defect: None,
        };
        body.total_mass = body.parts.iter().map(|p| p.mass).sum();
        body.reset(model, targets);
        body
    }

    /// Puts the body exactly at `targets`' pose and velocity.
    pub fn reset(&mut self, model: &BodyModel, targets: &DriveTargets) {
        self.momentum_goal = None;
        self.step_defect = MomentumDefect::default();
        let transforms = targets.part_transforms(model);
        let velocities = targets.part_velocities(model, &transforms);
        // World rotations composed in f64 exactly as the PDs compose their goals, so a body
        // reset onto a still input feels no torque at all (an f32 composition would leave
        // ~1e-7 rad of error, which the ×1000 gains turn into a feedforward of noise).
        let n = self.parts.len().min(transforms.len());
        for (k, velocity) in velocities.iter().enumerate().take(n) {
            let local = dq(targets.rotation[k]);
            self.rotation[k] = match self.parts[k].parent {
                None => local,
                Some(p) => self.rotation[p] * local,
            };
            self.angular[k] = d3(velocity.1);
        }
        self.hips = d3(targets.hips_position);
        self.hips_velocity = d3(velocities[0].0);
    }

    /// The largest joint angle, over the parts `which` selects, between this body and a
    /// body in `transforms` (part order, world rotations): how far contact has bent the
    /// other body away from this one, rad.
    pub fn max_joint_deflection(&self, transforms: &[RigidTransform], which: &[bool]) -> f64 {
        let mut max = 0.0_f64;
        for (k, part) in self.parts.iter().enumerate() {
            if !which.get(k).copied().unwrap_or(false) {
                continue;
            }
            let (Some(p), Some(t), Some(tp)) = (
                part.parent,
                transforms.get(k),
                part.parent.and_then(|p| transforms.get(p)),
            ) else {
                continue;
            };
            let own = self.rotation[p].inverse() * self.rotation[k];
            let other = dq(tp.rotation).inverse() * dq(t.rotation);
            let angle = rotation_vector(own * other.inverse()).length();
            if angle.is_finite() {
                max = max.max(angle);
            }
        }
        max
    }

    /// Whether the whole state is finite.
    pub fn is_finite(&self) -> bool {
        self.hips.is_finite()
            && self.hips_velocity.is_finite()
            && self.rotation.iter().all(|q| q.is_finite())
            && self.angular.iter().all(|w| w.is_finite())
    }

    /// World transform (joint, rotation) of every part.
    #[cfg(test)]
    pub fn transforms(&self, out: &mut Vec<RigidTransform>) {
        out.clear();
        let mut joints: Vec<DVec3> = Vec::with_capacity(self.parts.len());
        for (k, part) in self.parts.iter().enumerate() {
            let joint = match part.parent {
                None => self.hips,
                Some(p) => joints[p] + self.rotation[p] * part.offset_in_parent,
            };
            joints.push(joint);
            out.push(RigidTransform::new(
                joint.as_vec3(),
                self.rotation[k].as_quat().normalize(),
            ));
        }
    }

    /// Advances one step of `dt` seconds with every joint PD (`gains`, part order) and the
    /// root PD (`root`) driving toward `targets`; writes what each PD exerted to `out`.
    pub fn step(
        &mut self,
        targets: &DriveTargets,
        gains: &[PdGains],
        root: RootPd,
        dt: f32,
        out: &mut DriveWrenches,
    ) {
        let h = f64::from(dt);
        let root_acceleration = self.solve(targets, gains, root, None, h);
        self.report(root_acceleration, out);
        let expected = self.momentum_after(root_acceleration, h);
        self.integrate(root_acceleration, h, expected);
    }

    /// Puts the body in a given state: part transforms (joint, rotation) and velocities
    /// (joint-point linear velocity, angular velocity), part order. Only the hips' position
    /// and linear velocity are used besides the rotations and angular velocities: the
    /// other joints follow from the rotations, so the tree integrates exactly as the
    /// tracking sim's does.
    ///
    /// `impulses`, when given, is a velocity change per part (centre-of-mass linear,
    /// angular) that another solver applied on top (the main world's contacts and springs).
    /// It need not satisfy the joints (an iterative contact solver leaves a residual), so it
    /// is projected onto the tree's motions in the metric of the mass matrix,
    /// `Δq̇ = H⁻¹ Jᵀ M Δv`: the tree motion with the same generalized momentum. Its root
    /// rows are the total linear and angular momentum, so the projection keeps both
    /// exactly — what a contact gave one part reaches the whole body instead of being lost
    /// with the part's off-joint velocity. `targets` only sizes the solve.
    pub fn set_state(
        &mut self,
        transforms: &[RigidTransform],
        velocities: &[(Vec3, Vec3)],
        impulses: Option<&[(Vec3, Vec3)]>,
        targets: &DriveTargets,
    ) {
        let n = self.parts.len();
        for (k, (t, v)) in transforms.iter().zip(velocities).enumerate().take(n) {
            self.rotation[k] = dq(t.rotation);
            self.angular[k] = d3(v.1);
        }
        if let (Some(t), Some(v)) = (transforms.first(), velocities.first()) {
            self.hips = d3(t.translation);
            self.hips_velocity = d3(v.0);
        }
        let goal = self.momentum_goal.take();
        if let (Some(_), Some(goal)) = (impulses, goal) {
            // The end state read at the world's new configuration: what the drive promised
            // the momentum would be is restored before the contacts are added.
            self.restore_momentum(goal);
        }
        if let Some(impulses) = impulses.filter(|i| i.len() >= n)
            && impulses.iter().any(|(v, w)| {
                v.length_squared() > IMPULSE_EPSILON || w.length_squared() > IMPULSE_EPSILON
            })
        {
            self.project(impulses, targets);
        }
    }

    /// The end-of-step state of the last [`ArticulatedBody::drive_velocities`] per part:
    /// (joint-point linear velocity, angular velocity), the form [`Self::set_state`] takes.
    pub fn end_state(&self, out: &mut Vec<(Vec3, Vec3)>) {
        out.clear();
        out.extend(
            self.scratch
                .iter()
                .map(|s| (s.end_joint_velocity.as_vec3(), s.end_angular.as_vec3())),
        );
    }

    /// The drives of the next step of `dt` from the present state — every joint PD and the
    /// root PD solved implicitly against the whole tree's dynamics, plus the given `extra`
    /// torques (feedforward; joint torques in the parent frame) — as what they do: every
    /// part's velocity at the end of the step, `(centre-of-mass velocity, angular
    /// velocity)`, as the tree's velocity field at the present configuration (so it
    /// satisfies the joints' velocity constraints exactly). Setting these on the main
    /// world's bodies is applying the drives with no joint solver error left.
    ///
    /// With momentum bookkeeping ([`Self::set_momentum_bookkeeping`]), the velocities carry
    /// the linear momentum the drives and the root wrench give, less the allowed defect, and
    /// the next [`Self::set_state`] restores it at the world's new configuration.
    pub fn drive_velocities(
        &mut self,
        targets: &DriveTargets,
        gains: &[PdGains],
        root: RootPd,
        extra: Option<&DriveWrenches>,
        dt: f32,
        out: &mut Vec<(Vec3, Vec3)>,
    ) {
        let h = f64::from(dt);
        let root_acceleration = self.solve(targets, gains, root, extra, h);
        let allowed = self.allowed_defect;
        let expected = self.momentum_after(root_acceleration, h);
        self.momentum_goal = allowed.map(|a| expected - a.at_end);
        out.clear();
        let mut out_momentum = DVec3::ZERO;
        for (k, part) in self.parts.iter().enumerate() {
            let angular = self.angular[k] + h * self.scratch[k].acceleration.angular;
            let v_joint = match part.parent {
                None => self.hips_velocity + h * root_acceleration.1,
                Some(p) => {
                    let parent = self.scratch[p];
                    parent.end_joint_velocity
                        + parent
                            .end_angular
                            .cross(self.scratch[k].joint - parent.joint)
                }
            };
            self.scratch[k].end_angular = angular;
            self.scratch[k].end_joint_velocity = v_joint;
            let com_velocity = v_joint + angular.cross(self.rotation[k] * part.com_local);
            out_momentum += part.mass * com_velocity;
            out.push((com_velocity.as_vec3(), angular.as_vec3()));
        }
        let Some(allowed) = allowed else {
            return;
        };
        let shift = self.common_velocity_for(expected - allowed.at_start - out_momentum);
        if shift != DVec3::ZERO {
            let shift32 = shift.as_vec3();
            for ((v, _), s) in out.iter_mut().zip(&mut self.scratch) {
                *v += shift32;
                s.end_joint_velocity += shift;
            }
        }
    }

    /// One implicit solve: the root's acceleration, with every part's in the scratch.
    fn solve(
        &mut self,
        targets: &DriveTargets,
        gains: &[PdGains],
        root: RootPd,
        extra: Option<&DriveWrenches>,
        h: f64,
    ) -> (DVec3, DVec3) {
        self.root_pd(targets, root, h);
        self.forward_pass(targets, gains, h);
        if let Some(extra) = extra {
            self.add_explicit(extra);
        }
        self.backward_pass();
        let root_acceleration = self.solve_root();
        self.distribute(root_acceleration);
        root_acceleration
    }

    /// Adds explicit torques (and the root wrench) to this step's explicit drive terms.
    fn add_explicit(&mut self, extra: &DriveWrenches) {
        for k in 1..self.parts.len() {
            let Some(p) = self.parts[k].parent else {
                continue;
            };
            if let Some(torque) = extra.joint_torque_in_parent.get(k) {
                let world = self.rotation[p] * d3(*torque);
                if world.is_finite() {
                    self.scratch[k].tau0 += world;
                }
            }
        }
        let (moment, force) = (d3(extra.root_torque), d3(extra.root_force));
        if moment.is_finite() && force.is_finite() {
            self.root_wrench0.0 += moment;
            self.root_wrench0.1 += force;
        }
    }

    /// Positions, velocities, velocity-product terms, rigid inertias and the explicit PD
    /// torques, root to leaves.
    fn forward_pass(&mut self, targets: &DriveTargets, gains: &[PdGains], h: f64) {
        for k in 0..self.parts.len() {
            let part = &self.parts[k];
            let rotation = self.rotation[k];
            let angular = self.angular[k];
            let (joint, joint_velocity, bias_acceleration, tau0, armature) = match part.parent {
                None => {
                    // Root "joint" q̇₀ = (ω₀, v_H); Ṡ₀q̇₀ = (0, v_H × ω₀).
                    let bias = Motion::new(DVec3::ZERO, self.hips_velocity.cross(angular));
                    (self.hips, self.hips_velocity, bias, DVec3::ZERO, 0.0)
                }
                Some(p) => {
                    let parent_rotation = self.rotation[p];
                    let parent = self.scratch[p];
                    let joint = parent.joint + parent_rotation * part.offset_in_parent;
                    let joint_velocity = parent.velocity.velocity_at(joint);
                    let relative = angular - self.angular[p];
                    // S q̇ = (ω_rel, O × ω_rel); Ṡ q̇ = (0, Ȯ × ω_rel).
                    let bias = Motion::new(DVec3::ZERO, joint_velocity.cross(relative));
                    let g = gains.get(k).copied().unwrap_or_default();
                    let (stiffness, damping) = (f64::from(g.stiffness), f64::from(g.damping));
                    let goal = parent_rotation * dq(targets.rotation[k]);
                    let error = rotation_vector(goal * rotation.inverse());
                    let goal_velocity = parent_rotation * d3(targets.angular_velocity[k]);
                    let tau0 = stiffness * (error + h * goal_velocity) + damping * goal_velocity
                        - (h * stiffness + damping) * relative;
                    (
                        joint,
                        joint_velocity,
                        bias,
                        tau0,
                        h * (h * stiffness + damping),
                    )
                }
            };
            let velocity = Motion::of_point(angular, joint, joint_velocity);
            let inertia_at_com = {
                let r = DMat3::from_quat(rotation);
                r * part.inertia_local * r.transpose()
            };
            let com = joint + rotation * part.com_local;
            let inertia = Inertia::rigid(part.mass, com, inertia_at_com);
            // v ×* I v is Newton–Euler's velocity product; its couple ω × I_c ω is the
            // gyroscopic torque, which the main simulation leaves out: so do we.
            let gyroscopic = angular.cross(inertia_at_com * angular);
            let bias_force = velocity.cross_force(inertia.mul_motion(velocity))
                - Force {
                    moment: gyroscopic,
                    force: DVec3::ZERO,
                };
            let s = &mut self.scratch[k];
            s.joint = joint;
            s.joint_velocity = joint_velocity;
            s.velocity = velocity;
            s.bias_acceleration = bias_acceleration;
            s.articulated = inertia;
            s.bias_force = bias_force;
            s.tau0 = tau0;
            s.armature = armature;
        }
    }

    /// The explicit part of the root PD (hips to its world goal) and its armatures.
    fn root_pd(&mut self, targets: &DriveTargets, root: RootPd, h: f64) {
        let (lp, ld) = (d3(root.linear_p), d3(root.linear_d));
        let (ap, ad) = (f64::from(root.angular_p), f64::from(root.angular_d));
        let goal_velocity = d3(targets.hips_velocity);
        let force = lp * (d3(targets.hips_position) - self.hips + h * goal_velocity)
            + ld * goal_velocity
            - (h * lp + ld) * self.hips_velocity;
        let goal_angular = d3(targets.angular_velocity[0]);
        let error = rotation_vector(dq(targets.rotation[0]) * self.rotation[0].inverse());
        let moment =
            ap * (error + h * goal_angular) + ad * goal_angular - (h * ap + ad) * self.angular[0];
        self.root_wrench0 = (moment, force);
        self.root_armature = (h * (h * ap + ad), h * (h * lp + ld));
    }

    /// Articulated inertias and bias forces, leaves to root.
    fn backward_pass(&mut self) {
        for k in (1..self.parts.len()).rev() {
            let Some(p) = self.parts[k].parent else {
                continue;
            };
            let s = self.scratch[k];
            let ox = skew(s.joint);
            let ia = s.articulated;
            // U = I^A S with S = [1; [O]×]: U_moment = a + b[O]×, U_force = bᵀ + c[O]×.
            let u_moment = ia.a + ia.b * ox;
            let u_force = ia.b.transpose() + ia.c * ox;
            // D = Sᵀ U + armature, Sᵀ f = n − O × f.
            let d = u_moment - ox * u_force + DMat3::from_diagonal(DVec3::splat(s.armature));
            let d_inv = d.inverse();
            let u = s.tau0 - s.bias_force.moment_about(s.joint);
            // I^a = I^A − U D⁻¹ Uᵀ, p^a = p^A + I^a c + U D⁻¹ u.
            let ud = u_moment * d_inv;
            let fd = u_force * d_inv;
            let reduced = ia.sub(&Inertia {
                a: ud * u_moment.transpose(),
                b: ud * u_force.transpose(),
                c: fd * u_force.transpose(),
            });
            let d_inv_u = d_inv * u;
            let passed = s.bias_force
                + reduced.mul_motion(s.bias_acceleration)
                + Force {
                    moment: u_moment * d_inv_u,
                    force: u_force * d_inv_u,
                };
            let sk = &mut self.scratch[k];
            sk.u_moment = u_moment;
            sk.u_force = u_force;
            sk.d_inv = d_inv;
            sk.u = u;
            let sp = &mut self.scratch[p];
            sp.articulated = sp.articulated.add(&reduced);
            sp.bias_force = sp.bias_force + passed;
        }
    }

    /// The root's acceleration `(ω̇₀, v̇_H)` with the implicit root PD; stores the explicit
    /// root wrench for the readback.
    fn solve_root(&self) -> (DVec3, DVec3) {
        let s = self.scratch[0];
        // Shift the articulated inertia to the hips point H: S₀ = [[1, 0], [[H]×, 1]].
        let hx = skew(s.joint);
        let ia = s.articulated;
        let at_hips = Inertia {
            a: ia.a + ia.b * hx + hx.transpose() * ia.b.transpose() + hx.transpose() * ia.c * hx,
            b: ia.b + hx.transpose() * ia.c,
            c: ia.c,
        };
        let (angular_armature, linear_armature) = self.root_armature;
        let with_armature = Inertia {
            a: at_hips.a + DMat3::from_diagonal(DVec3::splat(angular_armature)),
            b: at_hips.b,
            c: at_hips.c + DMat3::from_diagonal(linear_armature),
        };
        let (moment0, force0) = self.root_wrench0;
        let p = s.bias_force;
        // u₀ = τ₀ − S₀ᵀ p^A − S₀ᵀ I^A c₀.
        let pc = p + ia.mul_motion(s.bias_acceleration);
        let rhs_angular = moment0 - pc.moment_about(s.joint);
        let rhs_linear = force0 - pc.force;
        solve6(&with_armature, rhs_angular, rhs_linear).unwrap_or((DVec3::ZERO, DVec3::ZERO))
    }

    /// Joint and spatial accelerations root to leaves from the root's (into the scratch).
    fn distribute(&mut self, root: (DVec3, DVec3)) {
        let n = self.parts.len();
        let s0 = self.scratch[0];
        self.scratch[0].acceleration =
            Motion::new(root.0, root.1 + s0.joint.cross(root.0)) + s0.bias_acceleration;
        for k in 1..n {
            let Some(p) = self.parts[k].parent else {
                continue;
            };
            let s = self.scratch[k];
            let a = self.scratch[p].acceleration + s.bias_acceleration;
            let qdd = s.d_inv
                * (s.u - s.u_moment.transpose() * a.angular - s.u_force.transpose() * a.linear);
            let sk = &mut self.scratch[k];
            sk.joint_acceleration = qdd;
            sk.acceleration = a + Motion::new(qdd, s.joint.cross(qdd));
        }
    }

    /// The torques the drives exert during the step (the implicit part at the solved
    /// accelerations).
    fn report(&self, root: (DVec3, DVec3), out: &mut DriveWrenches) {
        let n = self.parts.len();
        out.joint_torque_in_parent.clear();
        out.joint_torque_in_parent.resize(n, Vec3::ZERO);
        for k in 1..n {
            let Some(p) = self.parts[k].parent else {
                continue;
            };
            let s = self.scratch[k];
            let torque = s.tau0 - s.armature * s.joint_acceleration;
            out.joint_torque_in_parent[k] = (self.rotation[p].inverse() * torque).as_vec3();
        }
        let (moment0, force0) = self.root_wrench0;
        let (angular_armature, linear_armature) = self.root_armature;
        out.root_torque = (moment0 - angular_armature * root.0).as_vec3();
        out.root_force = (force0 - linear_armature * root.1).as_vec3();
    }

    /// Semi-implicit Euler: new velocities, then poses from them (rotations with rapier's
    /// linearized update). What the step leaves out of
    /// the `expected` linear momentum, at the start and at the new configuration, is
    /// recorded ([`Self::momentum_defect`]), not corrected: it is part of the motion a
    /// feedforward computed here describes.
    fn integrate(&mut self, root: (DVec3, DVec3), h: f64, expected: DVec3) {
        let n = self.parts.len();
        for k in 0..n {
            self.angular[k] += h * self.scratch[k].acceleration.angular;
        }
        self.hips_velocity += h * root.1;
        self.step_defect.at_start = expected - self.linear_momentum();
        self.hips += h * self.hips_velocity;
        for k in 0..n {
            let turn = h * self.angular[k];
            if turn == DVec3::ZERO {
                // A body at rest stays bit-for-bit where it is (renormalizing would move it
                // by rounding, and the ×1000 gains would feed that forward as noise).
                continue;
            }
            // Rapier's solver turns a body by the linearized quaternion update
            // `normalize((1, hω/2)·q)` (an angle of 2·atan(hω/2), not hω), and the main
            // world's bodies move that way: the tree turns the same way, so a feedforward
            // computed here is the same motion there. With the exact map, every large
            // per-step turn (a 60 Hz held-sample staircase turns the elbow 0.6 rad in one
            // step) left the main body 2-3 % behind the tracking body.
            let half = 0.5 * turn;
            let update = DQuat::from_xyzw(half.x, half.y, half.z, 1.0);
            self.rotation[k] = (update * self.rotation[k]).normalize();
        }
        self.step_defect.at_end = expected - self.linear_momentum();
    }
}

#[cfg(test)]
mod tests;
