//! The tracking-torque simulation (§3.3): the avatar alone in its own world, no collisions,
//! PD gains 1000× the main sim's, driven by the same input. The torques its implicit PDs
//! exert each step are τ_HG, the feedforward of the main simulation.

use crate::articulated::ArticulatedBody;
use crate::body::BodyModel;
use crate::body::gains::PdGains;
use crate::config::RootGains;
use crate::kinematics::DriveTargets;
use crate::rig::DriveWrenches;

/// Feedforward torques (N·m) and forces (N) smaller than this are rounding, not motion: a
/// millionth of what the weakest joint's PD exerts at a hundredth of a degree.
pub const ROUNDING_TORQUE: f32 = 1e-9;

/// One avatar's tracking simulation: the articulated-body solver (exact implicit PD, no
/// joint drift, no iteration count) driven by the ×1000 gains.
pub struct TrackingSim {
    body: ArticulatedBody,
    gains: Vec<PdGains>,
    root: RootGains,
    dt: f32,
    wrenches: DriveWrenches,
}

impl TrackingSim {
    /// Builds the tracking body at `targets`' pose and velocity.
    ///
    /// `gains` and `root` are the already multiplied (×1000) gains.
    pub fn new(
        model: &BodyModel,
        targets: &DriveTargets,
        gains: Vec<PdGains>,
        root: RootGains,
        dt: f32,
    ) -> Self {
        Self {
            body: ArticulatedBody::new(model, targets),
            gains,
            root,
            dt,
            wrenches: DriveWrenches::default(),
        }
    }

    /// Puts the tracking avatar exactly at `targets` (start-up, reset, controller switch).
    pub fn reset(&mut self, model: &BodyModel, targets: &DriveTargets) {
        self.body.reset(model, targets);
    }

    /// Steps once toward `targets` and returns τ_HG: what every PD exerted during the step.
    ///
    /// Torques below [`ROUNDING_TORQUE`] are set to zero: a tracking body resting on a still
    /// goal settles into a rounding-level limit cycle (~1e-14 N·m), and a contact solver
    /// can amplify any difference at all, so without this PLIANT under a still input would
    /// only be PD-WEAK to within chaos instead of exactly.
    pub fn step(&mut self, targets: &DriveTargets) -> &DriveWrenches {
        self.body.step(
            targets,
            &self.gains,
            self.root.into(),
            self.dt,
            &mut self.wrenches,
        );
        let round = |v: &mut glam::Vec3| {
            if v.length() < ROUNDING_TORQUE {
                *v = glam::Vec3::ZERO;
            }
        };
        for torque in &mut self.wrenches.joint_torque_in_parent {
            round(torque);
        }
        round(&mut self.wrenches.root_torque);
        round(&mut self.wrenches.root_force);
        &self.wrenches
    }

    /// τ_HG of the last step.
    pub fn wrenches(&self) -> &DriveWrenches {
        &self.wrenches
    }

    /// What the last step's first-order integration left out of the linear momentum
    /// (`articulated::momentum`).
    pub fn momentum_defect(&self) -> crate::articulated::MomentumDefect {
        self.body.momentum_defect()
    }

    /// The tracking avatar's current part transforms.
    #[cfg(test)]
    pub fn transforms(&self, out: &mut Vec<pliant_avatar::RigidTransform>) {
        self.body.transforms(out);
    }

    /// The largest joint angle, over the parts `which` selects, between the tracking body
    /// and the main body's part transforms: the bend that contact alone has caused, rad.
    pub fn deflection_of(&self, main: &[pliant_avatar::RigidTransform], which: &[bool]) -> f32 {
        self.body.max_joint_deflection(main, which) as f32
    }

    /// Whether the tracking body's state is finite.
    pub fn is_finite(&self) -> bool {
        self.body.is_finite()
    }
}

