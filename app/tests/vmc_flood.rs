//! A VMC flood against the real runtime: 12 000 unique tracker serials over 8 s (about 1500
//! datagrams a second to the receiver) must not slow the sim below 100 Hz, sampled from
//! `/api/state` every 0.5 s.

mod api_support;

use std::net::UdpSocket;
use std::time::{Duration, Instant};

use api_support::get;
use pliant_app::api::ApiConfig;
use pliant_app::runtime::{HeadlessServer, ServeOptions};
use pliant_app::settings::Settings;

/// Appends an OSC string (NUL-terminated, padded to 4 bytes).
fn osc_string(out: &mut Vec<u8>, s: &str) {
    out.extend(s.as_bytes());
    out.push(0);
    while !out.len().is_multiple_of(4) {
        out.push(0);
    }
}

/// `/VMC/Ext/Tra/Pos serial px py pz qx qy qz qw`.
fn tracker(serial: &str, x: f32) -> Vec<u8> {
    let mut out = Vec::new();
    osc_string(&mut out, "/VMC/Ext/Tra/Pos");
    osc_string(&mut out, ",sfffffff");
    osc_string(&mut out, serial);
    for v in [x, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0] {
        out.extend(f32::to_be_bytes(v));
    }
    out
}

#[test]
fn twelve_thousand_serials_keep_the_sim_above_100_hz() {
    let probe = UdpSocket::bind("127.0.0.1:0").expect("a free port");
    let port = probe.local_addr().expect("addr").port();
    drop(probe);
    let settings = Settings {
        api: ApiConfig::ephemeral(),
        ..Settings::default()
    };
    let server = HeadlessServer::start(&ServeOptions {
        http_port: Some(0),
        tits_port: Some(0),
        vmc_port: Some(port),
        settings: Some(settings),
        ..ServeOptions::default()
    })
    .expect("starts");
    let http = server.http_addr().expect("API up");
    std::thread::sleep(Duration::from_millis(1500));
    let sender = std::thread::Builder::new()
        .name("vmc-flood".into())
        .spawn(move || {
            let socket = UdpSocket::bind("127.0.0.1:0").expect("sender");
            let start = Instant::now();
            for i in 0..12_000u32 {
                // Spread evenly over 8 s.
                let due = Duration::from_secs_f64(f64::from(i) * 8.0 / 12_000.0);
                if let Some(wait) = due.checked_sub(start.elapsed()) {
                    std::thread::sleep(wait);
                }
                let datagram = tracker(&format!("FLOOD-{i:08}"), (i % 100) as f32 * 0.01);
                let _ = socket.send_to(&datagram, ("127.0.0.1", port));
            }
            start.elapsed()
        })
        .expect("sender thread");
    let mut rates = Vec::new();
    let start = Instant::now();
    while start.elapsed() < Duration::from_secs(9) {
        std::thread::sleep(Duration::from_millis(500));
        let state = get(http, "/api/state").json();
        rates.push(state["sim_rate_hz"].as_f64().unwrap_or(0.0));
    }
    let sent_in = sender.join().expect("sender");
    eprintln!("12 000 serials sent in {sent_in:?}; sim Hz every 0.5 s: {rates:?}");
    // The first sample can still be the window from before the flood.
    let worst = rates.iter().copied().fold(f64::INFINITY, f64::min);
    assert!(worst >= 100.0, "sim fell to {worst} Hz: {rates:?}");
    server.shutdown();
}
