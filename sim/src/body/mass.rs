//! Segment masses: the paper's Table 1 ratios, normalised over the bodies present.

use pliant_avatar::{HumanoidBone, Skeleton};

use super::SIMULATED_BONES;

/// Table 1 of the paper (PLIANT.md §3.1): mass ratio per segment, limbs per side.
pub fn table1_ratio(bone: HumanoidBone) -> f32 {
    use HumanoidBone as B;
    match bone {
        B::Head => 0.057,
        B::Neck => 0.013,
        B::LeftShoulder | B::RightShoulder => 0.019,
        B::LeftUpperArm | B::RightUpperArm => 0.038,
        B::LeftLowerArm | B::RightLowerArm => 0.019,
        B::LeftHand | B::RightHand => 0.0095,
        B::UpperChest => 0.057,
        B::Chest => 0.057,
        B::Spine => 0.13,
        B::Hips => 0.13,
        B::LeftUpperLeg | B::RightUpperLeg => 0.11,
        B::LeftLowerLeg | B::RightLowerLeg => 0.057,
        B::LeftFoot | B::RightFoot => 0.019,
        _ => 0.0,
    }
}

/// Mass in kg of every simulated bone the skeleton has, indexed by [`HumanoidBone::index`]
/// (0 for bones without a body).
///
/// A simulated bone the avatar lacks gives its ratio to its nearest present ancestor, then
/// all ratios are scaled so the bodies sum to `total_mass_kg`.
pub fn segment_masses(skeleton: &Skeleton, total_mass_kg: f32) -> [f32; HumanoidBone::COUNT] {
    let mut ratio = [0.0_f32; HumanoidBone::COUNT];
    for bone in SIMULATED_BONES {
        let mut owner = Some(bone);
        while let Some(b) = owner {
            if skeleton.has(b) {
                break;
            }
            owner = b.canonical_parent();
        }
        if let Some(b) = owner {
            ratio[b.index()] += table1_ratio(bone);
        }
    }
    let sum: f32 = ratio.iter().sum();
    let scale = if sum > 0.0 { total_mass_kg / sum } else { 0.0 };
    ratio.map(|r| r * scale)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pliant_avatar::mannequin;

    #[test]
    fn masses_sum_to_the_total_and_keep_table_ratios() {
        let s = mannequin::skeleton();
        let m = segment_masses(&s, 50.0);
        let total: f32 = m.iter().sum();
        assert!((total - 50.0).abs() < 1e-4, "total {total}");
        // Table 1 sums to 0.987 with both sides counted, so each mass is ratio * 50 / 0.987.
        let head = m[HumanoidBone::Head.index()];
        assert!((head - 0.057 * 50.0 / 0.987).abs() < 1e-4, "head {head}");
        let hand = m[HumanoidBone::LeftHand.index()];
        assert!((hand - 0.0095 * 50.0 / 0.987).abs() < 1e-5, "hand {hand}");
        assert_eq!(m[HumanoidBone::LeftToes.index()], 0.0);
    }

    #[test]
    fn a_missing_bone_gives_its_mass_to_the_parent() {
        let full = mannequin::skeleton();
        let no_upper_chest = Skeleton::from_rest_positions(
            full.bones()
                .filter(|&b| b != HumanoidBone::UpperChest)
                .filter_map(|b| full.rest_position(b).map(|p| (b, p))),
        )
        .expect("valid");
        let m = segment_masses(&no_upper_chest, 50.0);
        let total: f32 = m.iter().sum();
        assert!((total - 50.0).abs() < 1e-4);
        let chest = m[HumanoidBone::Chest.index()];
        assert!(
            (chest - 2.0 * 0.057 * 50.0 / 0.987).abs() < 1e-4,
            "chest {chest}"
        );
    }
}
