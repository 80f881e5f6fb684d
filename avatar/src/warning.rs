//! What loading found odd and worked around ([`LoadWarning`], kept in
//! [`crate::Avatar::warnings`]), and the one way an optional VRM part is parsed: as written,
//! or, when malformed, skipped with a warning ([`parse_or_warn`]).

use serde::Deserialize;

use crate::humanoid_bone::HumanoidBone;

/// A VRM part the loader parses as a whole and skips, with a warning, when it is malformed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum VrmPart {
    /// VRM 0.x `VRM.materialProperties`.
    Vrm0MaterialProperties,
    /// VRM 0.x `VRM.blendShapeMaster`.
    Vrm0BlendShapeMaster,
    /// VRM 0.x `VRM.secondaryAnimation`.
    Vrm0SecondaryAnimation,
    /// VRM 0.x `VRM.meta`.
    Vrm0Meta,
    /// VRM 1.0 `VRMC_vrm.expressions`.
    Vrm1Expressions,
    /// VRM 1.0 `VRMC_springBone`.
    Vrm1SpringBone,
    /// VRM 1.0 `VRMC_vrm.meta`.
    Vrm1Meta,
    /// VRM 1.0 `VRMC_materials_mtoon` of the material with this index.
    Vrm1Mtoon {
        /// Index of the glTF material.
        material: usize,
    },
}

impl VrmPart {
    /// The warning's text for this part when it does not parse.
    fn malformed(self, error: &str) -> String {
        match self {
            Self::Vrm0MaterialProperties => {
                format!("VRM materialProperties are malformed ({error}); using glTF materials")
            }
            Self::Vrm0BlendShapeMaster => {
                format!("VRM blendShapeMaster is malformed ({error}); no expressions loaded")
            }
            Self::Vrm0SecondaryAnimation => {
                format!("VRM secondaryAnimation is malformed ({error}); no spring bones loaded")
            }
            Self::Vrm0Meta => format!("VRM meta is malformed ({error}); licence unknown"),
            Self::Vrm1Expressions => {
                format!("VRMC_vrm expressions are malformed ({error}); none loaded")
            }
            Self::Vrm1SpringBone => {
                format!("VRMC_springBone is malformed ({error}); no spring bones loaded")
            }
            Self::Vrm1Meta => format!("VRMC_vrm meta is malformed ({error}); licence unknown"),
            Self::Vrm1Mtoon { material } => format!(
                "material {material}: malformed VRMC_materials_mtoon ({error}); treated as non-MToon"
            ),
        }
    }
}

fn bone_or(bone: Option<HumanoidBone>, none: &str) -> String {
    bone.map_or(none.to_string(), |b| b.to_string())
}

