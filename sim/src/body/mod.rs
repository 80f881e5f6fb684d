//! The simulated body built from an avatar: one rigid part per directly driven humanoid bone,
//! its collision shape, mass, inertia and T-pose subtree inertia (for the gains).

mod fit;
pub mod gains;
pub mod mass;
pub mod shapes;

use glam::{Mat3, Vec3};
use pliant_avatar::{HumanoidBone, Skeleton};

use crate::config::BodyConfig;
use crate::error::SimError;
pub use shapes::{PartInertia, PartShape};

/// The humanoid bones that get a rigid body (motion capture drives them directly); toes,
/// fingers, eyes and jaw follow their parent kinematically.
pub const SIMULATED_BONES: [HumanoidBone; 20] = {
    use HumanoidBone as B;
    [
        B::Hips,
        B::Spine,
        B::Chest,
        B::UpperChest,
        B::Neck,
        B::Head,
        B::LeftUpperLeg,
        B::LeftLowerLeg,
        B::LeftFoot,
        B::RightUpperLeg,
        B::RightLowerLeg,
        B::RightFoot,
        B::LeftShoulder,
        B::LeftUpperArm,
        B::LeftLowerArm,
        B::LeftHand,
        B::RightShoulder,
        B::RightUpperArm,
        B::RightLowerArm,
        B::RightHand,
    ]
};

/// Whether a bone gets a rigid body when the avatar has it.
pub fn is_simulated(bone: HumanoidBone) -> bool {
    SIMULATED_BONES.contains(&bone)
}

/// One rigid part of the body.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyPart {
    /// The humanoid bone it stands for.
    pub bone: HumanoidBone,
    /// Index of the parent part in [`BodyModel::parts`] (`None` for hips).
    pub parent: Option<usize>,
    /// The bone's joint (rotation centre) in the rest T-pose, world.
    pub joint_in_world: Vec3,
    /// Collision shape in the bone frame.
    pub shape: PartShape,
    /// Mass, kg.
    pub mass: f32,
    /// Centre of mass and inertia tensor in the bone frame.
    pub inertia: PartInertia,
    /// `I_i` of eq. 5: Σ over the parts on the leaf side of this joint (itself included) of
    /// mass × squared distance from this joint to their centre of mass, T-pose, kg·m².
    pub subtree_inertia: f32,
}

/// The body of one avatar, parts ordered parents first.
#[derive(Clone, Debug, PartialEq)]
pub struct BodyModel {
    parts: Vec<BodyPart>,
    part_of_bone: [Option<usize>; HumanoidBone::COUNT],
}

impl BodyModel {
    /// Builds the body of an avatar. With `vertices_by_bone` (skinned rest vertices per
    /// humanoid bone, world, indexed by [`HumanoidBone::index`]) shapes are fitted inside the
    /// surface; bones without enough vertices, or every bone without them, get shapes from
    /// bone lengths.
    pub fn build(
        skeleton: &Skeleton,
        vertices_by_bone: Option<&[Vec<Vec3>]>,
        config: &BodyConfig,
    ) -> Result<BodyModel, SimError> {
        if !(config.total_mass_kg.is_finite() && config.total_mass_kg > 0.0) {
            return Err(SimError::InvalidConfig("total_mass_kg must be positive"));
        }
        let masses = mass::segment_masses(skeleton, config.total_mass_kg);
        let mut parts: Vec<BodyPart> = Vec::new();
        let mut part_of_bone = [None; HumanoidBone::COUNT];
        for bone in skeleton.bones().filter(|&b| is_simulated(b)) {
            let joint_in_world = skeleton
                .rest_position(bone)
                .ok_or(SimError::MissingBone(bone))?;
            let parent = match skeleton.parent(bone) {
                Some(p) => Some(part_of_bone[p.index()].ok_or(SimError::MissingBone(p))?),
                None => None,
            };
            let shape = vertices_by_bone
                .and_then(|v| v.get(bone.index()))
                .and_then(|v| fit::shape_from_vertices(skeleton, bone, v))
                .unwrap_or_else(|| fit::shape_from_bone_lengths(skeleton, bone));
            let mass = masses[bone.index()];
            part_of_bone[bone.index()] = Some(parts.len());
            parts.push(BodyPart {
                bone,
                parent,
                joint_in_world,
                shape,
                mass,
                inertia: shape.inertia(mass),
                subtree_inertia: 0.0,
            });
        }
        if parts.first().map(|p| p.bone) != Some(HumanoidBone::Hips) {
            return Err(SimError::MissingBone(HumanoidBone::Hips));
        }
        let mut model = BodyModel {
            parts,
            part_of_bone,
        };
        for i in 0..model.parts.len() {
            model.parts[i].subtree_inertia = model.subtree_inertia(i);
        }
        Ok(model)
    }

