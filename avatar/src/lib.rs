//! The avatar model every pliant crate reads: loads VRM 0.x, VRM 1.0 and glTF files into one
//! [`Avatar`], exposes the humanoid as a normalized rig ([`Skeleton`], [`Pose`]) and converts
//! poses back to the file's raw node rotations for skinning. Owns the built-in default
//! avatar ([`mannequin`]). Knows nothing of physics, IK, GPU or UI, and must not depend on
//! any other pliant crate.
//!
//! # World convention
//! Metres, right-handed, +Y up. Every avatar faces +Z after loading (VRM 0.x files, which
//! face −Z, are turned 180° about Y at the scene root), so its left hand is at +X.
//!
//! # Quick start
//! ```
//! use pliant_avatar::{HumanoidBone, mannequin};
//! let skeleton = mannequin::skeleton();
//! let hand = skeleton.rest_position(HumanoidBone::LeftHand).unwrap_or_default();
//! assert!(hand.x > 0.0); // the left hand is at +X
//! ```

mod humanoid_bone;
pub mod mannequin;
mod pose;
mod skeleton;

pub use humanoid_bone::{HumanoidBone, Side};
pub use pose::{Pose, PoseVelocity};
pub use skeleton::{RigidTransform, Skeleton, SkeletonError};
pub mod test_support;
