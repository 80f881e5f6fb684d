//! The crate's error type.

use pliant_avatar::HumanoidBone;

/// What can go wrong building or editing a simulation.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum SimError {
    /// A bone the body model needs is absent.
    #[error("the skeleton lacks bone {0}")]
    MissingBone(HumanoidBone),
    /// A configuration value is out of range.
    #[error("invalid configuration: {0}")]
    InvalidConfig(&'static str),
    /// The world already holds the most avatars it can keep apart by collision groups.
    #[error("the world holds the maximum of {0} avatars")]
    TooManyAvatars(usize),
    /// No avatar with this id.
    #[error("no avatar {0}")]
    UnknownAvatar(u32),
    /// No gift with this id.
    #[error("no gift {0}")]
    UnknownGift(u64),
    /// A gift description is unusable (non-finite numbers, zero size or mass, a convex shape
    /// whose hull is flat).
    #[error("invalid gift: {0}")]
    InvalidGift(&'static str),
    /// A spring end is unusable.
    #[error("invalid spring: {0}")]
    InvalidSpring(&'static str),
}