    /// The parts, parents before children; `parts()[0]` is the hips.
    pub fn parts(&self) -> &[BodyPart] {
        &self.parts
    }

    /// The part index of a bone, if it has a body.
    pub fn part_of(&self, bone: HumanoidBone) -> Option<usize> {
        self.part_of_bone[bone.index()]
    }

    /// Total mass, kg.
    pub fn total_mass(&self) -> f32 {
        self.parts.iter().map(|p| p.mass).sum()
    }

    /// Whether part `k` is part `i` or on its leaf side.
    pub fn is_in_subtree(&self, k: usize, i: usize) -> bool {
        let mut p = Some(k);
        while let Some(j) = p {
            if j == i {
                return true;
            }
            p = self.parts[j].parent;
        }
        false
    }

    /// Centre of mass of part `k` in the rest T-pose, world.
    pub fn rest_com(&self, k: usize) -> Vec3 {
        self.parts[k].joint_in_world + self.parts[k].inertia.com
    }

    fn subtree_inertia(&self, i: usize) -> f32 {
        let centre = self.parts[i].joint_in_world;
        (0..self.parts.len())
            .filter(|&k| self.is_in_subtree(k, i))
            .map(|k| self.parts[k].mass * (centre - self.rest_com(k)).length_squared())
            .sum()
    }

    /// The inertia tensor of part `k` about its centre of mass (bone frame).
    pub fn inertia_tensor(&self, k: usize) -> Mat3 {
        self.parts[k].inertia.inertia
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::GainRule;
    use pliant_avatar::mannequin;

    #[test]
    fn the_mannequin_has_twenty_bodies_weighing_fifty_kilograms() {
        let model =
            BodyModel::build(&mannequin::skeleton(), None, &BodyConfig::default()).expect("build");
        assert_eq!(model.parts().len(), 20);
        assert!((model.total_mass() - 50.0).abs() < 1e-3);
        assert!(model.part_of(HumanoidBone::LeftToes).is_none());
        for p in model.parts() {
            assert!(p.mass > 0.0 && p.shape.volume() > 0.0, "{}", p.bone);
        }
    }

    /// Eq. 5–6 against a hand computation for the left elbow: its subtree is the forearm
    /// and the hand; I = Σ m·|c − com|², P = max(30·I, 10), D = 2·sqrt(P·I).
    #[test]
    fn elbow_and_shoulder_gains_match_a_hand_computation() {
        let s = mannequin::skeleton();
        let model = BodyModel::build(&s, None, &BodyConfig::default()).expect("build");
        let elbow = s
            .rest_position(HumanoidBone::LeftLowerArm)
            .expect("present");
        let com = |b: HumanoidBone| model.rest_com(model.part_of(b).expect("part"));
        let mass = |b: HumanoidBone| model.parts()[model.part_of(b).expect("part")].mass;
        let by_hand = mass(HumanoidBone::LeftLowerArm)
            * (elbow - com(HumanoidBone::LeftLowerArm)).length_squared()
            + mass(HumanoidBone::LeftHand) * (elbow - com(HumanoidBone::LeftHand)).length_squared();
        let part = &model.parts()[model.part_of(HumanoidBone::LeftLowerArm).expect("part")];
        assert!((part.subtree_inertia - by_hand).abs() < 1e-6);
        // Forearm 0.95 kg with its CoM ~0.1 m out, hand 0.48 kg ~0.28 m out: I ~ 0.05.
        assert!((0.03..0.08).contains(&by_hand), "I = {by_hand}");

        let weak = GainRule {
            p_ratio: 30.0,
            p_min: 10.0,
        };
        let g = gains::joint_gains(weak, by_hand);
        assert_eq!(g.stiffness, 10.0, "30·I < P_min, so P_min applies");
        assert!((g.damping - 2.0 * (10.0 * by_hand).sqrt()).abs() < 1e-6);

        let strong = GainRule {
            p_ratio: 2100.0,
            p_min: 10.0,
        };
        let g = gains::joint_gains(strong, by_hand);
        assert!((g.stiffness - 2100.0 * by_hand).abs() < 1e-3);
        assert!((g.damping - 2.0 * (2100.0_f32).sqrt() * by_hand).abs() < 1e-3);

        // The spine joint carries the whole upper body: far stiffer than P_min.
        let spine = &model.parts()[model.part_of(HumanoidBone::Spine).expect("part")];
        let g = gains::joint_gains(weak, spine.subtree_inertia);
        assert!(g.stiffness > 50.0, "spine P = {}", g.stiffness);
    }
}
