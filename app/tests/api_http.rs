//! The REST API over real loopback sockets: every endpoint, every error status, clamping,
//! the object cap, rate limits, cooldowns and the token.

mod api_support;

use std::time::Duration;

use api_support::{Rig, get, post_json, request, unlimited};
use pliant_app::api::{ApiCommand, ApiConfig, GiftShape, RateLimit, ThrowFrom};
use pliant_avatar::HumanoidBone;
use serde_json::json;

const WAIT: Duration = Duration::from_secs(5);

fn assert_json_error(response: &api_support::Response, status: u16) {
    assert_eq!(
        response.status,
        status,
        "{:?}",
        String::from_utf8_lossy(&response.body)
    );
    assert!(
        response
            .header("content-type")
            .is_some_and(|v| v.starts_with("application/json")),
        "{:?}",
        response.headers
    );
    let body = response.json();
    assert!(
        body["error"].as_str().is_some_and(|e| !e.is_empty()),
        "no error message in {body}"
    );
}

#[test]
fn items_list_builtins_with_fetchable_256px_pictures() {
    let rig = Rig::start(unlimited(), 100);
    let response = get(rig.http(), "/api/items");
    assert_eq!(response.status, 200);
    let items = response.json();
    let items = items.as_array().expect("an array");
    let ids: Vec<_> = items
        .iter()
        .map(|i| i["id"].as_str().expect("id"))
        .collect();
    assert_eq!(ids, ["box", "ball", "weight-10t", "plushie"]);
    let weight = &items[2];
    assert_eq!(weight["name"], "10 t weight");
    assert_eq!(weight["mass_kg"], 10_000.0);
    assert_eq!(weight["shape"], json!(GiftShape::Weight));
    for item in items {
        assert!(item["size_m"].as_f64().expect("size") > 0.0);
        let url = item["image"].as_str().expect("image url");
        let prefix = format!("http://{}", rig.http());
        let path = url
            .strip_prefix(&prefix)
            .expect("absolute URL on this server");
        let picture = get(rig.http(), path);
        assert_eq!(picture.status, 200);
        assert_eq!(picture.header("content-type"), Some("image/png"));
        let decoded = image::load_from_memory(&picture.body).expect("a PNG");
        assert_eq!((decoded.width(), decoded.height()), (256, 256));
    }
    assert_json_error(&get(rig.http(), "/api/items/anvil/image.png"), 404);
}

#[test]
fn throw_is_accepted_and_reaches_the_runtime_with_its_fields() {
    let rig = Rig::start(unlimited(), 100);
    let response = post_json(
        rig.http(),
        "/api/throw",
        r#"{"item": "ball", "count": 3, "interval_s": 0.2, "target": "leftHand", "from": "left"}"#,
    );
    assert_eq!(response.status, 202);
    assert_eq!(response.json(), json!({ "accepted": 3, "requested": 3 }));
    assert!(rig.sim.wait_for(WAIT, |c| !c.is_empty()));
    let ApiCommand::Throw(order) = &rig.sim.received()[0] else {
        panic!("expected a Throw, got {:?}", rig.sim.received());
    };
    assert_eq!(order.item.id, "ball");
    assert_eq!(order.count, 3);
    assert!((order.interval_s - 0.2).abs() < 1e-6);
    assert_eq!(order.target, HumanoidBone::LeftHand);
    assert_eq!(order.from, ThrowFrom::Left);

    // By name, with defaults: one, 0.05 s, at the head, from above.
    let response = post_json(rig.http(), "/api/throw", r#"{"item": "Box"}"#);
    assert_eq!(response.json()["accepted"], 1);
    assert!(rig.sim.wait_for(WAIT, |c| c.len() == 2));
    let ApiCommand::Throw(order) = &rig.sim.received()[1] else {
        panic!("expected a Throw");
    };
    assert_eq!(
        (
            order.item.id.as_str(),
            order.count,
            order.target,
            order.from
        ),
        ("box", 1, HumanoidBone::Head, ThrowFrom::Above)
    );
    assert!((order.interval_s - 0.05).abs() < 1e-6);

    // The runtime's published state shows the objects.
    let deadline = std::time::Instant::now() + WAIT;
    let mut state = get(rig.http(), "/api/state").json();
    while state["objects"] != 4 && std::time::Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
        state = get(rig.http(), "/api/state").json();
    }
    assert_eq!(state["objects"], 4);
    assert_eq!(state["object_cap"], 100);
    assert_eq!(state["latency_ms"], 12.5);
    assert!((state["sim_rate_hz"].as_f64().expect("sim_rate_hz") - 200.0).abs() < 0.01);
    assert_eq!(
        state["avatars"],
        json!([{
            "name": "test-avatar",
            "method": "PLIANT",
            "k_stiff": 0.6,
            "slot": 0,
            "twin": false,
            "expressions": [],
            "displacement_m": 0.0,
            "touching": [],
        }])
    );
}

