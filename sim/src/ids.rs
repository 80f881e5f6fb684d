//! The handles a [`crate::World`] gives out for what it simulates: avatars, static boxes,
//! gifts and springs. A leaf module: every other module may name them without importing
//! the world.

use serde::{Deserialize, Serialize};

/// Identifies an avatar in a [`crate::World`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct AvatarId(pub u32);

/// Identifies a static box.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct StaticId(pub u32);

/// Identifies a gift for its whole life (never reused).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct GiftId(pub u64);

/// Identifies an attached spring.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct SpringId(pub u64);
