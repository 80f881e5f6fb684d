//! The 55 VRM 1.0 humanoid bones, their names in both VRM versions and their canonical
//! hierarchy.

use std::fmt;

/// Generates [`HumanoidBone`] with its VRM 1.0 names and canonical parents in one table so
/// the three can never disagree.
macro_rules! humanoid_bones {
    ($( $variant:ident = $name:literal, parent $parent:expr, $req:literal; )*) => {
        /// A humanoid bone, named as in VRM 1.0 (`VRMC_vrm.humanoid.humanBones`).
        ///
        /// The discriminant is a dense index (`bone as usize`), so per-bone data can live in
        /// `[T; HumanoidBone::COUNT]` arrays.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[derive(serde::Serialize, serde::Deserialize)]
        #[serde(rename_all = "camelCase")]
        #[allow(missing_docs, reason = "the variant names are the VRM bone names")]
        pub enum HumanoidBone {
            $( $variant, )*
        }

        impl HumanoidBone {
            /// Every bone, in index order; parents always come before their children.
            pub const ALL: [HumanoidBone; 55] = [ $( HumanoidBone::$variant, )* ];

            /// The VRM 1.0 name (`"leftUpperArm"`).
            pub const fn vrm1_name(self) -> &'static str {
                match self { $( HumanoidBone::$variant => $name, )* }
            }

            /// The parent in the canonical VRM 1.0 hierarchy, or `None` for hips.
            ///
            /// An avatar may lack optional bones; [`crate::Skeleton`] then uses the
            /// nearest present ancestor.
            pub const fn canonical_parent(self) -> Option<HumanoidBone> {
                match self { $( HumanoidBone::$variant => $parent, )* }
            }

            /// Whether VRM 1.0 requires this bone.
            pub const fn is_required(self) -> bool {
                match self { $( HumanoidBone::$variant => $req, )* }
            }
        }
    };
}

use HumanoidBone as B;

humanoid_bones! {
    Hips = "hips", parent None, true;
    Spine = "spine", parent Some(B::Hips), true;
    Chest = "chest", parent Some(B::Spine), false;
    UpperChest = "upperChest", parent Some(B::Chest), false;
    Neck = "neck", parent Some(B::UpperChest), false;
    Head = "head", parent Some(B::Neck), true;
    Jaw = "jaw", parent Some(B::Head), false;
    LeftEye = "leftEye", parent Some(B::Head), false;
    RightEye = "rightEye", parent Some(B::Head), false;
    LeftUpperLeg = "leftUpperLeg", parent Some(B::Hips), true;
    LeftLowerLeg = "leftLowerLeg", parent Some(B::LeftUpperLeg), true;
    LeftFoot = "leftFoot", parent Some(B::LeftLowerLeg), true;
    LeftToes = "leftToes", parent Some(B::LeftFoot), false;
    RightUpperLeg = "rightUpperLeg", parent Some(B::Hips), true;
    RightLowerLeg = "rightLowerLeg", parent Some(B::RightUpperLeg), true;
    RightFoot = "rightFoot", parent Some(B::RightLowerLeg), true;
    RightToes = "rightToes", parent Some(B::RightFoot), false;
    LeftShoulder = "leftShoulder", parent Some(B::UpperChest), false;
    LeftUpperArm = "leftUpperArm", parent Some(B::LeftShoulder), true;
    LeftLowerArm = "leftLowerArm", parent Some(B::LeftUpperArm), true;
    LeftHand = "leftHand", parent Some(B::LeftLowerArm), true;
    RightShoulder = "rightShoulder", parent Some(B::UpperChest), false;
    RightUpperArm = "rightUpperArm", parent Some(B::RightShoulder), true;
    RightLowerArm = "rightLowerArm", parent Some(B::RightUpperArm), true;
    RightHand = "rightHand", parent Some(B::RightLowerArm), true;
    LeftThumbMetacarpal = "leftThumbMetacarpal", parent Some(B::LeftHand), false;
    LeftThumbProximal = "leftThumbProximal", parent Some(B::LeftThumbMetacarpal), false;
    LeftThumbDistal = "leftThumbDistal", parent Some(B::LeftThumbProximal), false;
    LeftIndexProximal = "leftIndexProximal", parent Some(B::LeftHand), false;
    LeftIndexIntermediate = "leftIndexIntermediate", parent Some(B::LeftIndexProximal), false;
    LeftIndexDistal = "leftIndexDistal", parent Some(B::LeftIndexIntermediate), false;
    LeftMiddleProximal = "leftMiddleProximal", parent Some(B::LeftHand), false;
    LeftMiddleIntermediate = "leftMiddleIntermediate", parent Some(B::LeftMiddleProximal), false;
    LeftMiddleDistal = "leftMiddleDistal", parent Some(B::LeftMiddleIntermediate), false;
    LeftRingProximal = "leftRingProximal", parent Some(B::LeftHand), false;
    LeftRingIntermediate = "leftRingIntermediate", parent Some(B::LeftRingProximal), false;
    LeftRingDistal = "leftRingDistal", parent Some(B::LeftRingIntermediate), false;
    LeftLittleProximal = "leftLittleProximal", parent Some(B::LeftHand), false;
    LeftLittleIntermediate = "leftLittleIntermediate", parent Some(B::LeftLittleProximal), false;
    LeftLittleDistal = "leftLittleDistal", parent Some(B::LeftLittleIntermediate), false;
    RightThumbMetacarpal = "rightThumbMetacarpal", parent Some(B::RightHand), false;
    RightThumbProximal = "rightThumbProximal", parent Some(B::RightThumbMetacarpal), false;
    RightThumbDistal = "rightThumbDistal", parent Some(B::RightThumbProximal), false;
    RightIndexProximal = "rightIndexProximal", parent Some(B::RightHand), false;
    RightIndexIntermediate = "rightIndexIntermediate", parent Some(B::RightIndexProximal), false;
    RightIndexDistal = "rightIndexDistal", parent Some(B::RightIndexIntermediate), false;
    RightMiddleProximal = "rightMiddleProximal", parent Some(B::RightHand), false;
    RightMiddleIntermediate = "rightMiddleIntermediate", parent Some(B::RightMiddleProximal), false;
    RightMiddleDistal = "rightMiddleDistal", parent Some(B::RightMiddleIntermediate), false;
    RightRingProximal = "rightRingProximal", parent Some(B::RightHand), false;
    RightRingIntermediate = "rightRingIntermediate", parent Some(B::RightRingProximal), false;
    RightRingDistal = "rightRingDistal", parent Some(B::RightRingIntermediate), false;
    RightLittleProximal = "rightLittleProximal", parent Some(B::RightHand), false;
    RightLittleIntermediate = "rightLittleIntermediate", parent Some(B::RightLittleProximal), false;
    RightLittleDistal = "rightLittleDistal", parent Some(B::RightLittleIntermediate), false;
}

