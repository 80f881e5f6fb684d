//! Malformed input gives an `Err` with a clear message, never a panic.

use proptest::prelude::*;
use serde_json::{Value, json};

use pliant_avatar::{Avatar, LoadError};
use pliant_testkit::shared_file;

/// Packs JSON and a binary chunk into a GLB.
fn glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    pliant_testkit::glb_from_parts(json, bin)
}

/// A minimal VRM 1.0: the 15 required bones in a T-pose and one triangle.
fn minimal_vrm() -> (Value, Vec<u8>) {
    // (bone, parent index, world position)
    let bones: [(&str, Option<usize>, [f32; 3]); 15] = [
        ("hips", None, [0.0, 1.0, 0.0]),
        ("spine", Some(0), [0.0, 1.1, 0.0]),
        ("head", Some(1), [0.0, 1.5, 0.0]),
        ("leftUpperLeg", Some(0), [0.1, 0.9, 0.0]),
        ("leftLowerLeg", Some(3), [0.1, 0.5, 0.0]),
        ("leftFoot", Some(4), [0.1, 0.1, 0.0]),
        ("rightUpperLeg", Some(0), [-0.1, 0.9, 0.0]),
        ("rightLowerLeg", Some(6), [-0.1, 0.5, 0.0]),
        ("rightFoot", Some(7), [-0.1, 0.1, 0.0]),
        ("leftUpperArm", Some(1), [0.2, 1.4, 0.0]),
        ("leftLowerArm", Some(9), [0.5, 1.4, 0.0]),
        ("leftHand", Some(10), [0.8, 1.4, 0.0]),
        ("rightUpperArm", Some(1), [-0.2, 1.4, 0.0]),
        ("rightLowerArm", Some(12), [-0.5, 1.4, 0.0]),
        ("rightHand", Some(13), [-0.8, 1.4, 0.0]),
    ];
    let mut nodes: Vec<Value> = bones
        .iter()
        .map(|(name, parent, p)| {
            let base = parent.map_or([0.0; 3], |q| bones[q].2);
            json!({ "name": name, "translation": [p[0] - base[0], p[1] - base[1], p[2] - base[2]] })
        })
        .collect();
    for (i, (_, parent, _)) in bones.iter().enumerate() {
        if let Some(p) = parent {
            let children = nodes[*p]
                .as_object_mut()
                .expect("object")
                .entry("children")
                .or_insert(json!([]));
            children.as_array_mut().expect("array").push(json!(i));
        }
    }
    nodes.push(json!({ "name": "body", "mesh": 0 }));
    let human_bones: serde_json::Map<String, Value> = bones
        .iter()
        .enumerate()
        .map(|(i, (name, _, _))| (name.to_string(), json!({ "node": i })))
        .collect();
    let mut bin = Vec::new();
    for v in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for c in v {
            bin.extend(c.to_le_bytes());
        }
    }
    for i in [0u16, 1, 2, 0] {
        bin.extend(i.to_le_bytes());
    }
    let json = json!({
        "asset": { "version": "2.0" },
        "extensionsUsed": ["VRMC_vrm"],
        "extensionsRequired": ["VRMC_vrm"],
        "scene": 0,
        "scenes": [{ "nodes": [0, 15] }],
        "nodes": nodes,
        "meshes": [{ "primitives": [{ "attributes": { "POSITION": 0 }, "indices": 1 }] }],
        "buffers": [{ "byteLength": bin.len() }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 36 },
            { "buffer": 0, "byteOffset": 36, "byteLength": 6 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
              "min": [0, 0, 0], "max": [1, 1, 0] },
            { "bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR" }
        ],
        "extensions": { "VRMC_vrm": {
            "specVersion": "1.0",
            "meta": { "name": "minimal", "authors": ["test"], "licenseUrl": "https://vrm.dev/licenses/1.0/" },
            "humanoid": { "humanBones": human_bones }
        } }
    });
    (json, bin)
}

