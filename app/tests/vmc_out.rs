//! The VMC sender as a receiving app gets it. In process: the real runtime's output through
//! pliant's own receiver (bones, root, the expressions as VRM 0.x blendshapes after Apply,
//! every datagram within 1400 bytes). As a process: `pliant serve --headless --vmc-out`
//! received by python-osc, and the desktop app's "Send VMC" checkbox the same way. And the
//! one refusal: pliant does not send into its own VMC input.

mod api_support;

use std::io::{BufRead, BufReader};
use std::net::{SocketAddr, TcpListener, UdpSocket};
use std::path::PathBuf;
use std::process::{Child, Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use api_support::{headless, post_json, unlimited};
use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use pliant_app::gui::{GuiOptions, PliantApp};
use pliant_app::runtime::Command as RuntimeCommand;
use pliant_app::settings::Settings;
use pliant_avatar::{Avatar, mannequin};
use pliant_input::vmc::sender::PRESETS;
use pliant_input::vmc::unity_bones::unity_name;
use pliant_input::vmc::{DEFAULT_MAX_DATAGRAM, VmcReceiver, VmcReceiverConfig};
use pliant_testkit::{python, python_has, require};

/// The built-in avatar, as the server loads it.
fn default_avatar() -> Avatar {
    Avatar::from_slice(&mannequin::generate_default_vrm()).expect("the built-in avatar loads")
}

/// Forwards every datagram from `relay` to `to`, noting the count and the largest size.
struct Relay {
    stop: Arc<AtomicBool>,
    count: Arc<AtomicUsize>,
    largest: Arc<AtomicUsize>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Relay {
    fn start(relay: UdpSocket, to: SocketAddr) -> Relay {
        relay
            .set_read_timeout(Some(Duration::from_millis(50)))
            .expect("timeout");
        let stop = Arc::new(AtomicBool::new(false));
        let count = Arc::new(AtomicUsize::new(0));
        let largest = Arc::new(AtomicUsize::new(0));
        let thread = std::thread::Builder::new()
            .name("vmc-relay".into())
            .spawn({
                let (stop, count, largest) = (stop.clone(), count.clone(), largest.clone());
                move || {
                    let mut buffer = [0_u8; 65_536];
                    while !stop.load(Ordering::Relaxed) {
                        let Ok((len, _)) = relay.recv_from(&mut buffer) else {
                            continue;
                        };
                        count.fetch_add(1, Ordering::Relaxed);
                        largest.fetch_max(len, Ordering::Relaxed);
                        if let Some(datagram) = buffer.get(..len) {
                            let _ = relay.send_to(datagram, to);
                        }
                    }
                }
            })
            .expect("relay thread");
        Relay {
            stop,
            count,
            largest,
            thread: Some(thread),
        }
    }

    fn stop(mut self) -> (usize, usize) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
        (
            self.count.load(Ordering::Relaxed),
            self.largest.load(Ordering::Relaxed),
        )
    }
}

#[test]
fn the_runtime_sends_bones_root_and_expressions_to_pliants_own_receiver() {
    let receiver = VmcReceiver::start(VmcReceiverConfig {
        bind: SocketAddr::from(([127, 0, 0, 1], 0)),
        ..VmcReceiverConfig::default()
    })
    .expect("receiver binds");
    let relay_socket = UdpSocket::bind("127.0.0.1:0").expect("relay binds");
    let relay_addr = relay_socket.local_addr().expect("relay address");
    let relay = Relay::start(relay_socket, receiver.local_addr());
    let settings = Settings {
        api: unlimited(),
        vmc_out: relay_addr.to_string(),
        vmc_out_enabled: true,
        auto_blink: false,
        ..Settings::default()
    };
    let server = headless(settings);
    server
        .runtime()
        .send(RuntimeCommand::ToggleExpression(0, "happy".into()));

    let deadline = Instant::now() + Duration::from_secs(15);
    let joy = |r: &VmcReceiver| {
        r.frame()
            .and_then(|f| f.blendshapes.get("Joy").copied())
            .unwrap_or(0.0)
    };
    while joy(&receiver) < 1.0 && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(20));
    }
    let stats = server.runtime().snapshot().map(|s| s.stats.vmc_out.clone());
    server.shutdown();
    let (datagrams, largest) = relay.stop();

    assert_eq!(
        stats,
        Some(Some(relay_addr.to_string())),
        "the stats name the target"
    );
    assert!(datagrams >= 2, "{datagrams} datagrams");
    assert!(largest <= DEFAULT_MAX_DATAGRAM, "a {largest}-byte datagram");
    assert_eq!(receiver.counters().malformed, 0);
    let frame = receiver.frame().expect("frames arrived");
    assert_eq!(
        frame.blendshapes.get("Joy").copied(),
        Some(1.0),
        "happy as Joy, applied"
    );
    for (preset, _) in PRESETS {
        assert!(frame.blendshapes.contains_key(preset), "{preset} sent");
    }
    assert!(!frame.blendshapes.contains_key("happy"), "no VRM 1.0 names");
    let avatar = default_avatar();
    assert_eq!(
        receiver.with_state(|s| s.bones_seen()),
        avatar.skeleton.bones().count()
    );
    // The root is identity and the hips carry the avatar where it stands (feet on the floor).
    let body = frame.body.expect("a body");
    assert!(
        body.hips_position.y > 0.5 && body.hips_position.y < 1.5,
        "hips at {}",
        body.hips_position
    );
    assert!(
        receiver
            .with_state(|s| s.sender_time())
            .is_some_and(|t| t > 0.0)
    );
    receiver.stop();
}

