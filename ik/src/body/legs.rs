//! Leg stage: feet stay planted (or follow foot trackers, or step when the hips drift), and
//! each leg is a two-bone solve from the hip joint with the knee over the toes, so knees
//! bend forward as the hips drop.

use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, Pose, RigidTransform};

use super::{BodySolver, ThreePointTargets};
use crate::geometry::{smoothstep, unit_quat_or, wrap_angle, yaw_of};
use crate::two_bone::{self, TwoBoneChain, TwoBoneGoal};

/// A leg longer than this share of its reach (the foot left hanging) triggers a step.
const OVERSTRETCH: f32 = 1.02;

/// A step in progress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Step {
    from: RigidTransform,
    to: RigidTransform,
    start_s: f64,
    duration_s: f64,
    height: f32,
}

/// Where one foot is: its ankle joint and rotation, and the step it is taking, if any.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct FootState {
    pub position: Vec3,
    pub rotation: Quat,
    step: Option<Step>,
}

impl FootState {
    fn planted(transform: RigidTransform) -> Self {
        Self {
            position: transform.translation,
            rotation: transform.rotation,
            step: None,
        }
    }
}

impl BodySolver {
    /// The feet from the last frame, or (first frame) planted at their rest places under the
    /// head, turned to the heading.
    pub(super) fn initial_feet(&self, targets: &ThreePointTargets, heading: f32) -> [FootState; 2] {
        if let Some(feet) = self.feet {
            return feet;
        }
        let layout = &self.layout;
        let heading_rotation = Quat::from_rotation_y(heading);
        let anchor = match targets.extras.hips {
            Some(hips) => hips.translation - heading_rotation * layout.rest_hips,
            None => targets.head.translation - heading_rotation * layout.rest_head,
        };
        let trackers = [targets.extras.left_foot, targets.extras.right_foot];
        let mut feet = [0, 1].map(|i| {
            let mut position = anchor + heading_rotation * layout.rest_feet[i];
            position.y = self.config.floor_height + layout.rest_feet[i].y;
            FootState::planted(RigidTransform::new(position, heading_rotation))
        });
        for (foot, tracker) in feet.iter_mut().zip(trackers) {
            if let Some(t) = tracker {
                *foot = FootState::planted(t);
            }
        }
        feet
    }

    /// Advances steps in progress, starts a new one if a foot is too far from its place
    /// under the hips (or turned too far from the heading), and applies foot trackers.
    pub(super) fn update_feet(
        &self,
        time_s: f64,
        targets: &ThreePointTargets,
        hips: RigidTransform,
        heading: f32,
        mut feet: [FootState; 2],
    ) -> [FootState; 2] {
        let trackers = [targets.extras.left_foot, targets.extras.right_foot];
        for (foot, tracker) in feet.iter_mut().zip(trackers) {
            if let Some(t) = tracker {
                *foot = FootState::planted(t);
            } else if let Some(step) = foot.step {
                advance_step(foot, &step, time_s);
            }
        }
        let Some(stepping) = self.config.stepping else {
            return feet;
        };
        if feet.iter().any(|f| f.step.is_some()) {
            return feet;
        }
        let layout = &self.layout;
        let heading_rotation = Quat::from_rotation_y(heading);
        // A foot's home is its rest place under the head (or the hips tracker), so that
        // after walking the body ends up standing upright over its feet again.
        let anchor = match targets.extras.hips {
            Some(tracked) => tracked.translation - heading_rotation * layout.rest_hips,
            None => targets.head.translation - heading_rotation * layout.rest_head,
        };
        let mut worst: Option<(usize, f32, RigidTransform)> = None;
        for i in 0..2 {
            if trackers[i].is_some() {
                continue;
            }
            let mut home = anchor + heading_rotation * layout.rest_feet[i];
            home.y = self.config.floor_height + layout.rest_feet[i].y;
            let offset = home - feet[i].position;
            let distance = (offset.x * offset.x + offset.z * offset.z).sqrt();
            let turned =
                yaw_of(feet[i].rotation).map_or(0.0, |yaw| wrap_angle(yaw - heading).abs());
            // A leg stretched past its reach (the foot left hanging) also calls for a step.
            let leg = &layout.legs[i];
            let stretch = (hips.transform_point(leg.root_offset) - feet[i].position).length()
                / leg.reach.max(1e-3);
            let overstretched = if stretch > OVERSTRETCH {
                stretch / OVERSTRETCH
            } else {
                0.0
            };
            let urgency = (distance / stepping.distance_threshold.max(1e-3))
                .max(turned / stepping.angle_threshold.max(1e-3))
                .max(overstretched);
            if urgency > 1.0 && worst.is_none_or(|(_, u, _)| urgency > u) {
                worst = Some((i, urgency, RigidTransform::new(home, heading_rotation)));
            }
        }
        if let Some((i, _, home)) = worst {
            let from = RigidTransform::new(feet[i].position, feet[i].rotation);
            feet[i].step = Some(Step {
                from,
                to: home,
                start_s: time_s,
                duration_s: f64::from(stepping.duration.max(1e-3)),
                height: stepping.height,
            });
        }
        feet
    }