fn error_of(json: &Value, bin: &[u8]) -> String {
    match Avatar::from_slice(&glb(json, bin)) {
        Ok(_) => panic!("accepted a broken file"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn the_minimal_fixture_loads() {
    let (json, bin) = minimal_vrm();
    let avatar = Avatar::from_slice(&glb(&json, &bin)).expect("minimal VRM loads");
    let s = avatar.summary();
    assert_eq!(s.humanoid_bones, 15);
    assert_eq!(s.vertices, 3);
    assert_eq!(avatar.meshes[0].primitives[0].indices, vec![0, 1, 2]);
    let hand = avatar
        .skeleton
        .rest_position(pliant_avatar::HumanoidBone::LeftHand);
    assert_eq!(hand, Some(glam::Vec3::new(0.8, 1.4, 0.0)));
    // The triangle spans y = 0..1 at the scene root.
    assert!((avatar.height() - 1.0).abs() < 1e-6);
}

#[test]
fn wrong_magic_html_and_garbage_are_named() {
    let html = Avatar::from_slice(b"<!DOCTYPE html>\n<html><head><title>Seed-san</title>")
        .expect_err("HTML");
    assert_eq!(
        html.to_string(),
        "not a glTF/VRM file (starts with '<!DOC…', looks like an HTML page)"
    );
    let magic = Avatar::from_slice(b"glTX\x02\0\0\0\x20\0\0\0").expect_err("bad magic");
    assert!(matches!(magic, LoadError::NotGltf(_)), "{magic}");
    assert!(magic.to_string().contains("no 'glTF' magic"), "{magic}");
    let empty = Avatar::from_slice(b"").expect_err("empty");
    assert_eq!(empty.to_string(), "not a glTF/VRM file (the file is empty)");
    let garbage = Avatar::from_slice(b"{ \"asset\": [1, 2,").expect_err("JSON garbage");
    assert!(
        garbage.to_string().starts_with("invalid glTF JSON"),
        "{garbage}"
    );
}

#[test]
fn truncated_glb_is_reported() {
    let (json, bin) = minimal_vrm();
    let bytes = glb(&json, &bin);
    for cut in [3, 11, 19, bytes.len() / 2, bytes.len() - 1] {
        let err = Avatar::from_slice(&bytes[..cut]).expect_err("truncated");
        let message = err.to_string();
        assert!(
            message.contains("truncated")
                || message.contains("shorter than")
                || message.contains("not a glTF"),
            "cut at {cut}: {message}"
        );
    }
}

#[test]
fn out_of_range_accessors_are_named() {
    let (mut json, bin) = minimal_vrm();
    json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = json!(7);
    assert_eq!(
        error_of(&json, &bin),
        "accessor 7: does not exist (the file has 2)"
    );

    let (mut json, bin) = minimal_vrm();
    json["accessors"][0]["count"] = json!(300);
    let message = error_of(&json, &bin);
    assert!(message.starts_with("accessor 0: 300 elements"), "{message}");

    let (mut json, bin) = minimal_vrm();
    json["bufferViews"][0]["byteLength"] = json!(4000);
    let message = error_of(&json, &bin);
    assert!(
        message.starts_with("buffer view 0: bytes 0..+4000 lie outside buffer 0"),
        "{message}"
    );

    let (mut json, mut bin) = minimal_vrm();
    bin[36] = 9; // index 9 of 3 vertices
    let message = error_of(&json, &bin);
    assert_eq!(
        message,
        "mesh 0 primitive 0: index 9 is out of range (3 vertices)"
    );

    json["nodes"][15]["mesh"] = json!(4);
    assert_eq!(
        error_of(&json, &bin),
        "node 15 mesh refers to mesh 4, but the file has only 1"
    );

    let (mut json, bin) = minimal_vrm();
    json["accessors"][0]["count"] = json!(0);
    json["accessors"][1]["type"] = json!("VEC2");
    let message = error_of(&json, &bin);
    assert!(message.contains("accessor 1: has type Vec2"), "{message}");
}

#[test]
fn humanoid_errors_name_the_bone() {
    let (mut json, bin) = minimal_vrm();
    json["extensions"]["VRMC_vrm"]["humanoid"]["humanBones"]["leftHand"] = json!({ "node": 99 });
    assert_eq!(
        error_of(&json, &bin),
        "humanoid: bone leftHand points at node 99, but the file has 16 nodes"
    );
    let (mut json, bin) = minimal_vrm();
    let bones = json["extensions"]["VRMC_vrm"]["humanoid"]["humanBones"]
        .as_object_mut()
        .expect("map");
    bones.remove("rightFoot");
    bones.remove("head");
    assert_eq!(
        error_of(&json, &bin),
        "the humanoid lacks required bones: head, rightFoot"
    );
    let (mut json, bin) = minimal_vrm();
    json["extensions"]["VRMC_vrm"]["humanoid"] = json!({ "humanBones": {} });
    assert_eq!(
        error_of(&json, &bin),
        "humanoid: the VRM humanoid bone map is empty"
    );
}

#[test]
fn bad_node_transforms_and_hierarchies_are_errors() {
    // serde_json cannot write NaN, so patch the JSON text.
    let (json, bin) = minimal_vrm();
    let text = serde_json::to_string(&json).expect("text");
    let patched = text.replacen(
        "\"translation\":[0.0,1.0,0.0]",
        "\"translation\":[NaN,1.0,0.0]",
        1,
    );
    assert_ne!(text, patched);
    let err = Avatar::from_slice(patched.as_bytes()).expect_err("NaN is not JSON");
    assert!(err.to_string().starts_with("invalid glTF JSON"), "{err}");

    let mut nan_bin = bin.clone();
    nan_bin[4..8].copy_from_slice(&f32::NAN.to_le_bytes());
    assert_eq!(
        error_of(&json, &nan_bin),
        "accessor 0: element 0 is not a finite number"
    );

    let (mut json, bin2) = minimal_vrm();
    json["nodes"][3]["translation"] = json!([1e39, 0.0, 0.0]); // beyond f32
    // Depending on serde_json's float parsing (its `float_roundtrip` feature, which the
    // workspace enables), the value is refused while parsing or overflows to infinity and is
    // refused by the node check; either way it is a clear error.
    let message = error_of(&json, &bin2);
    assert!(
        message == "node 3: translation has a NaN or infinite component"
            || message.starts_with("invalid glTF JSON: number out of range"),
        "{message}"
    );

    let (mut json, _) = minimal_vrm();
    json["nodes"][2]["rotation"] = json!([0.0, 0.0, 0.0, 0.0]);
    assert_eq!(
        error_of(&json, &bin),
        "node 2: rotation is not a unit quaternion (length 0)"
    );

    let (mut json, _) = minimal_vrm();
    json["nodes"][2]["children"] = json!([0]);
    let message = error_of(&json, &bin);
    assert!(message.contains("cycle"), "{message}");

    let (mut json, _) = minimal_vrm();
    json["nodes"][2]["children"] = json!([3]);
    assert_eq!(
        error_of(&json, &bin),
        "node 3: has two parents (nodes 0 and 2)"
    );
}

#[test]
fn plain_gltf_is_refused_without_a_humanoid() {
    let (mut json, bin) = minimal_vrm();
    json.as_object_mut().expect("root").remove("extensions");
    assert_eq!(
        error_of(&json, &bin),
        "this is a plain glTF file with no humanoid bone map (no VRM or VRMC_vrm extension), so it cannot be used as an avatar"
    );
}

fn real_file() -> Option<Vec<u8>> {
    let path = shared_file("fuzz_real_file", "models/debug_robot_vrm1.vrm")?;
    Some(std::fs::read(path).expect("readable"))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn mutated_files_never_panic(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..16),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let (json, bin) = minimal_vrm();
        let mut candidates = vec![glb(&json, &bin)];
        candidates.extend(real_file());
        for mut bytes in candidates {
            for (at, value) in &edits {
                let i = at.index(bytes.len());
                bytes[i] = *value;
            }
            if truncate {
                bytes.truncate(cut.index(bytes.len()));
            }
            // Ok or Err are both fine; a panic fails the test.
            let _ = Avatar::from_slice(&bytes);
        }
    }

    #[test]
    fn mutated_json_text_never_panics(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), prop::sample::select(vec![b'0', b'9', b'-', b'"', b'[', b']', b'{', b'}', b',', b'e'])), 1..8),
    ) {
        let (json, bin) = minimal_vrm();
        let mut text = serde_json::to_vec(&json).expect("text");
        for (at, value) in &edits {
            let i = at.index(text.len());
            text[i] = *value;
        }
        let parsed: Option<Value> = serde_json::from_slice(&text).ok();
        if let Some(value) = parsed {
            let _ = Avatar::from_slice(&glb(&value, &bin));
        }
    }
}

fn cool_loops() -> Option<Vec<u8>> {
    let path = shared_file("fuzz_cool_loops", "models/Cool_Loops_100AvatarsR2_vrm0.vrm")?;
    Some(std::fs::read(path).expect("readable"))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Mutations in the binary chunk keep the JSON intact, so they reach the accessor reader,
    /// the skin and morph checks and the PNG decoder of a skinned, textured file.
    #[test]
    fn mutated_binary_chunk_never_panics(
        edits in proptest::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..64),
    ) {
        let Some(mut bytes) = cool_loops() else { return Ok(()) };
        let json_length = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
        let bin_start = 20 + json_length + 8;
        let bin_length = bytes.len() - bin_start;
        for (at, value) in &edits {
            let i = bin_start + at.index(bin_length);
            bytes[i] = *value;
        }
        let _ = Avatar::from_slice(&bytes);
    }
}