impl HumanoidBone {
    /// Number of humanoid bones; the length of per-bone arrays.
    pub const COUNT: usize = 55;

    /// The dense index of this bone (`0..COUNT`).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The bone with this dense index, if the index is in range.
    pub fn from_index(index: usize) -> Option<HumanoidBone> {
        Self::ALL.get(index).copied()
    }

    /// Looks a bone up by its VRM 1.0 name; case-insensitive, because exporters vary.
    pub fn from_vrm1_name(name: &str) -> Option<HumanoidBone> {
        Self::ALL
            .iter()
            .copied()
            .find(|b| b.vrm1_name().eq_ignore_ascii_case(name))
    }

    /// Looks a bone up by its VRM 0.x name, applying the thumb renames
    /// (VRM0 `ThumbProximal/Intermediate/Distal` = VRM1 `ThumbMetacarpal/Proximal/Distal`).
    pub fn from_vrm0_name(name: &str) -> Option<HumanoidBone> {
        let lower = name.to_ascii_lowercase();
        let renamed = match lower.as_str() {
            "leftthumbproximal" => "leftThumbMetacarpal",
            "leftthumbintermediate" => "leftThumbProximal",
            "rightthumbproximal" => "rightThumbMetacarpal",
            "rightthumbintermediate" => "rightThumbProximal",
            other => other,
        };
        Self::from_vrm1_name(renamed)
    }

    /// The bones VRM 1.0 requires (15).
    pub fn required() -> impl Iterator<Item = HumanoidBone> {
        Self::ALL.iter().copied().filter(|b| b.is_required())
    }

    /// The same bone on the other side of the body (`leftHand` ↔ `rightHand`); centre bones
    /// map to themselves.
    pub fn mirrored(self) -> HumanoidBone {
        let name = self.vrm1_name();
        let other = if let Some(rest) = name.strip_prefix("left") {
            format!("right{rest}")
        } else if let Some(rest) = name.strip_prefix("right") {
            format!("left{rest}")
        } else {
            return self;
        };
        Self::from_vrm1_name(&other).unwrap_or(self)
    }

    /// Whether this is a finger or thumb bone.
    pub fn is_finger(self) -> bool {
        self.index() >= HumanoidBone::LeftThumbMetacarpal.index()
    }

    /// Which side of the body the bone is on.
    pub fn side(self) -> Side {
        let name = self.vrm1_name();
        if name.starts_with("left") {
            Side::Left
        } else if name.starts_with("right") {
            Side::Right
        } else {
            Side::Centre
        }
    }
}

impl fmt::Display for HumanoidBone {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.vrm1_name())
    }
}

/// The side of the body a bone is on. The avatar's left is +X in our world.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Side {
    /// The avatar's left (+X).
    Left,
    /// The avatar's right (−X).
    Right,
    /// On the mid-line.
    Centre,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_are_dense_and_parents_come_first() {
        for (i, bone) in HumanoidBone::ALL.iter().enumerate() {
            assert_eq!(bone.index(), i);
            if let Some(p) = bone.canonical_parent() {
                assert!(p.index() < i, "{bone} listed before its parent {p}");
            }
        }
        assert_eq!(HumanoidBone::required().count(), 15);
    }

    #[test]
    fn names_round_trip_and_thumbs_are_renamed() {
        for bone in HumanoidBone::ALL {
            assert_eq!(HumanoidBone::from_vrm1_name(bone.vrm1_name()), Some(bone));
        }
        assert_eq!(
            HumanoidBone::from_vrm0_name("leftThumbProximal"),
            Some(HumanoidBone::LeftThumbMetacarpal)
        );
        assert_eq!(
            HumanoidBone::from_vrm0_name("RightThumbIntermediate"),
            Some(HumanoidBone::RightThumbProximal)
        );
        assert_eq!(
            HumanoidBone::from_vrm0_name("UpperChest"),
            Some(HumanoidBone::UpperChest)
        );
        assert_eq!(HumanoidBone::from_vrm1_name("tail"), None);
    }

    #[test]
    fn mirror_swaps_sides() {
        assert_eq!(HumanoidBone::LeftHand.mirrored(), HumanoidBone::RightHand);
        assert_eq!(
            HumanoidBone::RightIndexDistal.mirrored(),
            HumanoidBone::LeftIndexDistal
        );
        assert_eq!(HumanoidBone::Head.mirrored(), HumanoidBone::Head);
        assert_eq!(HumanoidBone::LeftHand.side(), Side::Left);
    }
}