    /// Solves both legs toward their feet; toes stay at rest relative to the feet.
    pub(super) fn solve_legs(
        &mut self,
        pose: &mut Pose,
        targets: &ThreePointTargets,
        feet: &[FootState; 2],
    ) {
        let hips = self.world[HumanoidBone::Hips.index()];
        let hints = [
            targets.extras.left_knee_hint,
            targets.extras.right_knee_hint,
        ];
        for (i, foot) in feet.iter().enumerate() {
            let leg = self.layout.legs[i];
            let root = hips.transform_point(leg.root_offset);
            let forward = foot.rotation * Vec3::Z;
            let out = foot.rotation * Vec3::X * leg.side.0;
            let pole = match hints[i] {
                Some(point) => point - root,
                None => forward + out * self.config.knee_out_weight,
            };
            let chain = TwoBoneChain {
                root_in_world: root,
                parent_rotation: hips.rotation,
                upper_offset: leg.upper_offset,
                lower_offset: leg.lower_offset,
                rest_bend: Vec3::Z,
            };
            let goal = TwoBoneGoal {
                target_in_world: foot.position,
                end_rotation: Some(foot.rotation),
                bend_direction: pole,
                softness: self.config.leg_softness,
                lower_twist_share: 0.0,
            };
            let solved = two_bone::solve(&chain, &goal);
            pose.set_rotation(leg.upper, solved.upper_local);
            pose.set_rotation(leg.lower, solved.lower_local);
            pose.set_rotation(leg.end, solved.end_local);
            self.world[leg.upper.index()] = RigidTransform::new(root, solved.upper_world);
            self.world[leg.lower.index()] =
                RigidTransform::new(solved.mid_in_world, solved.lower_world);
            self.world[leg.end.index()] =
                RigidTransform::new(solved.end_in_world, solved.end_world);
        }
    }
}

/// Moves a stepping foot along its arc (eased along the ground, lifted in the middle) and
/// plants it when the step is over.
fn advance_step(foot: &mut FootState, step: &Step, time_s: f64) {
    let progress = if step.duration_s > 0.0 {
        ((time_s - step.start_s) / step.duration_s).clamp(0.0, 1.0) as f32
    } else {
        1.0
    };
    let eased = smoothstep(0.0, 1.0, progress);
    let lift = step.height * (std::f32::consts::PI * progress).sin();
    foot.position = step.from.translation.lerp(step.to.translation, eased) + Vec3::Y * lift;
    foot.rotation = unit_quat_or(
        step.from.rotation.slerp(step.to.rotation, eased),
        step.to.rotation,
    );
    if progress >= 1.0 {
        foot.position = step.to.translation;
        foot.rotation = step.to.rotation;
        foot.step = None;
    }
}
