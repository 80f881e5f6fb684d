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

use crate::articulated::ArticulatedBody;
use crate::body::BodyModel;
use crate::body::gains::PdGains;
use crate::config::RootGains;
use crate::kinematics::DriveTargets;
use crate::rig::{DriveWrenches, Rig};

/// Reusable state of one avatar's main-world drive.
pub struct MainDrive {
    body: ArticulatedBody,
    transforms: Vec<RigidTransform>,
    velocities: Vec<(Vec3, Vec3)>,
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
    /// Root gains before k_stiff.
    pub root: RootGains,
    /// The tracking sim's torques (PLIANT), and whether its root wrench is fed too.
    pub feedforward: Option<(&'a DriveWrenches, bool)>,
}

impl MainDrive {
    /// A drive for `model`, starting at `targets`.
    pub fn new(model: &BodyModel, targets: &DriveTargets) -> Self {
        Self {
            body: ArticulatedBody::new(model, targets),
            transforms: Vec::new(),
            velocities: Vec::new(),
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
        rig.velocities(main, model, &mut self.velocities);
        self.body.set_state(&self.transforms, &self.velocities);
        self.gains.clear();
        self.gains
            .extend(input.gains.iter().map(|g| g.scaled(input.k_stiff)));
        let extra = input.feedforward.map(|(ff, with_root)| {
            self.extra.clone_from(ff);
            if !with_root {
                self.extra.root_force = Vec3::ZERO;
                self.extra.root_torque = Vec3::ZERO;
            }
            &self.extra
        });
        self.body.drive_velocities(
            input.targets,
            &self.gains,
            input.root.scaled(input.k_stiff),
            extra,
            dt,
            &mut self.velocities,
        );
        rig.set_velocities(main, &self.velocities);
    }
}
