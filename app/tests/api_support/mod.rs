//! Shared helpers for the gift API tests: a stand-in runtime ("fake sim") that drains
//! commands at a fixed tick and publishes state, and a tiny blocking HTTP/1.1 client over
//! real loopback sockets; WebSocket helpers in [`ws`]. Every loop here is bounded in time.

#![allow(dead_code, reason = "each test file uses a different subset")]

use std::io::{BufRead, BufReader, Write};
use std::net::{SocketAddr, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use pliant_app::api::{
    ApiCommand, ApiConfig, ApiHandles, ApiServer, ApiState, AvatarStatus, DEFAULT_COMMAND_QUEUE,
    GiftCatalogue, HitPublisher, RuntimeEnd, SharedCatalogue,
};
use pliant_app::runtime::{HeadlessServer, ServeOptions};
use pliant_app::settings::Settings;
use serde_json::Value;

pub mod ws;

/// The longest any fake sim runs, whatever the test does.
const SIM_MAX_RUN: Duration = Duration::from_secs(120);

/// What the fake sim saw over its life.
#[derive(Debug, Clone, Default)]
pub struct SimReport {
    /// Ticks run.
    pub ticks: u64,
    /// Longest time between two consecutive ticks.
    pub max_gap: Duration,
    /// Most objects alive at once.
    pub max_objects: u32,
    /// Gifts received in all.
    pub gifts_received: u64,
}

/// A stand-in for the runtime: every `period` it drains all commands, spawns their gifts
/// at once (objects never despawn, so the cap binds), applies `Clear`, and publishes state.
pub struct FakeSim {
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<SimReport>>,
    /// Every command received, in order.
    pub commands: Arc<Mutex<Vec<ApiCommand>>>,
    /// Live object count, as last published.
    pub objects: Arc<Mutex<u32>>,
    /// Publishes hit events as the runtime would.
    pub hits: HitPublisher,
}

impl FakeSim {
    /// Starts the fake sim thread on `runtime` with object cap `cap`.
    pub fn start(mut runtime: RuntimeEnd, cap: u32, period: Duration) -> FakeSim {
        let stop = Arc::new(AtomicBool::new(false));
        let commands = Arc::new(Mutex::new(Vec::new()));
        let objects = Arc::new(Mutex::new(0u32));
        let hits = runtime.hit_publisher();
        let state = move |objects: u32| ApiState {
            objects,
            queued: 0,
            object_cap: cap,
            latency_ms: 12.5,
            avatars: vec![AvatarStatus {
                name: "test-avatar".into(),
                method: "PLIANT".into(),
                k_stiff: 0.6,
                ..AvatarStatus::default()
            }],
            sim_rate_hz: 1.0 / period.as_secs_f32(),
            ..ApiState::default()
        };
        runtime.publish_state(state(0));
        let thread = {
            let stop = Arc::clone(&stop);
            let commands = Arc::clone(&commands);
            let shared_objects = Arc::clone(&objects);
            std::thread::Builder::new()
                .name("fake-sim".into())
                .spawn(move || {
                    let mut report = SimReport::default();
                    let started = Instant::now();
                    let mut last_tick = Instant::now();
                    let mut live = 0u32;
                    while !stop.load(Ordering::Relaxed) && started.elapsed() < SIM_MAX_RUN {
                        while let Some(command) = runtime.try_next_command() {
                            report.gifts_received += command.gift_count();
                            match &command {
                                ApiCommand::Clear => live = 0,
                                other => live += other.gift_count() as u32,
                            }
                            commands.lock().expect("lock").push(command);
                        }
                        report.max_objects = report.max_objects.max(live);
                        runtime.publish_state(state(live));
                        *shared_objects.lock().expect("lock") = live;
                        std::thread::sleep(period);
                        let now = Instant::now();
                        report.max_gap = report.max_gap.max(now - last_tick);
                        last_tick = now;
                        report.ticks += 1;
                    }
                    report
                })
                .expect("spawn fake sim")
        };
        FakeSim {
            stop,
            thread: Some(thread),
            commands,
            objects,
            hits,
        }
    }

    /// Waits (at most `timeout`) until `done` holds for the received commands.
    pub fn wait_for(&self, timeout: Duration, done: impl Fn(&[ApiCommand]) -> bool) -> bool {
        let deadline = Instant::now() + timeout;
        while Instant::now() < deadline {
            if done(&self.commands.lock().expect("lock")) {
                return true;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        done(&self.commands.lock().expect("lock"))
    }

    /// A copy of the commands received so far.
    pub fn received(&self) -> Vec<ApiCommand> {
        self.commands.lock().expect("lock").clone()
    }

    /// Stops the thread and returns what it saw.
    pub fn stop(mut self) -> SimReport {
        self.stop.store(true, Ordering::Relaxed);
        self.thread
            .take()
            .map(|t| t.join().expect("fake sim panicked"))
            .unwrap_or_default()
    }
}

impl Drop for FakeSim {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// A running API with a fake sim behind it.
pub struct Rig {
    pub server: ApiServer,
    pub sim: FakeSim,
    pub catalogue: SharedCatalogue,
}

impl Rig {
    /// Starts the API on ephemeral loopback ports with `config` (ports are overridden) and
    /// a fake sim ticking every 5 ms with object cap `cap`.
    pub fn start(config: ApiConfig, cap: u32) -> Rig {
        let catalogue = GiftCatalogue::builtin().expect("builtins").into_shared();
        let (handles, runtime) = ApiHandles::link(catalogue.clone(), DEFAULT_COMMAND_QUEUE);
        let sim = FakeSim::start(runtime, cap, Duration::from_millis(5));
        let config = ApiConfig {
            http_port: 0,
            tits_port: 0,
            ..config
        };
        let server = ApiServer::start(config, handles).expect("server starts");
        Rig {
            server,
            sim,
            catalogue,
        }
    }

    pub fn http(&self) -> SocketAddr {
        self.server.http_addr()
    }

    pub fn tits(&self) -> SocketAddr {
        self.server.tits_addr().expect("T.I.T.S. enabled")
    }

    pub fn guid(&self, item: &str) -> String {
        let catalogue = self.catalogue.read().expect("lock");
        catalogue.find_item(item).expect("item").guid.clone()
    }
}

/// The REAL runtime, headless, with `settings`, its servers on free ports.
pub fn headless(settings: Settings) -> HeadlessServer {
    HeadlessServer::start(&ServeOptions {
        http_port: Some(0),
        tits_port: Some(0),
        settings: Some(settings),
        ..ServeOptions::default()
    })
    .expect("the headless server starts")
}

/// A configuration with no rate limits (tests that are not about them).
pub fn unlimited() -> ApiConfig {
    ApiConfig {
        request_rate: pliant_app::api::RateLimit::OFF,
        command_rate: pliant_app::api::RateLimit::OFF,
        ..ApiConfig::ephemeral()
    }
}

/// One HTTP response.
#[derive(Debug, Clone)]
pub struct Response {
    pub status: u16,
    pub headers: Vec<(String, String)>,
    pub body: Vec<u8>,
}

impl Response {
    /// The body as JSON (panics with the body text if it is not).
    pub fn json(&self) -> Value {
        serde_json::from_slice(&self.body).unwrap_or_else(|e| {
            panic!(
                "status {} body is not JSON ({e}): {:?}",
                self.status,
                String::from_utf8_lossy(&self.body)
            )
        })
    }

    pub fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k.eq_ignore_ascii_case(name))
            .map(|(_, v)| v.as_str())
    }
}

/// Sends one request on a fresh connection (`Connection: close`) and reads the response.
pub fn request(
    addr: SocketAddr,
    method: &str,
    path: &str,
    headers: &[(&str, &str)],
    body: &[u8],
) -> Response {
    let mut stream = TcpStream::connect(addr).expect("connect");
    stream
        .set_read_timeout(Some(Duration::from_secs(10)))
        .expect("timeout");
    let mut head = format!(
        "{method} {path} HTTP/1.1\r\nConnection: close\r\nContent-Length: {}\r\n",
        body.len()
    );
    if !headers
        .iter()
        .any(|(name, _)| name.eq_ignore_ascii_case("host"))
    {
        head.push_str(&format!("Host: {addr}\r\n"));
    }
    for (name, value) in headers {
        head.push_str(&format!("{name}: {value}\r\n"));
    }
    head.push_str("\r\n");
    let mut bytes = head.into_bytes();
    bytes.extend_from_slice(body);
    // The server may answer (413) before reading everything: a failed write is fine.
    let _ = stream.write_all(&bytes);
    let mut reader = BufReader::new(stream);
    read_response(&mut reader).expect("a response")
}

pub fn get(addr: SocketAddr, path: &str) -> Response {
    request(addr, "GET", path, &[], b"")
}

pub fn post_json(addr: SocketAddr, path: &str, body: &str) -> Response {
    request(
        addr,
        "POST",
        path,
        &[("Content-Type", "application/json")],
        body.as_bytes(),
    )
}

/// Reads one response (status line, headers, `Content-Length` body).
pub fn read_response(reader: &mut impl BufRead) -> std::io::Result<Response> {
    let mut line = String::new();
    reader.read_line(&mut line)?;
    let status = line
        .split_whitespace()
        .nth(1)
        .and_then(|s| s.parse().ok())
        .ok_or_else(|| std::io::Error::other(format!("bad status line {line:?}")))?;
    let mut headers = Vec::new();
    loop {
        line.clear();
        reader.read_line(&mut line)?;
        let trimmed = line.trim_end();
        if trimmed.is_empty() {
            break;
        }
        if let Some((k, v)) = trimmed.split_once(':') {
            headers.push((k.trim().to_owned(), v.trim().to_owned()));
        }
    }
    let length: usize = headers
        .iter()
        .find(|(k, _)| k.eq_ignore_ascii_case("content-length"))
        .and_then(|(_, v)| v.parse().ok())
        .unwrap_or(0);
    let mut body = vec![0; length];
    reader.read_exact(&mut body)?;
    Ok(Response {
        status,
        headers,
        body,
    })
}

/// A keep-alive connection for sending many requests quickly.
pub struct KeepAlive {
    reader: BufReader<TcpStream>,
    writer: TcpStream,
    host: String,
}

impl KeepAlive {
    pub fn connect(addr: SocketAddr) -> KeepAlive {
        let stream = TcpStream::connect(addr).expect("connect");
        stream
            .set_read_timeout(Some(Duration::from_secs(10)))
            .expect("timeout");
        stream.set_nodelay(true).expect("nodelay");
        KeepAlive {
            writer: stream.try_clone().expect("clone"),
            reader: BufReader::new(stream),
            host: addr.to_string(),
        }
    }

    pub fn post_json(&mut self, path: &str, body: &str) -> std::io::Result<Response> {
        let request = format!(
            "POST {path} HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
            self.host,
            body.len()
        );
        self.writer.write_all(request.as_bytes())?;
        read_response(&mut self.reader)
    }
}
