//! Loading a VRM 0.x / VRM 1.0 / glTF file into an [`Avatar`].
//!
//! The steps: split the container ([`glb`]), parse the JSON with the `gltf` crate *without*
//! validation (a VRM's `extensionsRequired: ["VRMC_vrm"]` fails the validating parse), import
//! buffers (only the file's own bytes for `.vrm`/`.glb`, see [`buffers`]), read every
//! accessor with checked bounds ([`crate::gltf_io::accessor`]), decode images in parallel under a memory
//! budget ([`images`]), read the VRM extensions of the file's version into the
//! version-neutral model, and finally refuse a body no solver can work with ([`plausible`]).

mod images;
mod plausible;

use std::path::Path;

use crate::warning::{LoadWarning, VrmPart, parse_or_warn};
use glam::Quat;

use crate::gltf_io::buffers::{self, Base};
use crate::gltf_io::{LoadError, glb};
use crate::{
    Avatar, AvatarFormat, HumanoidBone, Skeleton, SkeletonError, avatar::root_turn, expression,
    humanoid, material, mesh, meta, mtoon, node, spring_bone, texture,
};

impl Avatar {
    /// Loads an avatar from the bytes of a `.vrm`/`.glb` file (or `.gltf` JSON whose buffers
    /// are embedded as `data:` URIs).
    ///
    /// # Example
    /// ```
    /// let err = pliant_avatar::Avatar::from_slice(b"<!DOCTYPE html>").unwrap_err();
    /// assert!(err.to_string().contains("looks like an HTML page"));
    /// ```
    pub fn from_slice(bytes: &[u8]) -> Result<Avatar, LoadError> {
        load_bytes(bytes, Base::None)
    }

    /// The built-in default avatar (the project's mannequin, VRM 1.0), loaded through the
    /// same path as any user file.
    ///
    /// # Example
    /// ```
    /// let avatar = pliant_avatar::Avatar::builtin_default().expect("the built-in avatar loads");
    /// assert_eq!(avatar.format, pliant_avatar::AvatarFormat::Vrm1);
    /// ```
    pub fn builtin_default() -> Result<Avatar, LoadError> {
        Self::from_slice(crate::mannequin::DEFAULT_VRM)
    }

    /// Loads an avatar from a file. A `.vrm`/`.glb` reads only its own bytes (and `data:`
    /// URIs); a `.gltf` file's external buffers and images are read from regular files in
    /// or below its folder (see the `buffers` module). Devices, FIFOs and files over
    /// 1 GiB are refused before reading.
    pub fn load(path: &Path) -> Result<Avatar, LoadError> {
        buffers::check_avatar_file(path, MAX_AVATAR_BYTES)?;
        let bytes = buffers::read_capped(path, MAX_AVATAR_BYTES).map_err(|e| match e {
            buffers::CappedReadError::Io(source) => LoadError::Io {
                path: path.to_path_buf(),
                source,
            },
            buffers::CappedReadError::TooLarge => LoadError::File {
                path: path.to_path_buf(),
                reason: format!("grew past {} MiB while being read", MAX_AVATAR_BYTES >> 20),
            },
        })?;
        let is_gltf_json = path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("gltf"))
            && !bytes.starts_with(b"glTF");
        let folder = path.parent().unwrap_or(Path::new("."));
        let base = if is_gltf_json {
            Base::Folder(folder)
        } else {
            Base::None
        };
        load_bytes(&bytes, base)
    }
}

/// Largest avatar file [`Avatar::load`] reads.
const MAX_AVATAR_BYTES: u64 = 1 << 30;

