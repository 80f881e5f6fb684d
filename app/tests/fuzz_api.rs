//! Randomized messages against the API's JSON handlers, over real sockets: `/ws` commands,
//! T.I.T.S. requests and `POST /api/throw` bodies built from the protocol's own fields with
//! hostile values (huge and negative counts, NaN-like text, deep nesting, stray bytes,
//! truncations). Every message must get a JSON answer and the server must stay up.
//!
//! It runs for `PLIANT_FUZZ_SECS` seconds per surface (default 3); the long runs listed in
//! the README set it to 600.

mod api_support;

use std::time::{Duration, Instant};

use api_support::{Rig, get, post_json, unlimited, ws};
use futures_util::{SinkExt, StreamExt};
use tokio_tungstenite::tungstenite::Message;

fn budget() -> Duration {
    let secs = std::env::var("PLIANT_FUZZ_SECS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(3.0);
    Duration::from_secs_f64(secs)
}

/// A hostile JSON-ish value.
fn value(rng: &mut fastrand::Rng, depth: u32) -> String {
    match rng.u8(0..14) {
        0 => "null".into(),
        1 => rng.bool().to_string(),
        2 => rng.i64(..).to_string(),
        3 => format!("{}e{}", rng.i32(..), rng.i16(..)),
        4 => "4294967295".into(),
        5 => "-1".into(),
        6 => "1e309".into(),
        7 => format!(
            "\"{}\"",
            ["NaN", "Infinity", "box", "ball", "", "\\u0000"][rng.usize(..6)]
        ),
        8 => format!("\"{}\"", "x".repeat(rng.usize(0..3000))),
        9 if depth < 40 => format!("[{}]", value(rng, depth + 1)),
        10 if depth < 40 => format!("{{\"a\": {}}}", value(rng, depth + 1)),
        11 => "[".repeat(rng.usize(1..200)),
        _ => rng.f64().to_string(),
    }
}

const WS_FIELDS: &[&str] = &[
    "type",
    "item",
    "count",
    "interval_s",
    "from",
    "target",
    "trigger",
    "id",
];
const TITS_FIELDS: &[&str] = &[
    "apiName",
    "apiVersion",
    "requestID",
    "messageType",
    "data",
    "items",
    "amountOfThrows",
    "delayTime",
    "triggerID",
    "sendImage",
];
const TYPES: &[&str] = &[
    "throw",
    "clear",
    "trigger",
    "TITSItemListRequest",
    "TITSThrowItemsRequest",
    "TITSTriggerListRequest",
    "TITSTriggerActivateRequest",
    "TITSApiStateRequest",
];

fn message(rng: &mut fastrand::Rng, fields: &[&str]) -> String {
    let mut parts = Vec::new();
    for _ in 0..rng.usize(0..8) {
        let key = fields[rng.usize(..fields.len())];
        let v = if key == "type" || key == "messageType" && rng.bool() {
            format!("\"{}\"", TYPES[rng.usize(..TYPES.len())])
        } else if key == "data" {
            format!(
                "{{\"items\": [{}], \"amountOfThrows\": {}}}",
                value(rng, 0),
                value(rng, 0)
            )
        } else {
            value(rng, 0)
        };
        parts.push(format!("\"{key}\": {v}"));
    }
    let mut text = format!("{{{}}}", parts.join(", "));
    match rng.u8(0..10) {
        0 => text.truncate(rng.usize(0..=text.len())),
        1 => text.insert(rng.usize(0..=text.len()), char::from(rng.u8(..0x7f))),
        _ => {}
    }
    // Truncation may split nothing but ASCII here, so `text` stays valid UTF-8.
    text
}

async fn fuzz_socket(url: String, fields: &'static [&'static str], seed: u64) -> u64 {
    let mut rng = fastrand::Rng::with_seed(seed);
    let (mut socket, _) = tokio_tungstenite::connect_async(url.as_str())
        .await
        .expect("connects");
    let start = Instant::now();
    let mut sent = 0;
    while start.elapsed() < budget() {
        let text = message(&mut rng, fields);
        socket
            .send(Message::Text(text.clone().into()))
            .await
            .expect("the server keeps the socket open");
        let reply = tokio::time::timeout(Duration::from_secs(5), ws::next_json(&mut socket))
            .await
            .unwrap_or_else(|_| panic!("no reply in 5 s to {text:?}"));
        assert!(reply.is_some(), "a JSON reply to {text:?}");
        sent += 1;
    }
    let _ = socket.close(None).await;
    while socket.next().await.is_some() {}
    sent
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ws_commands_survive_random_messages() {
    let rig = Rig::start(unlimited(), 100);
    let sent = fuzz_socket(format!("ws://{}/ws", rig.http()), WS_FIELDS, 1).await;
    eprintln!("/ws: {sent} random messages in {:?}", budget());
    assert_eq!(get(rig.http(), "/api/state").status, 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tits_requests_survive_random_messages() {
    let rig = Rig::start(unlimited(), 100);
    let sent = fuzz_socket(format!("ws://{}/websocket", rig.tits()), TITS_FIELDS, 2).await;
    eprintln!("T.I.T.S.: {sent} random messages in {:?}", budget());
    assert_eq!(get(rig.http(), "/api/state").status, 200);
}

#[test]
fn throw_bodies_survive_random_json() {
    let rig = Rig::start(unlimited(), 100);
    let mut rng = fastrand::Rng::with_seed(3);
    let start = Instant::now();
    let mut sent = 0;
    while start.elapsed() < budget() {
        let body = message(&mut rng, WS_FIELDS);
        let response = post_json(rig.http(), "/api/throw", &body);
        assert!(
            [202, 400, 404, 413, 429].contains(&response.status),
            "{} for {body:?}",
            response.status
        );
        sent += 1;
    }
    eprintln!("POST /api/throw: {sent} random bodies in {:?}", budget());
    assert_eq!(get(rig.http(), "/api/state").status, 200);
}