fn free_tcp_port() -> u16 {
    let listener = TcpListener::bind("127.0.0.1:0").expect("a free port");
    listener.local_addr().expect("address").port()
}

fn free_udp_port() -> u16 {
    let socket = UdpSocket::bind("127.0.0.1:0").expect("a free port");
    socket.local_addr().expect("address").port()
}

/// A scratch settings file path (absent: the server starts from the defaults).
fn scratch_settings(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("pliant-vmc-out-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir.join("settings.toml")
}

/// Kills the child when dropped, so a failed assertion leaves no server behind.
struct Reap(Child);

impl Drop for Reap {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// A python-osc receiver on a free port, once it says it is ready; its report comes on
/// the returned lines once it has `--frames 20` frames showing Joy (or after 40 s).
fn python_peer() -> (
    u16,
    Reap,
    std::io::Lines<BufReader<std::process::ChildStdout>>,
) {
    let port = free_udp_port();
    let script = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/vmc_out_peer.py");
    let mut peer = Reap(
        Command::new(python())
            .arg(&script)
            .args(["--port", &port.to_string(), "--seconds", "40"])
            .args(["--frames", "20", "--want", "Joy"])
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("python runs"),
    );
    let mut lines = BufReader::new(peer.0.stdout.take().expect("peer stdout")).lines();
    let ready = lines.next().and_then(Result::ok);
    assert_eq!(ready.as_deref(), Some("ready"), "the peer binds {port}");

    (port, peer, lines)
}

/// Reads the peer's report and checks it: bones, root, every VRM 0.x preset with Joy at 1,
/// Apply after the values of every frame, datagrams python-osc parses within 1400 bytes.
fn check_peer_report(
    mut peer: Reap,
    lines: &mut std::io::Lines<BufReader<std::process::ChildStdout>>,
) {
    let report = lines.next().and_then(Result::ok).unwrap_or_default();
    let report: serde_json::Value = serde_json::from_str(&report).unwrap_or_else(|e| {
        let mut stderr = String::new();
        if let Some(mut err) = peer.0.stderr.take() {
            let _ = std::io::Read::read_to_string(&mut err, &mut stderr);
        }
        panic!("the peer's report ({e}): {report:?} {stderr}")
    });
    eprintln!("python-osc received: {report}");

    let number = |key: &str| report[key].as_u64().unwrap_or(0);
    assert!(number("datagrams") > 20, "{report}");
    assert_eq!(number("unparsed"), 0, "python-osc parses every datagram");
    assert!(
        number("max_datagram") as usize <= DEFAULT_MAX_DATAGRAM,
        "{report}"
    );
    let bones: Vec<&str> = report["bones"]
        .as_array()
        .map(|a| a.iter().filter_map(|b| b.as_str()).collect())
        .unwrap_or_default();
    let avatar = default_avatar();
    for bone in avatar.skeleton.bones() {
        assert!(
            bones.contains(&unity_name(bone)),
            "{bone} missing: {bones:?}"
        );
    }
    assert!(
        number("root") >= number("frames") && number("frames") > 0,
        "{report}"
    );
    assert_eq!(number("root_args"), 14, "Root/Pos in its 14-argument form");
    for (preset, _) in PRESETS {
        assert!(
            report["blend"].get(preset).is_some(),
            "{preset} missing: {report}"
        );
    }
    assert!(
        report["blend"]["Joy"].as_f64().unwrap_or(0.0) >= 0.99,
        "{report}"
    );
    assert!(report["blend"].get("happy").is_none(), "no VRM 1.0 names");
    // Every frame: the values, then one Apply.
    assert!(number("applies") >= number("frames") - 1, "{report}");
    assert!(
        number("frames_applied_after_values") + 1 >= number("frames"),
        "{report}"
    );
}

#[test]
fn serve_headless_vmc_out_reaches_a_python_osc_receiver() {
    let test = "serve_headless_vmc_out_reaches_a_python_osc_receiver";
    if !require(
        python_has("pythonosc"),
        test,
        "python3 with python-osc (a venv with python-osc; PLIANT_PYTHON names its python)",
    ) {
        return;
    }
    let (port, peer, mut lines) = python_peer();
    let http_port = free_tcp_port();
    let target = format!("127.0.0.1:{port}");
    let _server = Reap(
        Command::new(env!("CARGO_BIN_EXE_pliant"))
            .args(["serve", "--headless", "--http-port", &http_port.to_string()])
            .args(["--tits-port", "0", "--vmc-out", &target])
            .env("PLIANT_SETTINGS", scratch_settings("python"))
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("pliant serve runs"),
    );
    // Once the API answers, show "happy" for the rest of the test.
    let http = SocketAddr::from(([127, 0, 0, 1], http_port));
    let body = r#"{"expression": {"name": "happy", "weight": 1.0, "hold_s": 60}}"#;
    let deadline = Instant::now() + Duration::from_secs(30);
    while std::net::TcpStream::connect(http).is_err() && Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(100));
    }
    let response = post_json(http, "/api/avatars/0", body);
    assert_eq!(response.status, 202, "the control API took the expression");

    check_peer_report(peer, &mut lines);
}

