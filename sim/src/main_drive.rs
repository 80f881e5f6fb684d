//! The main world's joint drives: every PD (weak ×k_stiff, or strong) and the feedforward
//! solved together by the articulated-body solver on the main world's present state, and
//! applied to rapier's bodies as torque pairs.
//!
//! Why not rapier's motors: a motor is a soft constraint row that PGS relaxes one at a time,
//! so a chain of stiff rows (k_stiff 9: hips → spine → … → head) never converges in a
//! budget and the braced body is much softer than its gains (sim/README.md). Solved in
//! reduced coordinates, the implicit PD is exact for the whole tree in one O(n) sweep;
//! rapier keeps what it is good at: the ball joints' point constraints, contacts, friction,
//! gifts and springs. Contacts act on the PDs one step later (the solve sees the state,
//! not this step's contact impulses), which keeps the PD implicit with respect to the body.

use glam::Vec3;
use pliant_avatar::RigidTransform;
use rapier3d::prelude::PhysicsWorld;

use crate::articulated::{ArticulatedBody, MomentumDefect, RootPd};
use crate::body::BodyModel;
use crate::body::gains::PdGains;
use crate::config::RootGains;
use crate::kinematics::DriveTargets;
use crate::rig::{DriveWrenches, Rig};

/// (linear, angular) velocity of every part, part order.
type PartVelocities = Vec<(Vec3, Vec3)>;

/// Reusable state of one avatar's main-world drive.
pub struct MainDrive {
    body: ArticulatedBody,
    transforms: Vec<RigidTransform>,
    velocities: Vec<(Vec3, Vec3)>,
    /// The body's own end-of-step state of the last drive (joint-point form), and the
    /// centre-of-mass velocities set on rapier then; `None` after a teleport.
    last: Option<(PartVelocities, PartVelocities)>,
    /// The main world's centre-of-mass velocities now, and their change since they were set.
    now: Vec<(Vec3, Vec3)>,
    gains: Vec<PdGains>,
    extra: DriveWrenches,
}

/// What drives the body this step.
pub struct DriveInput<'a> {
    /// The goal.
    pub targets: &'a DriveTargets,
    /// Joint gains before k_stiff (part order).
    pub gains: &'a [PdGains],
    /// k_stiff: multiplies every joint and root gain.
    pub k_stiff: f32,
    /// The load reflex's factor on the P of the joints `stiffened` selects (D grows with its
    /// square root); 1 = none.
    pub stiffening: f32,
    /// Which joints (part order) the load reflex stiffens.
    pub stiffened: &'a [bool],
    /// The largest `ω·dt` the stiffening may give a joint ([`crate::LoadReflex`]'s
    /// `max_step_frequency`; infinite = no limit).
    pub max_step_frequency: f32,
    /// Root gains before k_stiff.
    pub root: RootGains,
    /// The balance's compliant root ([`crate::Balance`]): horizontal linear (P, D) that
    /// replace the root's (not scaled by k_stiff); `None`: the root PD as configured.
    pub root_horizontal: Option<(f32, f32)>,
    /// The tracking sim's torques (PLIANT), and whether its root wrench is fed too.
    pub feedforward: Option<(&'a DriveWrenches, bool)>,
    /// With momentum bookkeeping ([`crate::SimConfig::momentum_bookkeeping`]): the
    /// momentum the tracking sim's step of the same input left out (PLIANT), which this body
    /// keeps too so that the feedforward means the same motion; zero without a tracking sim
    /// (`articulated::momentum`). `None`: no bookkeeping.
    pub allowed_defect: Option<MomentumDefect>,
}

impl MainDrive {
    /// A drive for `model`, starting at `targets`.
    pub fn new(model: &BodyModel, targets: &DriveTargets) -> Self {
        Self {
            body: ArticulatedBody::new(model, targets),
            transforms: Vec::new(),
            velocities: Vec::new(),
            last: None,
            now: Vec::new(),
            gains: Vec::new(),
            extra: DriveWrenches::default(),
        }
    }

    /// Solves this step's drive torques from the main world's state and adds them to the
    /// rig's bodies (the caller has cleared their forces).
    pub fn apply(
        &mut self,
        main: &mut PhysicsWorld,
        rig: &Rig,
        model: &BodyModel,
        input: &DriveInput<'_>,
        dt: f32,
    ) {
        rig.transforms(main, &mut self.transforms);
        match self.last.take() {
            Some((end, set)) => {
                // The tree continues from its own end-of-step state (so it integrates as
                // the tracking sim does); what rapier changed — contacts, springs — is
                // projected onto it with the mass matrix, keeping the momentum.
                rig.com_velocities(main, &mut self.now);
                for (now, set) in self.now.iter_mut().zip(&set) {
                    *now = (now.0 - set.0, now.1 - set.1);
                }
                self.body
                    .set_state(&self.transforms, &end, Some(&self.now), input.targets);
                self.last = Some((end, set));
            }
            None => {
                rig.velocities(main, model, &mut self.velocities);
                self.body
                    .set_state(&self.transforms, &self.velocities, None, input.targets);
            }
        }
        self.gains.clear();
        let stiffening = input.stiffening.max(1.0);
        // ω = √(P/I) ≤ c/dt  ⇔  P ≤ (c/dt)²·I.
        let frequency_limit = (input.max_step_frequency / dt).powi(2);
        self.gains
            .extend(
                input
                    .gains
                    .iter()
                    .zip(model.parts())
                    .enumerate()
                    .map(|(k, (g, part))| {
                        let g = g.scaled(input.k_stiff);
                        if !input.stiffened.get(k).copied().unwrap_or(false) || stiffening <= 1.0 {
                            return g;
                        }
                        let most = frequency_limit * part.subtree_inertia / g.stiffness;
                        let factor = if most.is_finite() {
                            stiffening.min(most).max(1.0)
                        } else {
                            stiffening
                        };
                        PdGains {
                            stiffness: g.stiffness * factor,
                            damping: g.damping * factor.sqrt(),
                        }
                    }),
            );
        let extra = input.feedforward.map(|(ff, with_root)| {
            self.extra.clone_from(ff);
            if !with_root {
                self.extra.root_force = Vec3::ZERO;
                self.extra.root_torque = Vec3::ZERO;
            }
            &self.extra
        });
        let mut root = RootPd::from(input.root.scaled(input.k_stiff));
        if let Some((p, d)) = input.root_horizontal {
            (root.linear_p.x, root.linear_p.z) = (p, p);
            (root.linear_d.x, root.linear_d.z) = (d, d);
        }
        self.body.set_momentum_bookkeeping(input.allowed_defect);
        self.body.drive_velocities(
            input.targets,
            &self.gains,
            root,
            extra,
            dt,
            &mut self.velocities,
        );
        rig.set_velocities(main, &self.velocities);
        let (mut end, mut set) = self.last.take().unwrap_or_default();
        self.body.end_state(&mut end);
        set.clone_from(&self.velocities);
        self.last = Some((end, set));
    }

    /// Forgets the last drive's state: the bodies were moved by something else (a
    /// teleport, a kinematic phase), so the next drive starts from the world's state.
    pub fn forget(&mut self) {
        self.last = None;
    }
}