fn load_bytes(bytes: &[u8], base: Base<'_>) -> Result<Avatar, LoadError> {
    let container = glb::split(bytes)?;
    let gltf = gltf::Gltf::from_slice_without_validation(container.json)
        .map_err(|e| LoadError::Json(e.to_string()))?;
    let root = gltf.document.as_json();
    let root_extensions = root.extensions.as_ref().map(|e| &e.others);
    let vrm1 = root_extensions.and_then(|e| e.get("VRMC_vrm"));
    let vrm0 = root_extensions.and_then(|e| e.get("VRM"));
    let (format, vrm) = match (vrm1, vrm0) {
        (Some(v), _) => (AvatarFormat::Vrm1, v),
        (None, Some(v)) => (AvatarFormat::Vrm0, v),
        (None, None) => return Err(LoadError::NoHumanoid),
    };
    let field = |name: &str| vrm.get(name);
    let mut warnings = Vec::new();

    let hierarchy = node::read_hierarchy(root)?;
    let nodes = hierarchy.nodes;
    let humanoid = match format {
        AvatarFormat::Vrm1 => humanoid::from_vrm1(field("humanoid"), nodes.len(), &mut warnings)?,
        _ => humanoid::from_vrm0(field("humanoid"), nodes.len(), &mut warnings)?,
    };
    if humanoid.is_empty() {
        return Err(LoadError::Humanoid(
            "the VRM humanoid bone map is empty".into(),
        ));
    }

    // Rest frames in our world.
    let turn = root_turn(format);
    let world_from_file = glam::Mat4::from_quat(turn);
    let rest_world = node::world_matrices(&nodes, &hierarchy.parents_first, world_from_file, |n| {
        nodes[n].local_matrix()
    });
    let mut rest_world_rotation = vec![Quat::IDENTITY; nodes.len()];
    for &n in &hierarchy.parents_first {
        let parent = nodes[n].parent.map_or(turn, |p| rest_world_rotation[p]);
        rest_world_rotation[n] = (parent * nodes[n].rotation).normalize();
    }
    let skeleton = Skeleton::from_rest_positions(
        humanoid
            .bones()
            .map(|(bone, n)| (bone, rest_world[n].w_axis.truncate())),
    )
    .map_err(|e| match e {
        SkeletonError::MissingRequired(missing) => LoadError::MissingRequiredBones(missing),
        SkeletonError::NonFinite(bone) => LoadError::Humanoid(format!(
            "bone {bone} has a non-finite rest position (node {:?})",
            humanoid.node(bone)
        )),
    })?;
    let mut bone_of_node = vec![None; nodes.len()];
    for (bone, n) in humanoid.bones() {
        bone_of_node[n] = Some(bone);
        if nodes[n].scale.min_element() <= 0.0 {
            warnings.push(LoadWarning::NonPositiveScale { bone, node: n });
        }
    }
    check_bone_hierarchy(&skeleton, &humanoid, &nodes, &bone_of_node, &mut warnings);

    let buffers = buffers::import(root, container.bin, base)?;
    let (images, geometry) = rayon::join(
        || {
            let mut w = Vec::new();
            (images::decode_images(root, &buffers, base, &mut w), w)
        },
        || -> Result<_, LoadError> {
            let mut w = Vec::new();
            let meshes = mesh::read_meshes(root, &buffers, &mut w)?;
            let skins = mesh::read_skins(root, &buffers)?;
            Ok((meshes, skins, w))
        },
    );
    let (images, image_warnings) = images;
    let mut images = images?;
    let (meshes, skins, mesh_warnings) = geometry?;
    warnings.extend(mesh_warnings);
    warnings.extend(image_warnings);
    let mesh_instances = mesh::mesh_instances(&nodes, &meshes, &skins)?;
    let textures = texture::read_textures(root)?;
    let mut materials = material::read_materials(root)?;

    let morph_counts: Vec<usize> = meshes.iter().map(|m| m.morph_target_count()).collect();
    let material_names: Vec<String> = materials.iter().map(|m| m.name.clone()).collect();
    let cx = expression::Context {
        nodes: &nodes,
        morph_counts: &morph_counts,
        material_names: &material_names,
    };
    let (meta, expressions, springs) = match format {
        AvatarFormat::Vrm1 => {
            for (i, m) in materials.iter_mut().enumerate() {
                let ext = root.materials[i].extensions.as_ref();
                if let Some(v) = ext.and_then(|e| e.others.get("VRMC_materials_mtoon")) {
                    m.mtoon = mtoon::vrm1::from_vrm1(v, textures.len(), i, &mut warnings);
                }
            }
            (
                meta::from_vrm1(field("meta"), &mut warnings),
                expression::from_vrm1(field("expressions"), &cx, &mut warnings),
                spring_bone::from_vrm1(
                    root_extensions.and_then(|e| e.get("VRMC_springBone")),
                    nodes.len(),
                    &mut warnings,
                ),
            )
        }
        _ => {
            apply_vrm0_materials(
                field("materialProperties"),
                &mut materials,
                textures.len(),
                &mut warnings,
            );
            (
                meta::from_vrm0(field("meta"), &mut warnings),
                expression::from_vrm0(field("blendShapeMaster"), &cx, &mut warnings),
                spring_bone::from_vrm0(field("secondaryAnimation"), &nodes, &mut warnings),
            )
        }
    };
    material::assign_color_spaces(&materials, &textures, &mut images, &mut warnings);

    let avatar = Avatar {
        format,
        nodes,
        humanoid,
        skeleton,
        meshes,
        mesh_instances,
        skins,
        materials,
        textures,
        images,
        expressions,
        spring_chains: springs.chains,
        spring_colliders: springs.colliders,
        spring_collider_groups: springs.groups,
        meta,
        warnings,
        parents_first: hierarchy.parents_first,
        rest_world_rotation,
        bone_of_node,
    };
    plausible::check(&avatar)?;
    Ok(avatar)
}

/// VRM 0.x `materialProperties[i]` belongs to `materials[i]`.
fn apply_vrm0_materials(
    value: Option<&serde_json::Value>,
    materials: &mut [crate::Material],
    texture_count: usize,
    warnings: &mut Vec<LoadWarning>,
) {
    let Some(props) = parse_or_warn::<Vec<mtoon::vrm0::Vrm0MaterialProperties>>(
        value,
        VrmPart::Vrm0MaterialProperties,
        warnings,
    ) else {
        return;
    };
    let offsets = mtoon::vrm0::render_queue_offsets(&props);
    for (i, p) in props.iter().enumerate() {
        match materials.get_mut(i) {
            Some(m) => mtoon::vrm0::apply_vrm0(p, offsets[i], m, texture_count, warnings),
            None => warnings.push(LoadWarning::MaterialPropertiesWithoutMaterial { index: i }),
        }
    }
}

/// Warns when a humanoid node's nearest humanoid ancestor in the node tree is not the bone's
/// parent in the canonical hierarchy (normalized FK would then disagree with the file).
fn check_bone_hierarchy(
    skeleton: &Skeleton,
    humanoid: &crate::Humanoid,
    nodes: &[crate::Node],
    bone_of_node: &[Option<HumanoidBone>],
    warnings: &mut Vec<LoadWarning>,
) {
    for (bone, n) in humanoid.bones() {
        let mut ancestor = nodes[n].parent;
        let mut found = None;
        for _ in 0..nodes.len() {
            let Some(a) = ancestor else { break };
            if let Some(b) = bone_of_node[a] {
                found = Some(b);
                break;
            }
            ancestor = nodes[a].parent;
        }
        let expected = skeleton.parent(bone);
        if found != expected {
            warnings.push(LoadWarning::BoneHierarchy {
                bone,
                found,
                expected,
            });
        }
    }
}
