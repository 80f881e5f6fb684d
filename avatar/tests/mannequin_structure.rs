//! Checks on the generated default avatar's bytes that need no loader: the GLB container,
//! the glTF JSON, accessor ranges, skin weights, the VRM humanoid, expressions, MToon and
//! spring-bone extensions, and the rest pose against `mannequin::skeleton()`.

use glam::{Mat4, Quat, Vec3};
use gltf::Gltf;
use pliant_avatar::HumanoidBone;
use pliant_avatar::mannequin::{self, generate_default_vrm};
use serde_json::Value;

fn u32_at(bytes: &[u8], at: usize) -> u32 {
    u32::from_le_bytes([bytes[at], bytes[at + 1], bytes[at + 2], bytes[at + 3]])
}

/// Splits GLB bytes into (JSON chunk, BIN chunk), checking the container on the way.
fn chunks(glb: &[u8]) -> (&[u8], &[u8]) {
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(u32_at(glb, 4), 2, "GLB version");
    assert_eq!(u32_at(glb, 8) as usize, glb.len(), "header length");
    let json_len = u32_at(glb, 12) as usize;
    assert_eq!(&glb[16..20], b"JSON");
    assert_eq!(json_len % 4, 0);
    let json = &glb[20..20 + json_len];
    let bin_at = 20 + json_len;
    let bin_len = u32_at(glb, bin_at) as usize;
    assert_eq!(&glb[bin_at + 4..bin_at + 8], b"BIN\0");
    assert_eq!(bin_len % 4, 0);
    assert_eq!(
        bin_at + 8 + bin_len,
        glb.len(),
        "nothing after the BIN chunk"
    );
    (json, &glb[bin_at + 8..])
}

fn json_of(glb: &[u8]) -> Value {
    let (json, _) = chunks(glb);
    let text = std::str::from_utf8(json).expect("JSON chunk is UTF-8");
    // Padding is spaces after the document.
    let trimmed = text.trim_end_matches(' ');
    assert!(
        trimmed.ends_with('}'),
        "JSON chunk padded with something other than spaces"
    );
    serde_json::from_str(trimmed).expect("JSON chunk parses")
}

#[test]
fn glb_container_is_well_formed_and_parses_as_gltf() {
    let glb = generate_default_vrm();
    let (_, bin) = chunks(&glb);
    let gltf = Gltf::from_slice_without_validation(&glb).expect("glTF parses");
    let buffer = gltf.buffers().next().expect("one buffer");
    assert!(buffer.length() <= bin.len() && bin.len() - buffer.length() < 4);
    // No extension is required, so even the validating parser accepts the file.
    Gltf::from_slice(&glb).expect("validating parse");
}

#[test]
fn every_accessor_and_index_is_in_range_and_weights_sum_to_one() {
    let glb = generate_default_vrm();
    let gltf = Gltf::from_slice_without_validation(&glb).expect("parses");
    let blob = gltf.blob.as_deref().expect("BIN chunk");
    for accessor in gltf.accessors() {
        let view = accessor.view().expect("every accessor has a view");
        let end = accessor.offset() + accessor.count() * accessor.size();
        assert!(
            end <= view.length(),
            "accessor {} overruns its view",
            accessor.index()
        );
        assert!(
            view.offset() + view.length() <= blob.len(),
            "view {} overruns",
            view.index()
        );
    }
    let joint_count = gltf.skins().next().expect("a skin").joints().count();
    let mut vertices = 0;
    for mesh in gltf.meshes() {
        for primitive in mesh.primitives() {
            let reader = primitive.reader(|_| Some(blob));
            let positions: Vec<[f32; 3]> = reader.read_positions().expect("positions").collect();
            vertices += positions.len();
            let normals: Vec<[f32; 3]> = reader.read_normals().expect("normals").collect();
            assert_eq!(normals.len(), positions.len());
            for n in &normals {
                assert!((Vec3::from(*n).length() - 1.0).abs() < 1e-4);
            }
            let indices: Vec<u32> = reader.read_indices().expect("indices").into_u32().collect();
            assert_eq!(indices.len() % 3, 0);
            assert!(indices.iter().all(|&i| (i as usize) < positions.len()));
            let joints: Vec<[u16; 4]> = reader.read_joints(0).expect("joints").into_u16().collect();
            let weights: Vec<[f32; 4]> = reader
                .read_weights(0)
                .expect("weights")
                .into_f32()
                .collect();
            assert_eq!(joints.len(), positions.len());
            assert_eq!(weights.len(), positions.len());
            for (j, w) in joints.iter().zip(&weights) {
                let sum: f32 = w.iter().sum();
                assert!((sum - 1.0).abs() < 1e-6, "weights {w:?} sum to {sum}");
                assert!(w.iter().all(|&x| (0.0..=1.0).contains(&x)));
                for (joint, weight) in j.iter().zip(w) {
                    assert!(*weight == 0.0 || (*joint as usize) < joint_count);
                }
            }
            for target in reader.read_morph_targets() {
                let (p, _, _) = target;
                assert_eq!(p.expect("position displacements").count(), positions.len());
            }
        }
    }
    assert!(
        vertices > 3000,
        "only {vertices} vertices: is the mesh smooth enough?"
    );
}

