//! Helpers for tests across the workspace that need resources a machine may lack: the
//! `../shared` folder of test files (models, motion capture) beside the checkout, a GPU
//! adapter, an X display. Used only as a dev-dependency: no library links it.
//!
//! Such a test calls [`require`]; when the resource is absent it prints a `SKIPPED:` line and
//! returns `false` so the test can return early, unless the environment variable
//! `PLIANT_REQUIRE_ALL=1` is set (CI sets it), in which case a missing resource fails the
//! test instead: CI must not pass by skipping.

use std::path::PathBuf;

/// The environment variable that turns skips into failures.
pub const REQUIRE_ALL_VAR: &str = "PLIANT_REQUIRE_ALL";

/// Whether skipping is forbidden in this run (`PLIANT_REQUIRE_ALL=1`).
pub fn skipping_forbidden() -> bool {
    std::env::var(REQUIRE_ALL_VAR).is_ok_and(|v| v == "1")
}

/// Decides what a test does when `resource` is unavailable.
///
/// Returns `true` if the resource is there. Otherwise prints why the test is skipped and
/// returns `false`, or panics when [`skipping_forbidden`].
pub fn require(available: bool, test: &str, resource: &str) -> bool {
    if available {
        return true;
    }
    if skipping_forbidden() {
        panic!(
            "{test}: needs {resource}, which is missing, and {REQUIRE_ALL_VAR}=1 forbids skipping"
        );
    }
    eprintln!("SKIPPED: {test} needs {resource}");
    false
}

/// The environment variable naming the Python the tests run their peers with.
pub const PYTHON_VAR: &str = "PLIANT_PYTHON";

/// The Python for test peers: `$PLIANT_PYTHON` (`.ci/run` points it at its virtual
/// environment, since Debian's system Python refuses `pip install`), else `python3`.
pub fn python() -> std::ffi::OsString {
    std::env::var_os(PYTHON_VAR)
        .filter(|p| !p.is_empty())
        .unwrap_or_else(|| "python3".into())
}

/// Whether [`python`] runs and can import `module` (`"pythonosc"`).
pub fn python_has(module: &str) -> bool {
    std::process::Command::new(python())
        .args(["-c", &format!("import {module}")])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// The project's `../shared` folder (test models, mocap), found from the workspace root.
pub fn shared_dir() -> Option<PathBuf> {
    let root = workspace_root();
    let shared = root.parent()?.join("shared");
    shared.is_dir().then_some(shared)
}

/// A file under `../shared` (e.g. `"models/Fox.glb"`), or `None` with the skip/fail
/// behaviour of [`require`] if the folder or the file is missing.
pub fn shared_file(test: &str, relative: &str) -> Option<PathBuf> {
    let path = shared_dir().map(|d| d.join(relative));
    let found = path.as_ref().is_some_and(|p| p.is_file());
    require(found, test, &format!("../shared/{relative}")).then_some(path?)
}

/// The workspace root (the folder holding the top-level `Cargo.toml`).
pub fn workspace_root() -> PathBuf {
    // This crate sits one level below the root.
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// Packs glTF JSON and a binary chunk into a GLB container (both padded to 4 bytes), for
/// tests that build or alter files.
pub fn glb_from_parts(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    let mut text = serde_json::to_vec(json).unwrap_or_default();
    while !text.len().is_multiple_of(4) {
        text.push(b' ');
    }
    let mut bin = bin.to_vec();
    while !bin.len().is_multiple_of(4) {
        bin.push(0);
    }
    let total = 12 + 8 + text.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((text.len() as u32).to_le_bytes());
    out.extend(0x4E4F_534Au32.to_le_bytes());
    out.extend(text);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(0x004E_4942u32.to_le_bytes());
    out.extend(bin);
    out
}
