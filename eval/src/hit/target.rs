//! Where the cube is aimed, and from which side it comes.

use glam::Vec3;
use pliant_avatar::HumanoidBone;
use serde::{Deserialize, Serialize};

/// The aim of `pliant eval hit --target`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum HitTarget {
    /// The back of the head, flying forward (+Z): the paper's setup.
    #[default]
    HeadBack,
    /// The face, flying backward (−Z).
    HeadFront,
    /// The head's left side, flying to the right (−X).
    HeadSide,
    /// The chest from the front (−Z).
    Chest,
    /// The upper back from behind (+Z).
    Back,
}

impl HitTarget {
    /// Every target.
    pub const ALL: [HitTarget; 5] = [
        HitTarget::HeadBack,
        HitTarget::HeadFront,
        HitTarget::HeadSide,
        HitTarget::Chest,
        HitTarget::Back,
    ];

    /// The command-line name (`head-back`).
    pub const fn name(self) -> &'static str {
        match self {
            HitTarget::HeadBack => "head-back",
            HitTarget::HeadFront => "head-front",
            HitTarget::HeadSide => "head-side",
            HitTarget::Chest => "chest",
            HitTarget::Back => "back",
        }
    }

    /// Parses a command-line name (case-insensitive).
    ///
    /// # Example
    /// ```
    /// use pliant_eval::hit::HitTarget;
    /// assert_eq!(HitTarget::parse("head-back"), Some(HitTarget::HeadBack));
    /// assert_eq!(HitTarget::parse("knee"), None);
    /// ```
    pub fn parse(name: &str) -> Option<HitTarget> {
        Self::ALL
            .into_iter()
            .find(|t| t.name().eq_ignore_ascii_case(name))
    }

    /// The bone whose body centre is aimed at (the upper chest falls back to the chest and
    /// spine on avatars without it).
    pub fn bones(self) -> &'static [HumanoidBone] {
        match self {
            HitTarget::HeadBack | HitTarget::HeadFront | HitTarget::HeadSide => {
                &[HumanoidBone::Head]
            }
            HitTarget::Chest | HitTarget::Back => &[
                HumanoidBone::UpperChest,
                HumanoidBone::Chest,
                HumanoidBone::Spine,
            ],
        }
    }

    /// Unit flight direction of the cube (the avatar faces +Z, its left is +X).
    pub fn direction(self) -> Vec3 {
        match self {
            HitTarget::HeadBack | HitTarget::Back => Vec3::Z,
            HitTarget::HeadFront | HitTarget::Chest => Vec3::NEG_Z,
            HitTarget::HeadSide => Vec3::NEG_X,
        }
    }
}
