//! Two-PC collab, end to end: a host and a guest `pliant serve --headless` run as two
//! processes on loopback, linked through a UDP shim that delays every datagram by 25 ms each
//! way (50 ms round trip) and drops 2 % of them. Each process's performer comes in over VMC
//! from this test. The performers stand side by side with their arms down, then raise the
//! facing arms into a high five: the host must register the contact, and the guest's
//! `/api/state` (built from what the host sent back) must show both avatars, the touch and
//! the touched avatar pushed away from its tracked pose, with a round trip of 45–60 ms.

mod api_support;

use std::collections::VecDeque;
use std::net::{SocketAddr, UdpSocket};
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, AtomicU8, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use api_support::read_response;
use glam::Quat;
use pliant_avatar::{HumanoidBone, Pose, Skeleton};
use pliant_input::vmc::VmcSender;
use serde_json::Value;

/// One-way delay of the shim.
const ONE_WAY: Duration = Duration::from_millis(25);
/// Fraction of datagrams the shim drops, each way.
const DROP: f64 = 0.02;
/// Longest wait for either process to come up and link.
const START_LIMIT: Duration = Duration::from_secs(60);

/// A UDP relay between a guest and a host that delays and drops datagrams.
struct Shim {
    addr: SocketAddr,
    stop: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
}

impl Shim {
    fn start(host: SocketAddr) -> Shim {
        let guest_side = UdpSocket::bind("127.0.0.1:0").expect("shim binds");
        let host_side = UdpSocket::bind("127.0.0.1:0").expect("shim binds");
        for s in [&guest_side, &host_side] {
            s.set_read_timeout(Some(Duration::from_millis(20)))
                .expect("timeout");
        }
        let addr = guest_side.local_addr().expect("bound");
        let guest_side = Arc::new(guest_side);
        let host_side = Arc::new(host_side);
        let guest_addr: Arc<Mutex<Option<SocketAddr>>> = Arc::default();
        let stop = Arc::new(AtomicBool::new(false));
        let mut threads = Vec::new();
        // Guest → host.
        threads.extend(relay(
            [Arc::clone(&guest_side), Arc::clone(&host_side)],
            Arc::clone(&guest_addr),
            Direction::ToHost(host),
            Arc::clone(&stop),
            0x5eed,
        ));
        // Host → guest.
        threads.extend(relay(
            [host_side, guest_side],
            Arc::clone(&guest_addr),
            Direction::ToGuest,
            Arc::clone(&stop),
            0xbeef,
        ));
        Shim {
            addr,
            stop,
            threads,
        }
    }
}

impl Drop for Shim {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        for t in self.threads.drain(..) {
            let _ = t.join();
        }
    }
}

/// Where a relay sends.
#[derive(Clone, Copy)]
enum Direction {
    /// To the host, at this address (the guest's address is learnt on the way).
    ToHost(SocketAddr),
    /// Back to the guest's last address.
    ToGuest,
}

/// Datagrams waiting for their delay, in arrival order.
type Delayed = Arc<Mutex<VecDeque<(Instant, Vec<u8>)>>>;

/// One direction: a reader that drops some datagrams and stamps the rest, and a writer that
/// sends each one when its delay is up. `[from, out]`: the socket it reads, the one it sends
/// from.
fn relay(
    [from, out]: [Arc<UdpSocket>; 2],
    guest_addr: Arc<Mutex<Option<SocketAddr>>>,
    direction: Direction,
    stop: Arc<AtomicBool>,
    seed: u64,
) -> Vec<JoinHandle<()>> {
    let queue: Delayed = Arc::default();
    let reader = {
        let queue = Arc::clone(&queue);
        let stop = Arc::clone(&stop);
        let guest_addr = Arc::clone(&guest_addr);
        named("shim reader", move || {
            let mut rng = fastrand::Rng::with_seed(seed);
            let mut buffer = vec![0_u8; 65_536];
            while !stop.load(Ordering::Relaxed) {
                let Ok((n, src)) = from.recv_from(&mut buffer) else {
                    continue;
                };
                if matches!(direction, Direction::ToHost(_)) {
                    *guest_addr.lock().expect("lock") = Some(src);
                }
                if rng.f64() < DROP {
                    continue;
                }
                let due = Instant::now() + ONE_WAY;
                queue
                    .lock()
                    .expect("lock")
                    .push_back((due, buffer[..n].to_vec()));
            }
        })
    };
    let writer = named("shim writer", move || {
        while !stop.load(Ordering::Relaxed) {
            let next = queue.lock().expect("lock").pop_front();
            let Some((due, bytes)) = next else {
                std::thread::sleep(Duration::from_millis(1));
                continue;
            };
            let now = Instant::now();
            if due > now {
                std::thread::sleep(due - now);
            }
            let target = match direction {
                Direction::ToHost(host) => Some(host),
                Direction::ToGuest => *guest_addr.lock().expect("lock"),
            };
            if let Some(target) = target {
                let _ = out.send_to(&bytes, target);
            }
        }
    });
    vec![reader, writer]
}

