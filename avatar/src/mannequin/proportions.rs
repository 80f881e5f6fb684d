//! Rest joint positions of the built-in mannequin (metres, T-pose, facing +Z, left = +X,
//! soles at y = 0). Proportions follow an adult of 1.6 m with slightly stylized arms.

use glam::Vec3;

use crate::{HumanoidBone, Skeleton};

/// `(bone, rest position)` for every bone of the mannequin; right side mirrors the left.
pub const REST_POSITIONS: [(HumanoidBone, Vec3); 22] = {
    use HumanoidBone as B;
    [
        (B::Hips, Vec3::new(0.0, 0.90, 0.0)),
        (B::Spine, Vec3::new(0.0, 0.98, 0.0)),
        (B::Chest, Vec3::new(0.0, 1.10, 0.0)),
        (B::UpperChest, Vec3::new(0.0, 1.22, 0.0)),
        (B::Neck, Vec3::new(0.0, 1.37, 0.0)),
        (B::Head, Vec3::new(0.0, 1.45, 0.0)),
        (B::LeftShoulder, Vec3::new(0.02, 1.33, 0.0)),
        (B::LeftUpperArm, Vec3::new(0.15, 1.33, 0.0)),
        (B::LeftLowerArm, Vec3::new(0.41, 1.33, 0.0)),
        (B::LeftHand, Vec3::new(0.64, 1.33, 0.0)),
        (B::RightShoulder, Vec3::new(-0.02, 1.33, 0.0)),
        (B::RightUpperArm, Vec3::new(-0.15, 1.33, 0.0)),
        (B::RightLowerArm, Vec3::new(-0.41, 1.33, 0.0)),
        (B::RightHand, Vec3::new(-0.64, 1.33, 0.0)),
        (B::LeftUpperLeg, Vec3::new(0.09, 0.86, 0.0)),
        (B::LeftLowerLeg, Vec3::new(0.09, 0.48, 0.0)),
        (B::LeftFoot, Vec3::new(0.09, 0.08, 0.0)),
        (B::LeftToes, Vec3::new(0.09, 0.02, 0.12)),
        (B::RightUpperLeg, Vec3::new(-0.09, 0.86, 0.0)),
        (B::RightLowerLeg, Vec3::new(-0.09, 0.48, 0.0)),
        (B::RightFoot, Vec3::new(-0.09, 0.08, 0.0)),
        (B::RightToes, Vec3::new(-0.09, 0.02, 0.12)),
    ]
};

/// The mannequin's normalized rest skeleton.
pub fn skeleton() -> Skeleton {
    match Skeleton::from_rest_positions(REST_POSITIONS) {
        Ok(s) => s,
        // The table above holds every required bone with finite numbers; a test checks it.
        Err(e) => unreachable!("mannequin table is invalid: {e}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mannequin_is_human_sized_and_symmetric() {
        let s = skeleton();
        let h = s.height();
        assert!((1.55..1.65).contains(&h), "height {h}");
        for (bone, p) in REST_POSITIONS {
            let m = s.rest_position(bone.mirrored()).expect("mirror present");
            assert!((m - Vec3::new(-p.x, p.y, p.z)).length() < 1e-6, "{bone}");
        }
    }
}
