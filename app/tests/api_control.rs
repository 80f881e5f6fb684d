//! The control API against the REAL runtime (sim thread, built-in avatar):
//! `POST /api/avatars/{index}` and `/ws` `avatar` messages change k_stiff, the controller and
//! the expression, `GET /api/state` shows the change, and bad values get a 400 naming the
//! field; the token rule is the one throws follow.

mod api_support;

use std::time::{Duration, Instant};

use api_support::ws::{connect, next_json, send_json};
use api_support::{get, headless, post_json, request};
use pliant_app::api::{ApiConfig, RateLimit};
use pliant_app::runtime::HeadlessServer;
use pliant_app::settings::Settings;
use serde_json::{Value, json};

/// A headless server on free ports, with `api` changes applied to unlimited defaults.
fn server(api: impl FnOnce(&mut ApiConfig)) -> HeadlessServer {
    let mut settings = Settings {
        api: ApiConfig {
            request_rate: RateLimit::OFF,
            command_rate: RateLimit::OFF,
            ..ApiConfig::ephemeral()
        },
        ..Settings::default()
    };
    api(&mut settings.api);
    headless(settings)
}

/// Polls `/api/state` until avatar 0 satisfies `done` (at most 10 s); returns avatar 0.
fn wait_for_avatar(server: &HeadlessServer, done: impl Fn(&Value) -> bool) -> Value {
    let addr = server.http_addr().expect("API up");
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        let avatar = get(addr, "/api/state").json()["avatars"][0].clone();
        if done(&avatar) || Instant::now() > deadline {
            return avatar;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Posts `body` to avatar `index`; the status and the JSON reply.
fn control(server: &HeadlessServer, index: &str, body: &str) -> (u16, Value) {
    let addr = server.http_addr().expect("API up");
    let response = post_json(addr, &format!("/api/avatars/{index}"), body);
    (response.status, response.json())
}

#[test]
fn k_stiff_method_and_expression_show_in_the_state() {
    let server = server(|_| {});
    let before = wait_for_avatar(&server, |a| a["method"] == "PLIANT");
    assert_eq!(before["slot"], 0);
    let names = before["expressions"].as_array().expect("expression names");
    assert!(names.contains(&json!("happy")), "{before}");

    let (status, reply) = control(&server, "0", r#"{"k_stiff": 5}"#);
    assert_eq!(status, 202, "{reply}");
    assert_eq!(reply["applied"]["k_stiff"], 5.0);
    let after = wait_for_avatar(&server, |a| a["k_stiff"] == 5.0);
    assert_eq!(after["k_stiff"], 5.0, "{after}");

    let body =
        r#"{"method": "pd-strong", "expression": {"name": "Happy", "weight": 0.5, "hold_s": 30}}"#;
    let (status, reply) = control(&server, "0", body);
    assert_eq!(status, 202, "{reply}");
    assert_eq!(reply["applied"]["method"], "pd-strong");
    assert_eq!(reply["applied"]["expression"]["name"], "happy");
    let after = wait_for_avatar(&server, |a| {
        a["method"] == "PD-STRONG" && a["expression"]["name"] == "happy"
    });
    assert_eq!(after["method"], "PD-STRONG", "{after}");
    assert_eq!(after["expression"]["weight"], 0.5, "{after}");
    let left = after["expression"]["left_s"].as_f64().expect("left_s");
    assert!(left > 0.0 && left <= 30.0, "{after}");
    assert_eq!(after["k_stiff"], 5.0, "k_stiff kept: {after}");

    // A short hold goes back by itself.
    let (status, _) = control(
        &server,
        "0",
        r#"{"expression": {"name": "happy", "hold_s": 0.2}}"#,
    );
    assert_eq!(status, 202);
    let after = wait_for_avatar(&server, |a| a.get("expression").is_none());
    assert!(after.get("expression").is_none(), "{after}");
}

#[test]
fn bad_values_get_a_400_naming_the_field() {
    let server = server(|_| {});
    wait_for_avatar(&server, |a| a["method"] == "PLIANT");
    let cases = [
        (r#"{"k_stiff": "x"}"#, "k_stiff"),
        (r#"{"k_stiff": 12}"#, "k_stiff"),
        (r#"{"method": "fast"}"#, "method"),
        (r#"{"method": 3}"#, "method"),
        (
            r#"{"expression": {"name": "no-such-face"}}"#,
            "expression.name",
        ),
        (
            r#"{"expression": {"name": "happy", "weight": 1.5}}"#,
            "expression.weight",
        ),
        (
            r#"{"expression": {"name": "happy", "hold_s": -1}}"#,
            "expression.hold_s",
        ),
        (r#"{"expression": "happy"}"#, "expression"),
        (r#"{"stiffness": 5}"#, "stiffness"),
    ];
    for (body, field) in cases {
        let (status, reply) = control(&server, "0", body);
        assert_eq!(status, 400, "{body}: {reply}");
        assert_eq!(reply["field"], field, "{body}: {reply}");
        let error = reply["error"].as_str().expect("error text");
        assert!(error.starts_with(field), "{body}: {reply}");
    }
    let (status, reply) = control(&server, "0", "{}");
    assert_eq!(status, 400, "{reply}");
    let (status, reply) = control(&server, "0", "not json");
    assert_eq!(status, 400, "{reply}");
    let (status, reply) = control(&server, "7", r#"{"k_stiff": 5}"#);
    assert_eq!(status, 404, "{reply}");
    assert!(reply["error"].is_string());
    let (status, reply) = control(&server, "x", r#"{"k_stiff": 5}"#);
    assert_eq!((status, &reply["field"]), (400, &json!("index")), "{reply}");
    // Nothing was applied.
    let avatar = wait_for_avatar(&server, |_| true);
    assert_eq!(avatar["method"], "PLIANT", "{avatar}");
}

#[test]
fn the_ws_form_sets_and_refuses_like_http() {
    let server = server(|_| {});
    wait_for_avatar(&server, |a| a["method"] == "PLIANT");
    let addr = server.http_addr().expect("API up");
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("tokio");
    runtime.block_on(async {
        let mut socket = connect(&format!("ws://{addr}/ws")).await;
        let set = json!({"type": "avatar", "index": 0, "k_stiff": 3, "method": "oneway", "id": 9});
        send_json(&mut socket, &set).await;
        let reply = next_json(&mut socket).await.expect("reply");
        assert_eq!(reply["type"], "avatar", "{reply}");
        assert_eq!(reply["id"], 9);
        assert_eq!(reply["applied"]["k_stiff"], 3.0);
        assert_eq!(reply["applied"]["method"], "oneway");
        let bad = json!({"type": "avatar", "index": 0, "k_stiff": "x"});
        send_json(&mut socket, &bad).await;
        let reply = next_json(&mut socket).await.expect("reply");
        assert_eq!(reply["type"], "error", "{reply}");
        assert_eq!(
            (&reply["status"], &reply["field"]),
            (&json!(400), &json!("k_stiff"))
        );
        let missing = json!({"type": "avatar", "index": 5, "k_stiff": 2});
        send_json(&mut socket, &missing).await;
        let reply = next_json(&mut socket).await.expect("reply");
        assert_eq!(reply["status"], 404, "{reply}");
    });
    let after = wait_for_avatar(&server, |a| a["method"] == "ONEWAY");
    assert_eq!(
        (&after["method"], &after["k_stiff"]),
        (&json!("ONEWAY"), &json!(3.0))
    );
}

#[test]
fn a_token_guards_control_as_it_guards_throws() {
    let server = server(|api| api.token = Some("control-test-token-0123456789".into()));
    let addr = server.http_addr().expect("API up");
    let body = br#"{"k_stiff": 4}"#;
    let refused = request(addr, "POST", "/api/avatars/0", &[], body);
    assert_eq!(refused.status, 401);
    let auth = [("Authorization", "Bearer control-test-token-0123456789")];
    let deadline = Instant::now() + Duration::from_secs(10);
    let accepted = loop {
        let response = request(addr, "POST", "/api/avatars/0", &auth, body);
        // Until the sim publishes its first state there is no avatar 0.
        if response.status != 404 || Instant::now() > deadline {
            break response;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    assert_eq!(accepted.status, 202);
}
