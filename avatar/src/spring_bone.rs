//! Spring-bone data (hair, skirts, accessories): VRM 1.0 `VRMC_springBone` and VRM 0.x
//! `secondaryAnimation` in one model. Data only; a simulation reads these.
//!
//! # The model
//! A [`SpringChain`] is a list of [`SpringJoint`]s ordered parents first. Each joint is a
//! node the simulation rotates, with its *tail*: the point whose lag makes the rotation
//! (the next joint's node, or for VRM 0.x leaves a virtual point 7 cm along the node's own
//! offset direction). The per-joint parameters apply to the segment node → tail:
//!
//! - VRM 1.0: `springs[i].joints[k]` and `joints[k+1]` form joint `k` (the last listed
//!   joint is a tail only and has no entry of its own).
//! - VRM 0.x: each `boneGroups[g].bones[r]` root becomes one chain; every node in the root's
//!   subtree becomes a joint whose tail is its first child, or a virtual 7 cm tail for a
//!   leaf (three-vrm and the VRM 0.x spec). The group's parameters apply to all of them.
//!
//! Colliders are in their node's space (file axes, before our facing turn, i.e. what the
//! node's world matrix from [`crate::Avatar::node_world_matrices`] maps to our world).

use glam::Vec3;
use serde::Deserialize;

use crate::warning::{LoadWarning, VrmPart, parse_or_warn};

use crate::Node;

/// Where a spring joint's tail is.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum SpringTail {
    /// The tail is this node's origin (the next joint).
    Node(usize),
    /// A virtual tail at this offset in the joint node's local space (VRM 0.x leaves).
    Virtual(Vec3),
}

/// One simulated segment: a node and its tail.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SpringJoint {
    /// The node whose rotation the simulation drives.
    pub node: usize,
    /// The segment's tail.
    pub tail: SpringTail,
    /// Collision radius of the tail, metres.
    pub hit_radius: f32,
    /// Force pulling back to the rest direction (per second).
    pub stiffness: f32,
    /// Gravity strength (m/s² scale of `gravity_dir`).
    pub gravity_power: f32,
    /// Gravity direction in our world (unit vector). VRM 0.x values are used as stored, as
    /// three-vrm does (it does not turn them with the scene).
    pub gravity_dir: Vec3,
    /// Velocity damping per step, 0..1.
    pub drag_force: f32,
}

/// A chain of spring joints.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SpringChain {
    /// The spring's name (VRM 1.0 `name`, VRM 0.x group `comment`).
    pub name: String,
    /// Joints, parents first.
    pub joints: Vec<SpringJoint>,
    /// Indices into [`crate::Avatar::spring_collider_groups`] this chain collides with.
    pub collider_groups: Vec<usize>,
    /// Node whose space inertia is computed in (so walking does not whip the hair), if any.
    pub center: Option<usize>,
}

/// A collider shape in its node's local space.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum ColliderShape {
    /// A sphere.
    Sphere {
        /// Centre offset from the node, metres.
        offset: Vec3,
        /// Radius, metres.
        radius: f32,
    },
    /// A capsule from `offset` to `tail`.
    Capsule {
        /// One end, metres.
        offset: Vec3,
        /// Radius, metres.
        radius: f32,
        /// The other end, metres.
        tail: Vec3,
    },
}

/// A collider attached to a node.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SpringCollider {
    /// The node it follows.
    pub node: usize,
    /// Its shape in the node's space.
    pub shape: ColliderShape,
}

/// A named set of colliders that chains refer to.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ColliderGroup {
    /// The group's name.
    pub name: String,
    /// Indices into [`crate::Avatar::spring_colliders`].
    pub colliders: Vec<usize>,
}

/// Everything spring-bone related of one avatar.
#[derive(Clone, Debug, PartialEq, Default, serde::Serialize)]
pub(crate) struct SpringData {
    pub chains: Vec<SpringChain>,
    pub colliders: Vec<SpringCollider>,
    pub groups: Vec<ColliderGroup>,
}

