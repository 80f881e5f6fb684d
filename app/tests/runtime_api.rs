//! The gift API against the REAL runtime (sim thread, physics, built-in avatar): throws
//! become objects in `/api/state`, a throw at the head produces hit events on `/ws`, and a
//! flood of 10 000 requests neither stops the sim stepping nor breaks the object cap.

mod api_support;

use std::time::{Duration, Instant};

use api_support::{KeepAlive, get, headless, post_json};
use futures_util::StreamExt;
use pliant_app::api::ApiConfig;
use pliant_app::runtime::HeadlessServer;
use pliant_app::settings::Settings;
use serde_json::Value;
use tokio_tungstenite::tungstenite::Message;

/// A headless server on free ports, with `api` changes applied to the defaults.
fn server(api: impl FnOnce(&mut ApiConfig)) -> HeadlessServer {
    let mut settings = Settings {
        api: ApiConfig::ephemeral(),
        ..Settings::default()
    };
    api(&mut settings.api);
    settings.gifts.object_cap = 20;
    headless(settings)
}

fn state(server: &HeadlessServer) -> Value {
    let addr = server.http_addr().expect("API up");
    let response = get(addr, "/api/state");
    assert_eq!(response.status, 200);
    response.json()
}

/// Polls `/api/state` until `done` holds or `timeout` passes; returns the last state.
fn wait_for_state(
    server: &HeadlessServer,
    timeout: Duration,
    done: impl Fn(&Value) -> bool,
) -> Value {
    let deadline = Instant::now() + timeout;
    loop {
        let s = state(server);
        if done(&s) || Instant::now() > deadline {
            return s;
        }
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn thrown_items_appear_in_the_state() {
    let server = server(|_| {});
    let before = state(&server);
    assert_eq!(before["objects"], 0);
    assert_eq!(before["object_cap"], 20);
    assert_eq!(before["avatars"][0]["method"], "PLIANT");
    let addr = server.http_addr().expect("API up");
    let response = post_json(
        addr,
        "/api/throw",
        r#"{"item": "box", "count": 3, "from": "left"}"#,
    );
    assert_eq!(
        response.status,
        202,
        "{:?}",
        String::from_utf8_lossy(&response.body)
    );
    assert_eq!(response.json()["accepted"], 3);
    let after = wait_for_state(&server, Duration::from_secs(10), |s| s["objects"] == 3);
    assert_eq!(after["objects"], 3, "state: {after}");
    assert_eq!(after["queued"], 0);
    // The runtime's snapshot agrees, with the items named.
    let snapshot = server.runtime().snapshot().expect("published");
    assert_eq!(snapshot.gifts.len(), 3);
    assert!(snapshot.gifts.iter().all(|g| g.item_id == "box"));
    let response = post_json(addr, "/api/clear", "");
    assert_eq!(response.status, 202);
    let cleared = wait_for_state(&server, Duration::from_secs(5), |s| s["objects"] == 0);
    assert_eq!(cleared["objects"], 0);
    server.shutdown();
}

#[test]
fn a_throw_at_the_head_produces_hit_events_on_the_websocket() {
    let server = server(|_| {});
    let addr = server.http_addr().expect("API up");
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("tokio");
    let hit = runtime.block_on(async {
        let (mut socket, _) = tokio_tungstenite::connect_async(format!("ws://{addr}/ws"))
            .await
            .expect("connects");
        // A heavy box dropped right on the head.
        let response = post_json(
            addr,
            "/api/throw",
            r#"{"item": "box", "target": "head", "from": "above"}"#,
        );
        assert_eq!(response.status, 202);
        let deadline = tokio::time::Instant::now() + Duration::from_secs(20);
        loop {
            let Ok(Some(Ok(message))) = tokio::time::timeout_at(deadline, socket.next()).await
            else {
                return None;
            };
            if let Message::Text(text) = message
                && let Ok(value) = serde_json::from_str::<Value>(text.as_str())
                && value["type"] == "hit"
            {
                return Some(value);
            }
        }
    });
    let hit = hit.expect("a hit event within 20 s");
    assert_eq!(hit["item"], "box");
    let name = server.runtime().snapshot().expect("published").avatars[0]
        .name
        .clone();
    assert_eq!(hit["avatar"], name.as_str());
    let bone = hit["bone"].as_str().expect("bone name");
    assert!(
        [
            "head",
            "neck",
            "upperChest",
            "chest",
            "leftShoulder",
            "rightShoulder"
        ]
        .contains(&bone),
        "a drop on the head hits the head or what is beside it, got {bone}"
    );
    assert!(hit["impulse"].as_f64().expect("impulse") > 0.0);
    let direction = hit["direction"].as_array().expect("direction");
    let norm: f64 = direction
        .iter()
        .map(|c| c.as_f64().unwrap_or(0.0).powi(2))
        .sum();
    assert!(
        (norm.sqrt() - 1.0).abs() < 1e-3,
        "unit direction, got {direction:?}"
    );
    server.shutdown();
}

#[test]
fn the_sim_keeps_stepping_during_a_flood_and_the_cap_holds() {
    let server = server(|api| {
        // The default per-client limits stay on: most of the flood is refused with 429.
        api.max_count = 50;
    });
    let addr = server.http_addr().expect("API up");
    let steps_before = server.runtime().snapshot().expect("published").stats.steps;
    let started = Instant::now();
    let workers: Vec<_> = (0..2)
        .map(|n| {
            std::thread::Builder::new()
                .name(format!("flood-{n}"))
                .spawn(move || {
                    let mut connection = KeepAlive::connect(addr);
                    let mut statuses = Vec::new();
                    for _ in 0..5_000 {
                        match connection.post_json("/api/throw", r#"{"item": "ball", "count": 5}"#)
                        {
                            Ok(response) => statuses.push(response.status),
                            // The server may close a connection it rate-limits: reconnect.
                            Err(_) => connection = KeepAlive::connect(addr),
                        }
                    }
                    statuses
                })
                .expect("spawn flood thread")
        })
        .collect();
    let mut max_objects = 0u64;
    let mut samples = Vec::new();
    while workers.iter().any(|w| !w.is_finished()) {
        let snapshot = server.runtime().snapshot().expect("published");
        max_objects = max_objects.max(u64::from(snapshot.stats.objects));
        samples.push((Instant::now(), snapshot.stats.steps));
        std::thread::sleep(Duration::from_millis(20));
    }
    let statuses: Vec<u16> = workers
        .into_iter()
        .flat_map(|w| w.join().expect("flood thread"))
        .collect();
    let elapsed = started.elapsed();
    let steps = server.runtime().snapshot().expect("published").stats.steps - steps_before;
    let longest_stall = samples
        .windows(2)
        .filter(|w| w[1].1 == w[0].1)
        .map(|w| w[1].0 - w[0].0)
        .max()
        .unwrap_or_default();
    eprintln!(
        "flood: {} answers in {elapsed:?}, {steps} sim steps, longest stall {longest_stall:?}, max objects {max_objects}",
        statuses.len()
    );
    assert!(statuses.len() >= 9_000, "most requests answered");
    assert!(statuses.contains(&429), "the flood was rate limited");
    assert!(
        statuses.iter().all(|s| [202, 429, 503].contains(s)),
        "only expected statuses"
    );
    // 120 Hz nominal; on a loaded shared machine demand at least a fifth of it throughout.
    let expected = elapsed.as_secs_f64() * 120.0;
    assert!(
        steps as f64 >= 0.2 * expected,
        "{steps} steps in {elapsed:?} (expected about {expected:.0})"
    );
    assert!(
        longest_stall < Duration::from_secs(1),
        "the sim stalled for {longest_stall:?}"
    );
    assert!(max_objects <= 20, "the cap of 20 held (saw {max_objects})");
    server.shutdown();
}