/// The tracking sim's root gains: ×factor, or with `critical` the dampers ×sqrt(factor)
/// (the root PD's own ratio D/P is kept, as eq. 6 has no inertia for the root).
pub(crate) fn tracking_root(root: RootGains, factor: f32, critical: bool) -> RootGains {
    let d = if critical { factor.sqrt() } else { factor };
    RootGains {
        linear_p: root.linear_p * factor,
        linear_d: root.linear_d * d,
        angular_p: root.angular_p * factor,
        angular_d: root.angular_d * d,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::body::gains::{gains_for, tracking_gains};
    use crate::config::{BodyConfig, SimConfig, WorldConfig};
    use glam::Quat;
    use pliant_avatar::{HumanoidBone, PoseVelocity, mannequin};

    /// Implicit PD stability of the tracking sim: ×1000 gains, a 90° joint target step; the
    /// error must fall below 1e-3 rad within 0.2 s and never grow back.
    /// Runs 0.2 s of 90° steps at two joints; returns the per-step error per joint.
    fn ninety_degree_steps(critical: bool) -> Vec<(HumanoidBone, Vec<f32>)> {
        let skeleton = mannequin::skeleton();
        let model = BodyModel::build(&skeleton, None, &BodyConfig::default()).expect("build");
        let config = SimConfig::default();
        let world = WorldConfig::default();
        let dt = 1.0 / world.rate_hz;
        let factor = config.tracking_gain_factor;
        let weak = gains_for(&model, config.weak);
        let gains = tracking_gains(&weak, &model, factor, critical);
        let rest = skeleton.rest_pose();
        let still = PoseVelocity::default();
        let start = DriveTargets::from_pose(&model, &rest, &still);
        let mut sim = TrackingSim::new(
            &model,
            &start,
            gains,
            tracking_root(config.root, factor, critical),
            dt,
        );
        let mut out = Vec::new();
        for (bone, goal) in [
            (
                HumanoidBone::RightLowerArm,
                Quat::from_rotation_y(std::f32::consts::FRAC_PI_2),
            ),
            (
                HumanoidBone::LeftUpperLeg,
                Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2),
            ),
        ] {
            let mut pose = rest.clone();
            pose.set_rotation(bone, goal);
            let targets = DriveTargets::from_pose(&model, &pose, &still);
            sim.reset(&model, &start);
            let k = model.part_of(bone).expect("part");
            let parent = model.parts()[k].parent.expect("parent");
            let mut errors = Vec::new();
            let mut transforms = Vec::new();
            let steps = (0.2 / dt).round() as usize;
            for _ in 0..steps {
                sim.step(&targets);
                sim.transforms(&mut transforms);
                let local = transforms[parent].rotation.inverse() * transforms[k].rotation;
                errors.push(local.angle_between(goal));
            }
            for (j, t) in transforms.iter().enumerate() {
                assert!(
                    t.translation.is_finite() && t.rotation.is_finite(),
                    "part {j}"
                );
            }
            out.push((bone, errors));
        }
        out
    }

    /// Implicit PD stability of the tracking sim: ×1000 gains and a 90° target step: the
    /// error never grows and, critically damped, is below 1e-3 rad after 0.2 s.
    #[test]
    fn a_ninety_degree_step_with_thousandfold_gains_settles_without_oscillation() {
        for (bone, errors) in ninety_degree_steps(true) {
            let last = errors[errors.len() - 1];
            assert!(
                last < 1e-3,
                "{bone}: error after 0.2 s {last} rad ({errors:?})"
            );
            // No oscillation growth: once below 1°, it never climbs back above it.
            let settled = errors.iter().position(|&e| e < 0.0175).expect("settles");
            assert!(
                errors[settled..].iter().all(|&e| e < 0.0175),
                "{bone}: {errors:?}"
            );
            assert!(
                errors
                    .iter()
                    .all(|&e| e <= std::f32::consts::FRAC_PI_2 + 1e-3)
            );
        }
    }

    /// With the paper's D ×1000 (ζ ≈ 32) the same step decays monotonically with the
    /// overdamped time constant D/P; 0.2 s is not enough for 1e-3 rad (see README).
    #[test]
    fn the_papers_overdamped_tracking_gains_decay_monotonically() {
        for (bone, errors) in ninety_degree_steps(false) {
            assert!(
                errors.windows(2).all(|w| w[1] <= w[0] + 1e-5),
                "{bone}: {errors:?}"
            );
            let last = errors[errors.len() - 1];
            assert!(
                last < 0.7 * std::f32::consts::FRAC_PI_2 && last > 1e-3,
                "{bone}: {last}"
            );
        }
    }
}
