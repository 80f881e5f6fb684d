//! The layering rule of the workspace, checked on every crate's manifest:
//! `avatar` ← `ik`, `sim`, `input`, `render` ← `app`. The middle crates never import each other,
//! and only the crates named here may use the heavy dependencies that define a layer.

use std::path::PathBuf;

fn manifest(crate_dir: &str) -> String {
    let path = workspace_root().join(crate_dir).join("Cargo.toml");
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()))
}

fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(PathBuf::from)
        .expect("tests/ sits below the workspace root")
}

/// Names of the `[dependencies]` (not dev-dependencies) of a manifest.
fn normal_dependencies(toml_text: &str) -> Vec<String> {
    let value: toml::Value = toml::from_str(toml_text).expect("manifest is valid TOML");
    value
        .get("dependencies")
        .and_then(|d| d.as_table())
        .map(|t| t.keys().cloned().collect())
        .unwrap_or_default()
}

#[test]
fn crates_depend_one_way() {
    let allowed: &[(&str, &[&str])] = &[
        ("avatar", &[]),
        ("ik", &["pliant-avatar"]),
        ("sim", &["pliant-avatar"]),
        ("input", &["pliant-avatar"]),
        ("render", &["pliant-avatar"]),
        (
            "eval",
            &["pliant-avatar", "pliant-ik", "pliant-sim", "pliant-render"],
        ),
    ];
    for (dir, pliant_deps) in allowed {
        let deps = normal_dependencies(&manifest(dir));
        for dep in deps.iter().filter(|d| d.starts_with("pliant-")) {
            assert!(
                pliant_deps.contains(&dep.as_str()),
                "{dir}/ depends on {dep}, which breaks avatar <- ik, sim, input, render <- app"
            );
        }
    }
}

#[test]
fn layer_defining_dependencies_stay_in_their_layer() {
    // (dependency, crates allowed to use it)
    let rules: &[(&str, &[&str])] = &[
        ("rapier3d", &["sim"]),
        ("wgpu", &["render", "app"]),
        ("eframe", &["app"]),
        ("egui", &["app"]),
        ("axum", &["app"]),
        ("rosc", &["input"]),
        ("hidapi", &["input"]),
    ];
    for dir in ["avatar", "ik", "sim", "input", "render", "eval", "app"] {
        let deps = normal_dependencies(&manifest(dir));
        for (dep, owners) in rules {
            if deps.iter().any(|d| d == dep) {
                assert!(owners.contains(&dir), "{dir}/ must not depend on {dep}");
            }
        }
    }
}
