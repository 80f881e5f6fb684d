//! BVH motion files: parsing ([`parse`]), joint-name mapping ([`names`]), retargeting onto the
//! normalized humanoid ([`mod@retarget`]) and playback ([`player`]).

mod error;
pub mod names;
pub mod parse;
pub mod player;
pub mod retarget;
mod tokens;

pub use error::{BvhError, BvhErrorKind};
pub use names::NamingScheme;
pub use parse::{Bvh, BvhJoint, Channel};
pub use player::BvhPlayer;
pub use retarget::{
    JointMapping, RetargetError, RetargetOptions, RetargetedClip, detect_unit_scale, retarget,
};
