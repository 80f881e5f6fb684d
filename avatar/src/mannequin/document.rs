//! Assembles the glTF document of the mannequin: nodes, skin, meshes, materials, accessors
//! over one binary buffer, and the VRM extensions.

use glam::{DVec3, Mat4, Quat, Vec3};
use gltf_json as json;
use json::validation::{Checked, USize64};
use json::{Index, accessor, buffer, mesh};
use serde_json::{Map, Value};

use super::bind_pose::BindPose;
use super::body::{self, Part};
use super::face::{self, FacePart, TARGET_NAMES};
use super::materials::{Paint, material};
use super::rig::{self, Joint};
use super::skin_weights::pack;
use super::variant::Variant;
use super::vrm_extensions::{EXTENSIONS_USED, NodeRefs, vrmc_spring_bone, vrmc_vrm};
use crate::HumanoidBone;

/// The mesh data of one primitive, ready to be written.
#[derive(Default)]
struct PrimitiveData {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    uvs: Vec<[f32; 2]>,
    joints: Vec<[u8; 4]>,
    weights: Vec<[f32; 4]>,
    indices: Vec<u16>,
    /// Per morph target, one displacement per vertex.
    targets: Vec<Vec<[f32; 3]>>,
}

fn f32x3(v: DVec3) -> [f32; 3] {
    [v.x as f32, v.y as f32, v.z as f32]
}

impl PrimitiveData {
    /// Appends a part; `targets` holds its morph displacements (empty for body parts).
    fn append(&mut self, part: &Part, targets: &[Vec<DVec3>]) {
        let base = self.positions.len() as u16;
        let fallback = rig::joint(HumanoidBone::Hips);
        for (v, influences) in part.surface.vertices.iter().zip(&part.influences) {
            self.positions.push(f32x3(v.position));
            self.normals.push(f32x3(v.normal));
            self.uvs.push([v.uv[0] as f32, v.uv[1] as f32]);
            let (joints, weights) = pack(influences, fallback);
            self.joints.push(joints);
            self.weights.push(weights);
        }
        for t in part.surface.triangles.iter().flatten() {
            self.indices.push(base + *t as u16);
        }
        self.targets
            .resize(targets.len().max(self.targets.len()), Vec::new());
        for (out, displacements) in self.targets.iter_mut().zip(targets) {
            out.extend(displacements.iter().map(|&d| f32x3(d)));
        }
    }
}

/// Groups parts into one primitive per paint, in paint order.
fn by_paint<'a>(
    parts: impl Iterator<Item = (&'a Part, &'a [Vec<DVec3>])> + Clone,
) -> Vec<(Paint, PrimitiveData)> {
    Paint::ALL
        .iter()
        .filter_map(|&paint| {
            let mut data = PrimitiveData::default();
            for (part, targets) in parts.clone().filter(|(p, _)| p.paint == paint) {
                data.append(part, targets);
            }
            (!data.positions.is_empty()).then_some((paint, data))
        })
        .collect()
}

/// The binary buffer being filled, one 4-byte aligned view per accessor.
struct Binary<'r> {
    root: &'r mut json::Root,
    bytes: Vec<u8>,
}

