//! Checks of the articulated-body solver against physics and against rapier.

use super::*;
use crate::body::gains::gains_for;
use crate::config::{BodyConfig, GainRule, SimConfig};
use crate::rig::Rig;
use pliant_avatar::{HumanoidBone, Pose, PoseVelocity, mannequin};
use rapier3d::prelude::{IntegrationParameters, PhysicsWorld};

fn model() -> BodyModel {
    BodyModel::build(&mannequin::skeleton(), None, &BodyConfig::default()).expect("build")
}

/// A bent pose with every part turning: a state with real velocity-product terms.
fn moving_targets(model: &BodyModel) -> DriveTargets {
    let skeleton = mannequin::skeleton();
    let mut pose: Pose = skeleton.rest_pose();
    pose.set_rotation(HumanoidBone::Spine, Quat::from_rotation_x(0.3));
    pose.set_rotation(HumanoidBone::RightUpperArm, Quat::from_rotation_z(0.8));
    pose.set_rotation(HumanoidBone::RightLowerArm, Quat::from_rotation_y(1.0));
    pose.set_rotation(HumanoidBone::LeftUpperLeg, Quat::from_rotation_x(-0.5));
    let mut velocity = PoseVelocity::default();
    for (i, w) in velocity.angular.iter_mut().enumerate() {
        let f = i as f32;
        *w = Vec3::new((f * 0.7).sin(), (f * 1.3).cos(), (f * 0.4).sin()) * 3.0;
    }
    velocity.hips_linear = Vec3::new(0.3, -0.2, 0.5);
    DriveTargets::from_pose(model, &pose, &velocity)
}

/// The model, the moving start state, and the rest pose standing still as the goal.
fn moving_start_and_rest_goal() -> (BodyModel, DriveTargets, DriveTargets) {
    let model = model();
    let start = moving_targets(&model);
    let goal = DriveTargets::from_pose(
        &model,
        &mannequin::skeleton().rest_pose(),
        &PoseVelocity::default(),
    );
    (model, start, goal)
}

fn linear_momentum(body: &ArticulatedBody) -> DVec3 {
    body.scratch
        .iter()
        .zip(&body.parts)
        .zip(&body.rotation)
        .map(|((s, part), r)| {
            let com = s.joint + *r * part.com_local;
            s.velocity.velocity_at(com) * part.mass
        })
        .sum()
}

const NO_ROOT: RootGains = RootGains {
    linear_p: 0.0,
    linear_d: 0.0,
    angular_p: 0.0,
    angular_d: 0.0,
};

/// Relative change of the tree's linear momentum over one second of free whirling, with no
/// PD at all, at `rate` steps per second.
fn momentum_drift(rate: usize) -> f64 {
    let model = model();
    let targets = moving_targets(&model);
    let mut body = ArticulatedBody::new(&model, &targets);
    let gains = vec![PdGains::default(); model.parts().len()];
    let mut wrenches = DriveWrenches::default();
    let n = rate;
    let dt = 1.0 / n as f32;
    body.step(&targets, &gains, NO_ROOT.into(), dt, &mut wrenches);
    let start = linear_momentum(&body);
    for _ in 0..n {
        body.step(&targets, &gains, NO_ROOT.into(), dt, &mut wrenches);
    }
    let end = linear_momentum(&body);
    assert!(start.length() > 1.0, "the test must move: {start}");
    assert!(body.is_finite());
    (end - start).length() / start.length()
}

/// The joints exert only internal forces, so the tree's linear momentum (Σ m·v_com) is
/// conserved by the equations; semi-implicit Euler in joint coordinates loses some of it at
/// first order in the step (every joint whirls at ~3 rad/s here), and the loss must shrink
/// with the step like h: a wrong force anywhere would leave a drift that does not.
#[test]
fn a_free_tree_keeps_its_linear_momentum_to_first_order() {
    let coarse = momentum_drift(120);
    let fine = momentum_drift(1200);
    let finest = momentum_drift(12_000);
    eprintln!(
        "momentum drift per second: 120 Hz {coarse:.4}, 1200 Hz {fine:.5}, 12 kHz {finest:.6}"
    );
    assert!(fine < coarse / 5.0 && finest < fine / 5.0);
    assert!(finest < 1e-3);
}

