//! The avatar model every pliant crate reads: loads VRM 0.x, VRM 1.0 and glTF files into one
//! [`Avatar`], exposes the humanoid as a normalized rig ([`Skeleton`], [`Pose`]) and converts
//! poses back to the file's raw node rotations for skinning. Owns the built-in default
//! avatar ([`mannequin`]). Knows nothing of physics, IK, GPU or UI, and must not depend on
//! any other pliant crate.
//!
//! # World convention
//! Metres, right-handed, +Y up. Every avatar faces +Z after loading (VRM 0.x files, which
//! face −Z, are turned 180° about Y at the scene root, as three-vrm's `rotateVRM0` does), so
//! its left hand is at +X and its toes point to +Z. The turn is [`Avatar::world_from_file`];
//! every world matrix the crate returns includes it, while node rest transforms, mesh
//! vertices and collider offsets stay in the file's own axes.
//!
//! # Normalized rig
//! IK, physics, recordings and VMC speak a *normalized* humanoid ([`Skeleton`], [`Pose`]):
//! every bone's rest rotation is the identity and its axes are the world axes in the rest
//! T-pose, whatever rest rotations the file's nodes carry (VRM 0.x bakes them to identity,
//! VRM 1.0 files need not). A pose's rotation of bone `b` is local to its normalized parent;
//! composed down the chain it gives the normalized world rotation `N(b)`, which is applied in
//! world axes to the bone's rest frame: the raw node's posed world rotation is `N(b) · W(b)`
//! with `W(b)` its rest world rotation. Converting back to raw local rotations is three-vrm's
//! `raw = inv(parentWorldRest) · normalized · parentWorldRest · restLocal`
//! ([`Avatar::raw_from_normalized`], [`Avatar::normalized_from_raw`]); only skinning needs the
//! raw side ([`Avatar::node_world_matrices`], [`Avatar::joint_matrices`]). The hips move by
//! their world position ([`Pose::hips_position`]); other translations and all scales stay at
//! rest.
//!
//! # Loading
//! [`Avatar::from_slice`] / [`Avatar::load`] accept `.vrm` (VRM 0.x `VRM`, VRM 1.0
//! `VRMC_vrm`), `.glb` and `.gltf`; a plain glTF without a humanoid map is refused
//! ([`LoadError::NoHumanoid`]). Malformed input gives a [`LoadError`] naming the accessor,
//! node or bone at fault, never a panic; recoverable oddities land in [`Avatar::warnings`].
//!
//! # Quick start
//! ```
//! use pliant_avatar::{HumanoidBone, mannequin};
//! let skeleton = mannequin::skeleton();
//! let hand = skeleton.rest_position(HumanoidBone::LeftHand).unwrap_or_default();
//! assert!(hand.x > 0.0); // the left hand is at +X
//! ```

mod avatar;
mod color;
pub mod expression;
mod gltf_io;
mod humanoid;
mod humanoid_bone;
mod load;
pub mod mannequin;
pub mod material;
mod mesh;
mod meta;
pub mod mtoon;
mod node;
mod normalize;
mod pose;
mod skeleton;
mod skinning;
pub mod spring_bone;
pub mod spring_bone_sim;
mod summary;
mod texture;
mod warning;

pub use avatar::{Avatar, AvatarFormat};
pub use expression::Expression;
pub use gltf_io::LoadError;
pub use humanoid::Humanoid;
pub use humanoid_bone::{HumanoidBone, Side};
pub use material::{Image, Material, Texture};
pub use mesh::{Mesh, MeshInstance, MorphTarget, Primitive, Skin};
pub use meta::Meta;
pub use node::Node;
pub use pose::{Pose, PoseVelocity};
pub use skeleton::{RigidTransform, Skeleton, SkeletonError};
pub use spring_bone::{ColliderGroup, SpringChain, SpringCollider, SpringJoint};
pub use summary::AvatarSummary;
pub use warning::{LoadWarning, VrmPart};
