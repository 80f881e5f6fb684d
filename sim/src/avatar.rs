//! One avatar in the main world: its body, controller, stiffness, input track and tracking
//! simulation, and the per-step stages the world runs on it.

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, PoseVelocity, RigidTransform, Skeleton};
use rapier3d::prelude::{ImpulseJointHandle, PhysicsWorld};

use crate::articulated::MomentumDefect;
use crate::balance::{BalanceRig, BalanceStatus, Plan};
use crate::body::gains::{PdGains, gains_for, tracking_gains};
use crate::body::{BodyModel, PartShape};
use crate::config::{Controller, SimConfig};
use crate::error::SimError;
use crate::kinematics::DriveTargets;
use crate::main_drive::{DriveInput, MainDrive};
use crate::pin;
use crate::reflex::ReflexState;
use crate::rig::{ColliderSetup, Rig};
use crate::robustness::{TargetOutcome, is_blown_up, sanitize_target};
use crate::target::{TargetSample, TargetTrack, blend_pose, mean_velocity};
use crate::tracking::{TrackingSim, tracking_root};

/// Counters of one avatar's input and recovery events.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AvatarCounters {
    /// Targets refused (NaN, infinite, degenerate, out of order).
    pub rejected_targets: u64,
    /// Targets used after clamping (teleports, absurd speeds, non-unit rotations).
    pub clamped_targets: u64,
    /// Times the avatar blew up and was reset to the input pose.
    pub resets: u64,
}

/// A switch to ONEWAY in progress: the kinematic pose moves from `from` to the input.
struct Blend {
    from: Pose,
    elapsed: f32,
}

/// One avatar's simulation state.
pub(crate) struct AvatarSim {
    pub model: BodyModel,
    pub config: SimConfig,
    controller: Controller,
    k_stiff: f32,
    weak: Vec<PdGains>,
    strong: Vec<PdGains>,
    pub rig: Rig,
    tracking: TrackingSim,
    drive: MainDrive,
    tracking_in_sync: bool,
    track: TargetTrack,
    blend: Option<Blend>,
    pub previous: Vec<RigidTransform>,
    pub current: Vec<RigidTransform>,
    targets: DriveTargets,
    /// The input pose at the end of the current step (what the body should match).
    end_pose: Pose,
    /// The goal at the end of the current step: the input, or what the balance made of it.
    goal_end: Pose,
    end_velocity: PoseVelocity,
    pins: Vec<(usize, ImpulseJointHandle)>,
    /// The balance layer; `None` without [`SimConfig::balance`] or legs.
    balance: Option<BalanceRig>,
    reflex: ReflexState,
    /// The trunk's parts (spine to head, and the shoulders): what the load reflex watches
    /// and stiffens.
    trunk: Vec<bool>,
    /// Whether the load reflex may answer this step's deflection: not while only another
    /// avatar touches the body (a partner's push or hug is the performers' to act out); a
    /// gift pressing on it, or a bend that no partner holds, it answers.
    reflex_allowed: bool,
    pub counters: AvatarCounters,
}

