//! Tuning of the body solver. Defaults follow VRIK's published defaults where it has one
//! (heading dead zone 25°, body position stiffness 0.55, step threshold 0.4 m ...), scaled to
//! a 1.6 m avatar.

use glam::Vec3;

/// Settings of [`super::BodySolver`]. Distances are metres, angles radians, times seconds.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct SolverConfig {
    /// Added to the placed hips, in the heading frame (x = avatar left, z = forward).
    pub hips_offset: Vec3,
    /// The body heading follows the head yaw only beyond this angle (VRIK `maxRootAngle`).
    pub heading_dead_zone: f32,
    /// Share of the head's horizontal displacement the hips follow before the spine bends
    /// (VRIK `bodyPosStiffness`).
    pub body_position_stiffness: f32,
    /// Share of a head drop the hips follow (the spine and pelvis tilt take the rest).
    pub crouch_hips_share: f32,
    /// Backward hips shift per metre of head drop, so crouching sits back over the feet.
    pub crouch_back_shift: f32,
    /// Largest tilt of the pelvis away from upright.
    pub pelvis_tilt_limit: f32,
    /// Cone limit of each spine bone relative to its parent.
    pub spine_cone_limit: f32,
    /// Cone limit of the neck relative to its parent.
    pub neck_cone_limit: f32,
    /// Share of the head's yaw (relative to the hips) each spine bone takes.
    pub spine_twist_share: f32,
    /// Twist limit of each spine bone.
    pub spine_twist_limit: f32,
    /// Share of the head's yaw the neck takes.
    pub neck_twist_share: f32,
    /// Twist limit of the neck.
    pub neck_twist_limit: f32,
    /// How much the chest yaws toward where the hands are (VRIK `rotateChestByHands`),
    /// as a share of their direction's yaw, spread over the spine bones.
    pub chest_yaw_by_hands: f32,
    /// Largest chest yaw from the hands.
    pub chest_yaw_by_hands_limit: f32,
    /// FABRIK iterations for the spine.
    pub spine_iterations: u32,
    /// Soft-IK zone of the arms as a fraction of their length. Targets within
    /// `(1 - arm_softness)` of the reach are hit exactly.
    pub arm_softness: f32,
    /// Soft-IK zone of the legs.
    pub leg_softness: f32,
    /// Share of the hand's twist carried by the forearm.
    pub forearm_twist_share: f32,
    /// Weight of "the elbow points away from the thumb" against the arm-direction pole
    /// (below 1 so the pole can never flip).
    pub elbow_thumb_weight: f32,
    /// Largest shoulder (clavicle) lift as the hand rises.
    pub shoulder_lift_limit: f32,
    /// Largest shoulder turn forward as the hand reaches forward or across the body.
    pub shoulder_turn_limit: f32,
    /// How far the knees turn out from the foot direction (0 = straight over the toes).
    pub knee_out_weight: f32,
    /// Height of the floor (the feet are planted at their rest height above it).
    pub floor_height: f32,
    /// Procedural stepping when the hips drift from the feet; `None` keeps the feet planted.
    pub stepping: Option<SteppingConfig>,
    /// Time constant of the low-pass filter on the output velocities (0 = raw finite
    /// differences).
    pub velocity_filter_time: f32,
}

/// The simple stepping rule: a foot steps to its place under the hips when it is farther
/// than `distance_threshold` from it, or turned from the heading by more than
/// `angle_threshold`. One foot steps at a time.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default)]
pub struct SteppingConfig {
    /// Horizontal distance from the foot's home that triggers a step (VRIK `stepThreshold`).
    pub distance_threshold: f32,
    /// Foot yaw from the heading that triggers a step (VRIK `angleThreshold`).
    pub angle_threshold: f32,
    /// Duration of one step.
    pub duration: f32,
    /// Peak foot lift during a step.
    pub height: f32,
}

impl Default for SteppingConfig {
    fn default() -> Self {
        Self {
            distance_threshold: 0.3,
            angle_threshold: 60f32.to_radians(),
            duration: 0.3,
            height: 0.05,
        }
    }
}

impl Default for SolverConfig {
    fn default() -> Self {
        Self {
            hips_offset: Vec3::ZERO,
            heading_dead_zone: 25f32.to_radians(),
            body_position_stiffness: 0.55,
            crouch_hips_share: 0.8,
            crouch_back_shift: 0.3,
            pelvis_tilt_limit: 40f32.to_radians(),
            spine_cone_limit: 20f32.to_radians(),
            neck_cone_limit: 40f32.to_radians(),
            spine_twist_share: 0.12,
            spine_twist_limit: 15f32.to_radians(),
            neck_twist_share: 0.3,
            neck_twist_limit: 50f32.to_radians(),
            chest_yaw_by_hands: 0.25,
            chest_yaw_by_hands_limit: 25f32.to_radians(),
            spine_iterations: 12,
            arm_softness: 0.04,
            leg_softness: 0.01,
            forearm_twist_share: 0.5,
            elbow_thumb_weight: 0.5,
            shoulder_lift_limit: 25f32.to_radians(),
            shoulder_turn_limit: 20f32.to_radians(),
            knee_out_weight: 0.15,
            floor_height: 0.0,
            stepping: Some(SteppingConfig::default()),
            velocity_filter_time: 0.02,
        }
    }
}
