//! The state of one simulated chain: per joint, what it was at rest (bone axis, rest local
//! transform, tail offset) and where its tail is now and was one step ago.

use glam::{Mat4, Quat, Vec3};

use crate::spring_bone::{SpringChain, SpringJoint, SpringTail};
use crate::{Avatar, Node};

/// One joint of a chain being simulated.
#[derive(Clone, Debug)]
pub(crate) struct JointState {
    /// The node the simulation rotates.
    pub node: usize,
    /// Its parent node (`None` would be a scene root: such a joint is not simulated).
    pub parent: usize,
    /// Parameters from the file.
    pub params: SpringJoint,
    /// Rest local translation, rotation and scale of the node.
    pub rest_translation: Vec3,
    pub rest_rotation: Quat,
    pub rest_scale: Vec3,
    /// The tail in the node's rest local space.
    pub tail_in_node: Vec3,
    /// Unit direction of `tail_in_node`.
    pub bone_axis: Vec3,
    /// Tail now and one step ago, in the chain's centre space (world if it has none).
    pub current_tail: Vec3,
    pub previous_tail: Vec3,
    /// Tail now, in the world (for callers and debug overlays).
    pub tail_in_world: Vec3,
    /// The local rotation the simulation gives the node.
    pub rotation: Quat,
    /// That rotation one step earlier (to extrapolate between steps).
    pub previous_rotation: Quat,
}

impl JointState {
    /// The node's rest local matrix (`parent_from_node` at rest).
    pub fn rest_local(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(
            self.rest_scale,
            self.rest_rotation,
            self.rest_translation,
        )
    }

    /// The node's local matrix with the simulated rotation.
    pub fn simulated_local(&self) -> Mat4 {
        self.local_with(self.rotation)
    }

    /// The node's local matrix with some rotation.
    pub fn local_with(&self, rotation: Quat) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.rest_scale, rotation, self.rest_translation)
    }

    /// The rotation `ahead` steps (0..1) after the last one, continuing the last step's
    /// turn, so a caller faster than the step rate sees smooth motion without lag.
    pub fn extrapolated_rotation(&self, ahead: f32) -> Quat {
        if ahead <= 0.0 {
            return self.rotation;
        }
        // Shortest way from the previous to the current rotation, continued.
        let delta = self.rotation * self.previous_rotation.inverse();
        let delta = if delta.w < 0.0 { -delta } else { delta };
        (Quat::IDENTITY.slerp(delta, ahead) * self.rotation).normalize()
    }
}

/// One chain being simulated.
#[derive(Clone, Debug)]
pub(crate) struct ChainState {
    pub joints: Vec<JointState>,
    /// Indices into the avatar's colliders this chain collides with.
    pub colliders: Vec<usize>,
    /// Node whose space inertia is computed in.
    pub center: Option<usize>,
}

fn tail_offset(tail: SpringTail, nodes: &[Node]) -> Option<Vec3> {
    match tail {
        SpringTail::Node(n) => nodes.get(n).map(|n| n.translation),
        SpringTail::Virtual(offset) => Some(offset),
    }
}

impl ChainState {
    /// The simulated state of a chain; joints without a parent, with an out-of-range node
    /// or with a zero-length bone are left out (they cannot be rotated meaningfully).
    pub fn new(chain: &SpringChain, avatar: &Avatar) -> ChainState {
        let joints = chain
            .joints
            .iter()
            .filter_map(|j| {
                let node = avatar.nodes.get(j.node)?;
                let parent = node.parent?;
                let tail_in_node = tail_offset(j.tail, &avatar.nodes)?;
                let bone_axis = tail_in_node.try_normalize()?;
                Some(JointState {
                    node: j.node,
                    parent,
                    params: *j,
                    rest_translation: node.translation,
                    rest_rotation: node.rotation,
                    rest_scale: node.scale,
                    tail_in_node,
                    bone_axis,
                    current_tail: Vec3::ZERO,
                    previous_tail: Vec3::ZERO,
                    tail_in_world: Vec3::ZERO,
                    rotation: node.rotation,
                    previous_rotation: node.rotation,
                })
            })
            .collect();
        let mut colliders: Vec<usize> = chain
            .collider_groups
            .iter()
            .filter_map(|&g| avatar.spring_collider_groups.get(g))
            .flat_map(|g| g.colliders.iter().copied())
            .filter(|&c| c < avatar.spring_colliders.len())
            .collect();
        colliders.sort_unstable();
        colliders.dedup();
        ChainState {
            joints,
            colliders,
            center: chain.center.filter(|&c| c < avatar.nodes.len()),
        }
    }
}
