//! The balance layer ([`crate::Balance`], beyond the paper §5): when a heavy push arrives,
//! the root turns compliant, the feet stay where they stand and the body steps, then comes
//! back to the performer's stance and lets go.
//!
//! It works on the *goal*, before either simulation sees it, so the tracking sim's
//! feedforward describes the balanced motion and PLIANT follows it without lag:
//! - the root's goal stays the tracked root; the main root PD becomes a soft, critically
//!   damped spring horizontally ([`Plan::root_horizontal`]), so a push moves the whole body
//!   instead of folding the spine around a nailed pelvis, and it comes back on its own;
//! - each leg is re-solved (two bones, [`leg`]) to put its foot where the foot stands, seen
//!   from where the main body's hips will be at the end of the step, and a world PD holds the
//!   foot there ([`Plan::feet`]): planted feet do not skate however the root moves;
//! - the place a foot should stand is under the performer's stance, carried along by where
//!   the root is going (its position plus its velocity times the time a critically damped
//!   spring takes to its peak, `1/(e·ω)`, a capture point for this root); a foot farther
//!   than [`crate::Balance::step_threshold`] from it steps there, one foot at a time;
//! - the hips come down when a foot is out of reach, and only then.
//!
//! Free of pushes the layer is idle and the goal is the input, bit for bit.

mod held;
mod leg;

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, PoseVelocity, RigidTransform};
use serde::Serialize;

use crate::body::BodyModel;
use crate::config::Balance;
use crate::kinematics::DriveTargets;
pub use held::BalanceRig;
use leg::Leg;

/// The leg length (hip to ankle, m) [`Balance::root_frequency`] is given for.
const REFERENCE_LEG_M: f32 = 0.8;
/// The push impulses' memory, s: pushes closer together than this add up.
const PUSH_MEMORY_S: f32 = 0.1;
/// The root counts as at rest below this speed relative to the tracked root, m/s, and with
/// its capture point within [`REST_CAPTURE_M`] of the tracked root.
const REST_SPEED: f32 = 0.03;
/// See [`REST_SPEED`], m.
const REST_CAPTURE_M: f32 = 0.01;
/// How long the root must be at rest before settling steps and letting go, s.
const REST_FOR_S: f32 = 0.1;
/// The floor counts as clear this long after a gift last touched a foot, s.
const CLEAR_FOR_S: f32 = 0.5;
/// Seconds over which the layer hands the body back to the input.
const RELEASE_S: f32 = 0.3;
/// The layer lets go once the root is this close to the tracked root, m.
const LET_GO_M: f32 = 0.005;
/// A swinging foot lands (stands) once it is this close to where it was carried, m...
const LANDED_M: f32 = 0.003;
/// ...or this share of its swing time late at the most.
const MAX_LATE_SHARE: f32 = 0.5;
/// The share of a swing in which the foot travels across; in the rest it comes down.
const ACROSS_SHARE: f32 = 0.75;
/// A swinging foot stays at least this share of the stance's width away from the other
/// foot sideways (no crossed legs).
const MIN_WIDTH_SHARE: f32 = 0.5;
/// Fastest a foot is carried, leg lengths per second.
const MAX_FOOT_SPEED: f32 = 5.0;
/// Longest step from the stance foot, in leg lengths.
const MAX_STEP: f32 = 0.9;
/// A leg may stretch to this share of its length before the hips come down (or as far as
/// the performer's own leg is stretched).
const STRETCH: f32 = 0.97;
/// The hips come down at most this much to let a foot reach, in leg lengths.
const MAX_DROP: f32 = 0.3;

/// What the balance layer is doing, for the panels and the evaluations.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BalanceStatus {
    /// Whether it is holding the body (a push is being taken); idle otherwise.
    pub active: bool,
    /// Steps completed since the avatar was added.
    pub steps: u64,
    /// The left foot, then the right.
    pub feet: [FootStatus; 2],
}