#[test]
fn malformed_requests_are_400_with_a_json_error() {
    let rig = Rig::start(unlimited(), 100);
    for body in [
        "{not json",
        "",
        "[1, 2]",
        r#"{"count": 2}"#,
        r#"{"item": 7}"#,
        r#"{"item": "box", "count": -1}"#,
        r#"{"item": "box", "count": 1e99}"#,
        r#"{"item": "box", "interval_s": "soon"}"#,
        r#"{"item": "box", "target": "tail"}"#,
        r#"{"item": "box", "from": "below"}"#,
        "\u{0}\u{1}\u{2}",
    ] {
        let response = post_json(rig.http(), "/api/throw", body);
        assert_json_error(&response, 400);
    }
    assert_json_error(
        &post_json(rig.http(), "/api/trigger", r#"{"nope": 1}"#),
        400,
    );
    std::thread::sleep(Duration::from_millis(50));
    assert!(rig.sim.received().is_empty(), "nothing reached the runtime");
}

#[test]
fn unknown_items_routes_and_methods_are_json_errors() {
    let rig = Rig::start(unlimited(), 100);
    assert_json_error(
        &post_json(rig.http(), "/api/throw", r#"{"item": "anvil"}"#),
        404,
    );
    assert_json_error(
        &post_json(rig.http(), "/api/trigger", r#"{"trigger": "nope"}"#),
        404,
    );
    assert_json_error(&get(rig.http(), "/api/nothing-here"), 404);
    assert_json_error(&get(rig.http(), "/api/throw"), 405);
    assert_json_error(&request(rig.http(), "DELETE", "/api/items", &[], b""), 405);
    // A plain GET on the WebSocket route is refused with JSON too.
    let response = get(rig.http(), "/ws");
    assert!((400..500).contains(&response.status));
    assert_json_error(&response, response.status);
}

#[test]
fn oversized_bodies_are_413() {
    let config = ApiConfig {
        max_body_bytes: 1024,
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    let padding = "x".repeat(1500);
    let body = format!(r#"{{"item": "box", "pad": "{padding}"}}"#);
    assert_json_error(&post_json(rig.http(), "/api/throw", &body), 413);
    // Just under the limit is fine.
    let body = format!(r#"{{"item": "box", "pad": "{}"}}"#, "x".repeat(900));
    assert_eq!(post_json(rig.http(), "/api/throw", &body).status, 202);
}

#[test]
fn counts_are_clamped_and_the_object_cap_holds() {
    let rig = Rig::start(unlimited(), 8);
    let response = post_json(
        rig.http(),
        "/api/throw",
        r#"{"item": "box", "count": 100000}"#,
    );
    assert_eq!(response.status, 202);
    assert_eq!(response.json(), json!({ "accepted": 8, "requested": 50 }));
    let response = post_json(rig.http(), "/api/throw", r#"{"item": "box", "count": 2}"#);
    assert_eq!(response.json()["accepted"], 0, "the scene is full");
    assert!(rig.sim.wait_for(WAIT, |c| c.len() == 1));
    assert_eq!(rig.sim.received()[0].gift_count(), 8);

    // Clearing makes room again (once the runtime has published the empty scene).
    let response = post_json(rig.http(), "/api/clear", "");
    assert_eq!(response.status, 202);
    assert!(
        rig.sim
            .wait_for(WAIT, |c| matches!(c.last(), Some(ApiCommand::Clear)))
    );
    std::thread::sleep(Duration::from_millis(50));
    let response = post_json(rig.http(), "/api/throw", r#"{"item": "box", "count": 3}"#);
    assert_eq!(response.json()["accepted"], 3);

    // Intervals are clamped too.
    let response = post_json(
        rig.http(),
        "/api/throw",
        r#"{"item": "box", "interval_s": 1000}"#,
    );
    assert_eq!(response.json()["accepted"], 1);
    assert!(rig.sim.wait_for(WAIT, |c| c.len() == 4));
    let ApiCommand::Throw(order) = &rig.sim.received()[3] else {
        panic!("expected a Throw");
    };
    assert_eq!(order.interval_s, ApiConfig::default().max_interval_s);
}

#[test]
fn rate_limit_answers_429_with_retry_after() {
    let config = ApiConfig {
        command_rate: RateLimit {
            per_second: 1.0,
            burst: 2.0,
        },
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    for _ in 0..2 {
        assert_eq!(
            post_json(rig.http(), "/api/throw", r#"{"item": "box"}"#).status,
            202
        );
    }
    let limited = post_json(rig.http(), "/api/throw", r#"{"item": "box"}"#);
    assert_json_error(&limited, 429);
    let retry = limited.json()["retry_after_s"]
        .as_f64()
        .expect("retry_after_s");
    assert!(retry > 0.0 && retry <= 1.0, "{retry}");
    assert!(limited.header("retry-after").is_some());
    // Reads are not commands: still served.
    assert_eq!(get(rig.http(), "/api/state").status, 200);
}

#[test]
fn item_cooldowns_refuse_repeats_and_show_time_left() {
    let config = ApiConfig {
        item_cooldown_s: 30.0,
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    assert_eq!(
        post_json(rig.http(), "/api/throw", r#"{"item": "box"}"#).status,
        202
    );
    let refused = post_json(rig.http(), "/api/throw", r#"{"item": "box"}"#);
    assert_json_error(&refused, 429);
    let retry = refused.json()["retry_after_s"]
        .as_f64()
        .expect("retry_after_s");
    assert!(retry > 25.0 && retry <= 30.0, "{retry}");
    assert_eq!(
        post_json(rig.http(), "/api/throw", r#"{"item": "ball"}"#).status,
        202
    );
    let items = get(rig.http(), "/api/items").json();
    let left = items[0]["cooldown_left_s"]
        .as_f64()
        .expect("cooldown_left_s");
    assert!(left > 25.0, "{left}");
    assert_eq!(items[0]["cooldown_s"], 30.0);
}

#[test]
fn triggers_are_listed_and_fire_planned_throws() {
    let rig = Rig::start(unlimited(), 100);
    let triggers = get(rig.http(), "/api/triggers").json();
    let names: Vec<_> = triggers
        .as_array()
        .expect("array")
        .iter()
        .map(|t| t["name"].as_str().expect("name"))
        .collect();
    assert_eq!(names, ["Drop box", "Barrage", "10 t weight"]);
    let response = post_json(rig.http(), "/api/trigger", r#"{"trigger": "barrage"}"#);
    assert_eq!(response.status, 202);
    assert_eq!(response.json()["accepted"], 20);
    assert!(rig.sim.wait_for(WAIT, |c| !c.is_empty()));
    let ApiCommand::ActivateTrigger { trigger, throws } = &rig.sim.received()[0] else {
        panic!("expected ActivateTrigger");
    };
    assert_eq!(trigger.name, "Barrage");
    assert_eq!(throws.iter().map(|t| t.count).sum::<u32>(), 20);
    for order in throws {
        assert!(["box", "ball", "plushie"].contains(&order.item.id.as_str()));
        assert_eq!(order.from, ThrowFrom::Random);
    }
}

#[test]
fn recent_hits_are_served() {
    let rig = Rig::start(unlimited(), 100);
    let item = rig.catalogue.read().expect("lock").items()[1].clone();
    let hit = pliant_app::api::HitEvent::new("fox", HumanoidBone::Chest, &item, [0.0, 0.0, -2.0]);
    // The recorder subscribes when the server starts, so the first send is kept.
    rig.sim.hits.publish(hit);
    let deadline = std::time::Instant::now() + WAIT;
    let mut hits = get(rig.http(), "/api/hits").json();
    while hits.as_array().is_some_and(Vec::is_empty) && std::time::Instant::now() < deadline {
        std::thread::sleep(Duration::from_millis(10));
        hits = get(rig.http(), "/api/hits").json();
    }
    assert_eq!(hits[0]["avatar"], "fox");
    assert_eq!(hits[0]["bone"], "chest");
    assert_eq!(hits[0]["item"], "ball");
    assert_eq!(hits[0]["impulse"], 2.0);
    assert_eq!(hits[0]["direction"], json!([0.0, 0.0, -1.0]));
}

#[test]
fn viewer_page_is_served() {
    let rig = Rig::start(unlimited(), 100);
    let page = get(rig.http(), "/");
    assert_eq!(page.status, 200);
    assert!(
        page.header("content-type")
            .is_some_and(|v| v.starts_with("text/html"))
    );
    let html = String::from_utf8(page.body).expect("utf-8");
    assert!(html.contains("/api/throw") && html.contains("/api/items"));
}

#[test]
fn a_token_guards_every_request() {
    let config = ApiConfig {
        token: Some("correct-horse-battery".into()),
        ..unlimited()
    };
    // A configured token is enforced even on loopback.
    let rig = Rig::start(config, 100);
    assert_eq!(rig.server.token(), Some("correct-horse-battery"));
    for path in ["/", "/api/items", "/api/state", "/ws"] {
        assert_json_error(&get(rig.http(), path), 401);
        assert_json_error(
            &get(rig.http(), &format!("{path}?token=wrong-horse-battery")),
            401,
        );
        let ok = get(rig.http(), &format!("{path}?token=correct-horse-battery"));
        assert_ne!(ok.status, 401, "{path}");
    }
    let bearer = [("Authorization", "Bearer correct-horse-battery")];
    let wrong = [("Authorization", "Bearer correct-horse-batterx")];
    let body = br#"{"item": "box"}"#;
    assert_json_error(
        &request(rig.http(), "POST", "/api/throw", &wrong, body),
        401,
    );
    assert_eq!(
        request(rig.http(), "POST", "/api/throw", &bearer, body).status,
        202
    );
    assert!(
        rig.server
            .viewer_url()
            .ends_with("/?token=correct-horse-battery")
    );
}

#[test]
fn a_required_token_is_generated_when_none_is_set() {
    let config = ApiConfig {
        require_token: true,
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    let token = rig.server.token().expect("generated").to_owned();
    assert_eq!(token.len(), 32);
    assert_json_error(&get(rig.http(), "/api/items"), 401);
    assert_eq!(
        get(rig.http(), &format!("/api/items?token={token}")).status,
        200
    );
}

#[test]
fn a_short_configured_token_is_refused_at_start() {
    let catalogue = pliant_app::api::GiftCatalogue::builtin()
        .expect("builtins")
        .into_shared();
    let (handles, _runtime) = pliant_app::api::ApiHandles::link(catalogue, 16);
    let config = ApiConfig {
        token: Some("short".into()),
        ..ApiConfig::ephemeral()
    };
    assert!(pliant_app::api::ApiServer::start(config, handles).is_err());
}

#[test]
fn cross_origin_browser_requests_are_refused_unless_allowed() {
    let rig = Rig::start(unlimited(), 100);
    let body = br#"{"item": "box"}"#;
    let evil = [("Origin", "http://evil.example")];
    assert_json_error(&request(rig.http(), "POST", "/api/throw", &evil, body), 403);
    let own_origin = format!("http://{}", rig.http());
    let own = [("Origin", own_origin.as_str())];
    assert_eq!(
        request(rig.http(), "POST", "/api/throw", &own, body).status,
        202
    );
    drop(rig);

    let config = ApiConfig {
        allowed_origins: vec!["http://overlay.example".into()],
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    let overlay = [("Origin", "http://overlay.example")];
    assert_eq!(
        request(rig.http(), "POST", "/api/throw", &overlay, body).status,
        202
    );
    assert_json_error(&request(rig.http(), "POST", "/api/throw", &evil, body), 403);
}

#[test]
fn non_loopback_host_names_are_refused_without_a_token() {
    // A DNS-rebinding page reaches 127.0.0.1 under its own name.
    let rig = Rig::start(unlimited(), 100);
    let rebound = [("Host", "evil.example:8787")];
    assert_json_error(
        &request(rig.http(), "GET", "/api/items", &rebound, b""),
        403,
    );
    let localhost = [("Host", "localhost:8787")];
    assert_eq!(
        request(rig.http(), "GET", "/api/items", &localhost, b"").status,
        200
    );
    drop(rig);

    // With a token (the LAN setup) any host name is fine once the token is right.
    let config = ApiConfig {
        token: Some("lan-token-5678".into()),
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    let lan = [
        ("Host", "192.168.1.20:8787"),
        ("Authorization", "Bearer lan-token-5678"),
    ];
    assert_eq!(
        request(rig.http(), "GET", "/api/items", &lan, b"").status,
        200
    );
}

#[test]
fn a_port_in_use_is_a_bind_error() {
    let taken = std::net::TcpListener::bind("127.0.0.1:0").expect("bind");
    let port = taken.local_addr().expect("addr").port();
    let catalogue = pliant_app::api::GiftCatalogue::builtin()
        .expect("builtins")
        .into_shared();
    let (handles, _runtime) = pliant_app::api::ApiHandles::link(catalogue, 16);
    let config = ApiConfig {
        http_port: port,
        ..ApiConfig::ephemeral()
    };
    let error = pliant_app::api::ApiServer::start(config, handles).expect_err("port taken");
    assert!(
        matches!(error, pliant_app::api::ApiError::Bind { .. }),
        "{error}"
    );
}

#[test]
fn trigger_cooldowns_refuse_repeats() {
    let config = ApiConfig {
        trigger_cooldown_s: 30.0,
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    let fire = || post_json(rig.http(), "/api/trigger", r#"{"trigger": "Drop box"}"#);
    assert_eq!(fire().status, 202);
    let refused = fire();
    assert_json_error(&refused, 429);
    assert!(
        refused.json()["retry_after_s"]
            .as_f64()
            .is_some_and(|s| s > 25.0)
    );
    // Another trigger has its own cooldown.
    let other = post_json(rig.http(), "/api/trigger", r#"{"trigger": "10 t weight"}"#);
    assert_eq!(other.status, 202);
}

#[test]
fn user_items_added_while_serving_are_listed_and_throwable() {
    let rig = Rig::start(unlimited(), 100);
    let picture = image::RgbaImage::from_pixel(64, 32, image::Rgba([250, 200, 0, 255]));
    let path = std::env::temp_dir().join(format!("pliant-api-duck-{}.png", std::process::id()));
    picture.save(&path).expect("write PNG");
    let spec = pliant_app::api::UserItemSpec {
        name: "Rubber Duck".into(),
        picture: path.clone(),
        mass_kg: 0.2,
        size_m: 0.15,
        bounciness: 0.6,
    };
    let duck = rig
        .catalogue
        .write()
        .expect("lock")
        .add_user_item(&spec)
        .expect("added");
    let _ = std::fs::remove_file(&path);
    let items = get(rig.http(), "/api/items").json();
    let listed = items
        .as_array()
        .expect("array")
        .iter()
        .find(|i| i["id"] == "rubber-duck")
        .expect("the duck is listed")
        .clone();
    assert_eq!(listed["shape"], "png_box");
    assert_eq!(listed["guid"], duck.guid);
    let image = get(rig.http(), "/api/items/rubber-duck/image.png");
    let decoded = image::load_from_memory(&image.body)
        .expect("PNG")
        .to_rgba8();
    assert_eq!(decoded.dimensions(), (256, 256));
    assert_eq!(decoded.get_pixel(128, 128).0, [250, 200, 0, 255]);
    let response = post_json(rig.http(), "/api/throw", r#"{"item": "Rubber Duck"}"#);
    assert_eq!(response.json()["accepted"], 1);
    assert!(rig.sim.wait_for(WAIT, |c| {
        matches!(c.first(), Some(ApiCommand::Throw(o)) if o.item.id == "rubber-duck")
    }));
}
