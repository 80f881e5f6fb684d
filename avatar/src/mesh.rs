//! Meshes, their morph targets, the nodes that instance them, and skins.

use glam::{Mat4, Vec2, Vec3, Vec4};
use gltf::json::{self, accessor::Type, mesh::Semantic, validation::Checked};

use crate::gltf_io::{
    LoadError,
    accessor::{BufferData, read_f32, read_u32},
    check_index,
};
use crate::warning::LoadWarning;

/// A glTF mesh: primitives sharing one list of morph targets.
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// The mesh's name (empty if none).
    pub name: String,
    /// Its primitives (one draw call each).
    pub primitives: Vec<Primitive>,
    /// Morph target names (VRM 1.0 `meshes[*].extras.targetNames`, VRM 0.x
    /// `primitives[*].extras.targetNames`); empty strings where the file names none.
    pub morph_target_names: Vec<String>,
}

impl Mesh {
    /// Number of morph targets of this mesh (every primitive has the same number).
    pub fn morph_target_count(&self) -> usize {
        self.primitives
            .iter()
            .map(|p| p.morph_targets.len())
            .max()
            .unwrap_or(0)
    }

    /// The index of the morph target with this name, if any.
    pub fn morph_target_index(&self, name: &str) -> Option<usize> {
        self.morph_target_names.iter().position(|n| n == name)
    }
}

/// One triangle list with its vertex attributes, in the mesh node's space (file axes).
#[derive(Clone, Debug, PartialEq)]
pub struct Primitive {
    /// Vertex positions, metres.
    pub positions: Vec<Vec3>,
    /// Unit vertex normals (computed from the triangles when the file has none).
    pub normals: Vec<Vec3>,
    /// First UV set (zeros when the file has none).
    pub uv0: Vec<Vec2>,
    /// Tangents (xyz, w = handedness) when the file stores them.
    pub tangents: Option<Vec<Vec4>>,
    /// `JOINTS_0`: indices into the instancing skin's joints; empty when unskinned.
    pub joints: Vec<[u16; 4]>,
    /// `WEIGHTS_0`, normalised to sum 1; empty when unskinned.
    pub weights: Vec<[f32; 4]>,
    /// Triangle list indices (three per triangle), all `< positions.len()`.
    pub indices: Vec<u32>,
    /// Material index, `None` for the glTF default material.
    pub material: Option<usize>,
    /// Morph targets (deltas added to the rest attributes times the target weight).
    pub morph_targets: Vec<MorphTarget>,
}

/// One morph target's per-vertex deltas.
#[derive(Clone, Debug, PartialEq)]
pub struct MorphTarget {
    /// Position deltas (one per vertex).
    pub positions: Vec<Vec3>,
    /// Normal deltas (one per vertex, or empty).
    pub normals: Vec<Vec3>,
}

/// A node that draws a mesh, possibly skinned.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct MeshInstance {
    /// The glTF node.
    pub node: usize,
    /// The mesh it draws.
    pub mesh: usize,
    /// The skin deforming it; `None` for a rigid mesh that follows the node.
    pub skin: Option<usize>,
}

/// A glTF skin.
#[derive(Clone, Debug, PartialEq)]
pub struct Skin {
    /// The skin's name (empty if none).
    pub name: String,
    /// Joint nodes; `JOINTS_0` values index this list.
    pub joints: Vec<usize>,
    /// One inverse bind matrix per joint (identity when the file has none).
    pub inverse_bind_matrices: Vec<Mat4>,
}

fn primitive_error(mesh: usize, primitive: usize, reason: impl Into<String>) -> LoadError {
    LoadError::Primitive {
        mesh,
        primitive,
        reason: reason.into(),
    }
}