/// One foot as the balance layer holds it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct FootStatus {
    /// The foot's bone.
    pub bone: HumanoidBone,
    /// Whether it stands (carries weight and is held in place); `false` while it swings,
    /// and while the layer is idle.
    pub planted: bool,
    /// Where the layer holds its joint (the ankle), world, m.
    pub goal: Vec3,
}

/// This step's balance: the goal pose has been changed in place; these are the drives.
pub struct Plan {
    /// Horizontal (P, D) of the compliant root, N/m and N·s/m.
    pub root_horizontal: (f32, f32),
    /// Per foot (left, right): its world goal and the goal's (linear, angular) velocity.
    pub feet: [(usize, RigidTransform, (Vec3, Vec3)); 2],
    /// The stiffening of the trunk while the body takes the push (a factor on its joints'
    /// P, as the load reflex's).
    pub brace: f32,
    /// How far letting go has come (0 holding .. 1 handed back): the root's horizontal
    /// gains go from [`Plan::root_horizontal`] to the configured ones by it.
    pub release: f32,
}

/// A foot in the air.
#[derive(Clone, Copy, Debug)]
struct Swing {
    /// 0 = left, 1 = right.
    foot: usize,
    from: RigidTransform,
    elapsed: f32,
    duration: f32,
    lift: f32,
    /// Where it comes down: fixed once it starts coming down.
    landing: Option<RigidTransform>,
}

/// One avatar's balance state.
pub struct BalanceState {
    legs: [Leg; 2],
    mass: f32,
    active: bool,
    push: Vec3,
    planted: [RigidTransform; 2],
    goals: [RigidTransform; 2],
    swing: Option<Swing>,
    rest_s: f32,
    /// Seconds into letting go (feet, legs and root handed back to the input), if it has
    /// begun.
    release: Option<f32>,
    /// Seconds since a gift last touched a foot (or its shank).
    clear_s: f32,
    steps: u64,
}

fn flat(v: Vec3) -> Vec3 {
    Vec3::new(v.x, 0.0, v.z)
}

fn part_transforms(model: &BodyModel, pose: &Pose) -> Vec<RigidTransform> {
    DriveTargets::from_pose(model, pose, &PoseVelocity::default()).part_transforms(model)
}

impl BalanceState {
    /// The balance of `model`; `None` when it lacks a leg (thigh, shank and foot on each
    /// side): without feet there is nothing to stand on.
    pub fn new(model: &BodyModel) -> Option<Self> {
        let legs = [Leg::of(model, true)?, Leg::of(model, false)?];
        Some(Self {
            legs,
            mass: model.total_mass().max(1e-3),
            active: false,
            push: Vec3::ZERO,
            planted: [RigidTransform::default(); 2],
            goals: [RigidTransform::default(); 2],
            swing: None,
            rest_s: 0.0,
            release: None,
            clear_s: CLEAR_FOR_S,
            steps: 0,
        })
    }

    /// The foot parts (left, right).
    pub fn feet(&self) -> [usize; 2] {
        [self.legs[0].foot, self.legs[1].foot]
    }

    /// Goes idle at once (a reset, a controller switch): the next push starts afresh.
    pub fn let_go(&mut self) {
        self.active = false;
        self.push = Vec3::ZERO;
        self.swing = None;
        self.rest_s = 0.0;
        self.release = None;
    }

    /// What the layer is doing.
    pub fn status(&self, model: &BodyModel) -> BalanceStatus {
        let foot = |i: usize| FootStatus {
            bone: model.parts()[self.legs[i].foot].bone,
            planted: self.active && self.swing.is_none_or(|s| s.foot != i),
            goal: self.goals[i].translation,
        };
        BalanceStatus {
            active: self.active,
            steps: self.steps,
            feet: [foot(0), foot(1)],
        }
    }

