//! The humanoid bone map: which glTF node is which [`HumanoidBone`], read from VRM 0.x (array
//! form, VRM0 thumb names) or VRM 1.0 (object form).

use std::collections::BTreeMap;

use serde::Deserialize;

use crate::warning::LoadWarning;
use crate::{HumanoidBone, gltf_io::LoadError};

/// Which glTF node carries each humanoid bone.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Humanoid {
    nodes: Vec<Option<usize>>,
}

impl Humanoid {
    /// The node of a bone, if the avatar has that bone.
    pub fn node(&self, bone: HumanoidBone) -> Option<usize> {
        self.nodes[bone.index()]
    }

    /// The bone carried by a node, if any.
    pub fn bone_of_node(&self, node: usize) -> Option<HumanoidBone> {
        HumanoidBone::ALL
            .iter()
            .copied()
            .find(|b| self.nodes[b.index()] == Some(node))
    }

    /// The mapped bones and their nodes, in bone index order.
    pub fn bones(&self) -> impl Iterator<Item = (HumanoidBone, usize)> + '_ {
        HumanoidBone::ALL
            .iter()
            .filter_map(|&b| self.nodes[b.index()].map(|n| (b, n)))
    }

    /// How many bones are mapped.
    pub fn len(&self) -> usize {
        self.nodes.iter().flatten().count()
    }

    /// Whether no bone is mapped.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Builds a map from (bone, node) pairs after checking nodes exist and are unique.
    fn from_pairs(
        pairs: impl IntoIterator<Item = (HumanoidBone, i64)>,
        node_count: usize,
        warnings: &mut Vec<LoadWarning>,
    ) -> Result<Self, LoadError> {
        let mut nodes = vec![None; HumanoidBone::COUNT];
        for (bone, node) in pairs {
            let node = usize::try_from(node)
                .ok()
                .filter(|&n| n < node_count)
                .ok_or_else(|| {
                    LoadError::Humanoid(format!(
                        "bone {bone} points at node {node}, but the file has {node_count} nodes"
                    ))
                })?;
            if let Some(first) = nodes[bone.index()] {
                warnings.push(LoadWarning::BoneListedTwice { bone, first, node });
                continue;
            }
            nodes[bone.index()] = Some(node);
        }
        let humanoid = Self { nodes };
        for (bone, node) in humanoid.bones() {
            if let Some((other, _)) = humanoid.bones().find(|&(b, n)| n == node && b < bone) {
                return Err(LoadError::Humanoid(format!(
                    "node {node} is mapped to two bones, {other} and {bone}"
                )));
            }
        }
        Ok(humanoid)
    }
}

#[derive(Deserialize)]
struct Vrm0HumanBone {
    bone: Option<String>,
    node: Option<i64>,
}

#[derive(Deserialize, Default)]
struct Vrm0Humanoid {
    #[serde(default, rename = "humanBones")]
    human_bones: Vec<Vrm0HumanBone>,
}

#[derive(Deserialize)]
struct Vrm1HumanBone {
    node: i64,
}

#[derive(Deserialize, Default)]
struct Vrm1Humanoid {
    #[serde(default, rename = "humanBones")]
    human_bones: BTreeMap<String, Vrm1HumanBone>,
}

fn extension_error(extension: &'static str, e: serde_json::Error) -> LoadError {
    LoadError::Extension {
        extension,
        reason: format!("humanoid: {e}"),
    }
}

/// Reads `VRM.humanoid` (VRM 0.x): the first node listed for a bone wins.
pub(crate) fn from_vrm0(
    humanoid: Option<&serde_json::Value>,
    node_count: usize,
    warnings: &mut Vec<LoadWarning>,
) -> Result<Humanoid, LoadError> {
    let parsed: Vrm0Humanoid = match humanoid {
        Some(v) => Vrm0Humanoid::deserialize(v).map_err(|e| extension_error("VRM", e))?,
        None => Vrm0Humanoid::default(),
    };
    let mut pairs = Vec::new();
    for entry in parsed.human_bones {
        let name = entry.bone.unwrap_or_default();
        let Some(bone) = HumanoidBone::from_vrm0_name(&name) else {
            warnings.push(LoadWarning::UnknownVrm0Bone { name });
            continue;
        };
        let Some(node) = entry.node else {
            warnings.push(LoadWarning::BoneWithoutNode { bone });
            continue;
        };
        pairs.push((bone, node));
    }
    Humanoid::from_pairs(pairs, node_count, warnings)
}

/// Reads `VRMC_vrm.humanoid` (VRM 1.0).
pub(crate) fn from_vrm1(
    humanoid: Option<&serde_json::Value>,
    node_count: usize,
    warnings: &mut Vec<LoadWarning>,
) -> Result<Humanoid, LoadError> {
    let parsed: Vrm1Humanoid = match humanoid {
        Some(v) => Vrm1Humanoid::deserialize(v).map_err(|e| extension_error("VRMC_vrm", e))?,
        None => Vrm1Humanoid::default(),
    };
    let mut pairs = Vec::new();
    for (name, entry) in parsed.human_bones {
        let Some(bone) = HumanoidBone::from_vrm1_name(&name) else {
            warnings.push(LoadWarning::UnknownVrm1Bone { name });
            continue;
        };
        pairs.push((bone, entry.node));
    }
    Humanoid::from_pairs(pairs, node_count, warnings)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn vrm0_first_node_wins_and_thumbs_are_renamed() {
        let json = serde_json::json!({ "humanBones": [
            { "bone": "hips", "node": 0 },
            { "bone": "hips", "node": 3 },
            { "bone": "leftThumbProximal", "node": 1 },
            { "bone": "tail", "node": 2 },
        ]});
        let mut warnings = Vec::new();
        let h = from_vrm0(Some(&json), 4, &mut warnings).expect("valid map");
        assert_eq!(h.node(HumanoidBone::Hips), Some(0));
        assert_eq!(h.node(HumanoidBone::LeftThumbMetacarpal), Some(1));
        assert_eq!(h.len(), 2);
        assert_eq!(warnings.len(), 2, "{warnings:?}");
    }

    #[test]
    fn missing_and_shared_nodes_are_errors() {
        let json = serde_json::json!({ "humanBones": { "hips": { "node": 9 } } });
        let err = from_vrm1(Some(&json), 4, &mut Vec::new()).expect_err("node 9 is missing");
        assert_eq!(
            err.to_string(),
            "humanoid: bone hips points at node 9, but the file has 4 nodes"
        );
        let json = serde_json::json!({ "humanBones": {
            "hips": { "node": 1 }, "spine": { "node": 1 } } });
        let err = from_vrm1(Some(&json), 4, &mut Vec::new()).expect_err("shared node");
        assert!(
            err.to_string().contains("node 1 is mapped to two bones"),
            "{err}"
        );
    }
}