fn target_names(extras: &json::Extras) -> Option<Vec<String>> {
    #[derive(serde::Deserialize)]
    struct Names {
        #[serde(rename = "targetNames")]
        target_names: Vec<String>,
    }
    let raw = extras.as_ref()?;
    serde_json::from_str::<Names>(raw.get())
        .ok()
        .map(|n| n.target_names)
}

/// Reads every mesh.
pub(crate) fn read_meshes(
    root: &json::Root,
    buffers: &BufferData,
    warnings: &mut Vec<LoadWarning>,
) -> Result<Vec<Mesh>, LoadError> {
    let mut meshes = Vec::with_capacity(root.meshes.len());
    for (mesh_index, mesh) in root.meshes.iter().enumerate() {
        let mut primitives = Vec::with_capacity(mesh.primitives.len());
        for (p, json_primitive) in mesh.primitives.iter().enumerate() {
            if let Some(primitive) =
                read_primitive(root, buffers, mesh_index, p, json_primitive, warnings)?
            {
                primitives.push(primitive);
            }
        }
        let count = primitives
            .iter()
            .map(|p| p.morph_targets.len())
            .max()
            .unwrap_or(0);
        if primitives.iter().any(|p| p.morph_targets.len() != count) {
            return Err(primitive_error(
                mesh_index,
                0,
                "primitives of one mesh have different numbers of morph targets",
            ));
        }
        let mut names = target_names(&mesh.extras)
            .or_else(|| mesh.primitives.iter().find_map(|p| target_names(&p.extras)))
            .unwrap_or_default();
        if !names.is_empty() && names.len() != count {
            warnings.push(LoadWarning::TargetNameCount {
                mesh: mesh_index,
                names: names.len(),
                targets: count,
            });
        }
        names.resize(count, String::new());
        meshes.push(Mesh {
            name: mesh.name.clone().unwrap_or_default(),
            primitives,
            morph_target_names: names,
        });
    }
    Ok(meshes)
}

