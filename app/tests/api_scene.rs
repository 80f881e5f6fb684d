//! Scene presets through the control API: `POST /api/scene` and `/ws` `scene` messages
//! start a live scene preset (the Scenes panel's) or stop it, `GET /api/state` shows the
//! playing one by name (or `null`), unknown presets are a 404 and bad values a 400 naming
//! the field, and the token and rate-limit rules are the ones throws follow. Against the
//! REAL runtime (sim thread, built-in avatar), plus a fake sim for the refusals.

mod api_support;

use std::time::{Duration, Instant};

use api_support::ws::{connect, next_json, send_json};
use api_support::{Rig, get, headless, post_json, request, unlimited};
use pliant_app::api::{ApiCommand, ApiConfig, RateLimit, SceneOrder};
use pliant_app::runtime::HeadlessServer;
use pliant_app::settings::Settings;
use pliant_scenes::SceneId;
use serde_json::{Value, json};

/// A headless server on free ports without rate limits.
fn server() -> HeadlessServer {
    headless(Settings {
        api: unlimited(),
        ..Settings::default()
    })
}

/// Polls `/api/state` until its `scene` is `want` (at most 20 s); returns the last `scene`.
fn wait_for_scene(server: &HeadlessServer, want: &Value) -> Value {
    let addr = server.http_addr().expect("API up");
    let deadline = Instant::now() + Duration::from_secs(20);
    loop {
        let scene = get(addr, "/api/state").json()["scene"].clone();
        if &scene == want || Instant::now() > deadline {
            return scene;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn a_preset_starts_shows_in_the_state_and_stops() {
    let server = server();
    let addr = server.http_addr().expect("API up");
    assert_eq!(wait_for_scene(&server, &Value::Null), Value::Null);
    let response = post_json(addr, "/api/scene", r#"{"preset": "handshake"}"#);
    assert_eq!(response.status, 202, "{:?}", response.json());
    assert_eq!(
        response.json(),
        json!({ "scene": "handshake", "k_stiff": 1.0, "subject": "scripted", "loop": true })
    );
    assert_eq!(wait_for_scene(&server, &json!("handshake")), "handshake");
    // The scene's partner joins the stage.
    let avatars = get(addr, "/api/state").json()["avatars"].clone();
    assert!(
        avatars
            .as_array()
            .is_some_and(|a| a.iter().any(|v| v["slot"] == 1)),
        "{avatars}"
    );

    // Another preset replaces it; `null` stops.
    let response = post_json(addr, "/api/scene", r#"{"preset": "Refusing a hug"}"#);
    assert_eq!(response.status, 202);
    assert_eq!(wait_for_scene(&server, &json!("hug")), "hug");
    let response = post_json(addr, "/api/scene", r#"{"preset": null}"#);
    assert_eq!(response.status, 202);
    assert_eq!(response.json(), json!({ "scene": null }));
    assert_eq!(wait_for_scene(&server, &Value::Null), Value::Null);

    // `{"stop": true}` stops too.
    assert_eq!(
        post_json(addr, "/api/scene", r#"{"preset": "punch"}"#).status,
        202
    );
    assert_eq!(wait_for_scene(&server, &json!("punch")), "punch");
    assert_eq!(
        post_json(addr, "/api/scene", r#"{"stop": true}"#).status,
        202
    );
    assert_eq!(wait_for_scene(&server, &Value::Null), Value::Null);
    server.shutdown();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ws_scene_messages_start_and_stop() {
    let server = tokio::task::spawn_blocking(server).await.expect("starts");
    let addr = server.http_addr().expect("API up");
    let mut socket = connect(&format!("ws://{addr}/ws")).await;
    send_json(
        &mut socket,
        &json!({ "type": "scene", "preset": "slap-weak", "k_stiff": 9, "id": 3 }),
    )
    .await;
    let reply = next_json(&mut socket).await.expect("reply");
    assert_eq!(reply["type"], "scene", "{reply}");
    assert_eq!(reply["scene"], "slap-weak");
    assert_eq!(reply["k_stiff"], 9.0);
    assert_eq!(reply["id"], 3);
    let shown = tokio::task::block_in_place(|| wait_for_scene(&server, &json!("slap-weak")));
    assert_eq!(shown, "slap-weak");
    send_json(&mut socket, &json!({ "type": "scene", "preset": "wave" })).await;
    let refusal = next_json(&mut socket).await.expect("reply");
    assert_eq!(refusal["type"], "error");
    assert_eq!(refusal["status"], 404);
    assert_eq!(refusal["field"], "preset");
    send_json(&mut socket, &json!({ "type": "scene", "stop": true })).await;
    let reply = next_json(&mut socket).await.expect("reply");
    assert_eq!(reply, json!({ "type": "scene", "scene": null }));
    let shown = tokio::task::block_in_place(|| wait_for_scene(&server, &Value::Null));
    assert_eq!(shown, Value::Null);
    tokio::task::spawn_blocking(move || server.shutdown())
        .await
        .expect("stops");
}

#[test]
fn bad_scene_requests_name_the_field_and_change_nothing() {
    let rig = Rig::start(unlimited(), 100);
    for (body, status, field) in [
        (r#"{"preset": "wave"}"#, 404, "preset"),
        (r#"{}"#, 400, "preset"),
        (r#"{"preset": 3}"#, 400, "preset"),
        (r#"{"preset": "hug", "k_stiff": 0}"#, 400, "k_stiff"),
        (r#"{"preset": "hug", "subject": "dog"}"#, 400, "subject"),
        (r#"{"preset": "hug", "loop": 1}"#, 400, "loop"),
        (r#"{"preset": "hug", "stop": true}"#, 400, "stop"),
        (r#"{"preset": "hug", "speed": 2}"#, 400, "speed"),
    ] {
        let response = post_json(rig.http(), "/api/scene", body);
        assert_eq!(response.status, status, "{body}");
        let reply = response.json();
        assert_eq!(reply["field"], field, "{body}: {reply}");
        assert!(
            reply["error"]
                .as_str()
                .is_some_and(|e| e.starts_with(field)),
            "{reply}"
        );
    }
    assert_eq!(post_json(rig.http(), "/api/scene", "[1]").status, 400);
    assert_eq!(post_json(rig.http(), "/api/scene", "{").status, 400);
    assert!(rig.sim.received().is_empty(), "refusals send nothing");

    let response = post_json(
        rig.http(),
        "/api/scene",
        r#"{"preset": "brush-away", "k_stiff": 9, "subject": "performer", "loop": false}"#,
    );
    assert_eq!(response.status, 202);
    assert!(rig.sim.wait_for(Duration::from_secs(5), |c| !c.is_empty()));
    let ApiCommand::Scene(SceneOrder::Play(play)) = rig.sim.received()[0] else {
        panic!("expected a scene to play, got {:?}", rig.sim.received());
    };
    assert_eq!(play.scene, SceneId::BrushAway);
    assert_eq!(play.subject_k_stiff, 9.0);
    assert!(play.performer && !play.looping);
}

#[test]
fn scenes_follow_the_token_and_rate_limit_rules_of_throws() {
    let config = ApiConfig {
        token: Some("scene-test-token-0123".into()),
        command_rate: RateLimit {
            per_second: 0.5,
            burst: 1.0,
        },
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    let body = br#"{"preset": "handshake"}"#;
    let refused = request(rig.http(), "POST", "/api/scene", &[], body);
    assert_eq!(refused.status, 401);
    let auth = [("Authorization", "Bearer scene-test-token-0123")];
    assert_eq!(
        request(rig.http(), "POST", "/api/scene", &auth, body).status,
        202
    );
    let limited = request(
        rig.http(),
        "POST",
        "/api/scene",
        &auth,
        br#"{"stop": true}"#,
    );
    assert_eq!(limited.status, 429);
    assert!(
        limited.json()["retry_after_s"]
            .as_f64()
            .is_some_and(|s| s > 0.0)
    );
}