impl Binary<'_> {
    fn view(&mut self, bytes: &[u8], target: Option<buffer::Target>) -> Index<buffer::View> {
        while !self.bytes.len().is_multiple_of(4) {
            self.bytes.push(0);
        }
        let offset = self.bytes.len();
        self.bytes.extend_from_slice(bytes);
        self.root.push(buffer::View {
            buffer: Index::new(0),
            byte_length: USize64(bytes.len() as u64),
            byte_offset: Some(USize64(offset as u64)),
            byte_stride: None,
            name: None,
            target: target.map(Checked::Valid),
            extensions: None,
            extras: None,
        })
    }

    fn accessor(
        &mut self,
        bytes: &[u8],
        count: usize,
        (component, kind): (accessor::ComponentType, accessor::Type),
        target: Option<buffer::Target>,
        bounds: Option<(Value, Value)>,
    ) -> Index<accessor::Accessor> {
        let view = self.view(bytes, target);
        let (min, max) = bounds.unzip();
        self.root.push(accessor::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64(count as u64),
            component_type: Checked::Valid(accessor::GenericComponentType(component)),
            extensions: None,
            extras: None,
            type_: Checked::Valid(kind),
            min,
            max,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    fn vec3(&mut self, values: &[[f32; 3]], with_bounds: bool) -> Index<accessor::Accessor> {
        let bytes: Vec<u8> = values
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let bounds = with_bounds.then(|| {
            let mut min = [f32::MAX; 3];
            let mut max = [f32::MIN; 3];
            for v in values {
                for c in 0..3 {
                    min[c] = min[c].min(v[c]);
                    max[c] = max[c].max(v[c]);
                }
            }
            (
                Value::from(min.map(f64::from).to_vec()),
                Value::from(max.map(f64::from).to_vec()),
            )
        });
        let kind = (accessor::ComponentType::F32, accessor::Type::Vec3);
        self.accessor(
            &bytes,
            values.len(),
            kind,
            Some(buffer::Target::ArrayBuffer),
            bounds,
        )
    }

    fn primitive(&mut self, paint: Paint, data: &PrimitiveData) -> mesh::Primitive {
        use accessor::{ComponentType as C, Type as T};
        use mesh::Semantic as S;
        let array = Some(buffer::Target::ArrayBuffer);
        let position = self.vec3(&data.positions, true);
        let normal = self.vec3(&data.normals, false);
        let uv_bytes: Vec<u8> = data
            .uvs
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let uv = self.accessor(&uv_bytes, data.uvs.len(), (C::F32, T::Vec2), array, None);
        let joint_bytes: Vec<u8> = data.joints.iter().flatten().copied().collect();
        let joints = self.accessor(
            &joint_bytes,
            data.joints.len(),
            (C::U8, T::Vec4),
            array,
            None,
        );
        let weight_bytes: Vec<u8> = data
            .weights
            .iter()
            .flatten()
            .flat_map(|v| v.to_le_bytes())
            .collect();
        let weights = self.accessor(
            &weight_bytes,
            data.weights.len(),
            (C::F32, T::Vec4),
            array,
            None,
        );
        let index_bytes: Vec<u8> = data.indices.iter().flat_map(|v| v.to_le_bytes()).collect();
        let indices = self.accessor(
            &index_bytes,
            data.indices.len(),
            (C::U16, T::Scalar),
            Some(buffer::Target::ElementArrayBuffer),
            None,
        );
        let targets: Vec<mesh::MorphTarget> = data
            .targets
            .iter()
            .map(|displacements| mesh::MorphTarget {
                positions: Some(self.vec3(displacements, true)),
                normals: None,
                tangents: None,
            })
            .collect();
        mesh::Primitive {
            attributes: [
                (S::Positions, position),
                (S::Normals, normal),
                (S::TexCoords(0), uv),
                (S::Joints(0), joints),
                (S::Weights(0), weights),
            ]
            .into_iter()
            .map(|(s, a)| (Checked::Valid(s), a))
            .collect(),
            extensions: None,
            extras: None,
            indices: Some(indices),
            material: Some(Index::new(paint.index())),
            mode: Checked::Valid(mesh::Mode::Triangles),
            targets: (!targets.is_empty()).then_some(targets),
        }
    }
}

fn node(name: &str) -> json::Node {
    json::Node {
        name: Some(name.to_owned()),
        ..Default::default()
    }
}

/// A local rotation this close to the identity is written as none (a child that keeps its
/// parent's turned frame would otherwise carry rounding noise).
const IDENTITY_TOLERANCE: f32 = 1e-7;

fn joint_nodes(joints: &[Joint]) -> Vec<json::Node> {
    joints
        .iter()
        .enumerate()
        .map(|(i, j)| {
            let (parent_rest, parent_rotation) =
                j.parent.map_or((Vec3::ZERO, Quat::IDENTITY), |p| {
                    (joints[p].rest_in_world, joints[p].rest_rotation)
                });
            let children: Vec<Index<json::Node>> = joints
                .iter()
                .enumerate()
                .filter(|(_, c)| c.parent == Some(i))
                .map(|(c, _)| Index::new(c as u32 + 1))
                .collect();
            let offset = j.rest_in_world - parent_rest;
            // The default's frames are all the identity; skip the rotation so its floats
            // stay bit-exact.
            let (translation, local_rotation) = if parent_rotation == Quat::IDENTITY {
                (offset, j.rest_rotation)
            } else {
                let parent_from_world = parent_rotation.inverse();
                (
                    parent_from_world * offset,
                    (parent_from_world * j.rest_rotation).normalize(),
                )
            };
            let rotation = (local_rotation.w.abs() < 1.0 - IDENTITY_TOLERANCE)
                .then(|| json::scene::UnitQuaternion(local_rotation.to_array()));
            json::Node {
                translation: Some(translation.to_array()),
                rotation,
                children: (!children.is_empty()).then_some(children),
                ..node(&j.name)
            }
        })
        .collect()
}

/// Inverse of a joint's world bind transform.
fn inverse_bind(joint: &Joint) -> Mat4 {
    if joint.rest_rotation == Quat::IDENTITY {
        return Mat4::from_translation(-joint.rest_in_world);
    }
    let joint_from_world = joint.rest_rotation.inverse();
    Mat4::from_rotation_translation(joint_from_world, -(joint_from_world * joint.rest_in_world))
}

/// Builds the document and its binary buffer for a variant.
pub(crate) fn build(variant: &Variant) -> (json::Root, Vec<u8>) {
    let pose = BindPose::new(variant);
    let joints = pose.joints();
    // Node indices: 0 the scene root, then the joints, then the two mesh nodes.
    let body_node = joints.len() as u32 + 1;
    let face_node = joints.len() as u32 + 2;
    let mut root = json::Root {
        asset: json::Asset {
            version: "2.0".to_owned(),
            generator: Some("pliant mannequin generator".to_owned()),
            copyright: Some("pliant project, MIT OR Apache-2.0".to_owned()),
            min_version: None,
            extensions: None,
            extras: None,
        },
        ..Default::default()
    };

    // Nodes.
    let hips = rig::joint(HumanoidBone::Hips) as u32 + 1;
    root.push(json::Node {
        children: Some(vec![
            Index::new(hips),
            Index::new(body_node),
            Index::new(face_node),
        ]),
        ..node("Root")
    });
    for n in joint_nodes(&joints) {
        root.push(n);
    }

    // Geometry.
    let mut body_parts = body::parts();
    for part in &mut body_parts {
        pose.reshape(part, &mut []);
    }
    let mut face_parts = face::parts();
    for face in &mut face_parts {
        pose.reshape(&mut face.part, &mut face.targets);
    }
    let body_groups = by_paint(body_parts.iter().map(|p| (p, &[][..])));
    let face_groups = by_paint(
        face_parts
            .iter()
            .map(|f: &FacePart| (&f.part, &f.targets[..])),
    );
    let mut binary = Binary {
        root: &mut root,
        bytes: Vec::new(),
    };
    let body_primitives: Vec<_> = body_groups
        .iter()
        .map(|(p, d)| binary.primitive(*p, d))
        .collect();
    let face_primitives: Vec<_> = face_groups
        .iter()
        .map(|(p, d)| binary.primitive(*p, d))
        .collect();
    let inverse_binds: Vec<u8> = joints
        .iter()
        .flat_map(|j| inverse_bind(j).to_cols_array())
        .flat_map(|v| v.to_le_bytes())
        .collect();
    let ibm = binary.accessor(
        &inverse_binds,
        joints.len(),
        (accessor::ComponentType::F32, accessor::Type::Mat4),
        None,
        None,
    );
    let buffer_length = binary.bytes.len();
    let bin = std::mem::take(&mut binary.bytes);

    let body_mesh = root.push(json::Mesh {
        extensions: None,
        extras: None,
        name: Some("body".to_owned()),
        primitives: body_primitives,
        weights: None,
    });
    let target_names = serde_json::json!({ "targetNames": TARGET_NAMES });
    let face_mesh = root.push(json::Mesh {
        extensions: None,
        extras: serde_json::value::to_raw_value(&target_names).ok(),
        name: Some("face".to_owned()),
        primitives: face_primitives,
        weights: Some(vec![0.0; TARGET_NAMES.len()]),
    });
    let skin = root.push(json::Skin {
        extensions: None,
        extras: None,
        inverse_bind_matrices: Some(ibm),
        joints: (1..=joints.len() as u32).map(Index::new).collect(),
        name: Some("mannequin".to_owned()),
        skeleton: Some(Index::new(hips)),
    });
    root.push(json::Node {
        mesh: Some(body_mesh),
        skin: Some(skin),
        ..node("body")
    });
    root.push(json::Node {
        mesh: Some(face_mesh),
        skin: Some(skin),
        ..node("face")
    });
    for paint in Paint::ALL {
        root.push(material(paint));
    }
    root.push(json::Buffer {
        byte_length: USize64(buffer_length as u64),
        name: None,
        uri: None,
        extensions: None,
        extras: None,
    });
    let scene = root.push(json::Scene {
        extensions: None,
        extras: None,
        name: Some("mannequin".to_owned()),
        nodes: vec![Index::new(0)],
    });
    root.scene = Some(scene);

    // VRM extensions.
    let humanoid: Vec<(HumanoidBone, u32)> = joints
        .iter()
        .enumerate()
        .filter_map(|(i, j)| j.humanoid.map(|b| (b, i as u32 + 1)))
        .collect();
    let ponytail = [0, 1, 2, 3].map(|i| pose.joint_index(rig::ponytail_joint(i)) as u32 + 1);
    let name = if pose.is_identity() {
        "pliant mannequin".to_owned()
    } else {
        format!("pliant mannequin ({})", variant.name())
    };
    let refs = NodeRefs {
        humanoid: &humanoid,
        face: face_node,
        ponytail,
        pose: &pose,
        name: &name,
    };
    let mut others = Map::new();
    others.insert("VRMC_vrm".to_owned(), vrmc_vrm(&refs));
    others.insert("VRMC_springBone".to_owned(), vrmc_spring_bone(&refs));
    #[allow(
        clippy::needless_update,
        reason = "gltf-json features elsewhere in the build may add fields"
    )]
    let extensions = json::extensions::root::Root {
        others,
        ..Default::default()
    };
    root.extensions = Some(extensions);
    root.extensions_used = EXTENSIONS_USED.iter().map(|s| (*s).to_owned()).collect();
    (root, bin)
}
