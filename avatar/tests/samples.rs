//! Every sample file in `../shared/models/` loads with the numbers its licence notes list, or
//! is refused with a clear message.

use pliant_avatar::{Avatar, AvatarFormat, HumanoidBone, LoadError};
use pliant_testkit::shared_file;

fn load(test: &str, name: &str) -> Option<Avatar> {
    let path = shared_file(test, &format!("models/{name}"))?;
    Some(Avatar::load(&path).unwrap_or_else(|e| panic!("{name}: {e}")))
}

#[test]
fn cool_loops_is_a_skinned_vrm0_with_50_bones_and_16_morphs() {
    let Some(avatar) = load("cool_loops", "Cool_Loops_100AvatarsR2_vrm0.vrm") else {
        return;
    };
    let s = avatar.summary();
    assert_eq!(s.format, AvatarFormat::Vrm0);
    assert_eq!(s.humanoid_bones, 50);
    assert_eq!(s.skins, 1);
    assert_eq!(s.joints, 65);
    assert_eq!(s.meshes, 1);
    assert_eq!(s.morph_targets, 16);
    assert!(s.missing_required.is_empty(), "{:?}", s.missing_required);
    assert_eq!(s.materials_mtoon, 1);
    assert_eq!(s.facing, "+Z");
    assert_eq!(s.meta.name, "Cool_loops");
    assert_eq!(s.meta.authors, vec!["Polygonal Mind".to_string()]);
    assert_eq!(s.meta.commercial_usage.as_deref(), Some("corporation"));
    assert_eq!(s.meta.avatar_permission.as_deref(), Some("everyone"));
    // The one bone group lists no root bones, so there is no chain to simulate.
    assert_eq!(s.spring_chains, 0);
    let json = serde_json::to_value(&s).expect("serialisable");
    assert_eq!(json["format"], "vrm0");
    assert_eq!(json["facing"], "+Z");
    assert_eq!(json["humanoid_bones"], 50);
    assert_eq!(json["morph_targets"], 16);
    assert_eq!(json["meta"]["name"], "Cool_loops");
    assert_eq!(json["missing_required"], serde_json::json!([]));
    // "Other" licence: the warning points at the terms.
    let warnings = s.meta.license_warnings();
    assert_eq!(warnings.len(), 1, "{warnings:?}");
    assert!(
        warnings[0].starts_with("custom licence, read it before use: https://hub.vroid.com/"),
        "{warnings:?}"
    );
    // The file's mesh spans y = 0 .. 1.819 (POSITION accessor max).
    assert!((s.height_m - 1.819).abs() < 0.01, "height {}", s.height_m);
    // Expressions: VRM 0.x presets renamed to VRM 1.0.
    for name in [
        "aa",
        "ee",
        "ih",
        "oh",
        "ou",
        "blink",
        "lookLeft",
        "blinkLeft",
    ] {
        assert!(
            s.expressions.contains(&name.to_string()),
            "{name} missing: {:?}",
            s.expressions
        );
    }
    let blink = avatar.expression("blink").expect("blink");
    assert_eq!(blink.morph_binds.len(), 1);
    assert_eq!(blink.morph_binds[0].morph_index, 0);
    assert_eq!(blink.morph_binds[0].weight, 1.0);
    assert_eq!(
        avatar.meshes[0].morph_target_names[0],
        "blendShape16.vrc_blink"
    );
    // Skinned primitive data.
    let p = &avatar.meshes[0].primitives[0];
    assert_eq!(p.joints.len(), p.positions.len());
    for w in &p.weights {
        assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-5);
    }
    assert!(p.indices.iter().all(|&i| (i as usize) < p.positions.len()));
    assert_eq!(avatar.mesh_instances.len(), 1);
    assert_eq!(avatar.mesh_instances[0].skin, Some(0));
    // MToon converted from VRM 0.x: _ShadeToony 0.9, _ShadeShift 0 → toony 0.95.
    let mtoon = avatar.materials[0].mtoon.as_ref().expect("MToon");
    assert!((mtoon.shading_toony_factor - 0.95).abs() < 1e-6);
    // _ShadeColor r = 0.97 (gamma) → ((0.97 + 0.055) / 1.055)^2.4 = 0.93311 linear.
    assert!(
        (mtoon.shade_color_factor.x - 0.93311).abs() < 1e-4,
        "{}",
        mtoon.shade_color_factor
    );
    assert_eq!(avatar.images.len(), 1);
    let image = &avatar.images[0];
    assert_eq!(image.rgba8.len(), (image.width * image.height * 4) as usize);
    assert_eq!(image.color_space, pliant_avatar::material::ColorSpace::Srgb);
}

