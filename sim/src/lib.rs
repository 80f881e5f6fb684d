//! The PLIANT dual physics simulation (Sugimori et al. 2020) on rapier3d: builds a rigid
//! body model from any avatar's normalized skeleton (and skinned vertices when it has them),
//! runs the collision-free tracking simulation with 1000× gains beside the main simulation,
//! feeds the tracking torques forward into the main one with a weak implicit PD, and offers
//! the four controllers of the paper, gift objects, hit events and springs.
//! Depends only on `pliant-avatar` (and rapier3d); never on ik, input, render or app.
//!
//! # Quick start
//! ```
//! use pliant_sim::{AvatarConfig, Controller, GiftSpec, World, WorldConfig};
//! use glam::Vec3;
//!
//! let skeleton = pliant_avatar::mannequin::skeleton();
//! let mut world = World::new(WorldConfig::default());
//! let me = world.add_avatar(&skeleton, None, AvatarConfig::default()).unwrap();
//! world.set_controller(me, Controller::Pliant).unwrap();
//! world.spawn_gift(GiftSpec::cube(0.2, 1.0, Vec3::new(0.0, 2.0, 0.0))).unwrap();
//! for frame in 0..6 {
//!     let t = world.time();
//!     world.set_target(me, t, &skeleton.rest_pose(), &Default::default());
//!     world.advance(1.0 / 60.0);
//! }
//! let pose = world.simulated_pose(me).unwrap(); // what the renderer skins
//! assert!(pose.is_finite());
//! ```

mod articulated;
mod avatar;
mod balance;
pub mod body;
mod collision;
mod config;
mod error;
mod gift;
mod hit;
mod ids;
mod kinematics;
mod main_drive;
mod pin;
mod reflex;
mod rig;
mod robustness;
mod spring;
mod stats;
mod target;
mod tracking;
mod world;

pub use balance::{BalanceStatus, FootStatus};
pub use collision::MAX_AVATARS;
pub use config::{
    AvatarConfig, Balance, BodyConfig, Controller, GainRule, Limits, LoadReflex, RootGains,
    SimConfig, WorldConfig,
};
pub use error::SimError;
pub use gift::{GiftCollider, GiftInfo, GiftSpec};
pub use hit::HitEvent;
pub use ids::{AvatarId, GiftId, SpringId, StaticId};
pub use kinematics::DriveTargets;
pub use robustness::{TargetOutcome, TargetRejection};
pub use spring::{SpringAnchors, SpringEnd, SpringSpec};
pub use stats::WorldStats;
pub use world::World;
