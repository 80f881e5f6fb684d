//! `pliant render --camera full|upper|face` on the big-headed mannequin (the 2.4× head
//! variant, like a chibi or voxel-style VRM): the whole head stays in the shot, so the top
//! rows of every picture are background, and closer framings show the head larger. Also
//! `RUST_LOG=info pliant serve --headless` prints log lines. Needs a GPU adapter for the
//! renders (lavapipe counts); skips without one, fails under `PLIANT_REQUIRE_ALL=1`.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use pliant_avatar::mannequin::{self, Variant};
use pliant_testkit::require;

const KEY: image::Rgba<u8> = image::Rgba([0, 255, 0, 255]);

fn is_key(p: &image::Rgba<u8>) -> bool {
    p[0] < 40 && p[1] > 215 && p[2] < 40
}

#[test]
fn every_camera_keeps_the_big_head_whole() {
    let gpu = pliant_render::GpuContext::headless().is_ok();
    if !require(gpu, "cli_render_camera", "a GPU adapter (lavapipe counts)") {
        return;
    }
    let dir = std::env::temp_dir().join(format!("pliant-cli-camera-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let avatar = dir.join("big-head.vrm");
    std::fs::write(
        &avatar,
        mannequin::generate_vrm(&Variant::default_avatar().with_head_scale(2.4)),
    )
    .expect("writes the variant");
    let mut drawn = Vec::new();
    for camera in ["full", "upper", "face"] {
        let out = dir.join(format!("{camera}.png"));
        let status = Command::new(env!("CARGO_BIN_EXE_pliant"))
            .args(["render", "--avatar"])
            .arg(&avatar)
            .args([
                "--camera",
                camera,
                "--size",
                "480x270",
                "--background",
                "#00FF00",
            ])
            .arg("--out")
            .arg(&out)
            .status()
            .expect("pliant runs");
        assert!(status.success(), "{camera}: {status}");
        let image = image::open(&out).expect("a PNG").to_rgba8();
        assert_eq!(image.get_pixel(0, 0), &KEY);
        let top = (0..image.height())
            .find(|&y| (0..image.width()).any(|x| !is_key(image.get_pixel(x, y))))
            .expect("the avatar is drawn");
        eprintln!(
            "--camera {camera}: first drawn row {top} of {}",
            image.height()
        );
        assert!(
            top >= 3,
            "--camera {camera}: the head reaches row {top}: cut"
        );
        drawn.push(image.pixels().filter(|p| !is_key(p)).count());
    }
    // Closer shots fill more of the picture.
    assert!(drawn[0] < drawn[1] && drawn[1] < drawn[2], "{drawn:?}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn rust_log_info_makes_the_headless_server_log() {
    let dir = std::env::temp_dir().join(format!("pliant-serve-log-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut child = Command::new(env!("CARGO_BIN_EXE_pliant"))
        .args([
            "serve",
            "--headless",
            "--http-port",
            "0",
            "--tits-port",
            "0",
        ])
        .env("RUST_LOG", "info")
        .env("PLIANT_SETTINGS", dir.join("settings.toml"))
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("pliant runs");
    let stderr = child.stderr.take().expect("stderr");
    let lines = std::thread::Builder::new()
        .name("stderr reader".into())
        .spawn(move || {
            use std::io::BufRead;
            let mut found = Vec::new();
            for line in std::io::BufReader::new(stderr)
                .lines()
                .map_while(Result::ok)
            {
                found.push(line);
            }
            found
        })
        .expect("reader");
    let deadline = Instant::now() + Duration::from_secs(8);
    while Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(200));
    }
    let _ = child.kill();
    let _ = child.wait();
    let lines = lines.join().expect("reader ends");
    assert!(
        lines
            .iter()
            .any(|l| l.contains(" INFO ") && l.contains("gift API on http://")),
        "an INFO line from tracing: {lines:#?}"
    );
    // The same lines went to the log file beside the settings.
    let file = std::fs::read_to_string(dir.join("pliant.log")).unwrap_or_default();
    assert!(file.contains("gift API on http://"), "log file: {file:?}");
    let _ = std::fs::remove_dir_all(&dir);
}
