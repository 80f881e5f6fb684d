//! BVH joint names → humanoid bones for the common naming schemes: CMU's cgspeed 3dsMax
//! release (Bruce Hahne: `LeftHip`, `LeftCollar`, `LeftShoulder` = upper arm), the
//! MotionBuilder / Mixamo family (`LeftUpLeg`, `LeftArm`, `LeftShoulder` = clavicle,
//! `mixamorig:` prefixes), and VRM-style names (`leftUpperArm`, VRoid `J_Bip_L_UpperArm`).
//!
//! The two CMU releases disagree on `LeftShoulder`, so the scheme is chosen per file: any
//! 3dsMax-only name (`LeftCollar`, `LeftElbow`, `LeftHip`, `LeftWrist`, ...) selects it.

use pliant_avatar::HumanoidBone;

use HumanoidBone as B;

/// A naming scheme.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum NamingScheme {
    /// CMU cgspeed 3dsMax-friendly names.
    CmuMax,
    /// MotionBuilder / Mixamo names (also CMU's MotionBuilder release).
    MotionBuilder,
}

/// Lower-case, without namespaces (`mixamorig:`), separators or a `mixamorig` prefix.
pub fn normalize_name(name: &str) -> String {
    let base = name.rsplit(':').next().unwrap_or(name);
    let squashed: String = base
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .map(|c| c.to_ascii_lowercase())
        .collect();
    squashed
        .strip_prefix("mixamorig")
        .map(str::to_owned)
        .unwrap_or(squashed)
}

const MAX_ONLY: [&str; 8] = [
    "leftcollar",
    "rightcollar",
    "leftelbow",
    "rightelbow",
    "lefthip",
    "righthip",
    "leftwrist",
    "rightwrist",
];

/// Picks the scheme from all joint names of a file.
pub fn detect_scheme<'a>(names: impl IntoIterator<Item = &'a str>) -> NamingScheme {
    if names
        .into_iter()
        .any(|n| MAX_ONLY.contains(&normalize_name(n).as_str()))
    {
        NamingScheme::CmuMax
    } else {
        NamingScheme::MotionBuilder
    }
}

/// Left-side names per scheme (right = the same with "right"); `None` means "fold into the
/// children" (joints without a humanoid counterpart, such as `LHipJoint` or `Neck1`).
fn side_table(scheme: NamingScheme) -> &'static [(&'static str, HumanoidBone)] {
    match scheme {
        NamingScheme::CmuMax => &[
            ("lefthip", B::LeftUpperLeg),
            ("leftknee", B::LeftLowerLeg),
            ("leftankle", B::LeftFoot),
            ("lefttoe", B::LeftToes),
            ("leftcollar", B::LeftShoulder),
            ("leftshoulder", B::LeftUpperArm),
            ("leftelbow", B::LeftLowerArm),
            ("leftwrist", B::LeftHand),
        ],
        NamingScheme::MotionBuilder => &[
            ("leftupleg", B::LeftUpperLeg),
            ("leftleg", B::LeftLowerLeg),
            ("leftfoot", B::LeftFoot),
            ("lefttoebase", B::LeftToes),
            ("leftshoulder", B::LeftShoulder),
            ("leftarm", B::LeftUpperArm),
            ("leftforearm", B::LeftLowerArm),
            ("lefthand", B::LeftHand),
            ("lefthandthumb1", B::LeftThumbMetacarpal),
            ("lefthandthumb2", B::LeftThumbProximal),
            ("lefthandthumb3", B::LeftThumbDistal),
            ("lefthandindex1", B::LeftIndexProximal),
            ("lefthandindex2", B::LeftIndexIntermediate),
            ("lefthandindex3", B::LeftIndexDistal),
            ("lefthandmiddle1", B::LeftMiddleProximal),
            ("lefthandmiddle2", B::LeftMiddleIntermediate),
            ("lefthandmiddle3", B::LeftMiddleDistal),
            ("lefthandring1", B::LeftRingProximal),
            ("lefthandring2", B::LeftRingIntermediate),
            ("lefthandring3", B::LeftRingDistal),
            ("lefthandpinky1", B::LeftLittleProximal),
            ("lefthandpinky2", B::LeftLittleIntermediate),
            ("lefthandpinky3", B::LeftLittleDistal),
        ],
    }
}

