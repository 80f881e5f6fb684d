//! Spring bones (hair, skirts, accessories) in the render path: one
//! [`SpringBoneSim`] per drawn body, stepped on the UI side on the node matrices of the
//! pose being drawn. They are secondary motion only (the physics sim does not see them), so
//! they run where the frame is built, not on the sim thread.

use std::collections::HashMap;
use std::sync::Arc;

use glam::Mat4;
use pliant_avatar::Avatar;
use pliant_avatar::spring_bone_sim::SpringBoneSim;

/// A drawn body: (slot, twin, model generation), as [`super::AvatarDraw::key`].
pub(crate) type BodyKey = (usize, bool, u64);

/// Longest caller step handed to a simulation (s): after a stall (a minimized window) the
/// chains continue from where they were instead of replaying the gap.
const MAX_FRAME_STEP_S: f64 = 0.1;

struct BodySprings {
    sim: SpringBoneSim,
    /// The model the simulation was built for (a new model under the same key rebuilds).
    model: Arc<Avatar>,
    /// View time of the last step, s.
    last_s: f64,
}

/// The spring simulations of every drawn body.
#[derive(Default)]
pub(crate) struct SpringBones {
    bodies: HashMap<BodyKey, BodySprings>,
}

impl SpringBones {
    /// Steps body `key`'s springs to view time `time_s` and rewrites `node_world` (the
    /// pose's node matrices) for the spring joints and what hangs below them. Models
    /// without spring chains are left untouched.
    pub(crate) fn apply(
        &mut self,
        key: BodyKey,
        model: &Arc<Avatar>,
        time_s: f64,
        node_world: &mut [Mat4],
    ) {
        if model.spring_chains.is_empty() {
            return;
        }
        let body = self
            .bodies
            .entry(key)
            .and_modify(|b| {
                if !Arc::ptr_eq(&b.model, model) {
                    *b = BodySprings::new(model, time_s);
                }
            })
            .or_insert_with(|| BodySprings::new(model, time_s));
        let dt = (time_s - body.last_s).clamp(0.0, MAX_FRAME_STEP_S);
        body.last_s = time_s;
        body.sim.step(dt as f32, node_world);
    }

    /// Forgets the bodies no longer drawn (an avatar replaced or a twin hidden).
    pub(crate) fn retain(&mut self, mut drawn: impl FnMut(&BodyKey) -> bool) {
        self.bodies.retain(|key, _| drawn(key));
    }

    /// How many bodies have a simulation.
    #[cfg(test)]
    pub(crate) fn len(&self) -> usize {
        self.bodies.len()
    }
}

impl BodySprings {
    fn new(model: &Arc<Avatar>, time_s: f64) -> Self {
        BodySprings {
            sim: SpringBoneSim::new(model),
            model: Arc::clone(model),
            last_s: time_s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{Quat, Vec3};
    use pliant_avatar::HumanoidBone;

    /// The last spring joint's node position in the head's frame.
    fn tip_in_head(avatar: &Avatar, world: &[Mat4]) -> Vec3 {
        let head = avatar.humanoid.node(HumanoidBone::Head).expect("head");
        let chain = avatar.spring_chains.first().expect("a spring chain");
        let tip = chain.joints.last().expect("joints").node;
        world[head]
            .inverse()
            .transform_point3(world[tip].w_axis.truncate())
    }

    #[test]
    fn a_turning_head_makes_the_ponytail_lag_then_settle() {
        let avatar = Arc::new(Avatar::builtin_default().expect("default avatar"));
        let mut springs = SpringBones::default();
        let key = (0, false, 7);
        let rate = 60.0;
        // The head turns 0.8 rad about +Y in 0.2 s at t = 1 s, and holds.
        let pose_at = |t: f64| {
            let mut pose = avatar.skeleton.rest_pose();
            let turn = 0.8 * ((t - 1.0) / 0.2).clamp(0.0, 1.0) as f32;
            pose.set_rotation(HumanoidBone::Head, Quat::from_rotation_y(turn));
            pose
        };
        let mut before_turn = Vec3::ZERO;
        let mut worst_lag = 0.0_f32;
        let mut settled = Vec3::ZERO;
        for frame in 0..=(4.0 * rate) as u32 {
            let t = f64::from(frame) / rate;
            let pose = pose_at(t);
            // Without springs the tip is fixed in the head's frame: any change is the chain's.
            let mut world = avatar.node_world_matrices(&pose);
            springs.apply(key, &avatar, t, &mut world);
            if (0.9..1.0).contains(&t) {
                before_turn = tip_in_head(&avatar, &world);
            }
            if (1.0..1.6).contains(&t) {
                worst_lag = worst_lag.max((tip_in_head(&avatar, &world) - before_turn).length());
            }
            settled = tip_in_head(&avatar, &world);
        }
        assert!(
            worst_lag > 0.02,
            "the ponytail followed rigidly: {worst_lag} m"
        );
        assert!(
            (settled - before_turn).length() < 0.01,
            "still swinging 2.8 s after the turn: {} m",
            (settled - before_turn).length()
        );
        assert_eq!(springs.len(), 1);
        springs.retain(|k| *k != key);
        assert_eq!(springs.len(), 0, "a replaced avatar's springs are dropped");
    }

    #[test]
    fn a_model_without_springs_is_drawn_as_posed() {
        let mut avatar = Avatar::builtin_default().expect("default avatar");
        avatar.spring_chains.clear();
        let avatar = Arc::new(avatar);
        let mut springs = SpringBones::default();
        let rigid = avatar.node_world_matrices(&avatar.skeleton.rest_pose());
        let mut world = rigid.clone();
        springs.apply((0, false, 0), &avatar, 0.5, &mut world);
        assert_eq!(world, rigid);
        assert_eq!(springs.len(), 0);
    }
}