fn named(name: &str, f: impl FnOnce() + Send + 'static) -> JoinHandle<()> {
    std::thread::Builder::new()
        .name(name.into())
        .spawn(f)
        .expect("thread starts")
}

fn free_udp_port() -> u16 {
    UdpSocket::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

fn free_tcp_port() -> u16 {
    std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|s| s.local_addr())
        .map(|a| a.port())
        .expect("a free port")
}

/// A `pliant serve --headless` child, killed when dropped.
struct Serve {
    child: Child,
    http: SocketAddr,
    dir: std::path::PathBuf,
}

impl Serve {
    fn start(name: &str, vmc_port: u16, collab: &[&str]) -> Serve {
        let dir = std::env::temp_dir().join(format!("pliant-collab-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("temp dir");
        let http_port = free_tcp_port();
        let child = Command::new(env!("CARGO_BIN_EXE_pliant"))
            .args(["serve", "--headless", "--tits-port", "0"])
            .args(["--http-port", &http_port.to_string()])
            .args(["--vmc-port", &vmc_port.to_string()])
            .args(collab)
            .env("PLIANT_SETTINGS", dir.join("settings.toml"))
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .expect("pliant runs");
        Serve {
            child,
            http: SocketAddr::from(([127, 0, 0, 1], http_port)),
            dir,
        }
    }

    /// `/api/state`, once it answers.
    fn state(&self) -> Option<Value> {
        use std::io::Write as _;
        let mut stream =
            std::net::TcpStream::connect_timeout(&self.http, Duration::from_secs(1)).ok()?;
        stream.set_read_timeout(Some(Duration::from_secs(5))).ok()?;
        let request = "GET /api/state HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n";
        stream.write_all(request.as_bytes()).ok()?;
        let response = read_response(&mut std::io::BufReader::new(stream)).ok()?;
        (response.status == 200).then(|| response.json())
    }
}

impl Drop for Serve {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

/// The performers' poses: arms down, or the arm facing the partner raised to meet it.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Phase {
    ArmsDown = 0,
    HighFive = 1,
    Done = 2,
}

/// A pose with both upper arms lowered from the T-pose, and the arm `raised` blended by
/// `lift` (0..1) from lowered to `up` rad above the T-pose.
fn arms_pose(skeleton: &Skeleton, raised: HumanoidBone, lift: f32, up: f32) -> Pose {
    let mut pose = skeleton.rest_pose();
    let down = 1.2;
    let angle = |side: f32| side * (-down + lift * (up + down));
    let (left, right) = match raised {
        HumanoidBone::LeftUpperArm => (angle(1.0), down),
        _ => (-down, angle(-1.0)),
    };
    pose.set_rotation(HumanoidBone::LeftUpperArm, Quat::from_rotation_z(left));
    pose.set_rotation(HumanoidBone::RightUpperArm, Quat::from_rotation_z(right));
    pose
}

/// The lift (rad above the T-pose) at which the raised hand reaches `reach_m` sideways from
/// the avatar's centre: the highest high five whose hands still meet.
fn lift_for_reach(skeleton: &Skeleton, reach_m: f32) -> f32 {
    let mut best = 0.0;
    for step in 0..140 {
        let up = step as f32 * 0.01;
        let pose = arms_pose(skeleton, HumanoidBone::LeftUpperArm, 1.0, up);
        let world = skeleton.world_transforms(&pose);
        let hand = world[HumanoidBone::LeftHand.index()].translation;
        if hand.x - pose.hips_position.x >= reach_m {
            best = up;
        }
    }
    best
}

fn number(v: &Value, path: &[&str]) -> Option<f64> {
    let mut v = v;
    for key in path {
        v = v.get(*key)?;
    }
    v.as_f64()
}

#[test]
fn a_high_five_over_a_lossy_link_registers_on_the_host_and_shows_on_the_guest() {
    let skeleton = pliant_avatar::Avatar::builtin_default()
        .expect("the built-in avatar")
        .skeleton;
    // The stage puts the two performers 1.1 m apart; each hand reaches 6 cm past the middle.
    let up = lift_for_reach(&skeleton, 0.55 + 0.06);
    assert!(
        up > 0.1,
        "the built-in arm cannot reach the middle raised ({up})"
    );

    let collab_port = free_udp_port();
    let host_addr = SocketAddr::from(([127, 0, 0, 1], collab_port));
    let shim = Shim::start(host_addr);
    let (host_vmc, guest_vmc) = (free_udp_port(), free_udp_port());
    let host = Serve::start(
        "host",
        host_vmc,
        &["--collab-host", &collab_port.to_string()],
    );
    let guest = Serve::start(
        "guest",
        guest_vmc,
        &["--collab-join", &shim.addr.to_string()],
    );

    // The performers: the host's stands on the left (slot 0) and raises its left arm, the
    // guest's on the right (slot 1) and raises its right arm.
    let phase = Arc::new(AtomicU8::new(Phase::ArmsDown as u8));
    let feeder = {
        let phase = Arc::clone(&phase);
        let skeleton = skeleton.clone();
        named("vmc performers", move || {
            let to_host =
                VmcSender::new(("127.0.0.1", host_vmc), skeleton.clone()).expect("sender");
            let to_guest =
                VmcSender::new(("127.0.0.1", guest_vmc), skeleton.clone()).expect("sender");
            let started = Instant::now();
            let mut raised_at = None;
            loop {
                let p = phase.load(Ordering::Relaxed);
                if p == Phase::Done as u8 {
                    break;
                }
                // A performer's arm takes most of a second to come up.
                let lift = if p == Phase::HighFive as u8 {
                    let since = *raised_at.get_or_insert_with(Instant::now);
                    (since.elapsed().as_secs_f32() / 0.8).min(1.0)
                } else {
                    0.0
                };
                let host_pose = arms_pose(&skeleton, HumanoidBone::LeftUpperArm, lift, up);
                let guest_pose = arms_pose(&skeleton, HumanoidBone::RightUpperArm, lift, up);
                let t = started.elapsed().as_secs_f32();
                let _ = to_host.send_pose(&host_pose, t);
                let _ = to_guest.send_pose(&guest_pose, t);
                std::thread::sleep(Duration::from_millis(16));
            }
        })
    };

    // Both up, linked, the guest's avatar on the host's stage, nobody touching yet.
    let started = Instant::now();
    let linked = |s: &Value| {
        s["collab"]["connected"].as_bool() == Some(true)
            && s["avatars"].as_array().is_some_and(|a| a.len() == 2)
    };
    let (mut host_state, mut guest_state) = (Value::Null, Value::Null);
    while started.elapsed() < START_LIMIT {
        host_state = host.state().unwrap_or(Value::Null);
        guest_state = guest.state().unwrap_or(Value::Null);
        if linked(&host_state) && linked(&guest_state) {
            break;
        }
        std::thread::sleep(Duration::from_millis(200));
    }
    assert!(linked(&host_state), "host never linked: {host_state}");
    assert!(linked(&guest_state), "guest never linked: {guest_state}");
    assert_eq!(host_state["collab"]["role"], "host");
    assert_eq!(guest_state["collab"]["role"], "guest");
    // Let the arms settle down, then check nobody touches.
    std::thread::sleep(Duration::from_secs(2));
    let host_state = host.state().expect("host state");
    for avatar in host_state["avatars"].as_array().expect("avatars") {
        assert_eq!(
            avatar["touching"],
            serde_json::json!([]),
            "arms down must not touch: {host_state}"
        );
    }

    // The high five.
    phase.store(Phase::HighFive as u8, Ordering::Relaxed);
    let raised = Instant::now();
    let mut host_touched = false;
    let mut guest_touched = false;
    let mut guest_displaced: f64 = 0.0;
    let (mut rtts, mut losses) = (Vec::new(), Vec::new());
    while raised.elapsed() < Duration::from_secs(6) {
        if let Some(s) = host.state() {
            host_touched |= s["avatars"][0]["touching"] == serde_json::json!([1]);
            rtts.extend(number(&s, &["collab", "rtt_ms"]).map(|r| ("host", r)));
            losses.extend(number(&s, &["collab", "loss"]).map(|r| ("host", r)));
        }
        if let Some(s) = guest.state() {
            let avatars = s["avatars"].as_array().cloned().unwrap_or_default();
            for a in &avatars {
                if a["touching"].as_array().is_some_and(|t| !t.is_empty()) {
                    guest_touched = true;
                    guest_displaced =
                        guest_displaced.max(a["displacement_m"].as_f64().unwrap_or(0.0));
                }
            }
            rtts.extend(number(&s, &["collab", "rtt_ms"]).map(|r| ("guest", r)));
            losses.extend(number(&s, &["collab", "loss"]).map(|r| ("guest", r)));
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    phase.store(Phase::Done as u8, Ordering::Relaxed);
    let _ = feeder.join();
    let last_rtt = |who: &str| rtts.iter().rev().find(|(w, _)| *w == who).map(|r| r.1);
    let last_loss = |who: &str| losses.iter().rev().find(|(w, _)| *w == who).map(|r| r.1);
    eprintln!(
        "collab through the shim: host rtt {:?} ms loss {:?}, guest rtt {:?} ms loss {:?}; \
         host saw the touch: {host_touched}; guest saw it: {guest_touched}, \
         largest displacement on the guest {guest_displaced:.3} m",
        last_rtt("host"),
        last_loss("host"),
        last_rtt("guest"),
        last_loss("guest"),
    );
    assert!(host_touched, "the host never registered the high five");
    assert!(guest_touched, "the guest's state never showed the touch");
    assert!(
        guest_displaced > 0.02,
        "the touched avatar is not displaced on the guest ({guest_displaced} m)"
    );
    for who in ["host", "guest"] {
        let rtt = last_rtt(who).expect("an rtt");
        assert!((45.0..=60.0).contains(&rtt), "{who} rtt {rtt} ms");
        let loss = last_loss(who).expect("a loss");
        assert!(loss < 0.08, "{who} loss {loss}");
    }
    drop(guest);
    drop(host);
    drop(shim);
}