#[test]
fn humanoid_names_every_bone_of_the_skeleton() {
    let json = json_of(&generate_default_vrm());
    let vrm = &json["extensions"]["VRMC_vrm"];
    assert_eq!(vrm["specVersion"], "1.0");
    let bones = vrm["humanoid"]["humanBones"]
        .as_object()
        .expect("object form");
    assert!(bones.len() >= 20, "{} bones", bones.len());
    for bone in HumanoidBone::required() {
        assert!(bones.contains_key(bone.vrm1_name()), "missing {bone}");
    }
    let skeleton = mannequin::skeleton();
    for bone in skeleton.bones() {
        let node = bones[bone.vrm1_name()]["node"]
            .as_u64()
            .expect("node index") as usize;
        assert_eq!(json["nodes"][node]["name"], bone.vrm1_name());
    }
    let used: Vec<&str> = json["extensionsUsed"]
        .as_array()
        .expect("extensionsUsed")
        .iter()
        .filter_map(Value::as_str)
        .collect();
    for ext in ["VRMC_vrm", "VRMC_springBone", "VRMC_materials_mtoon"] {
        assert!(used.contains(&ext), "{ext} not in extensionsUsed");
    }
    let meta = &vrm["meta"];
    assert_eq!(meta["name"], "pliant mannequin");
    assert_eq!(meta["licenseUrl"], "https://vrm.dev/licenses/1.0/");
    assert_eq!(meta["avatarPermission"], "everyone");
    assert_eq!(meta["commercialUsage"], "corporation");
    assert_eq!(meta["allowRedistribution"], true);
    assert_eq!(meta["modification"], "allowModificationRedistribution");
}

/// World matrix of every node in the rest pose.
fn rest_world(gltf: &Gltf) -> Vec<Mat4> {
    let mut world = vec![Mat4::IDENTITY; gltf.nodes().count()];
    fn visit(node: gltf::Node, parent: Mat4, world: &mut [Mat4]) {
        let (t, r, s) = node.transform().decomposed();
        let local = Mat4::from_scale_rotation_translation(s.into(), Quat::from_array(r), t.into());
        world[node.index()] = parent * local;
        for child in node.children() {
            visit(child, world[node.index()], world);
        }
    }
    for scene in gltf.scenes() {
        for node in scene.nodes() {
            visit(node, Mat4::IDENTITY, &mut world);
        }
    }
    world
}

#[test]
fn rest_pose_matches_the_skeleton_and_inverse_binds() {
    let glb = generate_default_vrm();
    let gltf = Gltf::from_slice_without_validation(&glb).expect("parses");
    let json = json_of(&glb);
    let world = rest_world(&gltf);
    let bones = &json["extensions"]["VRMC_vrm"]["humanoid"]["humanBones"];
    let skeleton = mannequin::skeleton();
    for bone in skeleton.bones() {
        let node = bones[bone.vrm1_name()]["node"].as_u64().expect("node") as usize;
        let expected = skeleton.rest_position(bone).expect("present");
        let (_, rotation, at) = world[node].to_scale_rotation_translation();
        assert!(
            (at - expected).length() < 1e-5,
            "{bone}: {at} vs {expected}"
        );
        assert!(
            rotation.angle_between(Quat::IDENTITY) < 1e-6,
            "{bone} rest rotation"
        );
    }
    let blob = gltf.blob.as_deref().expect("BIN");
    let skin = gltf.skins().next().expect("skin");
    let inverse_binds: Vec<[[f32; 4]; 4]> = skin
        .reader(|_| Some(blob))
        .read_inverse_bind_matrices()
        .expect("inverse binds")
        .collect();
    for (joint, ibm) in skin.joints().zip(inverse_binds) {
        let product = world[joint.index()] * Mat4::from_cols_array_2d(&ibm);
        assert!(
            product.abs_diff_eq(Mat4::IDENTITY, 1e-5),
            "joint {:?}",
            joint.name()
        );
    }
}

