//! Golden-image comparison, the one place its tolerance lives.
//!
//! Tolerance: a pixel differs when any channel is off by more than [`CHANNEL_TOLERANCE`];
//! at most [`MAX_DIFFERING_FRACTION`] of the pixels may differ, and the mean absolute
//! channel difference over the image must stay under [`MAX_MEAN_DIFFERENCE`]. Set on
//! lavapipe (Mesa llvmpipe); the margins cover rasteriser and MSAA-resolve differences
//! between drivers along silhouette edges, not changes in shape or colour.
//!
//! `UPDATE_GOLDEN=1 cargo test -p pliant-render` rewrites the committed PNGs under
//! `render/tests/golden/`. On a mismatch the actual image and a diff image (differing pixels
//! red, the rest dimmed) are written next to the test binary's temp dir and named in the
//! panic message.

use std::path::PathBuf;

use image::{Rgba, RgbaImage};

/// Largest per-channel difference (0..255) that still counts as equal.
pub const CHANNEL_TOLERANCE: u8 = 12;
/// Largest fraction of differing pixels.
pub const MAX_DIFFERING_FRACTION: f64 = 0.004;
/// Largest mean absolute channel difference.
pub const MAX_MEAN_DIFFERENCE: f64 = 0.6;

/// Compares `actual` with `tests/golden/{name}.png`.
pub fn assert_golden(name: &str, actual: &RgbaImage) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/golden")
        .join(format!("{name}.png"));
    if std::env::var("UPDATE_GOLDEN").is_ok_and(|v| v == "1") {
        actual.save(&path).expect("write golden");
        eprintln!("updated golden {}", path.display());
        return;
    }
    let expected = match image::open(&path) {
        Ok(img) => img.to_rgba8(),
        Err(e) => panic!(
            "golden {} unreadable ({e}); run with UPDATE_GOLDEN=1 to create it",
            path.display()
        ),
    };
    let out_dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("golden");
    std::fs::create_dir_all(&out_dir).expect("diff dir");
    let actual_path = out_dir.join(format!("{name}.actual.png"));
    if expected.dimensions() != actual.dimensions() {
        actual.save(&actual_path).expect("write actual");
        panic!(
            "golden {name}: size {:?} differs from {:?}; actual at {}",
            actual.dimensions(),
            expected.dimensions(),
            actual_path.display()
        );
    }
    let (differing, mean) = compare(&expected, actual);
    let total = (actual.width() * actual.height()) as f64;
    let fraction = differing as f64 / total;
    if fraction > MAX_DIFFERING_FRACTION || mean > MAX_MEAN_DIFFERENCE {
        let diff_path = out_dir.join(format!("{name}.diff.png"));
        actual.save(&actual_path).expect("write actual");
        diff_image(&expected, actual)
            .save(&diff_path)
            .expect("write diff");
        panic!(
            "golden {name}: {differing} pixels ({:.3} %) differ by more than {CHANNEL_TOLERANCE}, mean difference {mean:.3} \
             (limits {:.3} %, {MAX_MEAN_DIFFERENCE}); actual {}, diff {}",
            fraction * 100.0,
            MAX_DIFFERING_FRACTION * 100.0,
            actual_path.display(),
            diff_path.display()
        );
    }
}

fn compare(expected: &RgbaImage, actual: &RgbaImage) -> (usize, f64) {
    let mut differing = 0;
    let mut sum = 0u64;
    for (e, a) in expected.pixels().zip(actual.pixels()) {
        let mut worst = 0u8;
        for c in 0..4 {
            let d = e[c].abs_diff(a[c]);
            worst = worst.max(d);
            sum += d as u64;
        }
        if worst > CHANNEL_TOLERANCE {
            differing += 1;
        }
    }
    (differing, sum as f64 / (expected.len() as f64))
}

fn diff_image(expected: &RgbaImage, actual: &RgbaImage) -> RgbaImage {
    RgbaImage::from_fn(actual.width(), actual.height(), |x, y| {
        let (e, a) = (expected.get_pixel(x, y), actual.get_pixel(x, y));
        let worst = (0..4).map(|c| e[c].abs_diff(a[c])).max().unwrap_or(0);
        if worst > CHANNEL_TOLERANCE {
            Rgba([255, 0, 0, 255])
        } else {
            let grey = ((a[0] as u32 + a[1] as u32 + a[2] as u32) / 12) as u8;
            Rgba([grey, grey, grey, 255])
        }
    })
}