/// Largest rotation difference between our solver and rapier's converged impulse-joint
/// world over 0.2 s of the same driven motion at `rate` steps per second.
fn difference_from_rapier(rate: usize) -> f32 {
    let (model, start, goal) = moving_start_and_rest_goal();
    let gains = gains_for(
        &model,
        GainRule {
            p_ratio: 300.0,
            p_min: 30.0,
        },
    );
    let root = SimConfig::default().root;
    let n = rate;
    let dt = 1.0 / n as f32;

    let mut world = PhysicsWorld::new();
    world.gravity = Vec3::ZERO;
    world.integration_parameters = IntegrationParameters {
        dt,
        num_solver_iterations: 1,
        num_internal_pgs_iterations: 400,
        ..IntegrationParameters::default()
    };
    let transforms = start.part_transforms(&model);
    let velocities = start.part_velocities(&model, &transforms);
    let mut rig = Rig::insert(&mut world, &model, &transforms, &velocities, None);
    let mut body = ArticulatedBody::new(&model, &start);
    let mut wrenches = DriveWrenches::default();
    let (mut ours, mut theirs) = (Vec::new(), Vec::new());
    let mut worst = 0.0_f32;
    let mut moved = 0.0_f32;
    for _ in 0..n / 5 {
        rig.drive(&mut world, &goal, &gains, 1.0, root);
        world.step();
        body.step(&goal, &gains, root.into(), dt, &mut wrenches);
        rig.transforms(&world, &mut theirs);
        body.transforms(&mut ours);
        for (k, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            worst = worst.max(a.rotation.angle_between(b.rotation));
            moved = moved.max(a.rotation.angle_between(transforms[k].rotation));
        }
    }
    assert!(moved > 0.3, "the body must move: {moved} rad");
    worst
}

/// The same body, gains and targets in rapier's impulse-joint world (a different
/// formulation: maximal coordinates, joints as constraints, 400 PGS sweeps) must move the
/// same way up to the integrators' first-order difference: this checks the velocity-product
/// terms, the PD law and the integration against an independent implementation.
#[test]
fn the_solver_moves_like_a_converged_rapier_world() {
    let at_120 = difference_from_rapier(120);
    let at_1200 = difference_from_rapier(1200);
    eprintln!(
        "largest rotation difference from rapier: 120 Hz {at_120:.4} rad, 1200 Hz {at_1200:.5} rad"
    );
    assert!(at_120 < 0.08, "{at_120}");
    assert!(at_1200 < at_120 / 4.0 && at_1200 < 0.01, "{at_1200}");
}

/// The torque read back is exactly what the implicit PD law gives at the end-of-step
/// velocity: `τ = P(e + hω_g) + Dω_g − (hP + D)ω⁺`, checked on one joint.
#[test]
fn the_read_back_torque_is_the_pd_law_at_the_new_velocity() {
    let (model, start, goal) = moving_start_and_rest_goal();
    let gains = gains_for(
        &model,
        GainRule {
            p_ratio: 30_000.0,
            p_min: 10_000.0,
        },
    );
    let mut body = ArticulatedBody::new(&model, &start);
    let k = model.part_of(HumanoidBone::RightLowerArm).expect("elbow");
    let p = model.parts()[k].parent.expect("parent");
    let before_rotation = (body.rotation[p], body.rotation[k]);
    let before_relative = body.angular[k] - body.angular[p];
    let dt = 1.0 / 120.0;
    let mut wrenches = DriveWrenches::default();
    body.step(&goal, &gains, NO_ROOT.into(), dt, &mut wrenches);
    let h = f64::from(dt);
    let g = gains[k];
    let (stiffness, damping) = (f64::from(g.stiffness), f64::from(g.damping));
    let goal_world = before_rotation.0 * dq(goal.rotation[k]);
    let error = rotation_vector(goal_world * before_rotation.1.inverse());
    let after_relative = body.angular[k] - body.angular[p];
    let expected = stiffness * error - (h * stiffness + damping) * after_relative;
    let got = before_rotation.0 * d3(wrenches.joint_torque_in_parent[k]);
    assert!(before_relative.length() > 1.0);
    assert!(
        (got - expected).length() < 1e-3 * expected.length(),
        "{got} vs {expected}"
    );
}
