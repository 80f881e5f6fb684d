//! The built-in default avatar: a stylized 1.6 m mannequin made by the project.
//!
//! [`skeleton`] is the rest skeleton the generator builds the mesh around.

mod proportions;

pub use proportions::{REST_POSITIONS, skeleton};