fn centre_table(scheme: NamingScheme) -> &'static [(&'static str, HumanoidBone)] {
    match scheme {
        // lowerback sits at the hips and bends the lower spine; lowerneck (at Chest2) folds
        // into the neck.
        NamingScheme::CmuMax => &[
            ("hips", B::Hips),
            ("lowerback", B::Spine),
            ("chest", B::Chest),
            ("chest2", B::UpperChest),
            ("neck", B::Neck),
            ("head", B::Head),
        ],
        NamingScheme::MotionBuilder => &[
            ("hips", B::Hips),
            ("spine", B::Spine),
            ("spine1", B::Chest),
            ("spine2", B::UpperChest),
            ("neck", B::Neck),
            ("head", B::Head),
        ],
    }
}

/// The humanoid bone for a joint name under a scheme, or `None` (fold into children).
pub fn bone_for_name(name: &str, scheme: NamingScheme) -> Option<HumanoidBone> {
    let key = normalize_name(name);
    if let Some(&(_, bone)) = centre_table(scheme).iter().find(|(n, _)| *n == key) {
        return Some(bone);
    }
    for &(left_name, bone) in side_table(scheme) {
        if key == left_name {
            return Some(bone);
        }
        if key.strip_prefix("right") == left_name.strip_prefix("left") {
            return Some(bone.mirrored());
        }
    }
    vrm_style(name)
}

/// VRM 1.0 names (case-insensitive) and VRoid's `J_Bip_{C,L,R}_Bone` names.
fn vrm_style(name: &str) -> Option<HumanoidBone> {
    if let Some(bone) = HumanoidBone::from_vrm1_name(name) {
        return Some(bone);
    }
    let rest = name.strip_prefix("J_Bip_")?;
    let (side, bone) = rest.split_once('_')?;
    let bone = bone.replace("ToeBase", "Toes");
    let full = match side {
        "C" => bone,
        "L" => format!("left{bone}"),
        "R" => format!("right{bone}"),
        _ => return None,
    };
    HumanoidBone::from_vrm0_name(&full)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cmu_max_names_map_and_the_shoulder_clash_is_resolved() {
        let names = [
            "Hips",
            "LHipJoint",
            "LeftHip",
            "LeftCollar",
            "LeftShoulder",
            "lowerneck",
        ];
        let scheme = detect_scheme(names);
        assert_eq!(scheme, NamingScheme::CmuMax);
        assert_eq!(bone_for_name("LeftShoulder", scheme), Some(B::LeftUpperArm));
        assert_eq!(bone_for_name("RightCollar", scheme), Some(B::RightShoulder));
        assert_eq!(bone_for_name("RightAnkle", scheme), Some(B::RightFoot));
        assert_eq!(bone_for_name("LHipJoint", scheme), None);
        assert_eq!(bone_for_name("lowerneck", scheme), None);
    }

    #[test]
    fn motionbuilder_and_mixamo_names_map() {
        let scheme = detect_scheme(["Hips", "LeftUpLeg", "LeftArm"]);
        assert_eq!(scheme, NamingScheme::MotionBuilder);
        assert_eq!(bone_for_name("LeftShoulder", scheme), Some(B::LeftShoulder));
        assert_eq!(
            bone_for_name("mixamorig:RightForeArm", scheme),
            Some(B::RightLowerArm)
        );
        assert_eq!(
            bone_for_name("mixamorig:Spine2", scheme),
            Some(B::UpperChest)
        );
        assert_eq!(
            bone_for_name("mixamorig:LeftHandPinky2", scheme),
            Some(B::LeftLittleIntermediate)
        );
        assert_eq!(bone_for_name("Neck1", scheme), None);
    }

    #[test]
    fn vrm_style_names_map() {
        let s = NamingScheme::MotionBuilder;
        assert_eq!(bone_for_name("leftUpperArm", s), Some(B::LeftUpperArm));
        assert_eq!(bone_for_name("J_Bip_L_LowerLeg", s), Some(B::LeftLowerLeg));
        assert_eq!(bone_for_name("J_Bip_C_UpperChest", s), Some(B::UpperChest));
        assert_eq!(bone_for_name("J_Bip_R_ToeBase", s), Some(B::RightToes));
        assert_eq!(bone_for_name("tail", s), None);
    }
}
