//! The glTF node hierarchy with rest (file) transforms, checked for NaN, cycles and nodes
//! with two parents.

use glam::{Mat4, Quat, Vec3};

use crate::gltf_io::{LoadError, check_index};

/// One glTF node with its rest transform as stored in the file (parent space, file axes).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Node {
    /// The node's name (empty if it has none).
    pub name: String,
    /// The parent node, `None` for a root.
    pub parent: Option<usize>,
    /// Child nodes.
    pub children: Vec<usize>,
    /// Rest translation relative to the parent, metres.
    pub translation: Vec3,
    /// Rest rotation relative to the parent (unit quaternion).
    pub rotation: Quat,
    /// Rest scale.
    pub scale: Vec3,
    /// The mesh this node instances, if any.
    pub mesh: Option<usize>,
    /// The skin that deforms that mesh, if any.
    pub skin: Option<usize>,
}

impl Node {
    /// The rest local matrix (`parent_from_node`).
    pub fn local_matrix(&self) -> Mat4 {
        Mat4::from_scale_rotation_translation(self.scale, self.rotation, self.translation)
    }
}

/// The nodes plus an order in which every parent comes before its children.
pub(crate) struct Hierarchy {
    pub nodes: Vec<Node>,
    pub parents_first: Vec<usize>,
}

fn node_error(index: usize, reason: impl Into<String>) -> LoadError {
    LoadError::Node {
        index,
        reason: reason.into(),
    }
}

pub(crate) fn read_hierarchy(root: &gltf::json::Root) -> Result<Hierarchy, LoadError> {
    let count = root.nodes.len();
    let mut nodes = Vec::with_capacity(count);
    for (index, json) in root.nodes.iter().enumerate() {
        let (translation, rotation, scale) = match json.matrix {
            Some(m) => {
                let matrix = Mat4::from_cols_array(&m);
                if !matrix.is_finite() {
                    return Err(node_error(index, "matrix has a NaN or infinite entry"));
                }
                let (s, r, t) = matrix.to_scale_rotation_translation();
                (t, r, s)
            }
            None => (
                Vec3::from(json.translation.unwrap_or([0.0; 3])),
                json.rotation
                    .map_or(Quat::IDENTITY, |q| Quat::from_array(q.0)),
                Vec3::from(json.scale.unwrap_or([1.0; 3])),
            ),
        };
        if !translation.is_finite() {
            return Err(node_error(
                index,
                "translation has a NaN or infinite component",
            ));
        }
        if !rotation.is_finite() {
            return Err(node_error(
                index,
                "rotation has a NaN or infinite component",
            ));
        }
        if !scale.is_finite() {
            return Err(node_error(index, "scale has a NaN or infinite component"));
        }
        let length = rotation.length();
        if !(0.5..=1.5).contains(&length) {
            return Err(node_error(
                index,
                format!("rotation is not a unit quaternion (length {length})"),
            ));
        }
        let mesh = json
            .mesh
            .map(|m| {
                check_index(
                    m.value(),
                    root.meshes.len(),
                    || format!("node {index} mesh"),
                    "mesh",
                )
            })
            .transpose()?;
        let skin = json
            .skin
            .map(|s| {
                check_index(
                    s.value(),
                    root.skins.len(),
                    || format!("node {index} skin"),
                    "skin",
                )
            })
            .transpose()?;
        let children = json
            .children
            .iter()
            .flatten()
            .map(|c| {
                check_index(
                    c.value(),
                    count,
                    || format!("node {index} children"),
                    "node",
                )
            })
            .collect::<Result<Vec<_>, _>>()?;
        nodes.push(Node {
            name: json.name.clone().unwrap_or_default(),
            parent: None,
            children,
            translation,
            rotation: rotation.normalize(),
            scale,
            mesh,
            skin,
        });
    }
    for index in 0..count {
        for c in nodes[index].children.clone() {
            if c == index {
                return Err(node_error(index, "lists itself as a child"));
            }
            if let Some(other) = nodes[c].parent {
                return Err(node_error(
                    c,
                    format!("has two parents (nodes {other} and {index})"),
                ));
            }
            nodes[c].parent = Some(index);
        }
    }
    // Breadth-first from the roots; a node never reached sits on a cycle.
    let mut parents_first: Vec<usize> = (0..count).filter(|&i| nodes[i].parent.is_none()).collect();
    let mut next = 0;
    while next < parents_first.len() {
        let n = parents_first[next];
        parents_first.extend(nodes[n].children.iter().copied());
        next += 1;
    }
    if parents_first.len() != count {
        let mut reached = vec![false; count];
        for &n in &parents_first {
            reached[n] = true;
        }
        let on_cycle = reached.iter().position(|r| !r).unwrap_or(0);
        return Err(node_error(
            on_cycle,
            "is part of a cycle in the node hierarchy",
        ));
    }
    Ok(Hierarchy {
        nodes,
        parents_first,
    })
}

/// World matrices of all nodes for given local matrices, `world_from_file` applied at the root.
pub(crate) fn world_matrices(
    nodes: &[Node],
    parents_first: &[usize],
    world_from_file: Mat4,
    local: impl Fn(usize) -> Mat4,
) -> Vec<Mat4> {
    let mut world = vec![Mat4::IDENTITY; nodes.len()];
    for &n in parents_first {
        let parent = nodes[n].parent.map_or(world_from_file, |p| world[p]);
        world[n] = parent * local(n);
    }
    world
}
