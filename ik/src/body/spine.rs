//! Spine stage: FABRIK from the hips joint to the head joint with cone limits (the pelvis
//! tilt is the first segment), twist shared along the spine, then the whole chain shifted
//! so the head lands exactly on its target.

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, RigidTransform};

use super::{BodySolver, ThreePointTargets};
use crate::fabrik::{self, FabrikChain, FabrikSettings, MAX_JOINTS};
use crate::geometry::{smoothstep, twist_angle, unit_quat_or};

impl BodySolver {
    /// Solves hips, spine, chest, upper chest, neck and head; writes their rotations into
    /// `pose` and their world transforms into the scratch. Returns the hips world transform.
    pub(super) fn solve_spine(
        &mut self,
        pose: &mut Pose,
        hips_guess: Vec3,
        targets: &ThreePointTargets,
        heading: f32,
    ) -> RigidTransform {
        let layout = &self.layout;
        let config = &self.config;
        let joints = layout.spine_len;
        let segments = layout.spine_segments();
        let rest_directions = &layout.spine_rest_directions[..segments];
        let tracked_hips = targets.extras.hips;
        let (root_rotation, hips_twist) = match tracked_hips {
            Some(hips) => (
                hips.rotation,
                twist_angle(hips.rotation, rest_directions[0]),
            ),
            None => (Quat::from_rotation_y(heading), heading),
        };

        // Initial guess: the spine bent with uniform curvature so that it spans the distance
        // to the head, curling forward (the back rounds), in the plane of the head target.
        // FABRIK then only enforces the limits and refines, so the shape is smooth in time
        // and the rest pose comes out exactly straight.
        let mut lengths = [0.0_f32; MAX_JOINTS];
        for (i, length) in lengths.iter_mut().enumerate().take(segments) {
            *length = (layout.spine_rest[i + 1] - layout.spine_rest[i]).length();
        }
        let forward = root_rotation * Vec3::Z;
        let up = root_rotation * rest_directions[0];
        let mut positions = [Vec3::ZERO; MAX_JOINTS];
        fabrik::uniform_bend_guess(
            &mut positions[..joints],
            &lengths[..segments],
            hips_guess,
            targets.head.translation,
            forward,
            up,
            config.spine_cone_limit,
        );
        let mut cones = [0.0_f32; MAX_JOINTS];
        for (i, cone) in cones.iter_mut().enumerate().take(segments) {
            *cone = if i == 0 {
                if tracked_hips.is_some() {
                    0.0
                } else {
                    config.pelvis_tilt_limit
                }
            } else if i + 1 == segments || layout.spine[i] == HumanoidBone::Neck {
                config.neck_cone_limit
            } else {
                config.spine_cone_limit
            };
        }
        let head_target = targets.head.translation;
        let mut chain = FabrikChain {
            positions: &mut positions[..joints],
            rest_directions,
            cone_limits: &cones[..segments],
            root_rotation,
        };
        let settings = FabrikSettings {
            max_iterations: config.spine_iterations,
            tolerance: 1e-4,
        };
        // The layout always has hips, spine and head, so the chain is valid; on the
        // impossible error the initial guess stands.
        let _ = fabrik::solve(&mut chain, head_target, settings);
        if tracked_hips.is_none() {
            // Whatever the spine could not reach, the hips make up for: the head is exact.
            let shift = head_target - positions[joints - 1];
            for p in positions.iter_mut().take(joints) {
                *p += shift;
            }
        }

        // Twist: the hips take the heading, the spine and neck shares of the head's yaw
        // relative to it, plus the chest's turn toward the hands.
        let relative_yaw = twist_angle(
            Quat::from_rotation_y(hips_twist).inverse() * targets.head.rotation,
            glam::Vec3::Y,
        );
        let spine_bones = (1..segments)
            .filter(|&i| !(i + 1 == segments || layout.spine[i] == HumanoidBone::Neck))
            .count()
            .max(1);
        let hands_yaw =
            self.chest_yaw_from_hands(targets, positions[0], heading) / spine_bones as f32;
        let mut twists = [0.0_f32; MAX_JOINTS];
        let mut twist_limits = [0.0_f32; MAX_JOINTS];
        twists[0] = hips_twist;
        twist_limits[0] = std::f32::consts::PI;
        for i in 1..segments {
            let is_neck = i + 1 == segments || layout.spine[i] == HumanoidBone::Neck;
            if is_neck {
                twists[i] = relative_yaw * config.neck_twist_share;
                twist_limits[i] = config.neck_twist_limit;
            } else {
                twists[i] = relative_yaw * config.spine_twist_share + hands_yaw;
                twist_limits[i] = config.spine_twist_limit;
            }
        }
        let mut locals = [Quat::IDENTITY; MAX_JOINTS];
        let last_world = fabrik::bone_rotations(
            &positions[..joints],
            rest_directions,
            Quat::IDENTITY,
            &twists[..segments],
            &twist_limits[..segments],
            &mut locals[..segments],
        )
        .unwrap_or(root_rotation);

        pose.hips_position = positions[0];
        let mut world_rotation = Quat::IDENTITY;
        for i in 0..segments {
            world_rotation = unit_quat_or(world_rotation * locals[i], world_rotation);
            let bone = layout.spine[i];
            pose.set_rotation(bone, locals[i]);
            self.world[bone.index()] = RigidTransform::new(positions[i], world_rotation);
        }
        let head_rotation = targets.head.rotation;
        pose.set_rotation(
            HumanoidBone::Head,
            unit_quat_or(last_world.inverse() * head_rotation, Quat::IDENTITY),
        );
        self.world[HumanoidBone::Head.index()] =
            RigidTransform::new(positions[joints - 1], head_rotation);
        self.world[HumanoidBone::Hips.index()]
    }

    /// Yaw the chest takes toward where the hands are (radians, relative to the heading),
    /// fading out as the hands go behind the body or close to its axis.
    fn chest_yaw_from_hands(&self, targets: &ThreePointTargets, origin: Vec3, heading: f32) -> f32 {
        let config = &self.config;
        let middle = (targets.left_hand.translation + targets.right_hand.translation) * 0.5;
        let local = Quat::from_rotation_y(heading).inverse() * (middle - origin);
        let horizontal = (local.x * local.x + local.z * local.z).sqrt();
        if horizontal < 1e-4 {
            return 0.0;
        }
        let facing = smoothstep(-0.2, 0.3, local.z / horizontal);
        let near_axis = smoothstep(0.02, 0.12, horizontal);
        let limit = config.chest_yaw_by_hands_limit.abs();
        (local.x.atan2(local.z) * config.chest_yaw_by_hands).clamp(-limit, limit)
            * facing
            * near_axis
    }
}
