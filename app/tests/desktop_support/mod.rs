//! Shared helpers for the tests that run the real `pliant` binary on a private Xvfb display:
//! starting Xvfb, finding windows by title with `xwininfo`, reading a window's size, and
//! killing what a test started however it ends.

#![allow(dead_code, reason = "each test file uses a different subset")]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// Kills a child we started when the test ends, however it ends.
pub struct Reaper(pub Child);

impl Drop for Reaper {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Whether `tool` is on PATH.
pub fn have(tool: &str) -> bool {
    Command::new("sh")
        .args(["-c", &format!("command -v {tool}")])
        .stdout(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn free_display() -> Option<u32> {
    (91..160).find(|n| {
        !Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
            && !Path::new(&format!("/tmp/.X{n}-lock")).exists()
    })
}

/// A private Xvfb server (killed on drop) and its display name.
pub struct Xvfb {
    _server: Reaper,
    /// `:N`.
    pub display: String,
}

impl Xvfb {
    /// Starts Xvfb with one screen of `size` (`WxH`) and waits for its socket. Tests of one
    /// binary run in parallel threads: one at a time picks a display number. Another test
    /// process (a second checkout's test run) may pick the same free number at the same
    /// moment; the X lock file names the server that won (`/tmp/.X{n}-lock` holds its pid),
    /// so a server that lost is killed and the next free number is tried.
    pub fn start(size: &str) -> Xvfb {
        static PICKING: std::sync::Mutex<()> = std::sync::Mutex::new(());
        let _one_at_a_time = PICKING
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner);
        for _attempt in 0..8 {
            let Some(n) = free_display() else {
                panic!("no free X display number");
            };
            if let Some(xvfb) = Self::try_display(n, size) {
                return xvfb;
            }
        }
        panic!("Xvfb could not take a display in 8 tries (other X servers starting too?)");
    }

    /// Xvfb on `:n`, once its socket is up and the display's lock names it; `None` if it
    /// exited or another server holds `:n`.
    fn try_display(n: u32, size: &str) -> Option<Xvfb> {
        let display = format!(":{n}");
        let mut server = Reaper(
            Command::new("Xvfb")
                .args([
                    display.as_str(),
                    "-screen",
                    "0",
                    &format!("{size}x24"),
                    "-nolisten",
                    "tcp",
                ])
                .stdout(Stdio::null())
                .stderr(Stdio::null())
                .spawn()
                .expect("Xvfb starts"),
        );
        let pid = server.0.id();
        let socket = PathBuf::from(format!("/tmp/.X11-unix/X{n}"));
        let lock = PathBuf::from(format!("/tmp/.X{n}-lock"));
        let deadline = Instant::now() + Duration::from_secs(15);
        loop {
            if server.0.try_wait().ok().flatten().is_some() {
                return None; // it exited: the display was taken
            }
            let owner = std::fs::read_to_string(&lock)
                .ok()
                .and_then(|text| text.trim().parse::<u32>().ok());
            match owner {
                Some(owner) if owner != pid => return None, // drop kills ours
                Some(_) if socket.exists() => {
                    return Some(Xvfb {
                        _server: server,
                        display,
                    });
                }
                _ => {}
            }
            assert!(Instant::now() < deadline, "Xvfb did not open {display}");
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}

/// `xwininfo -root -tree` of a display.
pub fn tree(display: &str) -> String {
    Command::new("xwininfo")
        .env("LC_ALL", "C.UTF-8")
        .args(["-display", display, "-root", "-tree"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).into_owned())
        .unwrap_or_default()
}

/// The window id of the first tree line naming `title` (exactly, in quotes). Non-ASCII
/// characters may be printed escaped, so only the ASCII words of the title are required,
/// in order, between the quotes.
pub fn window_id(tree: &str, title: &str) -> Option<String> {
    let words: Vec<&str> = title
        .split(|c: char| !c.is_ascii_alphanumeric())
        .filter(|w| !w.is_empty())
        .collect();
    tree.lines()
        .find(|line| {
            let Some(name) = line.split('"').nth(1) else {
                return false;
            };
            let found: Vec<&str> = name
                .split(|c: char| !c.is_ascii_alphanumeric())
                .filter(|w| !w.is_empty() && w.chars().all(|c| c.is_ascii_alphabetic()))
                .collect();
            found == words
        })
        .and_then(|line| line.split_whitespace().next())
        .map(str::to_owned)
}

/// A window's client size from `xwininfo -id` (`Width:` and `Height:` lines).
pub fn window_size(display: &str, id: &str) -> Option<(u32, u32)> {
    let out = Command::new("xwininfo")
        .args(["-display", display, "-id", id])
        .output()
        .ok()?;
    let text = String::from_utf8_lossy(&out.stdout);
    let field = |name: &str| -> Option<u32> {
        text.lines()
            .find_map(|l| l.trim().strip_prefix(name))
            .and_then(|v| v.trim().parse().ok())
    };
    Some((field("Width:")?, field("Height:")?))
}

/// Waits up to `limit` for both windows; `None` when they did not appear (the child's
/// exit, if it exited, is in the panic message of the caller's choice).
pub fn wait_for_windows(
    display: &str,
    app: &mut Reaper,
    limit: Duration,
) -> Result<(String, String), String> {
    let deadline = Instant::now() + limit;
    loop {
        if let Ok(Some(status)) = app.0.try_wait() {
            return Err(format!("pliant exited with {status}"));
        }
        let tree = tree(display);
        if let (Some(control), Some(stream)) = (
            window_id(&tree, pliant_app::gui::CONTROL_TITLE),
            window_id(&tree, pliant_app::gui::STREAM_TITLE),
        ) {
            return Ok((control, stream));
        }
        if Instant::now() > deadline {
            return Err(format!(
                "windows did not appear within {limit:?}; tree:\n{tree}"
            ));
        }
        std::thread::sleep(Duration::from_millis(200));
    }
}