#[test]
fn mesh_stands_on_the_floor_at_human_height() {
    let glb = generate_default_vrm();
    let gltf = Gltf::from_slice_without_validation(&glb).expect("parses");
    let (mut min, mut max) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for mesh in gltf.meshes() {
        for primitive in mesh.primitives() {
            let b = primitive.bounding_box();
            min = min.min(b.min.into());
            max = max.max(b.max.into());
        }
    }
    assert!(min.y.abs() < 1e-4, "soles at {}", min.y);
    assert!((1.58..1.68).contains(&max.y), "top of head at {}", max.y);
    let span = max.x - min.x;
    assert!((1.5..1.7).contains(&span), "T-pose span {span}");
    assert!((min.x + max.x).abs() < 1e-4, "not symmetric");
}

#[test]
fn expressions_bind_existing_morph_targets() {
    let json = json_of(&generate_default_vrm());
    let presets = &json["extensions"]["VRMC_vrm"]["expressions"]["preset"];
    for name in ["blink", "blinkLeft", "blinkRight", "aa", "happy"] {
        let binds = presets[name]["morphTargetBinds"].as_array().expect(name);
        assert!(!binds.is_empty(), "{name} binds nothing");
        for bind in binds {
            let node = &json["nodes"][bind["node"].as_u64().expect("node") as usize];
            let mesh = &json["meshes"][node["mesh"].as_u64().expect("node has a mesh") as usize];
            let names = mesh["extras"]["targetNames"]
                .as_array()
                .expect("targetNames");
            let index = bind["index"].as_u64().expect("index") as usize;
            assert!(index < names.len());
            for primitive in mesh["primitives"].as_array().expect("primitives") {
                assert_eq!(
                    primitive["targets"].as_array().expect("targets").len(),
                    names.len()
                );
            }
            assert_eq!(bind["weight"], 1.0);
        }
    }
    assert_eq!(presets["blink"]["morphTargetBinds"][0]["index"], 0);
}

#[test]
fn every_material_is_mtoon_with_a_pbr_fallback() {
    let json = json_of(&generate_default_vrm());
    let materials = json["materials"].as_array().expect("materials");
    assert!(materials.len() >= 6);
    for m in materials {
        let mtoon = &m["extensions"]["VRMC_materials_mtoon"];
        assert_eq!(mtoon["specVersion"], "1.0", "{}", m["name"]);
        assert!(mtoon["shadeColorFactor"].is_array());
        assert!(m["pbrMetallicRoughness"]["baseColorFactor"].is_array());
    }
    let outlined = materials
        .iter()
        .filter(|m| {
            m["extensions"]["VRMC_materials_mtoon"]["outlineWidthMode"] == "worldCoordinates"
        })
        .count();
    assert!(outlined >= 6, "body materials have world-space outlines");
}

#[test]
fn spring_bone_chain_hangs_from_the_head() {
    let json = json_of(&generate_default_vrm());
    let spring = &json["extensions"]["VRMC_springBone"];
    assert_eq!(spring["specVersion"], "1.0");
    let joints = spring["springs"][0]["joints"].as_array().expect("joints");
    assert!(joints.len() >= 3);
    let head = json["extensions"]["VRMC_vrm"]["humanoid"]["humanBones"]["head"]["node"].clone();
    let first = joints[0]["node"].as_u64().expect("node");
    let head_children = json["nodes"][head.as_u64().expect("head") as usize]["children"]
        .as_array()
        .expect("head has children")
        .clone();
    assert!(
        head_children.contains(&Value::from(first)),
        "chain root is a child of the head"
    );
    // Each joint is the child of the previous one.
    for pair in joints.windows(2) {
        let parent = pair[0]["node"].as_u64().expect("node") as usize;
        let children = json["nodes"][parent]["children"]
            .as_array()
            .expect("children");
        assert!(children.contains(&pair[1]["node"]));
    }
    let colliders = spring["colliders"].as_array().expect("colliders");
    assert_eq!(colliders[0]["node"], head);
    assert!(
        colliders[0]["shape"]["sphere"]["radius"]
            .as_f64()
            .expect("radius")
            > 0.05
    );
}