#[test]
fn vrm1_samples_load_with_their_bone_counts() {
    for (name, bones, expressions) in [
        ("VRMC_materials_mtoon_UV_Animation_Test.vrm", 53, 0),
        ("VRMC_vrm_expressions_isBinary_Overridden.vrm", 22, 2),
        ("debug_robot_vrm1.vrm", 53, 18),
    ] {
        let Some(avatar) = load("vrm1_samples", name) else {
            return;
        };
        let s = avatar.summary();
        assert_eq!(s.format, AvatarFormat::Vrm1, "{name}");
        assert_eq!(s.humanoid_bones, bones, "{name}");
        assert_eq!(s.skins, 0, "{name}");
        assert_eq!(s.joints, 0, "{name}");
        assert_eq!(
            s.expressions.len(),
            expressions,
            "{name}: {:?}",
            s.expressions
        );
        assert!(s.missing_required.is_empty(), "{name}");
        assert_eq!(
            s.meta.commercial_usage.as_deref(),
            Some("corporation"),
            "{name}"
        );
        // Permissive settings, except the pixiv samples forbid antisocial or hateful use.
        let expected_warnings = usize::from(name != "debug_robot_vrm1.vrm");
        assert_eq!(
            s.meta.license_warnings().len(),
            expected_warnings,
            "{name}: {:?}",
            s.meta.license_warnings()
        );
        assert!(
            avatar.rest_vertices_by_bone().iter().all(Vec::is_empty),
            "{name}: unskinned"
        );
    }
}

#[test]
fn mtoon_uv_animation_sample_has_three_mtoon_materials() {
    let Some(avatar) = load("mtoon_uv", "VRMC_materials_mtoon_UV_Animation_Test.vrm") else {
        return;
    };
    assert_eq!(avatar.summary().materials_mtoon, 3);
    let speeds: Vec<(f32, f32, f32)> = avatar
        .materials
        .iter()
        .map(|m| {
            let t = m.mtoon.as_ref().expect("MToon");
            (
                t.uv_animation_scroll_x_speed_factor,
                t.uv_animation_scroll_y_speed_factor,
                t.uv_animation_rotation_speed_factor,
            )
        })
        .collect();
    assert_eq!(
        speeds,
        vec![(1.0, 0.0, 0.0), (0.0, 1.0, 0.0), (0.0, 0.0, 1.0)]
    );
    assert!(avatar.materials.iter().all(|m| m.unlit && m.double_sided));
}

#[test]
fn is_binary_sample_has_happy_with_blend_override_and_binary_blink() {
    let Some(avatar) = load("is_binary", "VRMC_vrm_expressions_isBinary_Overridden.vrm") else {
        return;
    };
    let happy = avatar.expression("happy").expect("happy");
    assert_eq!(
        happy.override_blink,
        pliant_avatar::expression::ExpressionOverride::Blend
    );
    assert!(!happy.is_binary);
    assert_eq!(happy.texture_transform_binds.len(), 2);
    let blink = avatar.expression("blink").expect("blink");
    assert!(blink.is_binary);
    assert_eq!(blink.texture_transform_binds[0].offset.y, 0.875);
}

#[test]
fn debug_robot_has_all_53_bones_and_18_presets() {
    let Some(avatar) = load("debug_robot", "debug_robot_vrm1.vrm") else {
        return;
    };
    assert_eq!(avatar.humanoid.len(), 53);
    for bone in [
        HumanoidBone::LeftEye,
        HumanoidBone::RightToes,
        HumanoidBone::LeftThumbMetacarpal,
    ] {
        assert!(avatar.skeleton.has(bone), "{bone}");
    }
    assert!(avatar.expressions.iter().all(|e| e.is_preset));
    assert_eq!(avatar.meta.authors, vec!["@saturday06".to_string()]);
}

#[test]
fn fox_is_refused_for_having_no_humanoid() {
    let Some(path) = shared_file("fox", "models/Fox.glb") else {
        return;
    };
    let err = Avatar::load(&path).expect_err("a fox is not a humanoid");
    assert!(matches!(err, LoadError::NoHumanoid));
    assert!(err.to_string().contains("no humanoid bone map"), "{err}");
}

#[test]
fn every_shared_model_is_covered() {
    let Some(dir) = pliant_testkit::shared_dir() else {
        pliant_testkit::require(false, "every_shared_model", "../shared");
        return;
    };
    let mut files: Vec<String> = std::fs::read_dir(dir.join("models"))
        .expect("models folder")
        .filter_map(|e| e.ok()?.file_name().into_string().ok())
        .filter(|n| n.ends_with(".vrm") || n.ends_with(".glb") || n.ends_with(".gltf"))
        .collect();
    files.sort();
    for name in &files {
        let result = Avatar::load(&dir.join("models").join(name));
        match name.as_str() {
            "Fox.glb" | "CesiumMan.glb" => {
                assert!(matches!(result, Err(LoadError::NoHumanoid)), "{name}")
            }
            _ => {
                let avatar = result.unwrap_or_else(|e| panic!("{name}: {e}"));
                assert!(avatar.summary().humanoid_bones >= 15, "{name}");
            }
        }
    }
    assert!(files.len() >= 5, "{files:?}");
}
