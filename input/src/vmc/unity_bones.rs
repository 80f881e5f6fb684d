//! Unity `HumanBodyBones` names (what VMC's `/VMC/Ext/Bone/Pos` carries) ↔ our VRM 1.0
//! [`HumanoidBone`].
//!
//! The names agree with VRM 1.0 apart from capitalisation, except the thumbs: Unity counts
//! `ThumbProximal / ThumbIntermediate / ThumbDistal` where VRM 1.0 has
//! `ThumbMetacarpal / ThumbProximal / ThumbDistal`.

use pliant_avatar::HumanoidBone;

use HumanoidBone as B;

/// Every Unity humanoid bone name with its VRM 1.0 bone (55 entries, Unity's enum order).
pub const UNITY_BONES: [(&str, HumanoidBone); 55] = [
    ("Hips", B::Hips),
    ("LeftUpperLeg", B::LeftUpperLeg),
    ("RightUpperLeg", B::RightUpperLeg),
    ("LeftLowerLeg", B::LeftLowerLeg),
    ("RightLowerLeg", B::RightLowerLeg),
    ("LeftFoot", B::LeftFoot),
    ("RightFoot", B::RightFoot),
    ("Spine", B::Spine),
    ("Chest", B::Chest),
    ("Neck", B::Neck),
    ("Head", B::Head),
    ("LeftShoulder", B::LeftShoulder),
    ("RightShoulder", B::RightShoulder),
    ("LeftUpperArm", B::LeftUpperArm),
    ("RightUpperArm", B::RightUpperArm),
    ("LeftLowerArm", B::LeftLowerArm),
    ("RightLowerArm", B::RightLowerArm),
    ("LeftHand", B::LeftHand),
    ("RightHand", B::RightHand),
    ("LeftToes", B::LeftToes),
    ("RightToes", B::RightToes),
    ("LeftEye", B::LeftEye),
    ("RightEye", B::RightEye),
    ("Jaw", B::Jaw),
    ("LeftThumbProximal", B::LeftThumbMetacarpal),
    ("LeftThumbIntermediate", B::LeftThumbProximal),
    ("LeftThumbDistal", B::LeftThumbDistal),
    ("LeftIndexProximal", B::LeftIndexProximal),
    ("LeftIndexIntermediate", B::LeftIndexIntermediate),
    ("LeftIndexDistal", B::LeftIndexDistal),
    ("LeftMiddleProximal", B::LeftMiddleProximal),
    ("LeftMiddleIntermediate", B::LeftMiddleIntermediate),
    ("LeftMiddleDistal", B::LeftMiddleDistal),
    ("LeftRingProximal", B::LeftRingProximal),
    ("LeftRingIntermediate", B::LeftRingIntermediate),
    ("LeftRingDistal", B::LeftRingDistal),
    ("LeftLittleProximal", B::LeftLittleProximal),
    ("LeftLittleIntermediate", B::LeftLittleIntermediate),
    ("LeftLittleDistal", B::LeftLittleDistal),
    ("RightThumbProximal", B::RightThumbMetacarpal),
    ("RightThumbIntermediate", B::RightThumbProximal),
    ("RightThumbDistal", B::RightThumbDistal),
    ("RightIndexProximal", B::RightIndexProximal),
    ("RightIndexIntermediate", B::RightIndexIntermediate),
    ("RightIndexDistal", B::RightIndexDistal),
    ("RightMiddleProximal", B::RightMiddleProximal),
    ("RightMiddleIntermediate", B::RightMiddleIntermediate),
    ("RightMiddleDistal", B::RightMiddleDistal),
    ("RightRingProximal", B::RightRingProximal),
    ("RightRingIntermediate", B::RightRingIntermediate),
    ("RightRingDistal", B::RightRingDistal),
    ("RightLittleProximal", B::RightLittleProximal),
    ("RightLittleIntermediate", B::RightLittleIntermediate),
    ("RightLittleDistal", B::RightLittleDistal),
    ("UpperChest", B::UpperChest),
];

/// The humanoid bone for a Unity `HumanBodyBones` name (exact, case-sensitive as Unity
/// spells it; VMC senders use the enum's `ToString()`).
pub fn bone_from_unity_name(name: &str) -> Option<HumanoidBone> {
    UNITY_BONES
        .iter()
        .find(|(unity, _)| *unity == name)
        .map(|&(_, bone)| bone)
}

/// The Unity `HumanBodyBones` name of a humanoid bone.
pub fn unity_name(bone: HumanoidBone) -> &'static str {
    UNITY_BONES
        .iter()
        .find(|(_, b)| *b == bone)
        .map(|&(name, _)| name)
        // The table covers all 55 bones; a test checks it.
        .unwrap_or("Hips")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_is_a_bijection_over_all_bones() {
        for bone in HumanoidBone::ALL {
            let name = unity_name(bone);
            assert_eq!(bone_from_unity_name(name), Some(bone), "{bone} via {name}");
        }
        let mut names: Vec<_> = UNITY_BONES.iter().map(|(n, _)| *n).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), 55);
    }

    #[test]
    fn thumbs_shift_by_one_and_others_match_vrm1_names() {
        assert_eq!(
            bone_from_unity_name("LeftThumbProximal"),
            Some(B::LeftThumbMetacarpal)
        );
        assert_eq!(
            bone_from_unity_name("RightThumbIntermediate"),
            Some(B::RightThumbProximal)
        );
        assert_eq!(
            bone_from_unity_name("LeftThumbDistal"),
            Some(B::LeftThumbDistal)
        );
        for (unity, bone) in UNITY_BONES {
            if !unity.contains("Thumb") {
                assert!(
                    unity.eq_ignore_ascii_case(bone.vrm1_name()),
                    "{unity} vs {bone}"
                );
            }
        }
        assert_eq!(bone_from_unity_name("LastBone"), None);
    }
}
