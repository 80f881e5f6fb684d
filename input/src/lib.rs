//! Tracking input for pliant: how the performer reaches the avatar. Owns the one
//! [`TrackingFrame`] type every source produces (head/hand poses, extra trackers, optional
//! full-body pose, analog triggers, buttons, blendshapes) in our world convention, the
//! trigger → k_stiff mapping, and the sources: the VMC protocol receiver and sender
//! ([`vmc`]), HID devices through hidapi with pure report decoders ([`hid`]), BVH files with
//! retargeting and playback ([`bvh`]), our own recordings ([`recording`]), and the two-PC
//! collab link that carries one performer's pose to a host and the host's scene back
//! ([`collab`]) (`pliant
//! probe` reports on them from `pliant-eval`). Depends only on `pliant-avatar`; must never
//! depend on the IK, sim, render, eval or app crates (a scripted IK motion becomes a source by the
//! app implementing [`TrackingSource`]).
//!
//! # World convention
//! Metres, right-handed, +Y up, the avatar faces +Z, its left hand at +X (the avatar
//! crate's). VMC's Unity coordinates are converted with one mirror ([`vmc::mirror`]).
//!
//! # Quick start
//! ```
//! use pliant_input::{StiffnessMapping, TrackingFrame};
//! let mut frame = TrackingFrame::default();
//! frame.right.trigger = Some(0.5);
//! assert_eq!(StiffnessMapping::default().k_stiff(&frame), 5.0); // 1 + 8·0.5
//! ```

#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod bvh;
pub mod collab;
pub mod frame;
pub mod hid;
pub mod recording;
pub mod stiffness;
pub mod vmc;
mod worker;

pub use frame::{
    Hand, HandAnalog, LOST_AFTER_S, Liveness, SourceClock, Tracker, TrackerRole, TrackingFrame,
    TrackingSource,
};
pub use stiffness::{StiffnessCurve, StiffnessHand, StiffnessMapping};
