//! Conversion between the normalized humanoid pose ([`Pose`]) and the file's raw node
//! rotations, and the world matrix of every node for a pose.
//!
//! With `W(n)` the rest world rotation of node `n` in our world (VRM 0.x turn included) and
//! `N(b)` the normalized world rotation of bone `b` (from [`crate::Skeleton::world_transforms`]),
//! a humanoid node's posed world rotation is `N(b) · W(n)`: the normalized rotation applied in
//! world axes to the bone's rest frame. Its raw local rotation is therefore
//! `inv(parent posed world) · N(b) · W(n)`, which for a humanoid parent chain is three-vrm's
//! `inv(parentWorldRest) · normalized · parentWorldRest · restLocal`. Non-humanoid nodes keep
//! their rest local transform; the hips node is moved so its world position is
//! [`Pose::hips_position`].

use glam::{Mat4, Quat, Vec3};

use crate::{Avatar, HumanoidBone, Pose};

/// The posed state of every node.
struct PosedNodes {
    local_rotation: Vec<Quat>,
    world: Vec<Mat4>,
}

impl Avatar {
    fn pose_nodes(&self, pose: &Pose) -> PosedNodes {
        let normalized_world = self.skeleton.world_transforms(pose);
        let root_turn = self.root_turn();
        let world_from_file = self.world_from_file();
        let count = self.nodes.len();
        let mut local_rotation: Vec<Quat> = self.nodes.iter().map(|n| n.rotation).collect();
        let mut world_rotation = vec![Quat::IDENTITY; count];
        let mut world = vec![Mat4::IDENTITY; count];
        for &n in &self.parents_first {
            let node = &self.nodes[n];
            let (parent_rotation, parent_world) =
                node.parent.map_or((root_turn, world_from_file), |p| {
                    (world_rotation[p], world[p])
                });
            let mut translation = node.translation;
            if let Some(bone) = self.bone_of_node[n] {
                let posed = normalized_world[bone.index()].rotation * self.rest_world_rotation[n];
                local_rotation[n] = (parent_rotation.inverse() * posed).normalize();
                if bone == HumanoidBone::Hips && parent_world.determinant().abs() > 1e-12 {
                    translation = parent_world.inverse().transform_point3(pose.hips_position);
                }
            }
            world_rotation[n] = parent_rotation * local_rotation[n];
            world[n] = parent_world
                * Mat4::from_scale_rotation_translation(node.scale, local_rotation[n], translation);
        }
        PosedNodes {
            local_rotation,
            world,
        }
    }

    /// World matrix of every glTF node (indexed like [`Avatar::nodes`]) in our +Z-facing world
    /// when the humanoid takes a normalized pose.
    pub fn node_world_matrices(&self, pose: &Pose) -> Vec<Mat4> {
        self.pose_nodes(pose).world
    }

    /// World matrix of every node in the file's rest pose (in our world).
    pub fn rest_node_world_matrices(&self) -> Vec<Mat4> {
        crate::node::world_matrices(
            &self.nodes,
            &self.parents_first,
            self.world_from_file(),
            |n| self.nodes[n].local_matrix(),
        )
    }

    /// The raw local rotation of each humanoid node for a normalized pose, indexed by
    /// [`HumanoidBone::index`] (identity for bones the avatar lacks).
    pub fn raw_from_normalized(&self, pose: &Pose) -> Vec<Quat> {
        let posed = self.pose_nodes(pose);
        HumanoidBone::ALL
            .iter()
            .map(|&b| {
                self.humanoid
                    .node(b)
                    .map_or(Quat::IDENTITY, |n| posed.local_rotation[n])
            })
            .collect()
    }

    /// The raw rest rotations of the humanoid nodes as stored in the file, indexed by
    /// [`HumanoidBone::index`] (identity for absent bones).
    pub fn rest_raw_rotations(&self) -> Vec<Quat> {
        HumanoidBone::ALL
            .iter()
            .map(|&b| {
                self.humanoid
                    .node(b)
                    .map_or(Quat::IDENTITY, |n| self.nodes[n].rotation)
            })
            .collect()
    }

    /// The normalized pose for raw local rotations of the humanoid nodes (indexed by
    /// [`HumanoidBone::index`]; a shorter slice leaves the remaining bones at rest) and a hips
    /// world position. Non-humanoid nodes are taken at rest. Inverse of
    /// [`Avatar::raw_from_normalized`].
    pub fn normalized_from_raw(&self, raw: &[Quat], hips_position: Vec3) -> Pose {
        let count = self.nodes.len();
        let root_turn = self.root_turn();
        let mut world_rotation = vec![Quat::IDENTITY; count];
        for &n in &self.parents_first {
            let node = &self.nodes[n];
            let parent = node.parent.map_or(root_turn, |p| world_rotation[p]);
            let local = self.bone_of_node[n]
                .and_then(|b| raw.get(b.index()).copied())
                .unwrap_or(node.rotation);
            world_rotation[n] = parent * local;
        }
        let mut normalized_world = [Quat::IDENTITY; HumanoidBone::COUNT];
        for (bone, n) in self.humanoid.bones() {
            normalized_world[bone.index()] =
                (world_rotation[n] * self.rest_world_rotation[n].inverse()).normalize();
        }
        let mut pose = self.skeleton.rest_pose();
        pose.hips_position = hips_position;
        for bone in self.skeleton.bones() {
            let parent = self
                .skeleton
                .parent(bone)
                .map_or(Quat::IDENTITY, |p| normalized_world[p.index()]);
            pose.rotations[bone.index()] =
                (parent.inverse() * normalized_world[bone.index()]).normalize();
        }
        pose
    }
}
