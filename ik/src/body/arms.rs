//! Arm stage: the shoulder (clavicle) lifts and turns toward the hand, then a two-bone solve
//! from the upper-arm joint with an elbow pole that stays natural and never flips.
//!
//! The elbow pole is a smooth field over arm directions: a reference pole (down and back for
//! an arm held out to the side) carried by the shortest rotation from the reference arm
//! direction to the actual one. Its only singular direction points from the shoulder into
//! the chest, where a hand target cannot be. The hand's roll then moves it away from the
//! thumb, with a weight below 1 so it can turn the pole but never reverse it.

use glam::{Quat, Vec3};
use pliant_avatar::{Pose, RigidTransform};

use super::layout::{Limb, Shoulder, SideSign};
use super::{BodySolver, ThreePointTargets};
use crate::geometry::{perpendicular, rotation_arc, smoothstep, unit_or, unit_quat_or};
use crate::two_bone::{self, TwoBoneChain, TwoBoneGoal};

/// Reference arm direction (left arm, chest frame): out to the side, a little forward.
const REFERENCE_ARM: Vec3 = Vec3::new(0.957, 0.0, 0.29);
/// The elbow's direction for the reference arm: down and back (made perpendicular below).
const REFERENCE_ELBOW: Vec3 = Vec3::new(0.0, -0.6, -0.8);
/// The direction the thumb points in the hand's rest orientation (both hands).
const REST_THUMB: Vec3 = Vec3::Z;

/// Mirrors a chest-frame vector of the right side onto the left (x ↦ −x), or leaves a left
/// one alone.
fn to_left(v: Vec3, side: SideSign) -> Vec3 {
    Vec3::new(v.x * side.0, v.y, v.z)
}

impl BodySolver {
    /// Solves both shoulders, arms and hands; writes rotations into `pose`.
    pub(super) fn solve_arms(&mut self, pose: &mut Pose, targets: &ThreePointTargets) {
        let extras = &targets.extras;
        let goals = [
            (targets.left_hand, extras.left_elbow_hint),
            (targets.right_hand, extras.right_elbow_hint),
        ];
        for (side_index, (hand, hint)) in goals.into_iter().enumerate() {
            let arm = self.layout.arms[side_index];
            if let Some(shoulder) = self.layout.shoulders[side_index] {
                self.solve_shoulder(pose, &shoulder, &arm, hand.translation);
            }
            self.solve_arm(pose, &arm, &hand, hint);
        }
    }

    /// Lifts the shoulder as the hand rises above it and turns it forward as the hand
    /// reaches forward or across the body, more the farther the hand is.
    fn solve_shoulder(&mut self, pose: &mut Pose, shoulder: &Shoulder, arm: &Limb, hand: Vec3) {
        let config = &self.config;
        let chest = self.world[shoulder.parent.index()];
        let shoulder_joint = chest.transform_point(shoulder.offset);
        let shoulder_length = arm.root_offset.length();
        let arm_root_at_rest =
            shoulder_joint + chest.rotation * shoulder.rest_direction * shoulder_length;
        let to_hand = chest.rotation.inverse() * (hand - arm_root_at_rest);
        let reach_ratio = if arm.reach > 0.0 {
            to_hand.length() / arm.reach
        } else {
            0.0
        };
        let direction = to_left(unit_or(to_hand, Vec3::NEG_Y), arm.side);
        let reach_weight = smoothstep(0.4, 1.0, reach_ratio);
        let lift = config.shoulder_lift_limit * smoothstep(0.1, 0.9, direction.y) * reach_weight;
        let forward = smoothstep(0.2, 1.0, direction.z);
        let across = smoothstep(-0.2, 0.7, -direction.x);
        let turn = config.shoulder_turn_limit * (0.5 * forward + 0.5 * across) * reach_weight;
        let rest = shoulder.rest_direction;
        let lift_axis = unit_or(rest.cross(Vec3::Y), Vec3::Z * arm.side.0);
        let turn_axis = unit_or(rest.cross(Vec3::Z), Vec3::NEG_Y * arm.side.0);
        let local = unit_quat_or(
            Quat::from_axis_angle(turn_axis, turn) * Quat::from_axis_angle(lift_axis, lift),
            Quat::IDENTITY,
        );
        pose.set_rotation(shoulder.bone, local);
        self.world[shoulder.bone.index()] = RigidTransform::new(
            shoulder_joint,
            unit_quat_or(chest.rotation * local, chest.rotation),
        );
    }

    /// Two-bone solve of one arm with the hand oriented from its target.
    fn solve_arm(
        &mut self,
        pose: &mut Pose,
        arm: &Limb,
        hand: &RigidTransform,
        hint: Option<Vec3>,
    ) {
        let config = &self.config;
        let parent = self.world[arm.parent.index()];
        let root = parent.transform_point(arm.root_offset);
        // The pole lives in the frame of the spine bone the arm hangs from (through the
        // shoulder, if any), so shrugging does not swing the elbow.
        let chest_rotation = self
            .layout
            .shoulders
            .iter()
            .flatten()
            .find(|s| s.bone == arm.parent)
            .map_or(parent.rotation, |s| self.world[s.parent.index()].rotation);
        let pole = match hint {
            Some(point) => point - root,
            None => elbow_pole(
                chest_rotation,
                arm.side,
                hand.translation - root,
                hand.rotation,
                config.elbow_thumb_weight,
            ),
        };
        let chain = TwoBoneChain {
            root_in_world: root,
            parent_rotation: parent.rotation,
            upper_offset: arm.upper_offset,
            lower_offset: arm.lower_offset,
            rest_bend: Vec3::NEG_Z,
        };
        let goal = TwoBoneGoal {
            target_in_world: hand.translation,
            end_rotation: Some(hand.rotation),
            bend_direction: pole,
            softness: config.arm_softness,
            lower_twist_share: config.forearm_twist_share,
        };
        let solved = two_bone::solve(&chain, &goal);
        pose.set_rotation(arm.upper, solved.upper_local);
        pose.set_rotation(arm.lower, solved.lower_local);
        pose.set_rotation(arm.end, solved.end_local);
        self.world[arm.upper.index()] = RigidTransform::new(root, solved.upper_world);
        self.world[arm.lower.index()] =
            RigidTransform::new(solved.mid_in_world, solved.lower_world);
        self.world[arm.end.index()] = RigidTransform::new(solved.end_in_world, solved.end_world);
    }
}

/// The direction the elbow should point for an arm from its root toward `to_hand` (world),
/// with the chest's world rotation, the hand's world rotation and the thumb weight (< 1).
pub(crate) fn elbow_pole(
    chest_rotation: Quat,
    side: SideSign,
    to_hand: Vec3,
    hand_rotation: Quat,
    thumb_weight: f32,
) -> Vec3 {
    let reference_arm = unit_or(REFERENCE_ARM, Vec3::X);
    let reference_elbow = unit_or(perpendicular(REFERENCE_ELBOW, reference_arm), Vec3::NEG_Y);
    let arm_in_chest = to_left(
        unit_or(chest_rotation.inverse() * to_hand, reference_arm),
        side,
    );
    let carried = rotation_arc(reference_arm, arm_in_chest) * reference_elbow;
    let pole = chest_rotation * to_left(carried, side);
    let axis = unit_or(to_hand, chest_rotation * to_left(reference_arm, side));
    let thumb = perpendicular(hand_rotation * REST_THUMB, axis);
    let weight = if thumb_weight.is_finite() {
        thumb_weight.clamp(0.0, 0.95)
    } else {
        0.0
    };
    pole - thumb * weight
}