#[test]
fn the_desktop_apps_send_vmc_checkbox_reaches_a_python_osc_receiver() {
    let test = "the_desktop_apps_send_vmc_checkbox_reaches_a_python_osc_receiver";
    if !require(
        python_has("pythonosc"),
        test,
        "python3 with python-osc (a venv with python-osc; PLIANT_PYTHON names its python)",
    ) {
        return;
    }
    let (port, peer, mut lines) = python_peer();
    let path = scratch_settings("gui");
    let settings = Settings {
        vmc_out: format!("127.0.0.1:{port}"),
        vmc_out_enabled: false,
        ..Settings::default()
    };
    settings.save(&path).expect("settings saved");
    let ctx = egui::Context::default();
    let options = GuiOptions {
        settings_path: Some(path),
        save_settings: false,
        api: false,
        stream_size: Some((192, 108)),
        stream_window: Some(false),
        ..GuiOptions::default()
    };
    let app = PliantApp::with_context(&ctx, None, options).expect("the app starts");
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut PliantApp| app.control_ui(ui), app);
    harness.step();
    harness.get_by_label("Output").click();
    harness.step();
    harness.get_by_label("Send VMC").click();
    harness.step();
    harness
        .state()
        .runtime()
        .send(RuntimeCommand::ToggleExpression(0, "happy".into()));
    // Keep the UI running while the peer listens (the sim runs on its own thread).
    let reader = std::thread::Builder::new()
        .name("peer report".into())
        .spawn(move || {
            check_peer_report(peer, &mut lines);
        })
        .expect("thread starts");
    while !reader.is_finished() {
        harness.step();
        std::thread::sleep(Duration::from_millis(20));
    }
    if let Err(panic) = reader.join() {
        std::panic::resume_unwind(panic);
    }
}

#[test]
fn serve_refuses_to_send_into_its_own_vmc_input() {
    let port = free_udp_port();
    let output = Command::new(env!("CARGO_BIN_EXE_pliant"))
        .args([
            "serve",
            "--headless",
            "--http-port",
            "0",
            "--tits-port",
            "0",
        ])
        .args(["--vmc-port", &port.to_string()])
        .args(["--vmc-out", &format!("127.0.0.1:{port}")])
        .env("PLIANT_SETTINGS", scratch_settings("own-input"))
        .output()
        .expect("pliant serve runs");
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(!output.status.success(), "{stderr}");
    assert!(
        stderr.contains("own VMC input") && stderr.contains(&port.to_string()),
        "{stderr}"
    );
}