    /// One step: `push` is the impulse gifts gave the body in the last step (N·s, world),
    /// `hips` the main body's hips joint (position, velocity) now, `feet` its feet (left,
    /// right) now, `touched` whether a gift touched each foot (or its shank) in the
    /// last step, `k_stiff` the body's stiffness, `start` the goal at the
    /// step's start and `goal` the input at its end. When the layer is (or becomes) active
    /// it rewrites `goal`'s legs and hips height and returns the drives; idle, it returns
    /// `None` and leaves `goal` alone.
    #[allow(
        clippy::too_many_arguments,
        reason = "one call site; the step's inputs are separate things"
    )]
    pub fn plan(
        &mut self,
        config: &Balance,
        model: &BodyModel,
        start: &Pose,
        goal: &mut Pose,
        hips: (Vec3, Vec3),
        feet: [RigidTransform; 2],
        touched: [bool; 2],
        push: Vec3,
        k_stiff: f32,
        dt: f32,
    ) -> Option<Plan> {
        let leg_length = 0.5 * (self.legs[0].length() + self.legs[1].length());
        // A pendulum's frequency goes as 1/√length: a small body sways back sooner, and the
        // same push carries its root less far.
        // k_stiff stiffens the compliant root as it does every gain (P ×k, D ×√k, so it stays
        // critically damped): a braced body is carried less far by the same push.
        let omega = config.root_frequency.max(0.5)
            * (REFERENCE_LEG_M / leg_length).sqrt()
            * k_stiff.max(0.1).sqrt();
        let reach_time = 1.0 / (std::f32::consts::E * omega);
        if push.is_finite() {
            self.push = self.push * (-dt / PUSH_MEMORY_S).exp() + flat(push);
        }
        // Cluttered: a gift touched a foot within the last CLEAR_FOR_S.
        self.clear_s = if touched.iter().any(|&t| t) {
            0.0
        } else {
            self.clear_s + dt
        };
        let cluttered = self.clear_s < CLEAR_FOR_S;
        if !self.active {
            // It steps only on a clear floor: with a gift against a foot the paper's root
            // takes the push.
            if cluttered || self.push.length() / self.mass * reach_time < config.trigger_m {
                return None;
            }
            // Every foot stands where it is (a gift may have knocked it off its place).
            self.planted = feet;
            self.goals = self.planted;
            self.active = true;
            self.swing = None;
            self.rest_s = 0.0;
        }
        let input = part_transforms(model, goal);
        let tracked_velocity = (goal.hips_position - start.hips_position) / dt.max(1e-6);
        let offset = flat(hips.0 - goal.hips_position);
        let relative_velocity = flat(hips.1 - tracked_velocity);
        let capture = offset + relative_velocity * reach_time;
        let home = |i: usize| {
            let t = input[self.legs[i].foot];
            RigidTransform::new(t.translation + capture, t.rotation)
        };
        // At rest: the root still by the tracked root, no foot in the air, both feet down
        // where they are held.
        let feet_held =
            (0..2).all(|i| (feet[i].translation - self.goals[i].translation).length() < LANDED_M);
        let at_rest = relative_velocity.length() < REST_SPEED
            && capture.length() < REST_CAPTURE_M
            && self.swing.is_none()
            && feet_held;
        self.rest_s = if at_rest { self.rest_s + dt } else { 0.0 };
        let rested = self.rest_s >= REST_FOR_S;

        // The swing in progress: advance; land at its end, once the foot is down where it
        // was carried (a foot that is still arriving is not standing yet).
        if let Some(swing) = &mut self.swing {
            swing.elapsed += dt;
            let i = swing.foot;
            let landed = (feet[i].translation - self.goals[i].translation).length() < LANDED_M
                || swing.elapsed >= (1.0 + MAX_LATE_SHARE) * swing.duration;
            if swing.elapsed >= swing.duration && landed {
                self.planted[i] = self.goals[i];
                self.swing = None;
                self.steps += 1;
            }
        }
        // A new step: the foot farthest from its place, if it is too far.
        if self.swing.is_none() {
            let error = |i: usize| flat(home(i).translation - self.planted[i].translation).length();
            let worst = if error(0) >= error(1) { 0 } else { 1 };
            let threshold = if rested {
                config.settle_m
            } else {
                config.step_threshold * leg_length
            };
            let far = error(worst);
            if far > threshold && !cluttered && self.release.is_none() {
                self.swing = Some(Swing {
                    foot: worst,
                    from: self.planted[worst],
                    elapsed: 0.0,
                    duration: config.swing_s.max(2.0 * dt),
                    lift: (config.lift * leg_length).min(0.5 * far).max(0.01),
                    landing: None,
                });
            } else if rested && offset.length() < LET_GO_M && self.release.is_none() {
                self.release = Some(0.0);
            }
        }
        // Letting go: over RELEASE_S the held feet move onto the input's, the legs turn onto
        // the input's and the root stiffens back to the configured PD, so that nothing jumps
        // when the layer stops. Once begun it runs to its end (a push meanwhile wakes the
        // layer again after it).
        if cluttered {
            // A gift against a foot: hand the body back (a foot held, or swung, against
            // gifts piled on the floor would be squeezed out at speed); a swinging foot
            // stands where it is carried now.
            if let Some(swing) = self.swing.take() {
                self.planted[swing.foot] = self.goals[swing.foot];
            }
            self.release.get_or_insert(0.0);
        }
        let release = match &mut self.release {
            Some(elapsed) => {
                *elapsed += dt;
                if *elapsed >= RELEASE_S {
                    self.let_go();
                    return None;
                }
                let x = *elapsed / RELEASE_S;
                x * x * (3.0 - 2.0 * x)
            }
            None => 0.0,
        };

        let mut goals = self.planted;
        if release > 0.0 {
            for (i, g) in goals.iter_mut().enumerate() {
                let to = input[self.legs[i].foot];
                *g = RigidTransform::new(
                    g.translation.lerp(to.translation, release),
                    g.rotation.slerp(to.rotation, release).normalize(),
                );
            }
        }
        if let Some(mut swing) = self.swing {
            let phase = (swing.elapsed / swing.duration).clamp(0.0, 1.0);
            let i = swing.foot;
            let target = swing
                .landing
                .unwrap_or_else(|| self.swing_target(i, home(i), &input));
            if phase >= ACROSS_SHARE {
                swing.landing = Some(target);
            }
            goals[i] = swing_goal(&swing, target, phase);
            self.swing = Some(swing);
        }
        // A foot is carried no faster than a swinging foot moves: a hit that jolts the root
        // moves the capture point at once, and a foot yanked after it at tens of m/s into
        // whatever lies on the floor would be launched.
        let most = MAX_FOOT_SPEED * leg_length * dt;
        for (g, last) in goals.iter_mut().zip(self.goals) {
            let step = g.translation - last.translation;
            if step.length() > most {
                g.translation = last.translation + step * (most / step.length());
            }
        }
        let feet = std::array::from_fn(|i| {
            let (a, b) = (self.goals[i], goals[i]);
            let mut turn = b.rotation * a.rotation.inverse();
            if turn.w < 0.0 {
                turn = -turn;
            }
            let velocity = (
                (b.translation - a.translation) / dt.max(1e-6),
                turn.to_scaled_axis() / dt.max(1e-6),
            );
            (self.legs[i].foot, b, velocity)
        });
        self.goals = goals;
        let legs_in = self.leg_rotations(model, goal);
        self.solve_legs(model, goal, hips, dt, leg_length);
        for (bone, input_rotation) in legs_in {
            let mut rotation = goal.rotations[bone];
            if release > 0.0 {
                rotation = rotation.slerp(input_rotation, release).normalize();
            }
            goal.rotations[bone] = rotation;
        }
        Some(Plan {
            root_horizontal: (self.mass * omega * omega, 2.0 * self.mass * omega),
            feet,
            brace: config.brace,
            release,
        })
    }

    /// (bone index, rotation) of both legs' bones in `pose`.
    fn leg_rotations(&self, model: &BodyModel, pose: &Pose) -> Vec<(usize, Quat)> {
        self.legs
            .iter()
            .flat_map(|l| [l.upper, l.lower, l.foot])
            .map(|k| {
                let bone = model.parts()[k].bone.index();
                (bone, pose.rotations[bone])
            })
            .collect()
    }

    /// Where swinging foot `i` should come down for `home`: on its own side of the other
    /// foot, within a step's length of it.
    fn swing_target(
        &self,
        i: usize,
        home: RigidTransform,
        input: &[RigidTransform],
    ) -> RigidTransform {
        let other = self.planted[1 - i].translation;
        let side_axis = input[self.legs[0].foot].translation - input[self.legs[1].foot].translation;
        let width = flat(side_axis).length();
        let side = flat(side_axis).normalize_or(Vec3::X) * if i == 0 { 1.0 } else { -1.0 };
        let mut target = home.translation;
        let lateral = flat(target - other).dot(side);
        if lateral < MIN_WIDTH_SHARE * width {
            target += side * (MIN_WIDTH_SHARE * width - lateral);
        }
        let leg_length = self.legs[i].length();
        let reach = flat(target - other);
        if reach.length() > MAX_STEP * leg_length {
            target = other
                + reach * (MAX_STEP * leg_length / reach.length())
                + Vec3::Y * (target.y - other.y);
        }
        RigidTransform::new(target, home.rotation)
    }

    /// Re-solves both legs of `goal` for the feet's goals, seen from where the main body's
    /// hips will be at the step's end, and lowers the goal's hips if a foot is out of reach.
    fn solve_legs(
        &self,
        model: &BodyModel,
        goal: &mut Pose,
        hips: (Vec3, Vec3),
        dt: f32,
        leg_length: f32,
    ) {
        // How far the hips must come down is measured from the tracked height; the legs are
        // solved from where the main body's hips will be (so they agree with the pins
        // whatever the hips do).
        let ahead = hips.0 + hips.1 * dt;
        let mut seen = goal.clone();
        seen.hips_position = Vec3::new(ahead.x, goal.hips_position.y, ahead.z);
        let parts = part_transforms(model, &seen);
        let drop = (0..2)
            .map(|i| {
                let leg = &self.legs[i];
                // As straight as the performer's own leg, or nearly straight.
                let own = parts[leg.foot].translation - parts[leg.upper].translation;
                let stretch = own.length().max(STRETCH * leg.length());
                leg.drop_to_reach(
                    parts[leg.upper].translation,
                    self.goals[i].translation,
                    stretch,
                )
            })
            .fold(0.0_f32, f32::max)
            .min(MAX_DROP * leg_length);
        goal.hips_position.y -= drop;
        let lift = ahead.y - goal.hips_position.y - drop;
        let parts: Vec<RigidTransform> = parts
            .into_iter()
            .map(|t| RigidTransform::new(t.translation + Vec3::Y * lift, t.rotation))
            .collect();
        for (leg, foot) in self.legs.iter().zip(self.goals) {
            leg.solve(model, &parts, foot.translation, foot.rotation, goal);
        }
    }
}

/// Where a swinging foot is at `phase` (0 lift-off, 1 landing) on its way to `target`:
/// across in a smooth-step over the first [`ACROSS_SHARE`] of it (then straight down, so a
/// foot that lags its way across still comes down where it should instead of sliding in),
/// up and down in a sine squared.
fn swing_goal(swing: &Swing, target: RigidTransform, phase: f32) -> RigidTransform {
    let across = (phase / ACROSS_SHARE).min(1.0);
    let s = across * across * (3.0 - 2.0 * across);
    let mut at = swing.from.translation.lerp(target.translation, s);
    // sin²: up and down with no speed at lift-off and touch-down (a foot coming down at
    // speed would dig into the floor before its PD stops it).
    at.y += swing.lift * (std::f32::consts::PI * phase).sin().powi(2);
    let rotation = swing.from.rotation.slerp(target.rotation, s).normalize();
    RigidTransform::new(at, rotation)
}