/// Something odd in a file that loading worked around (the avatar still loads).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum LoadWarning {
    /// An optional VRM part does not parse; it is skipped as a whole.
    #[error("{}", .part.malformed(.error))]
    Malformed {
        /// The part.
        part: VrmPart,
        /// The parser's message.
        error: String,
    },
    /// A humanoid bone's node has a zero or negative scale.
    #[error("humanoid bone {bone} (node {node}) has a non-positive scale")]
    NonPositiveScale {
        /// The bone.
        bone: HumanoidBone,
        /// Its node.
        node: usize,
    },
    /// A humanoid node's nearest humanoid ancestor in the node tree is not the bone's parent
    /// in the VRM hierarchy.
    #[error(
        "humanoid bone {bone} sits under {} in the file but under {} in the VRM hierarchy",
        bone_or(*.found, "no humanoid bone"),
        bone_or(*.expected, "nothing")
    )]
    BoneHierarchy {
        /// The bone.
        bone: HumanoidBone,
        /// Its nearest humanoid ancestor in the file.
        found: Option<HumanoidBone>,
        /// Its parent in the VRM hierarchy.
        expected: Option<HumanoidBone>,
    },
    /// A humanoid bone is mapped twice; the first node is kept.
    #[error("humanoid bone {bone} is listed twice (nodes {first} and {node}); using node {first}")]
    BoneListedTwice {
        /// The bone.
        bone: HumanoidBone,
        /// The node kept.
        first: usize,
        /// The node ignored.
        node: usize,
    },
    /// A VRM 0.x humanoid bone name that is not in the VRM humanoid.
    #[error("ignoring unknown VRM 0.x humanoid bone '{name}'")]
    UnknownVrm0Bone {
        /// The name in the file.
        name: String,
    },
    /// A VRM 1.0 humanoid bone name that is not in the VRM humanoid.
    #[error("ignoring unknown VRM 1.0 humanoid bone '{name}'")]
    UnknownVrm1Bone {
        /// The name in the file.
        name: String,
    },
    /// A VRM 0.x humanoid entry without a node.
    #[error("humanoid bone {bone} has no node; ignored")]
    BoneWithoutNode {
        /// The bone.
        bone: HumanoidBone,
    },
    /// A mesh's `extras.targetNames` does not match its morph-target count.
    #[error("mesh {mesh}: {names} target names for {targets} morph targets")]
    TargetNameCount {
        /// The mesh.
        mesh: usize,
        /// How many names the file gives.
        names: usize,
        /// How many morph targets the mesh has.
        targets: usize,
    },
    /// A primitive of points or lines, which pliant does not draw.
    #[error("mesh {mesh} primitive {primitive}: {mode} are not drawn; skipped")]
    PrimitiveNotDrawn {
        /// The mesh.
        mesh: usize,
        /// The primitive within it.
        primitive: usize,
        /// The glTF primitive mode (`Points`, `Lines`, `LineLoop`, `LineStrip`).
        mode: String,
    },
    /// An image whose bytes do not decode; it is replaced by white.
    #[error("image {image} cannot be decoded ({reason}); using white")]
    ImageUndecodable {
        /// The image.
        image: usize,
        /// The decoder's message.
        reason: String,
    },
    /// An image used by both colour and data slots; it is sampled as sRGB.
    #[error("image {image} is used as both colour and data; sampled as sRGB")]
    ImageColorAndData {
        /// The image.
        image: usize,
    },
    /// A VRM 1.0 MToon texture slot names a texture the file lacks.
    #[error("MToon {slot} refers to texture {texture}, but the file has {count}; ignored")]
    MtoonTextureMissing {
        /// The slot's name in `VRMC_materials_mtoon`.
        slot: &'static str,
        /// The texture index.
        texture: usize,
        /// How many textures the file has.
        count: usize,
    },
    /// A VRM 0.x material texture property names a texture the file lacks.
    #[error(
        "VRM 0.x material '{material}' {property} refers to texture {texture}, but the file has {count}; ignored"
    )]
    Vrm0TextureMissing {
        /// The material's name.
        material: String,
        /// The texture property (`_MainTex`, …).
        property: String,
        /// The texture index.
        texture: usize,
        /// How many textures the file has.
        count: usize,
    },
    /// A VRM 0.x material with a shader pliant does not convert; its glTF material is used.
    #[error(
        "VRM 0.x material '{material}' uses unknown shader '{shader}'; using its glTF material"
    )]
    UnknownShader {
        /// The material's name.
        material: String,
        /// The shader name.
        shader: String,
    },
    /// VRM 0.x `materialProperties` has more entries than the file has materials.
    #[error("VRM materialProperties[{index}] has no glTF material; ignored")]
    MaterialPropertiesWithoutMaterial {
        /// The entry's index.
        index: usize,
    },
    /// A VRM 1.0 expression's morph bind names a node or target that does not exist.
    #[error(
        "expression {expression}: morph bind to node {node} target {target} does not exist; ignored"
    )]
    MorphBindMissing {
        /// The expression.
        expression: String,
        /// The node.
        node: usize,
        /// The morph target index.
        target: usize,
    },
    /// A VRM 0.x blend shape group that is unnamed or has a name already used.
    #[error("VRM 0.x blend shape group '{name}' is unnamed or duplicated; ignored")]
    BlendShapeGroupName {
        /// The group's name.
        name: String,
    },
    /// A VRM 0.x blend shape bind names a morph target the mesh lacks.
    #[error("expression {expression}: mesh {mesh} has no morph target {target}; ignored")]
    MorphTargetMissing {
        /// The expression.
        expression: String,
        /// The mesh.
        mesh: usize,
        /// The morph target index.
        target: usize,
    },
    /// A VRM 0.x material value bind on a property pliant does not animate.
    #[error("expression {expression}: material property {property} is not supported; ignored")]
    UnsupportedMaterialProperty {
        /// The expression.
        expression: String,
        /// The property name.
        property: String,
    },
    /// A VRM 1.0 spring collider on a node the file lacks.
    #[error("spring collider {collider} is on missing node {node}; ignored")]
    ColliderNodeMissing {
        /// The collider.
        collider: usize,
        /// The node index.
        node: usize,
    },
    /// A VRM 1.0 spring with a joint on a node the file lacks; the whole spring is dropped.
    #[error("spring {spring} has a joint on missing node {node}; spring ignored")]
    JointNodeMissing {
        /// The spring.
        spring: usize,
        /// The node index.
        node: usize,
    },
    /// A VRM 0.x collider group on a node the file lacks.
    #[error("VRM 0.x collider group {group} is on missing node {node}; ignored")]
    ColliderGroupNodeMissing {
        /// The collider group.
        group: usize,
        /// The node index as written.
        node: i64,
    },
    /// A VRM 0.x bone group root on a node the file lacks.
    #[error("VRM 0.x bone group {group} has a root on missing node {node}; ignored")]
    BoneGroupRootMissing {
        /// The bone group.
        group: usize,
        /// The node index as written.
        node: i64,
    },
}

/// Parses an optional VRM part: `None` when the file has none, or (with a
/// [`LoadWarning::Malformed`]) when it does not parse.
pub(crate) fn parse_or_warn<'a, T: Deserialize<'a>>(
    value: Option<&'a serde_json::Value>,
    part: VrmPart,
    warnings: &mut Vec<LoadWarning>,
) -> Option<T> {
    T::deserialize(value?)
        .map_err(|e| {
            warnings.push(LoadWarning::Malformed {
                part,
                error: e.to_string(),
            })
        })
        .ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn malformed_parts_keep_their_messages() {
        let mut warnings = Vec::new();
        let value = serde_json::json!(3);
        let parsed: Option<Vec<u32>> = parse_or_warn(
            Some(&value),
            VrmPart::Vrm1Mtoon { material: 2 },
            &mut warnings,
        );
        assert!(parsed.is_none());
        let text = warnings[0].to_string();
        assert!(
            text.starts_with("material 2: malformed VRMC_materials_mtoon (")
                && text.ends_with("); treated as non-MToon"),
            "{text}"
        );
        let hierarchy = LoadWarning::BoneHierarchy {
            bone: HumanoidBone::Head,
            found: None,
            expected: Some(HumanoidBone::Neck),
        };
        assert_eq!(
            hierarchy.to_string(),
            "humanoid bone head sits under no humanoid bone in the file but under neck in the VRM hierarchy"
        );
    }
}