fn read_primitive(
    root: &json::Root,
    buffers: &BufferData,
    mesh: usize,
    p: usize,
    json: &json::mesh::Primitive,
    warnings: &mut Vec<LoadWarning>,
) -> Result<Option<Primitive>, LoadError> {
    use json::mesh::Mode;
    let mode = match json.mode {
        Checked::Valid(mode) => mode,
        Checked::Invalid => return Err(primitive_error(mesh, p, "unknown primitive mode")),
    };
    if matches!(
        mode,
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip
    ) {
        warnings.push(LoadWarning::PrimitiveNotDrawn {
            mesh,
            primitive: p,
            mode: format!("{mode:?}"),
        });
        return Ok(None);
    }
    let attribute = |semantic: Semantic| {
        json.attributes
            .get(&Checked::Valid(semantic))
            .map(|a| a.value())
    };
    let position_accessor = attribute(Semantic::Positions)
        .ok_or_else(|| primitive_error(mesh, p, "has no POSITION attribute"))?;
    let positions: Vec<Vec3> = read_f32(root, buffers, position_accessor, &[Type::Vec3])?
        .arrays::<3>()
        .into_iter()
        .map(Vec3::from)
        .collect();
    let vertex_count = positions.len();
    let check_len = |what: &str, len: usize| {
        if len == vertex_count {
            Ok(())
        } else {
            Err(primitive_error(
                mesh,
                p,
                format!("{what} has {len} elements but POSITION has {vertex_count}"),
            ))
        }
    };
    let raw_indices: Vec<u32> = match json.indices {
        Some(i) => read_u32(root, buffers, i.value(), &[Type::Scalar])?.data,
        None => (0..vertex_count as u32).collect(),
    };
    if let Some(bad) = raw_indices.iter().find(|&&i| i as usize >= vertex_count) {
        return Err(primitive_error(
            mesh,
            p,
            format!("index {bad} is out of range ({vertex_count} vertices)"),
        ));
    }
    let indices = triangle_list(mode, &raw_indices);
    let normals = match attribute(Semantic::Normals) {
        Some(a) => {
            let n: Vec<Vec3> = read_f32(root, buffers, a, &[Type::Vec3])?
                .arrays::<3>()
                .into_iter()
                .map(|n| Vec3::from(n).normalize_or(Vec3::Y))
                .collect();
            check_len("NORMAL", n.len())?;
            n
        }
        None => smooth_normals(&positions, &indices),
    };
    let uv0 = match attribute(Semantic::TexCoords(0)) {
        Some(a) => {
            let uv: Vec<Vec2> = read_f32(root, buffers, a, &[Type::Vec2])?
                .arrays::<2>()
                .into_iter()
                .map(Vec2::from)
                .collect();
            check_len("TEXCOORD_0", uv.len())?;
            uv
        }
        None => vec![Vec2::ZERO; vertex_count],
    };
    let tangents = match attribute(Semantic::Tangents) {
        Some(a) => {
            let t: Vec<Vec4> = read_f32(root, buffers, a, &[Type::Vec4])?
                .arrays::<4>()
                .into_iter()
                .map(Vec4::from)
                .collect();
            check_len("TANGENT", t.len())?;
            Some(t)
        }
        None => None,
    };
    let (joints, weights) = match (
        attribute(Semantic::Joints(0)),
        attribute(Semantic::Weights(0)),
    ) {
        (Some(j), Some(w)) => {
            let joints = read_u32(root, buffers, j, &[Type::Vec4])?.arrays::<4>();
            check_len("JOINTS_0", joints.len())?;
            let weights = read_f32(root, buffers, w, &[Type::Vec4])?.arrays::<4>();
            check_len("WEIGHTS_0", weights.len())?;
            let mut out_joints = Vec::with_capacity(vertex_count);
            for (v, js) in joints.iter().enumerate() {
                let mut converted = [0u16; 4];
                for (k, &joint) in js.iter().enumerate() {
                    converted[k] = u16::try_from(joint).map_err(|_| {
                        primitive_error(mesh, p, format!("vertex {v} has joint index {joint}"))
                    })?;
                }
                out_joints.push(converted);
            }
            let weights = weights.into_iter().map(normalise_weights).collect();
            (out_joints, weights)
        }
        (None, None) => (Vec::new(), Vec::new()),
        _ => {
            return Err(primitive_error(
                mesh,
                p,
                "has JOINTS_0 without WEIGHTS_0 or the reverse",
            ));
        }
    };
    let mut morph_targets = Vec::new();
    for (t, target) in json.targets.iter().flatten().enumerate() {
        let read_deltas = |accessor: Option<json::Index<json::Accessor>>, what: &str| {
            let Some(a) = accessor else {
                return Ok(Vec::new());
            };
            let d: Vec<Vec3> = read_f32(root, buffers, a.value(), &[Type::Vec3])?
                .arrays::<3>()
                .into_iter()
                .map(Vec3::from)
                .collect();
            check_len(&format!("morph target {t} {what}"), d.len())?;
            Ok::<_, LoadError>(d)
        };
        let mut positions = read_deltas(target.positions, "POSITION")?;
        if positions.is_empty() {
            positions = vec![Vec3::ZERO; vertex_count];
        }
        let normals = read_deltas(target.normals, "NORMAL")?;
        morph_targets.push(MorphTarget { positions, normals });
    }
    let material = json
        .material
        .map(|m| {
            check_index(
                m.value(),
                root.materials.len(),
                || format!("mesh {mesh} primitive {p} material"),
                "material",
            )
        })
        .transpose()?;
    Ok(Some(Primitive {
        positions,
        normals,
        uv0,
        tangents,
        joints,
        weights,
        indices,
        material,
        morph_targets,
    }))
}

