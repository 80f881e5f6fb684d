//! The [`Avatar`]: everything loaded from one VRM/glTF file, in one model.

use glam::{Mat4, Quat};

use crate::warning::LoadWarning;
use crate::{
    Expression, Humanoid, Image, Material, Mesh, MeshInstance, Meta, Node, Skeleton, Skin, Texture,
    spring_bone::{ColliderGroup, SpringChain, SpringCollider},
};

/// Which kind of file an avatar came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AvatarFormat {
    /// VRM 0.x (extension `VRM`); faces −Z in the file, turned to +Z on load.
    Vrm0,
    /// VRM 1.0 (extension `VRMC_vrm`); faces +Z.
    Vrm1,
    /// Plain glTF without a VRM extension.
    Gltf,
}

impl AvatarFormat {
    /// `"vrm0"`, `"vrm1"` or `"gltf"`.
    pub fn as_str(self) -> &'static str {
        match self {
            AvatarFormat::Vrm0 => "vrm0",
            AvatarFormat::Vrm1 => "vrm1",
            AvatarFormat::Gltf => "gltf",
        }
    }
}

/// An avatar loaded from a VRM 0.x, VRM 1.0 or glTF file.
///
/// Node, mesh, skin, material and texture indices are the file's own glTF indices. Geometry
/// (mesh vertices, node rest transforms, collider offsets) is in the file's own axes; the
/// turn into our world (+Z facing) is [`Avatar::world_from_file`], which every world matrix
/// this type returns already includes.
#[derive(Clone, Debug)]
pub struct Avatar {
    /// Which kind of file this came from.
    pub format: AvatarFormat,
    /// Every glTF node with its rest transform.
    pub nodes: Vec<Node>,
    /// The humanoid bone → node map.
    pub humanoid: Humanoid,
    /// The normalized humanoid rig (rest positions in our world).
    pub skeleton: Skeleton,
    /// Meshes.
    pub meshes: Vec<Mesh>,
    /// Nodes that draw meshes.
    pub mesh_instances: Vec<MeshInstance>,
    /// Skins.
    pub skins: Vec<Skin>,
    /// Materials (glTF + MToon).
    pub materials: Vec<Material>,
    /// Textures (image + sampler).
    pub textures: Vec<Texture>,
    /// Decoded images.
    pub images: Vec<Image>,
    /// Facial expressions.
    pub expressions: Vec<Expression>,
    /// Spring-bone chains.
    pub spring_chains: Vec<SpringChain>,
    /// Spring-bone colliders.
    pub spring_colliders: Vec<SpringCollider>,
    /// Spring-bone collider groups.
    pub spring_collider_groups: Vec<ColliderGroup>,
    /// Metadata and licence.
    pub meta: Meta,
    /// Things in the file that were ignored or repaired while loading.
    pub warnings: Vec<LoadWarning>,
    /// Nodes ordered parents first.
    pub(crate) parents_first: Vec<usize>,
    /// Rest world rotation of every node in our world, composed from local rotations only
    /// (scale ignored), as the normalization formula needs.
    pub(crate) rest_world_rotation: Vec<Quat>,
    /// The humanoid bone of each node, if any.
    pub(crate) bone_of_node: Vec<Option<crate::HumanoidBone>>,
}

impl Avatar {
    /// The turn from the file's axes into ours: 180° about Y for VRM 0.x, identity otherwise.
    pub fn world_from_file(&self) -> Mat4 {
        Mat4::from_quat(self.root_turn())
    }

    /// The rotation part of [`Avatar::world_from_file`].
    pub fn root_turn(&self) -> Quat {
        root_turn(self.format)
    }

    /// The expression with this name (VRM 1.0 preset names, case-insensitive), if any.
    pub fn expression(&self, name: &str) -> Option<&Expression> {
        self.expressions
            .iter()
            .find(|e| e.name.eq_ignore_ascii_case(name))
    }
}

/// The facing turn for a format.
pub(crate) fn root_turn(format: AvatarFormat) -> Quat {
    match format {
        AvatarFormat::Vrm0 => Quat::from_rotation_y(std::f32::consts::PI),
        AvatarFormat::Vrm1 | AvatarFormat::Gltf => Quat::IDENTITY,
    }
}
