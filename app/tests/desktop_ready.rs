//! "Ready for a stream", measured on the real `pliant` binary under Xvfb: with an empty
//! HOME both windows appear within 20 s and the stream window's client area is exactly the
//! output size in physical pixels (the default 1920×1080, and `--stream-size 1280x720` at
//! X11 scale factors 1 and 1.5 with `GDK_SCALE=2`); a settings file that does not parse
//! survives byte for byte as `settings.toml.bad-*` after a 20 s run. Needs `Xvfb` and
//! `xwininfo` (Debian: `xvfb x11-utils`) and a Vulkan adapter (lavapipe counts); skips
//! without them, fails under `PLIANT_REQUIRE_ALL=1`.

mod desktop_support;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use desktop_support::{Reaper, Xvfb, have, wait_for_windows, window_size};
use pliant_testkit::require;

/// The bound for both windows to appear.
const WINDOWS_WITHIN: Duration = Duration::from_secs(20);

fn resources(test: &str) -> bool {
    let tools = ["Xvfb", "xwininfo"].iter().all(|t| have(t));
    if !require(tools, test, "Xvfb and xwininfo (xvfb, x11-utils)") {
        return false;
    }
    let gpu = pliant_render::GpuContext::headless().is_ok();
    require(gpu, test, "a Vulkan adapter (lavapipe counts)")
}

fn empty_home(name: &str) -> PathBuf {
    let home = std::env::temp_dir().join(format!("pliant-home-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&home);
    std::fs::create_dir_all(&home).expect("home");
    home
}

/// Runs `pliant ARGS` with `home` as its whole world: no settings variable, no XDG
/// folders of the test runner's, any free API ports taken by other tests are its problem
/// (the API failing to bind is not fatal to the GUI).
fn pliant(display: &str, home: &Path, args: &[&str], env: &[(&str, &str)]) -> Reaper {
    let mut command = Command::new(env!("CARGO_BIN_EXE_pliant"));
    command
        .args(args)
        .env("DISPLAY", display)
        .env("HOME", home)
        .env_remove("WAYLAND_DISPLAY")
        .env_remove("PLIANT_SETTINGS")
        .env_remove("XDG_CONFIG_HOME")
        .env_remove("XDG_DATA_HOME")
        .env_remove("WINIT_X11_SCALE_FACTOR")
        .env_remove("GDK_SCALE")
        .stdout(Stdio::null())
        .stderr(std::fs::File::create(home.join("stderr.log")).expect("log"));
    for (k, v) in env {
        command.env(k, v);
    }
    Reaper(command.spawn().expect("pliant starts"))
}

/// Waits (bounded) until the stream window has `expected` size; the last size seen.
fn settle_size(display: &str, id: &str, expected: (u32, u32)) -> Option<(u32, u32)> {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let size = window_size(display, id);
        if size == Some(expected) || Instant::now() > deadline {
            return size;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}

/// One start: the flags, extra environment, and the stream window size expected.
type Run = (
    &'static [&'static str],
    &'static [(&'static str, &'static str)],
    (u32, u32),
);

fn stderr_of(home: &Path) -> String {
    std::fs::read_to_string(home.join("stderr.log")).unwrap_or_default()
}

#[test]
fn with_an_empty_home_both_windows_appear_and_the_stream_is_exactly_the_output_size() {
    let test = "desktop_ready_sizes";
    if !resources(test) {
        return;
    }
    let xvfb = Xvfb::start("2560x1600");
    let runs: [Run; 3] = [
        (&[], &[], (1920, 1080)),
        (
            &["--stream-size", "1280x720"],
            &[("GDK_SCALE", "2")],
            (1280, 720),
        ),
        (
            &["--stream-size", "1280x720"],
            &[("GDK_SCALE", "2"), ("WINIT_X11_SCALE_FACTOR", "1.5")],
            (1280, 720),
        ),
    ];
    for (i, (args, env, expected)) in runs.into_iter().enumerate() {
        let home = empty_home(&format!("size{i}"));
        let started = Instant::now();
        let mut app = pliant(&xvfb.display, &home, args, env);
        let (_, stream) = wait_for_windows(&xvfb.display, &mut app, WINDOWS_WITHIN)
            .unwrap_or_else(|e| panic!("{args:?} {env:?}: {e}\n{}", stderr_of(&home)));
        eprintln!(
            "{args:?} {env:?}: both windows after {:.1} s",
            started.elapsed().as_secs_f32()
        );
        let size = settle_size(&xvfb.display, &stream, expected);
        eprintln!("{args:?} {env:?}: stream window {size:?}");
        assert_eq!(
            size,
            Some(expected),
            "{args:?} {env:?}: the stream window's client area\n{}",
            stderr_of(&home)
        );
        drop(app);
        let _ = std::fs::remove_dir_all(&home);
    }
}

#[test]
fn a_settings_file_that_does_not_parse_survives_a_20_s_run_byte_for_byte() {
    let test = "desktop_ready_bad_settings";
    if !resources(test) {
        return;
    }
    let xvfb = Xvfb::start("1600x1000");
    let home = empty_home("badsettings");
    let folder = home.join(".config").join("pliant");
    std::fs::create_dir_all(&folder).expect("config folder");
    let garbage: &[u8] =
        b"[avatar]\npath = \"/home/me/My Avatar.vrm\"\n[stream\nwidth = 1920\n\xff\n";
    std::fs::write(folder.join("settings.toml"), garbage).expect("writes");
    let mut app = pliant(&xvfb.display, &home, &["--stream-size", "480x270"], &[]);
    let windows = wait_for_windows(&xvfb.display, &mut app, WINDOWS_WITHIN);
    assert!(windows.is_ok(), "{windows:?}\n{}", stderr_of(&home));
    std::thread::sleep(Duration::from_secs(20));
    assert!(
        app.0.try_wait().ok().flatten().is_none(),
        "still running after 20 s\n{}",
        stderr_of(&home)
    );
    drop(app);
    let kept: Vec<PathBuf> = std::fs::read_dir(&folder)
        .expect("lists")
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("settings.toml.bad-"))
        })
        .collect();
    assert_eq!(kept.len(), 1, "one kept copy in {}", folder.display());
    assert_eq!(std::fs::read(&kept[0]).expect("reads"), garbage);
    let stderr = stderr_of(&home);
    assert!(
        stderr.contains("settings.toml.bad-"),
        "logged where: {stderr}"
    );
    assert!(
        folder.join("pliant.log").exists(),
        "the log file beside the settings"
    );
    let _ = std::fs::remove_dir_all(&home);
}
