//! Getting avatars into an evaluation's start pose without a transient, and the one input
//! convention every evaluation uses.
//!
//! Held poses (the placement, the hold, a hit's still stance) are handed over the way the
//! app hands over live samples, [`World::set_live_target`]: the goal for the end of the
//! coming step.

use pliant_avatar::{Pose, PoseVelocity};
use pliant_sim::{AvatarConfig, AvatarId, Controller, SimConfig, World, WorldConfig};

use crate::avatar_ref::EvalAvatar;
use crate::error::EvalError;

/// Seconds the avatars are held kinematically at the start pose (ONEWAY) so that the body
/// jumps there at rest.
const PLACE_S: f64 = 0.1;

/// An avatar to bring to its start pose and the controller it runs afterwards.
pub struct Start<'p> {
    /// The avatar (added with [`Controller::Oneway`]).
    pub id: AvatarId,
    /// Its first input pose.
    pub pose: &'p Pose,
    /// The controller it runs after the warm-up.
    pub controller: Controller,
}

/// Places every avatar at its start pose kinematically, switches each to its controller and
/// holds the pose still for `hold_s` seconds, so recording starts from rest. Returns the
/// world time at which the warm-up ended.
pub fn warm_up(world: &mut World, starts: &[Start<'_>], hold_s: f64) -> Result<f64, EvalError> {
    let still = PoseVelocity::default();
    for s in starts {
        if world.controller(s.id)? != Controller::Oneway {
            world.set_controller(s.id, Controller::Oneway)?;
        }
    }
    let place_steps = steps_for(world, PLACE_S);
    for _ in 0..place_steps {
        for s in starts {
            world.set_live_target(s.id, s.pose, &still);
        }
        world.step();
    }
    for s in starts {
        world.set_controller(s.id, s.controller)?;
    }
    for _ in 0..steps_for(world, hold_s) {
        for s in starts {
            world.set_live_target(s.id, s.pose, &still);
        }
        world.step();
    }
    Ok(world.time())
}

/// The setup of a one-avatar evaluation (tracking, hit): a fresh world, `avatar` added with
/// `sim` at `k_stiff`, warmed up in `pose` ([`warm_up`]) and switched to `controller`.
/// Returns the world, the avatar and the world time at which the warm-up ended.
pub fn lone_avatar(
    world_config: &WorldConfig,
    avatar: EvalAvatar<'_>,
    sim: &SimConfig,
    k_stiff: f32,
    start: (&Pose, Controller),
    hold_s: f64,
) -> Result<(World, AvatarId, f64), EvalError> {
    let mut world = World::new(world_config.clone());
    let id = world.add_avatar(
        avatar.skeleton,
        avatar.vertices_by_bone,
        AvatarConfig {
            controller: Controller::Oneway,
            sim: sim.clone(),
            start_hips_position: None,
        },
    )?;
    world.set_k_stiff(id, k_stiff)?;
    let (pose, controller) = start;
    let origin = warm_up(
        &mut world,
        &[Start {
            id,
            pose,
            controller,
        }],
        hold_s,
    )?;
    Ok((world, id, origin))
}

/// The IK's neutral stance of `skeleton`: the still pose hits and pushes are thrown at.
pub fn neutral_stance(skeleton: &pliant_avatar::Skeleton) -> Pose {
    pliant_ik::BodySolver::new(skeleton, pliant_ik::SolverConfig::default())
        .solve(0.0, &pliant_ik::motions::neutral_targets(skeleton))
        .pose
}

/// The number of physics steps in `seconds` (at least one when positive).
pub fn steps_for(world: &World, seconds: f64) -> usize {
    if !(seconds.is_finite() && seconds > 0.0) {
        return 0;
    }
    ((seconds / f64::from(world.dt())).round() as usize).max(1)
}