/// Weights scaled to sum 1; a vertex with no weight at all is bound fully to its first joint.
fn normalise_weights(w: [f32; 4]) -> [f32; 4] {
    let w = w.map(|x| x.max(0.0));
    let sum: f32 = w.iter().sum();
    if sum > 1e-8 {
        w.map(|x| x / sum)
    } else {
        [1.0, 0.0, 0.0, 0.0]
    }
}

fn triangle_list(mode: json::mesh::Mode, indices: &[u32]) -> Vec<u32> {
    use json::mesh::Mode;
    match mode {
        Mode::TriangleStrip => (2..indices.len())
            .flat_map(|i| {
                if i % 2 == 0 {
                    [indices[i - 2], indices[i - 1], indices[i]]
                } else {
                    [indices[i - 1], indices[i - 2], indices[i]]
                }
            })
            .collect(),
        Mode::TriangleFan => (2..indices.len())
            .flat_map(|i| [indices[0], indices[i - 1], indices[i]])
            .collect(),
        _ => indices[..indices.len() - indices.len() % 3].to_vec(),
    }
}

fn smooth_normals(positions: &[Vec3], indices: &[u32]) -> Vec<Vec3> {
    let mut normals = vec![Vec3::ZERO; positions.len()];
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| i as usize);
        let n = (positions[b] - positions[a]).cross(positions[c] - positions[a]);
        for v in [a, b, c] {
            normals[v] += n;
        }
    }
    normals
        .into_iter()
        .map(|n| n.normalize_or(Vec3::Y))
        .collect()
}

/// Reads every skin.
pub(crate) fn read_skins(root: &json::Root, buffers: &BufferData) -> Result<Vec<Skin>, LoadError> {
    root.skins
        .iter()
        .enumerate()
        .map(|(index, skin)| {
            let joints = skin
                .joints
                .iter()
                .map(|j| {
                    check_index(
                        j.value(),
                        root.nodes.len(),
                        || format!("skin {index} joints"),
                        "node",
                    )
                })
                .collect::<Result<Vec<_>, _>>()?;
            let inverse_bind_matrices = match skin.inverse_bind_matrices {
                Some(a) => {
                    let m = read_f32(root, buffers, a.value(), &[Type::Mat4])?;
                    if m.count() < joints.len() {
                        return Err(LoadError::Skin {
                            index,
                            reason: format!(
                                "{} inverse bind matrices for {} joints",
                                m.count(),
                                joints.len()
                            ),
                        });
                    }
                    m.arrays::<16>()
                        .into_iter()
                        .take(joints.len())
                        .map(|a| Mat4::from_cols_array(&a))
                        .collect()
                }
                None => vec![Mat4::IDENTITY; joints.len()],
            };
            Ok(Skin {
                name: skin.name.clone().unwrap_or_default(),
                joints,
                inverse_bind_matrices,
            })
        })
        .collect()
}

/// The mesh instances, checking that each skinned primitive's joint indices fit its skin.
pub(crate) fn mesh_instances(
    nodes: &[crate::Node],
    meshes: &[Mesh],
    skins: &[Skin],
) -> Result<Vec<MeshInstance>, LoadError> {
    let mut instances = Vec::new();
    for (node, n) in nodes.iter().enumerate() {
        let Some(mesh) = n.mesh else { continue };
        let skin = n
            .skin
            .filter(|_| meshes[mesh].primitives.iter().any(|p| !p.joints.is_empty()));
        if let Some(s) = skin {
            let joint_count = skins[s].joints.len();
            for (p, primitive) in meshes[mesh].primitives.iter().enumerate() {
                if let Some(bad) = primitive
                    .joints
                    .iter()
                    .flatten()
                    .find(|&&j| j as usize >= joint_count)
                {
                    return Err(primitive_error(
                        mesh,
                        p,
                        format!(
                            "joint index {bad} is out of range of skin {s} ({joint_count} joints), used by node {node}"
                        ),
                    ));
                }
            }
        }
        instances.push(MeshInstance { node, mesh, skin });
    }
    Ok(instances)
}