impl AvatarSim {
    /// Builds the avatar in the main world (and its own tracking world) at its start pose.
    #[allow(
        clippy::too_many_arguments,
        reason = "internal constructor called from one place"
    )]
    pub fn new(
        main: &mut PhysicsWorld,
        skeleton: &Skeleton,
        vertices_by_bone: Option<&[Vec<Vec3>]>,
        config: SimConfig,
        controller: Controller,
        start_hips: Option<Vec3>,
        colliders: ColliderSetup,
        now: f64,
        dt: f32,
    ) -> Result<Self, SimError> {
        let model = BodyModel::build(skeleton, vertices_by_bone, &config.body)?;
        let weak = gains_for(&model, config.weak);
        let strong = gains_for(&model, config.strong);
        let mut pose = skeleton.rest_pose();
        if let Some(h) = start_hips.filter(|h| h.is_finite()) {
            pose.hips_position = h;
        }
        let velocity = PoseVelocity::default();
        let targets = DriveTargets::from_pose(&model, &pose, &velocity);
        let transforms = targets.part_transforms(&model);
        let velocities = targets.part_velocities(&model, &transforms);
        let rig = Rig::insert(main, &model, &transforms, &velocities, Some(colliders));
        rig.release_motors(main);
        let factor = config.tracking_gain_factor;
        let tracking = TrackingSim::new(
            &model,
            &targets,
            tracking_gains(&weak, &model, factor, config.tracking_critical_damping),
            tracking_root(config.root, factor, config.tracking_critical_damping),
            dt,
        );
        let drive = MainDrive::new(&model, &targets);
        let mut pins = Vec::new();
        if let Some(gains) = config.foot_pinning {
            for bone in [
                HumanoidBone::LeftFoot,
                HumanoidBone::RightFoot,
                HumanoidBone::LeftLowerLeg,
                HumanoidBone::RightLowerLeg,
            ] {
                if let Some(k) = model.part_of(bone) {
                    pins.push((k, pin::insert(main, &rig, k, transforms[k], gains, None)));
                }
            }
        }
        let balance = config
            .balance
            .and_then(|b| BalanceRig::new(main, &rig, &model, &transforms, b));
        let track = TargetTrack::new(
            TargetSample {
                time: now,
                pose: pose.clone(),
                velocity,
            },
            config.limits.max_extrapolation_s,
        );
        let k_stiff = config.k_stiff.clamp(0.0, 100.0);
        let trunk = model
            .parts()
            .iter()
            .map(|p| crate::reflex::is_trunk(p.bone))
            .collect();
        let mut avatar = Self {
            model,
            config,
            controller: Controller::Pliant,
            k_stiff,
            weak,
            strong,
            rig,
            tracking,
            drive,
            tracking_in_sync: true,
            track,
            blend: None,
            previous: transforms.clone(),
            current: transforms,
            targets,
            goal_end: pose.clone(),
            end_pose: pose,
            end_velocity: PoseVelocity::default(),
            pins,
            balance,
            reflex: ReflexState::default(),
            trunk,
            reflex_allowed: true,
            counters: AvatarCounters::default(),
        };
        if controller == Controller::Oneway {
            avatar.rig.set_kinematic(main, true);
        }
        avatar.controller = controller;
        Ok(avatar)
    }

    pub fn controller(&self) -> Controller {
        self.controller
    }

    pub fn k_stiff(&self) -> f32 {
        self.k_stiff
    }

    /// The load reflex's stiffening in force (1 = relaxed).
    pub fn load_stiffening(&self) -> f32 {
        self.reflex.stiffening()
    }

    /// Sets k_stiff (clamped to 0..100; NaN ignored). Returns whether it was accepted.
    pub fn set_k_stiff(&mut self, k: f32) -> bool {
        if !k.is_finite() {
            return false;
        }
        self.k_stiff = k.clamp(0.0, 100.0);
        true
    }

    /// The joint gains of the weak PD (PD-WEAK and PLIANT), part order.
    pub fn weak_gains(&self) -> &[PdGains] {
        &self.weak
    }

    /// The joint gains of PD-STRONG, part order.
    pub fn strong_gains(&self) -> &[PdGains] {
        &self.strong
    }

    /// Validates and stores a target.
    pub fn set_target(&mut self, time: f64, pose: &Pose, velocity: &PoseVelocity) -> TargetOutcome {
        let latest = self.track.latest();
        match sanitize_target(time, pose, velocity, Some(latest), &self.config.limits) {
            Ok((sample, clamped)) => {
                self.track.push(sample);
                if clamped {
                    self.counters.clamped_targets += 1;
                    TargetOutcome::Clamped
                } else {
                    TargetOutcome::Accepted
                }
            }
            Err(why) => {
                self.counters.rejected_targets += 1;
                tracing::debug!("target rejected: {why}");
                TargetOutcome::Rejected
            }
        }
    }

    /// Switches controller without a jump: into ONEWAY the pose blends from the simulated
    /// one to the input over `switch_blend_s`; out of ONEWAY the bodies keep the velocity of
    /// their kinematic motion; PLIANT restarts its tracking sim at the input.
    pub fn set_controller(&mut self, main: &mut PhysicsWorld, controller: Controller, dt: f32) {
        if controller == self.controller {
            return;
        }
        let was_oneway = self.controller == Controller::Oneway;
        if controller == Controller::Oneway {
            self.blend = Some(Blend {
                from: self.simulated_pose(),
                elapsed: 0.0,
            });
            self.rig.set_kinematic(main, true);
        } else if was_oneway {
            self.blend = None;
            self.rig.set_kinematic(main, false);
            let velocities: Vec<(Vec3, Vec3)> = self
                .previous
                .iter()
                .zip(&self.current)
                .map(|(a, b)| finite_difference(a, b, dt))
                .collect();
            let current = self.current.clone();
            self.rig.teleport(main, &self.model, &current, &velocities);
        }
        self.drive.forget();
        self.let_go_balance(main);
        // Whatever the switch, the tracking sim restarts at the input: it ran on while the
        // controller did not use it, or (out of ONEWAY) sat at the pose it was made in.
        self.tracking_in_sync = false;
        self.controller = controller;
    }

    /// Restarts the tracking sim at the input pose and velocity at the next step (a new or
    /// returning input source: the tracking body must not carry the old one's motion).
    pub fn resync_tracking(&mut self) {
        self.tracking_in_sync = false;
    }

    /// Stage 1 of a step: sample the input at the step's end `t + dt`, step the tracking sim (PLIANT), and set
    /// the main-sim drives (or the kinematic targets for ONEWAY).
    pub fn drive(&mut self, main: &mut PhysicsWorld, t: f64, dt: f32) {
        let (end_pose, end_velocity) = self.track.sample_at(t + f64::from(dt));
        self.end_pose = end_pose;
        let mut goal_end = self.end_pose.clone();
        let plan = self.plan_balance(main, &mut goal_end, dt);
        // The goal of a step starts where the previous step's goal ended, so the goal path
        // is continuous whatever the input does: a live sample that differs from what was
        // expected (a new sample after a held one, a correction) is a change of the goal
        // *velocity* over one step, never a jump the PDs would not see. The implicit PD aims
        // at q_goal(t) + dt·ω_goal, so ω is the step's mean velocity between both ends: the
        // PD aims exactly at the input pose of the step's end. (The input's own velocities
        // come from backward differences and filters and lag by half an input interval or
        // more; they are used only to extrapolate past the newest sample.)
        let start = std::mem::replace(&mut self.goal_end, goal_end);
        let resync = self.controller.uses_feedforward()
            && (!self.tracking_in_sync || !self.tracking.is_finite());
        let (pose, velocity) = if resync {
            // The tracking sim restarts on the goal path with the input's own velocity (no
            // one-step catch-up from a goal that went stale while it was not used).
            (start, end_velocity.clone())
        } else {
            let v = mean_velocity(&start, &self.goal_end, dt);
            (start, v)
        };
        self.targets = DriveTargets::from_pose(&self.model, &pose, &velocity);
        self.end_velocity = end_velocity;
        match self.controller {
            Controller::Oneway => {
                let mut kinematic = self.end_pose.clone();
                if let Some(blend) = &mut self.blend {
                    blend.elapsed += dt;
                    let x = (blend.elapsed / self.config.switch_blend_s.max(1e-3)).min(1.0);
                    let w = x * x * (3.0 - 2.0 * x);
                    kinematic = blend_pose(&blend.from, &kinematic, w);
                    if x >= 1.0 {
                        self.blend = None;
                    }
                }
                let rest = PoseVelocity::default();
                let transforms = DriveTargets::from_pose(&self.model, &kinematic, &rest)
                    .part_transforms(&self.model);
                self.rig.set_next_kinematic(main, &transforms);
            }
            Controller::PdWeak | Controller::PdStrong | Controller::Pliant => {
                self.rig.clear_forces(main);
                let k = self.k_stiff;
                let gains = if self.controller == Controller::PdStrong {
                    &self.strong
                } else {
                    &self.weak
                };
                let mut stiffening = 1.0;
                let mut allowed_defect = MomentumDefect::default();
                let feedforward = if self.controller == Controller::Pliant {
                    if !self.tracking_in_sync || !self.tracking.is_finite() {
                        self.tracking.reset(&self.model, &self.targets);
                        self.tracking_in_sync = true;
                        self.reflex.relax();
                    }
                    if let Some(reflex) = &self.config.load_reflex {
                        // Both bodies are at the step's start: their difference is what
                        // contact has done. A partner's touch is not a load.
                        let deflection = if self.reflex_allowed {
                            self.tracking.deflection_of(&self.current, &self.trunk)
                        } else {
                            0.0
                        };
                        stiffening = self.reflex.update(reflex, deflection, self.k_stiff, dt);
                    }
                    if let Some(plan) = &plan {
                        stiffening = stiffening.max(plan.brace);
                    }
                    self.tracking.step(&self.targets);
                    allowed_defect = self.tracking.momentum_defect();
                    Some((self.tracking.wrenches(), self.config.feedforward_root))
                } else {
                    None
                };
                let input = DriveInput {
                    targets: &self.targets,
                    gains,
                    k_stiff: k,
                    stiffening,
                    stiffened: &self.trunk,
                    max_step_frequency: self
                        .config
                        .load_reflex
                        .map_or(f32::INFINITY, |r| r.max_step_frequency),
                    root: self.config.root,
                    root_horizontal: plan.as_ref().map(|p| {
                        // Letting go: from the compliant gains to the configured ones.
                        let stiff = (self.config.root.linear_p * k, self.config.root.linear_d * k);
                        let blend = |soft: f32, stiff: f32| {
                            soft.max(1e-6).powf(1.0 - p.release) * stiff.max(1e-6).powf(p.release)
                        };
                        (
                            blend(p.root_horizontal.0, stiff.0),
                            blend(p.root_horizontal.1, stiff.1),
                        )
                    }),
                    feedforward,
                    allowed_defect: self.config.momentum_bookkeeping.then_some(allowed_defect),
                };
                self.drive.apply(main, &self.rig, &self.model, &input, dt);
                if let Some(gains) = self.config.foot_pinning {
                    // While the balance holds the feet, it alone does.
                    let on = plan.is_none();
                    let transforms = self.targets.part_transforms(&self.model);
                    let velocities = self.targets.part_velocities(&self.model, &transforms);
                    for &(k, joint) in &self.pins {
                        pin::set_enabled(main, joint, on);
                        if on {
                            pin::drive(main, joint, transforms[k], velocities[k], gains);
                        }
                    }
                }
                if let Some(balance) = &self.balance {
                    balance.drive_pins(main, plan.as_ref());
                }
            }
        }
    }

    /// The balance's plan for this step (rewriting `goal`), or `None` while it is idle.
    fn plan_balance(&mut self, main: &PhysicsWorld, goal: &mut Pose, dt: f32) -> Option<Plan> {
        let pliant = self.controller == Controller::Pliant;
        self.balance.as_mut()?.plan(
            main,
            &self.rig,
            &self.model,
            &self.current,
            (&self.goal_end, goal),
            pliant,
            self.k_stiff,
            dt,
        )
    }

    /// Stops the balance at once and frees the feet (a reset, a controller switch).
    fn let_go_balance(&mut self, main: &mut PhysicsWorld) {
        if let Some(balance) = &mut self.balance {
            balance.let_go(main);
        }
    }

    /// Tells the balance which parts gifts touched in the last step (`touched(part)`).
    pub fn set_gift_touch(&mut self, touched: impl Fn(usize) -> bool) {
        if let Some(balance) = &mut self.balance {
            balance.set_gift_touch(&self.model, touched);
        }
    }

    /// Adds an impulse gifts gave the body (N·s, world) for the balance to answer.
    pub fn add_push(&mut self, impulse: Vec3) {
        if let Some(balance) = &mut self.balance {
            balance.add_push(impulse);
        }
    }

    /// What the balance layer is doing; `None` without one.
    pub fn balance_status(&self) -> Option<BalanceStatus> {
        self.balance.as_ref().map(|b| b.status(&self.model))
    }

    /// Tells the avatar what touched its body in the last step: a gift (pressing with at
    /// least the hit impulse), another avatar.
    pub fn set_contact(&mut self, gift: bool, partner: bool) {
        self.reflex_allowed = gift || !partner;
    }

    /// Stage 3 of a step: read the new body poses; reset the avatar if it blew up. Returns
    /// whether it was reset.
    pub fn read_back(&mut self, main: &mut PhysicsWorld) -> bool {
        std::mem::swap(&mut self.previous, &mut self.current);
        if self.controller != Controller::Oneway {
            self.rig.snap_joints(main, &self.model);
        }
        self.rig.transforms(main, &mut self.current);
        if self.controller == Controller::Oneway {
            // Kinematic: the bodies are where the input put them, however fast it moved.
            return false;
        }
        self.rig.limit_joint_speeds(
            main,
            &self.model,
            self.config.limits.max_body_joint_speed,
            &self.targets,
        );
        let rest = PoseVelocity::default();
        let goal = DriveTargets::from_pose(&self.model, &self.end_pose, &rest);
        let goal_transforms = goal.part_transforms(&self.model);
        let limits = &self.config.limits;
        let blown = self.rig.bodies.iter().zip(&goal_transforms).any(|(&h, g)| {
            main.bodies.get(h).is_none_or(|b| {
                is_blown_up(
                    b.translation(),
                    b.linvel(),
                    b.angvel(),
                    g.translation,
                    limits,
                )
            })
        });
        if !blown {
            return false;
        }
        let targets = DriveTargets::from_pose(&self.model, &self.end_pose, &self.end_velocity);
        let velocities = targets.part_velocities(&self.model, &goal_transforms);
        self.rig
            .teleport(main, &self.model, &goal_transforms, &velocities);
        self.tracking.reset(&self.model, &targets);
        self.drive.forget();
        self.reflex.relax();
        self.let_go_balance(main);
        self.goal_end.clone_from(&self.end_pose);
        self.current.clone_from(&goal_transforms);
        self.previous.clone_from(&goal_transforms);
        self.counters.resets += 1;
        tracing::warn!("avatar simulation blew up; reset to the input pose");
        true
    }

    /// The simulated body as a normalized pose; bones without a body copy the input.
    pub fn simulated_pose(&self) -> Pose {
        pose_from_transforms(&self.model, &self.current, &self.end_pose)
    }

    /// The input pose the current body state corresponds to.
    pub fn input_pose(&self) -> &Pose {
        &self.end_pose
    }

    /// Every simulated bone with its transform after the last step.
    pub fn bone_transforms(&self) -> impl Iterator<Item = (HumanoidBone, RigidTransform)> + '_ {
        self.model
            .parts()
            .iter()
            .zip(&self.current)
            .map(|(p, t)| (p.bone, *t))
    }

    /// Part transforms between the last two steps (`alpha` 0 = previous, 1 = current).
    pub fn interpolated(&self, alpha: f32) -> Vec<RigidTransform> {
        let a = alpha.clamp(0.0, 1.0);
        self.previous
            .iter()
            .zip(&self.current)
            .map(|(p, c)| {
                RigidTransform::new(
                    p.translation.lerp(c.translation, a),
                    p.rotation.slerp(c.rotation, a),
                )
            })
            .collect()
    }

    /// (bone, shape) of every part.
    pub fn shapes(&self) -> Vec<(HumanoidBone, PartShape)> {
        self.model
            .parts()
            .iter()
            .map(|p| (p.bone, p.shape))
            .collect()
    }

    /// Removes the avatar's bodies from the main world.
    pub fn remove(&self, main: &mut PhysicsWorld) {
        self.rig.remove(main);
    }
}

/// Builds a normalized pose from part transforms; `fallback` supplies the bones without one.
pub(crate) fn pose_from_transforms(
    model: &BodyModel,
    transforms: &[RigidTransform],
    fallback: &Pose,
) -> Pose {
    let mut pose = fallback.clone();
    for (k, part) in model.parts().iter().enumerate() {
        let rotation = match part.parent {
            None => transforms[k].rotation,
            Some(p) => transforms[p].rotation.inverse() * transforms[k].rotation,
        };
        pose.rotations[part.bone.index()] = rotation.normalize();
    }
    pose.hips_position = transforms[0].translation;
    pose
}

/// (joint linear velocity, angular velocity) that moves `a` to `b` in `dt`.
fn finite_difference(a: &RigidTransform, b: &RigidTransform, dt: f32) -> (Vec3, Vec3) {
    let inv = 1.0 / dt.max(1e-6);
    let mut delta = b.rotation * a.rotation.inverse();
    if delta.w < 0.0 {
        delta = -delta;
    }
    let delta: Quat = delta;
    (
        (b.translation - a.translation) * inv,
        delta.to_scaled_axis() * inv,
    )
}
