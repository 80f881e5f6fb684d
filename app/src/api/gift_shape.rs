//! The shape kinds of the gift catalogue, shared by the catalogue and its icon painter.

use serde::{Deserialize, Serialize};

/// How the runtime should shape an item's body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GiftShape {
    /// A cube of side `size_m`.
    Box,
    /// A sphere of diameter `size_m`.
    Ball,
    /// A dense cartoon weight (a squat box) of width `size_m`.
    Weight,
    /// A soft, light plushie (a sphere of diameter `size_m`, low bounce).
    Plushie,
    /// A thin box showing a user PNG on its faces, of width `size_m`.
    PngBox,
}
