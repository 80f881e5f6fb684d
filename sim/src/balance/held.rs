//! The balance layer in one avatar's main world: its state, the world pins that hold its
//! feet, and what gifts did to the body in the last step — the glue between
//! [`BalanceState`] (which only plans) and the avatar's step.

use glam::Vec3;
use pliant_avatar::{Pose, RigidTransform};
use rapier3d::prelude::{ImpulseJointHandle, PhysicsWorld};

use super::{BalanceState, BalanceStatus, Plan};
use crate::body::BodyModel;
use crate::config::Balance;
use crate::pin;
use crate::rig::Rig;

/// The most a foot pin exerts, in the body's weights (see [`pin::insert`]): a foot carries
/// the body, a few times its weight at most.
const FOOT_FORCE_BODY_WEIGHTS: f32 = 3.0;

/// One avatar's balance layer with its foot pins (off while it is idle).
pub struct BalanceRig {
    config: Balance,
    state: BalanceState,
    /// (foot part, its pin), left then right.
    pins: [(usize, ImpulseJointHandle); 2],
    /// Impulse gifts gave the body in the last step, N·s (what the balance answers).
    push: Vec3,
    /// Whether a gift touched each foot or its shank in the last step. Such a foot is not
    /// held (a foot pinned under a fallen weight, or against a gift lying by it, would be
    /// squeezed out at speed): the gift moves it, as without the balance.
    feet_touched: [bool; 2],
}

impl BalanceRig {
    /// The balance of `model` in `main` (its pins inserted, off); `None` when the model lacks
    /// a leg.
    pub fn new(
        main: &mut PhysicsWorld,
        rig: &Rig,
        model: &BodyModel,
        transforms: &[RigidTransform],
        config: Balance,
    ) -> Option<Self> {
        let state = BalanceState::new(model)?;
        let cap = FOOT_FORCE_BODY_WEIGHTS * 9.81 * model.total_mass();
        let pins = state.feet().map(|k| {
            let joint = pin::insert(main, rig, k, transforms[k], config.foot_gains, Some(cap));
            pin::set_enabled(main, joint, false);
            (k, joint)
        });
        Some(Self {
            config,
            state,
            pins,
            push: Vec3::ZERO,
            feet_touched: [false; 2],
        })
    }

    /// Adds an impulse gifts gave the body (N·s, world) for the balance to answer.
    pub fn add_push(&mut self, impulse: Vec3) {
        if impulse.is_finite() {
            self.push += impulse;
        }
    }

    /// Tells the balance which parts gifts touched in the last step (`touched(part)`).
    pub fn set_gift_touch(&mut self, model: &BodyModel, touched: impl Fn(usize) -> bool) {
        self.feet_touched = self.pins.map(|(k, _)| {
            let shank = model.parts()[k].parent;
            touched(k) || shank.is_some_and(&touched)
        });
    }

    /// This step's plan (rewriting `goal`, the input at the step's end; `start` is the goal
    /// at its start), or `None` while the layer is idle. `current` are the main body's part
    /// transforms now; the layer runs only under PLIANT (`pliant`).
    #[allow(
        clippy::too_many_arguments,
        reason = "one call site; the step's inputs are separate things"
    )]
    pub fn plan(
        &mut self,
        main: &PhysicsWorld,
        rig: &Rig,
        model: &BodyModel,
        current: &[RigidTransform],
        (start, goal): (&Pose, &mut Pose),
        pliant: bool,
        k_stiff: f32,
        dt: f32,
    ) -> Option<Plan> {
        let push = std::mem::take(&mut self.push);
        if !pliant {
            self.state.let_go();
            return None;
        }
        let hips = rig.joint_state(main, model, 0)?;
        let feet = self.state.feet().map(|k| current[k]);
        self.state.plan(
            &self.config,
            model,
            start,
            goal,
            hips,
            feet,
            self.feet_touched,
            push,
            k_stiff,
            dt,
        )
    }

    /// Holds the feet where `plan` says, or frees them while the layer is idle.
    pub fn drive_pins(&self, main: &mut PhysicsWorld, plan: Option<&Plan>) {
        for (&(k, joint), touched) in self.pins.iter().zip(self.feet_touched) {
            let foot = plan
                .filter(|_| !touched)
                .and_then(|p| p.feet.iter().find(|f| f.0 == k));
            pin::set_enabled(main, joint, foot.is_some());
            if let Some(&(_, goal, velocity)) = foot {
                pin::drive(main, joint, goal, velocity, self.config.foot_gains);
            }
        }
    }

    /// Stops at once and frees the feet (a reset, a controller switch).
    pub fn let_go(&mut self, main: &mut PhysicsWorld) {
        self.state.let_go();
        self.drive_pins(main, None);
    }

    /// What the layer is doing.
    pub fn status(&self, model: &BodyModel) -> BalanceStatus {
        self.state.status(model)
    }
}
