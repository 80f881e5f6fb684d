//! The committed default avatar (`assets/default_avatar.vrm`) is exactly what the generator
//! makes, and the generator is deterministic.
//!
//! Refresh the file after changing the generator with
//! `UPDATE_ASSETS=1 cargo test -p pliant-avatar --test mannequin_asset`.

use pliant_avatar::mannequin::{DEFAULT_VRM, generate_default_vrm};

fn asset_path() -> std::path::PathBuf {
    pliant_testkit::workspace_root().join("assets/default_avatar.vrm")
}

#[test]
fn committed_default_avatar_matches_its_generator() {
    let generated = generate_default_vrm();
    if std::env::var("UPDATE_ASSETS").is_ok_and(|v| v == "1") {
        std::fs::write(asset_path(), &generated).expect("write assets/default_avatar.vrm");
        eprintln!(
            "wrote {} ({} bytes)",
            asset_path().display(),
            generated.len()
        );
        return;
    }
    let on_disk = std::fs::read(asset_path()).expect("read assets/default_avatar.vrm");
    let first_difference = generated.iter().zip(&on_disk).position(|(a, b)| a != b);
    assert!(
        generated == on_disk,
        "assets/default_avatar.vrm ({} bytes) differs from the generator's output ({} bytes; \
         first difference at byte {first_difference:?}). Refresh it with \
         `UPDATE_ASSETS=1 cargo test -p pliant-avatar --test mannequin_asset` and commit it.",
        on_disk.len(),
        generated.len(),
    );
    assert!(
        DEFAULT_VRM == on_disk.as_slice(),
        "DEFAULT_VRM is stale: rebuild the crate after refreshing the asset"
    );
}

#[test]
fn generator_is_deterministic_and_small() {
    let a = generate_default_vrm();
    let b = generate_default_vrm();
    assert!(a == b, "two runs gave different bytes");
    assert!(a.len() < 1_000_000, "{} bytes", a.len());
}
