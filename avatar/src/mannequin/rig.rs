//! The mannequin's joints: the 22 humanoid bones of [`REST_POSITIONS`] followed by a
//! four-node ponytail chain hanging from the head (the spring-bone demo).
//!
//! Joint `j` is `skins[0].joints[j]` and glTF node `j + 1` (node 0 is the scene root).

use glam::{DVec3, Quat, Vec3};

use super::proportions::REST_POSITIONS;
use crate::{HumanoidBone, Skeleton};

/// Rest positions of the ponytail joints, root (behind the crown) to tip.
pub(crate) const PONYTAIL: [DVec3; 4] = [
    DVec3::new(0.0, 1.600, -0.112),
    DVec3::new(0.0, 1.530, -0.160),
    DVec3::new(0.0, 1.440, -0.180),
    DVec3::new(0.0, 1.350, -0.185),
];

/// Joint index of a humanoid bone of the mannequin.
///
/// Every bone the generator asks for is in the table (a test checks each part's bones); an
/// absent one would fall back to the hips rather than produce an invalid index.
pub(crate) fn joint(bone: HumanoidBone) -> u8 {
    REST_POSITIONS
        .iter()
        .position(|&(b, _)| b == bone)
        .map_or(0, |i| i as u8)
}

/// Joint index of ponytail node `i` (0 = root).
pub(crate) fn ponytail_joint(i: usize) -> u8 {
    (REST_POSITIONS.len() + i.min(PONYTAIL.len() - 1)) as u8
}

/// Rest position of a humanoid bone, in `f64`.
pub(crate) fn rest(bone: HumanoidBone) -> DVec3 {
    REST_POSITIONS
        .iter()
        .find(|&&(b, _)| b == bone)
        .map_or(DVec3::ZERO, |&(_, p)| p.as_dvec3())
}

/// One skin joint: its node name, world rest (bind) position and rotation, and parent joint.
#[derive(Clone, Debug)]
pub(crate) struct Joint {
    pub name: String,
    pub humanoid: Option<HumanoidBone>,
    pub rest_in_world: Vec3,
    /// Identity for the default avatar; a variant may turn its frames.
    pub rest_rotation: Quat,
    pub parent: Option<usize>,
}

/// All joints in skin order, parents before children.
pub(crate) fn joints(skeleton: &Skeleton) -> Vec<Joint> {
    let mut out: Vec<Joint> = REST_POSITIONS
        .iter()
        .map(|&(bone, p)| Joint {
            name: bone.vrm1_name().to_owned(),
            humanoid: Some(bone),
            rest_in_world: p,
            rest_rotation: Quat::IDENTITY,
            parent: skeleton.parent(bone).map(|parent| joint(parent) as usize),
        })
        .collect();
    for (i, p) in PONYTAIL.iter().enumerate() {
        out.push(Joint {
            name: format!("ponytail_{i}"),
            humanoid: None,
            rest_in_world: p.as_vec3(),
            rest_rotation: Quat::IDENTITY,
            parent: Some(if i == 0 {
                joint(HumanoidBone::Head) as usize
            } else {
                REST_POSITIONS.len() + i - 1
            }),
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parents_come_before_children() {
        let joints = joints(&super::super::skeleton());
        assert_eq!(joints.len(), REST_POSITIONS.len() + PONYTAIL.len());
        for (i, j) in joints.iter().enumerate() {
            if let Some(p) = j.parent {
                assert!(p < i, "{} before its parent", j.name);
            }
        }
        assert_eq!(joints[joint(HumanoidBone::Hips) as usize].parent, None);
    }
}
