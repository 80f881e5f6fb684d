//! The paper's two-avatar scenes (§4.2) with a scripted partner — high five, weak and strong
//! slap, handshake and pulling by the hand (the paper's hand spring), a weak punch, brushing
//! away a stroking hand, refusing a hug, and falling objects with k_stiff raised mid-scene —
//! as plain data, and the driver that plays one into a `pliant_sim::World`.
//!
//! Owns: what a scene is ([`SceneScript`]: placed actors with timed head and hand paths,
//! timed events, probes that say what to measure), the scene library ([`SceneId`]: every
//! script built from the two avatars' skeletons, so a scene fits any avatar) and
//! [`SceneDriver`], which before each physics step fires the events that came due and hands
//! every scripted actor its IK-solved target. The app replays the scenes live through it and
//! `pliant-eval` measures them headless through the same driver.
//!
//! Depends on `pliant-avatar`, `pliant-ik` (the driver's solver) and `pliant-sim` (the world
//! it plays into). It must not depend on `pliant-eval`, `pliant-render`, `pliant-input` or
//! the app: measuring, drawing and live input are its users' business.
//!
//! # Quick start
//! ```
//! use pliant_scenes::SceneId;
//! let skeleton = pliant_avatar::mannequin::skeleton();
//! let script = SceneId::Handshake.script(&skeleton, &skeleton, 1.0);
//! assert_eq!(script.label, "handshake");
//! assert!(script.duration_s > 2.0);
//! ```

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod driver;
mod error;
mod library;
mod script;

pub use driver::{
    ActorBinding, ENTRANCE_S, FiredEvent, SceneDriver, entrance_pose, place_pose, waiting_place,
};
pub use error::SceneError;
pub use library::SceneId;
pub use script::{
    ActorScript, Contest, Ease, EffectorPath, Key, Probe, Role, SceneEvent, SceneScript, TimedEvent,
};
