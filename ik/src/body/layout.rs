//! What the body solver needs to know about a skeleton, worked out once in
//! [`super::BodySolver::new`]: which optional bones exist, the spine chain, limb offsets.

use glam::Vec3;
use pliant_avatar::{HumanoidBone, Skeleton};

use crate::fabrik::MAX_JOINTS;
use crate::geometry::unit_or;

/// The joints of the spine chain the solver drives: hips, spine, the optional chest, upper
/// chest and neck, then the head.
pub(crate) const SPINE_CANDIDATES: [HumanoidBone; 6] = [
    HumanoidBone::Hips,
    HumanoidBone::Spine,
    HumanoidBone::Chest,
    HumanoidBone::UpperChest,
    HumanoidBone::Neck,
    HumanoidBone::Head,
];

/// Side of the body as a sign along X: the avatar's left is +X.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SideSign(pub f32);

/// One arm or leg.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Limb {
    /// Upper bone (upper arm, upper leg), whose joint is the chain root.
    pub upper: HumanoidBone,
    /// Lower bone (lower arm, lower leg).
    pub lower: HumanoidBone,
    /// End bone (hand, foot).
    pub end: HumanoidBone,
    /// The upper bone's parent in this skeleton (shoulder, a spine bone, hips).
    pub parent: HumanoidBone,
    /// Rest offset of the upper joint from the parent joint.
    pub root_offset: Vec3,
    /// Rest offset upper joint → middle joint.
    pub upper_offset: Vec3,
    /// Rest offset middle joint → end joint.
    pub lower_offset: Vec3,
    /// Length of the chain (upper + lower bone).
    pub reach: f32,
    /// Which side.
    pub side: SideSign,
}

/// The shoulder (clavicle) bone of an arm, when the skeleton has one.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Shoulder {
    /// The shoulder bone.
    pub bone: HumanoidBone,
    /// Its parent (a spine bone).
    pub parent: HumanoidBone,
    /// Rest offset of the shoulder joint from its parent joint.
    pub offset: Vec3,
    /// Rest direction shoulder joint → upper-arm joint.
    pub rest_direction: Vec3,
}

/// The solver's view of a skeleton.
#[derive(Clone, Debug)]
pub(crate) struct Layout {
    /// Spine chain bones (hips first, head last); `spine_len` entries are valid.
    pub spine: [HumanoidBone; MAX_JOINTS],
    /// Number of joints in the spine chain.
    pub spine_len: usize,
    /// Rest positions of the spine chain joints.
    pub spine_rest: [Vec3; MAX_JOINTS],
    /// Rest direction of each spine segment (bone `i` → bone `i + 1`).
    pub spine_rest_directions: [Vec3; MAX_JOINTS],
    /// Left arm, right arm.
    pub arms: [Limb; 2],
    /// Left leg, right leg.
    pub legs: [Limb; 2],
    /// Left and right shoulder bones.
    pub shoulders: [Option<Shoulder>; 2],
    /// Rest hips joint.
    pub rest_hips: Vec3,
    /// Rest head joint.
    pub rest_head: Vec3,
    /// Rest ankle joints (left, right).
    pub rest_feet: [Vec3; 2],
}

impl Layout {
    pub(crate) fn new(skeleton: &Skeleton) -> Self {
        let rest = |bone| skeleton.rest_position(bone).unwrap_or(Vec3::ZERO);
        let mut spine = [HumanoidBone::Hips; MAX_JOINTS];
        let mut spine_rest = [Vec3::ZERO; MAX_JOINTS];
        let mut spine_len = 0;
        for bone in SPINE_CANDIDATES {
            if skeleton.has(bone) {
                spine[spine_len] = bone;
                spine_rest[spine_len] = rest(bone);
                spine_len += 1;
            }
        }
        let mut spine_rest_directions = [Vec3::Y; MAX_JOINTS];
        for i in 0..spine_len.saturating_sub(1) {
            spine_rest_directions[i] = unit_or(spine_rest[i + 1] - spine_rest[i], Vec3::Y);
        }
        let limb = |upper: HumanoidBone, lower: HumanoidBone, end: HumanoidBone, side: f32| {
            let upper_offset = rest(lower) - rest(upper);
            let lower_offset = rest(end) - rest(lower);
            let parent = skeleton.parent(upper).unwrap_or(HumanoidBone::Hips);
            Limb {
                upper,
                lower,
                end,
                parent,
                root_offset: rest(upper) - rest(parent),
                upper_offset,
                lower_offset,
                reach: upper_offset.length() + lower_offset.length(),
                side: SideSign(side),
            }
        };
        use HumanoidBone as B;
        let shoulder = |bone: HumanoidBone, upper_arm: HumanoidBone, side: f32| {
            skeleton.has(bone).then(|| {
                let parent = skeleton.parent(bone).unwrap_or(B::Spine);
                Shoulder {
                    bone,
                    parent,
                    offset: rest(bone) - rest(parent),
                    rest_direction: unit_or(rest(upper_arm) - rest(bone), Vec3::X * side),
                }
            })
        };
        Self {
            spine,
            spine_len,
            spine_rest,
            spine_rest_directions,
            arms: [
                limb(B::LeftUpperArm, B::LeftLowerArm, B::LeftHand, 1.0),
                limb(B::RightUpperArm, B::RightLowerArm, B::RightHand, -1.0),
            ],
            legs: [
                limb(B::LeftUpperLeg, B::LeftLowerLeg, B::LeftFoot, 1.0),
                limb(B::RightUpperLeg, B::RightLowerLeg, B::RightFoot, -1.0),
            ],
            shoulders: [
                shoulder(B::LeftShoulder, B::LeftUpperArm, 1.0),
                shoulder(B::RightShoulder, B::RightUpperArm, -1.0),
            ],
            rest_hips: rest(B::Hips),
            rest_head: rest(B::Head),
            rest_feet: [rest(B::LeftFoot), rest(B::RightFoot)],
        }
    }

    /// Number of spine segments (bones whose rotation the spine solve sets).
    pub(crate) fn spine_segments(&self) -> usize {
        self.spine_len.saturating_sub(1)
    }

    /// Midpoint of the rest ankles.
    pub(crate) fn rest_feet_middle(&self) -> Vec3 {
        (self.rest_feet[0] + self.rest_feet[1]) * 0.5
    }
}
