//! Joint matrices for skinning and the skinned rest vertices grouped by humanoid bone.

use glam::{Mat4, Vec3};

use crate::{Avatar, HumanoidBone};

impl Avatar {
    /// Skinning matrices of one skin: `node_world[joint] · inverse_bind` per joint, for node
    /// world matrices from [`Avatar::node_world_matrices`]. A skinned vertex in our world is
    /// `Σ wᵢ · joint_matrices[jointsᵢ] · v`. Empty if `skin` is out of range; a joint whose
    /// node is missing from `node_world` gets the identity.
    pub fn joint_matrices(&self, skin: usize, node_world: &[Mat4]) -> Vec<Mat4> {
        let Some(skin) = self.skins.get(skin) else {
            return Vec::new();
        };
        skin.joints
            .iter()
            .zip(&skin.inverse_bind_matrices)
            .map(|(&joint, ibm)| node_world.get(joint).map_or(Mat4::IDENTITY, |w| *w * *ibm))
            .collect()
    }

    /// Axis-aligned bounds `(min, max)` of every drawn vertex in the rest pose, in our world
    /// (skinned meshes through their joints, rigid ones through their node), or `None` when
    /// the avatar has no mesh.
    pub fn rest_mesh_bounds(&self) -> Option<(Vec3, Vec3)> {
        let node_world = self.rest_node_world_matrices();
        let mut bounds: Option<(Vec3, Vec3)> = None;
        let mut add = |p: Vec3| {
            bounds = Some(bounds.map_or((p, p), |(lo, hi)| (lo.min(p), hi.max(p))));
        };
        for instance in &self.mesh_instances {
            let joint_matrices = instance
                .skin
                .map(|s| self.joint_matrices(s, &node_world))
                .unwrap_or_default();
            let rigid = node_world
                .get(instance.node)
                .copied()
                .unwrap_or(Mat4::IDENTITY);
            for primitive in &self.meshes[instance.mesh].primitives {
                for (v, p) in primitive.positions.iter().enumerate() {
                    match (primitive.joints.get(v), primitive.weights.get(v)) {
                        (Some(joints), Some(weights)) if !joint_matrices.is_empty() => {
                            let mut skinned = Vec3::ZERO;
                            for (&j, &w) in joints.iter().zip(weights) {
                                if let Some(m) = joint_matrices.get(j as usize) {
                                    skinned += w * m.transform_point3(*p);
                                }
                            }
                            add(skinned);
                        }
                        _ => add(rigid.transform_point3(*p)),
                    }
                }
            }
        }
        bounds
    }

    /// Standing height in metres: from the floor (y = 0, or the lowest point if below it) to
    /// the top of the rest mesh; the skeleton's estimate ([`crate::Skeleton::height`]) when
    /// the avatar has no mesh.
    pub fn height(&self) -> f32 {
        match self.rest_mesh_bounds() {
            Some((lo, hi)) if hi.y > lo.y => hi.y - lo.y.min(0.0),
            _ => self.skeleton.height(),
        }
    }

    /// The humanoid bone that moves a node: the node's own bone or its nearest humanoid
    /// ancestor's; `None` above the hips.
    pub fn humanoid_bone_moving(&self, node: usize) -> Option<HumanoidBone> {
        let mut current = Some(node);
        let mut steps = 0;
        while let Some(n) = current {
            if let Some(bone) = self.bone_of_node.get(n).copied().flatten() {
                return Some(bone);
            }
            current = self.nodes.get(n).and_then(|node| node.parent);
            steps += 1;
            if steps > self.nodes.len() {
                break;
            }
        }
        None
    }

    /// Skinned rest-pose vertex positions in our world, grouped by the humanoid bone that
    /// dominates each vertex's weights (a joint that is not humanoid counts for its nearest
    /// humanoid ancestor), indexed by [`HumanoidBone::index`]. Vertices dominated by joints
    /// above the hips are left out. Empty vectors for unskinned avatars.
    pub fn rest_vertices_by_bone(&self) -> Vec<Vec<Vec3>> {
        let mut by_bone = vec![Vec::new(); HumanoidBone::COUNT];
        let node_world = self.rest_node_world_matrices();
        for instance in &self.mesh_instances {
            let Some(skin_index) = instance.skin else {
                continue;
            };
            let joint_matrices = self.joint_matrices(skin_index, &node_world);
            let joint_bones: Vec<Option<HumanoidBone>> = self.skins[skin_index]
                .joints
                .iter()
                .map(|&j| self.humanoid_bone_moving(j))
                .collect();
            for primitive in &self.meshes[instance.mesh].primitives {
                if primitive.joints.is_empty() {
                    continue;
                }
                for ((p, joints), weights) in primitive
                    .positions
                    .iter()
                    .zip(&primitive.joints)
                    .zip(&primitive.weights)
                {
                    let mut skinned = Vec3::ZERO;
                    let mut bone_weight = [0.0f32; HumanoidBone::COUNT];
                    for (&j, &w) in joints.iter().zip(weights) {
                        let j = j as usize;
                        let Some(m) = joint_matrices.get(j) else {
                            continue;
                        };
                        skinned += w * m.transform_point3(*p);
                        if let Some(bone) = joint_bones.get(j).copied().flatten() {
                            bone_weight[bone.index()] += w;
                        }
                    }
                    let dominant = bone_weight
                        .iter()
                        .enumerate()
                        .filter(|(_, w)| **w > 0.0)
                        .max_by(|a, b| a.1.total_cmp(b.1))
                        .map(|(i, _)| i);
                    if let Some(bone) = dominant {
                        by_bone[bone].push(skinned);
                    }
                }
            }
        }
        by_bone
    }
}
