//! The real `pliant` binary on a private Xvfb display: the control window and the stream
//! window appear under their titles, and a screenshot of the stream window (`xwd`, parsed
//! here) shows the avatar on the chosen chroma background. Needs `Xvfb`, `xwininfo` and
//! `xwd` (Debian: `xvfb x11-utils x11-apps`) and a Vulkan adapter (lavapipe counts); skips
//! without them, fails under `PLIANT_REQUIRE_ALL=1`.

mod desktop_support;

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use desktop_support::{Reaper, Xvfb, have, tree, window_id};
use pliant_testkit::require;

const TEST: &str = "desktop_xvfb";
/// The chosen background: magenta, which nothing in the default avatar is.
const KEY: [u8; 3] = [255, 0, 255];

/// An `xwd` dump as RGB rows.
struct Shot {
    width: usize,
    height: usize,
    rgb: Vec<[u8; 3]>,
}

fn parse_xwd(bytes: &[u8]) -> Option<Shot> {
    let field = |i: usize| -> Option<u32> {
        let b = bytes.get(4 * i..4 * i + 4)?;
        Some(u32::from_be_bytes([b[0], b[1], b[2], b[3]]))
    };
    let header_size = field(0)? as usize;
    let (width, height) = (field(4)? as usize, field(5)? as usize);
    let byte_order = field(7)?;
    let bits_per_pixel = field(11)?;
    let bytes_per_line = field(12)? as usize;
    let masks = [field(14)?, field(15)?, field(16)?];
    let ncolors = field(19)? as usize;
    if bits_per_pixel != 32 {
        return None;
    }
    let data = bytes.get(header_size + 12 * ncolors..)?;
    let mut rgb = Vec::with_capacity(width * height);
    for y in 0..height {
        for x in 0..width {
            let at = y * bytes_per_line + 4 * x;
            let b = data.get(at..at + 4)?;
            let pixel = if byte_order == 0 {
                u32::from_le_bytes([b[0], b[1], b[2], b[3]])
            } else {
                u32::from_be_bytes([b[0], b[1], b[2], b[3]])
            };
            let channel = |mask: u32| ((pixel & mask) >> mask.trailing_zeros()) as u8;
            rgb.push([channel(masks[0]), channel(masks[1]), channel(masks[2])]);
        }
    }
    Some(Shot { width, height, rgb })
}

fn is_key(p: [u8; 3]) -> bool {
    p.iter().zip(KEY).all(|(a, b)| a.abs_diff(b) < 24)
}

#[test]
fn both_windows_appear_and_the_stream_shows_the_avatar_on_the_chroma_background() {
    let tools = ["Xvfb", "xwininfo", "xwd"].iter().all(|t| have(t));
    if !require(
        tools,
        TEST,
        "Xvfb, xwininfo and xwd (xvfb, x11-utils, x11-apps)",
    ) {
        return;
    }
    let gpu = pliant_render::GpuContext::headless().is_ok();
    if !require(gpu, TEST, "a Vulkan adapter (lavapipe counts)") {
        return;
    }
    let xvfb = Xvfb::start("1600x1000");
    let display = xvfb.display.clone();

    let dir = std::env::temp_dir().join(format!("pliant-desktop-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let settings = dir.join("settings.toml");
    std::fs::write(
        &settings,
        format!(
            "compare = false\n\n[stream]\nwidth = 480\nheight = 270\nopen_at_start = true\n\n\
             [stream.background]\nkind = \"chroma\"\nrgb = [{}, {}, {}]\n\n\
             [api]\nhttp_port = 0\ntits_port = 0\n",
            KEY[0], KEY[1], KEY[2]
        ),
    )
    .expect("settings");
    let log = dir.join("pliant.log");
    let mut app = Reaper(
        Command::new(env!("CARGO_BIN_EXE_pliant"))
            .env("DISPLAY", &display)
            .env_remove("WAYLAND_DISPLAY")
            .env("PLIANT_SETTINGS", settings.as_path())
            .stdout(Stdio::null())
            .stderr(std::fs::File::create(&log).expect("log file"))
            .spawn()
            .expect("pliant starts"),
    );

    let deadline = Instant::now() + Duration::from_secs(180);
    let (control, stream) = loop {
        if let Ok(Some(status)) = app.0.try_wait() {
            let stderr = std::fs::read_to_string(&log).unwrap_or_default();
            if stderr.contains("not built yet") {
                // The CLI does not start the GUI yet: that is the lead's wiring.
                require(
                    false,
                    TEST,
                    "a `pliant` binary whose no-argument run starts the GUI",
                );
                return;
            }
            panic!("pliant exited with {status}: {stderr}");
        }
        let tree = tree(&display);
        if let (Some(control), Some(stream)) = (
            window_id(&tree, "pliant"),
            window_id(&tree, pliant_app::gui::STREAM_TITLE),
        ) {
            break (control, stream);
        }
        assert!(
            Instant::now() < deadline,
            "windows did not appear; tree:\n{tree}\nlog:\n{}",
            std::fs::read_to_string(&log).unwrap_or_default()
        );
        std::thread::sleep(Duration::from_millis(250));
    };
    assert_ne!(control, stream);

    // Give the software renderer time for its first frames, then take the shot.
    let deadline = Instant::now() + Duration::from_secs(60);
    let shot = loop {
        std::thread::sleep(Duration::from_secs(2));
        let dump = Command::new("xwd")
            .args(["-display", &display, "-id", &stream, "-silent"])
            .output()
            .expect("xwd runs");
        let shot = parse_xwd(&dump.stdout).expect("an xwd image");
        let keyed = shot.rgb.iter().filter(|p| is_key(**p)).count();
        if keyed * 4 > shot.rgb.len() || Instant::now() > deadline {
            break shot;
        }
    };
    let out = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("desktop_stream.png");
    let mut png = image::RgbImage::new(shot.width as u32, shot.height as u32);
    for (i, p) in shot.rgb.iter().enumerate() {
        png.put_pixel(
            (i % shot.width) as u32,
            (i / shot.width) as u32,
            image::Rgb(*p),
        );
    }
    let _ = png.save(&out);
    eprintln!("stream window screenshot: {}", out.display());

    let keyed = shot.rgb.iter().filter(|p| is_key(**p)).count();
    assert!(
        keyed * 2 > shot.rgb.len(),
        "the chroma background fills most of the stream ({keyed} of {} px)",
        shot.rgb.len()
    );
    // The avatar: non-key pixels in the middle third of the picture.
    let (w, h) = (shot.width, shot.height);
    let avatar = (h / 6..5 * h / 6)
        .flat_map(|y| (w / 3..2 * w / 3).map(move |x| (x, y)))
        .filter(|&(x, y)| !is_key(shot.rgb[y * w + x]))
        .count();
    assert!(
        avatar > w * h / 100,
        "the avatar is in the middle ({avatar} px)"
    );
}
