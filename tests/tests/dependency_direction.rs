//! The layering rule of the workspace, checked on every crate's manifest:
//! `avatar` ← `ik`, `sim`, `input`, `render` ← `scenes` ← `eval` ← `app`. The middle crates
//! never import each other, only the crates named here may use the heavy dependencies that
//! define a layer, and the app's runtime and GUI use the scenes crate, never the evaluations
//! (only the command line in `app/src/cli/` runs those).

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
        ("scenes", &["pliant-avatar", "pliant-ik", "pliant-sim"]),
        (
            "eval",
            &[
                "pliant-avatar",
                "pliant-ik",
                "pliant-sim",
                "pliant-input",
                "pliant-render",
                "pliant-scenes",
            ],
        ),
    ];
    for (dir, pliant_deps) in allowed {
        let deps = normal_dependencies(&manifest(dir));
        for dep in deps.iter().filter(|d| d.starts_with("pliant-")) {
            assert!(
                pliant_deps.contains(&dep.as_str()),
                "{dir}/ depends on {dep}, which breaks \
                 avatar <- ik, sim, input, render <- scenes <- eval <- app"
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
    for dir in [
        "avatar", "ik", "sim", "input", "render", "scenes", "eval", "app",
    ] {
        let deps = normal_dependencies(&manifest(dir));
        for (dep, owners) in rules {
            if deps.iter().any(|d| d == dep) {
                assert!(owners.contains(&dir), "{dir}/ must not depend on {dep}");
            }
        }
    }
}

/// Every `.rs` file below `dir`, sorted.
fn rust_files(dir: &std::path::Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut folders = vec![dir.to_path_buf()];
    while let Some(folder) = folders.pop() {
        let entries =
            std::fs::read_dir(&folder).unwrap_or_else(|e| panic!("read {}: {e}", folder.display()));
        for entry in entries {
            let path = entry.expect("directory entry").path();
            if path.is_dir() {
                folders.push(path);
            } else if path.extension().is_some_and(|e| e == "rs") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

#[test]
fn only_the_command_line_runs_the_evaluations() {
    let src = workspace_root().join("app").join("src");
    let cli = src.join("cli");
    let mut offenders = Vec::new();
    for file in rust_files(&src) {
        if file.starts_with(&cli) {
            continue;
        }
        let text = std::fs::read_to_string(&file)
            .unwrap_or_else(|e| panic!("read {}: {e}", file.display()));
        // Code paths only: a log filter may still name the crate's target in a string.
        if text.contains("pliant_eval::") || text.contains("use pliant_eval") {
            offenders.push(
                file.strip_prefix(&src)
                    .unwrap_or(&file)
                    .display()
                    .to_string(),
            );
        }
    }
    assert!(
        offenders.is_empty(),
        "app/src files outside cli/ use pliant_eval (the live scenes come from pliant_scenes): \
         {offenders:?}"
    );
    assert!(
        normal_dependencies(&manifest("app"))
            .iter()
            .any(|d| d == "pliant-scenes"),
        "the app plays the scenes through pliant-scenes"
    );
}