/// The VRM 0.x virtual tail length.
const VRM0_VIRTUAL_TAIL: f32 = 0.07;

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct Vrm1Joint {
    node: usize,
    hit_radius: Option<f32>,
    stiffness: Option<f32>,
    gravity_power: Option<f32>,
    gravity_dir: Option<[f32; 3]>,
    drag_force: Option<f32>,
}

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct Vrm1Spring {
    name: Option<String>,
    joints: Vec<Vrm1Joint>,
    collider_groups: Vec<usize>,
    center: Option<usize>,
}

#[derive(Deserialize)]
struct Vrm1Sphere {
    offset: Option<[f32; 3]>,
    radius: Option<f32>,
}

#[derive(Deserialize)]
struct Vrm1Capsule {
    offset: Option<[f32; 3]>,
    radius: Option<f32>,
    tail: Option<[f32; 3]>,
}

#[derive(Deserialize)]
struct Vrm1Shape {
    sphere: Option<Vrm1Sphere>,
    capsule: Option<Vrm1Capsule>,
}

#[derive(Deserialize)]
struct Vrm1Collider {
    node: usize,
    shape: Vrm1Shape,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct Vrm1ColliderGroup {
    name: Option<String>,
    colliders: Vec<usize>,
}

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct Vrm1SpringBone {
    colliders: Vec<Vrm1Collider>,
    collider_groups: Vec<Vrm1ColliderGroup>,
    springs: Vec<Vrm1Spring>,
}

fn gravity_dir(d: Option<[f32; 3]>) -> Vec3 {
    d.map(Vec3::from)
        .unwrap_or(Vec3::NEG_Y)
        .normalize_or(Vec3::NEG_Y)
}

/// Parses `VRMC_springBone` (VRM 1.0). Entries naming missing nodes are dropped with a warning.
pub(crate) fn from_vrm1(
    value: Option<&serde_json::Value>,
    node_count: usize,
    warnings: &mut Vec<LoadWarning>,
) -> SpringData {
    let Some(parsed) = parse_or_warn::<Vrm1SpringBone>(value, VrmPart::Vrm1SpringBone, warnings)
    else {
        return SpringData::default();
    };
    let mut collider_index = vec![None; parsed.colliders.len()];
    let mut colliders = Vec::new();
    for (i, c) in parsed.colliders.iter().enumerate() {
        let v = |a: Option<[f32; 3]>| a.map_or(Vec3::ZERO, Vec3::from);
        let shape = match (&c.shape.sphere, &c.shape.capsule) {
            (Some(s), _) => ColliderShape::Sphere {
                offset: v(s.offset),
                radius: s.radius.unwrap_or(0.0),
            },
            (None, Some(c)) => ColliderShape::Capsule {
                offset: v(c.offset),
                radius: c.radius.unwrap_or(0.0),
                tail: v(c.tail),
            },
            (None, None) => continue,
        };
        if c.node >= node_count {
            warnings.push(LoadWarning::ColliderNodeMissing {
                collider: i,
                node: c.node,
            });
            continue;
        }
        collider_index[i] = Some(colliders.len());
        colliders.push(SpringCollider {
            node: c.node,
            shape,
        });
    }
    let groups = parsed
        .collider_groups
        .into_iter()
        .map(|g| ColliderGroup {
            name: g.name.unwrap_or_default(),
            colliders: g
                .colliders
                .iter()
                .filter_map(|&c| collider_index.get(c).copied().flatten())
                .collect(),
        })
        .collect::<Vec<_>>();
    let mut chains = Vec::new();
    for (s, spring) in parsed.springs.into_iter().enumerate() {
        if let Some(bad) = spring.joints.iter().find(|j| j.node >= node_count) {
            warnings.push(LoadWarning::JointNodeMissing {
                spring: s,
                node: bad.node,
            });
            continue;
        }
        let joints = spring
            .joints
            .windows(2)
            .map(|pair| {
                let j = &pair[0];
                SpringJoint {
                    node: j.node,
                    tail: SpringTail::Node(pair[1].node),
                    hit_radius: j.hit_radius.unwrap_or(0.0),
                    stiffness: j.stiffness.unwrap_or(1.0),
                    gravity_power: j.gravity_power.unwrap_or(0.0),
                    gravity_dir: gravity_dir(j.gravity_dir),
                    drag_force: j.drag_force.unwrap_or(0.5),
                }
            })
            .collect::<Vec<_>>();
        if joints.is_empty() {
            continue;
        }
        chains.push(SpringChain {
            name: spring.name.unwrap_or_default(),
            joints,
            collider_groups: spring
                .collider_groups
                .into_iter()
                .filter(|&g| g < groups.len())
                .collect(),
            center: spring.center.filter(|&c| c < node_count),
        });
    }
    SpringData {
        chains,
        colliders,
        groups,
    }
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct XyzJson {
    x: f32,
    y: f32,
    z: f32,
}

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct Vrm0BoneGroup {
    comment: Option<String>,
    stiffiness: Option<f32>,
    gravity_power: Option<f32>,
    gravity_dir: Option<XyzJson>,
    drag_force: Option<f32>,
    center: Option<i64>,
    hit_radius: Option<f32>,
    bones: Vec<i64>,
    collider_groups: Vec<i64>,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct Vrm0Collider {
    offset: Option<XyzJson>,
    radius: Option<f32>,
}

#[derive(Deserialize, Default)]
#[serde(default)]
struct Vrm0ColliderGroup {
    node: i64,
    colliders: Vec<Vrm0Collider>,
}

#[derive(Deserialize, Default)]
#[serde(default, rename_all = "camelCase")]
struct Vrm0Secondary {
    bone_groups: Vec<Vrm0BoneGroup>,
    collider_groups: Vec<Vrm0ColliderGroup>,
}

/// Parses `VRM.secondaryAnimation` (VRM 0.x).
pub(crate) fn from_vrm0(
    value: Option<&serde_json::Value>,
    nodes: &[Node],
    warnings: &mut Vec<LoadWarning>,
) -> SpringData {
    let Some(parsed) =
        parse_or_warn::<Vrm0Secondary>(value, VrmPart::Vrm0SecondaryAnimation, warnings)
    else {
        return SpringData::default();
    };
    let node_of = |i: i64| usize::try_from(i).ok().filter(|&n| n < nodes.len());
    let mut data = SpringData::default();
    // Collider groups keep their VRM 0.x indices (empty where the node is missing).
    for (g, group) in parsed.collider_groups.iter().enumerate() {
        let mut members = Vec::new();
        if let Some(node) = node_of(group.node) {
            for c in &group.colliders {
                let o = c
                    .offset
                    .as_ref()
                    .map_or(Vec3::ZERO, |o| Vec3::new(o.x, o.y, o.z));
                members.push(data.colliders.len());
                data.colliders.push(SpringCollider {
                    node,
                    // VRM 0.x stores collider offsets with z negated (Unity's left-handed axes).
                    shape: ColliderShape::Sphere {
                        offset: Vec3::new(o.x, o.y, -o.z),
                        radius: c.radius.unwrap_or(0.0),
                    },
                });
            }
        } else {
            warnings.push(LoadWarning::ColliderGroupNodeMissing {
                group: g,
                node: group.node,
            });
        }
        data.groups.push(ColliderGroup {
            name: format!("colliderGroup{g}"),
            colliders: members,
        });
    }
    for (g, group) in parsed.bone_groups.iter().enumerate() {
        let dir = group.gravity_dir.as_ref().map(|d| [d.x, d.y, d.z]);
        let params = |node: usize, tail: SpringTail| SpringJoint {
            node,
            tail,
            hit_radius: group.hit_radius.unwrap_or(0.0),
            stiffness: group.stiffiness.unwrap_or(1.0),
            gravity_power: group.gravity_power.unwrap_or(0.0),
            gravity_dir: gravity_dir(dir),
            drag_force: group.drag_force.unwrap_or(0.4),
        };
        let collider_groups: Vec<usize> = group
            .collider_groups
            .iter()
            .filter_map(|&c| usize::try_from(c).ok().filter(|&c| c < data.groups.len()))
            .collect();
        for &root in &group.bones {
            let Some(root) = node_of(root) else {
                warnings.push(LoadWarning::BoneGroupRootMissing {
                    group: g,
                    node: root,
                });
                continue;
            };
            let mut joints = Vec::new();
            let mut stack = vec![root];
            while let Some(node) = stack.pop() {
                let tail = match nodes[node].children.first() {
                    Some(&child) => SpringTail::Node(child),
                    None => SpringTail::Virtual(
                        nodes[node].translation.normalize_or(Vec3::Y) * VRM0_VIRTUAL_TAIL,
                    ),
                };
                joints.push(params(node, tail));
                stack.extend(nodes[node].children.iter().rev());
            }
            data.chains.push(SpringChain {
                name: group.comment.clone().unwrap_or_default(),
                joints,
                collider_groups: collider_groups.clone(),
                center: group.center.and_then(node_of),
            });
        }
    }
    data
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;

    fn node(children: Vec<usize>, translation: Vec3) -> Node {
        Node {
            name: String::new(),
            parent: None,
            children,
            translation,
            rotation: Quat::IDENTITY,
            scale: Vec3::ONE,
            mesh: None,
            skin: None,
        }
    }

    #[test]
    fn vrm0_expands_descendants_with_virtual_tails_and_flips_collider_z() {
        let nodes = vec![
            node(vec![1], Vec3::ZERO),
            node(vec![2, 3], Vec3::new(0.0, -0.1, 0.0)),
            node(vec![], Vec3::new(0.0, -0.2, 0.0)),
            node(vec![], Vec3::new(0.3, 0.0, 0.0)),
        ];
        let json = serde_json::json!({
            "boneGroups": [{ "stiffiness": 2.0, "dragForce": 0.3, "bones": [1], "colliderGroups": [0],
                             "gravityDir": { "x": 0, "y": -1, "z": 0 }, "hitRadius": 0.02 }],
            "colliderGroups": [{ "node": 0, "colliders": [{ "offset": { "x": 0.1, "y": 0.2, "z": 0.3 }, "radius": 0.05 }] }]
        });
        let data = from_vrm0(Some(&json), &nodes, &mut Vec::new());
        assert_eq!(data.chains.len(), 1);
        let joints = &data.chains[0].joints;
        assert_eq!(
            joints.iter().map(|j| j.node).collect::<Vec<_>>(),
            vec![1, 2, 3]
        );
        assert_eq!(joints[0].tail, SpringTail::Node(2));
        assert_eq!(
            joints[1].tail,
            SpringTail::Virtual(Vec3::new(0.0, -0.07, 0.0))
        );
        assert_eq!(
            joints[2].tail,
            SpringTail::Virtual(Vec3::new(0.07, 0.0, 0.0))
        );
        assert_eq!(joints[0].stiffness, 2.0);
        assert_eq!(data.chains[0].collider_groups, vec![0]);
        assert_eq!(
            data.colliders[0].shape,
            ColliderShape::Sphere {
                offset: Vec3::new(0.1, 0.2, -0.3),
                radius: 0.05
            }
        );
    }

    #[test]
    fn vrm1_pairs_joints_with_the_next_as_tail() {
        let json = serde_json::json!({
            "colliders": [{ "node": 0, "shape": { "capsule": { "offset": [0,0,0], "radius": 0.1, "tail": [0,1,0] } } }],
            "colliderGroups": [{ "name": "body", "colliders": [0] }],
            "springs": [{ "name": "hair", "joints": [{ "node": 1, "stiffness": 0.5 }, { "node": 2 }, { "node": 3 }],
                          "colliderGroups": [0], "center": 0 }]
        });
        let data = from_vrm1(Some(&json), 4, &mut Vec::new());
        let chain = &data.chains[0];
        assert_eq!(chain.joints.len(), 2);
        assert_eq!(chain.joints[0].tail, SpringTail::Node(2));
        assert_eq!(chain.joints[1].tail, SpringTail::Node(3));
        assert_eq!(chain.joints[0].stiffness, 0.5);
        assert_eq!(chain.joints[1].drag_force, 0.5);
        assert_eq!(chain.joints[1].gravity_dir, Vec3::NEG_Y);
        assert_eq!(chain.center, Some(0));
        assert_eq!(data.groups[0].colliders, vec![0]);
    }
}
