//! The sim thread's supervisor, against the real runtime: a crash injected into the sim
//! thread is restarted and reported (a notice for the GUI's status line, `"sim"` in
//! `/api/state`) within 2 s; three crashes in a row give up and say `"failed"`.

mod api_support;

use std::time::{Duration, Instant};

use api_support::{get, headless, post_json};
use pliant_app::api::{ApiConfig, SimHealth};
use pliant_app::runtime::{Command, HeadlessServer, Notice};
use pliant_app::settings::Settings;
use serde_json::Value;

fn server() -> HeadlessServer {
    let settings = Settings {
        api: ApiConfig::ephemeral(),
        ..Settings::default()
    };
    headless(settings)
}

fn state(server: &HeadlessServer) -> Value {
    let response = get(server.http_addr().expect("API up"), "/api/state");
    assert_eq!(response.status, 200);
    response.json()
}

/// Polls `/api/state` every 20 ms until `done` or `timeout`; returns every `sim` value seen
/// and the last state.
fn watch(
    server: &HeadlessServer,
    timeout: Duration,
    done: impl Fn(&Value) -> bool,
) -> (Vec<String>, Value, Duration) {
    let start = Instant::now();
    let mut seen: Vec<String> = Vec::new();
    loop {
        let s = state(server);
        let sim = s["sim"].as_str().unwrap_or("missing").to_string();
        if seen.last() != Some(&sim) {
            seen.push(sim);
        }
        if done(&s) || start.elapsed() > timeout {
            return (seen, s, start.elapsed());
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

#[test]
fn an_injected_crash_is_restarted_and_reported_within_2_s() {
    let server = server();
    assert_eq!(state(&server)["sim"], "running");
    server.runtime().drain_notices();
    server.runtime().send(Command::CrashForTest);
    let (seen, last, took) = watch(&server, Duration::from_secs(5), |s| {
        s["sim"] == "running" && s["sim_restarts"] == 1
    });
    eprintln!("sim states seen: {seen:?}, recovered after {took:?}: {last}");
    assert!(took < Duration::from_secs(2), "took {took:?}");
    assert!(seen.contains(&"restarting".to_string()), "{seen:?}");
    assert!(
        last["sim_error"]
            .as_str()
            .is_some_and(|e| e.contains("CrashForTest")),
        "{last}"
    );
    assert_eq!(server.runtime().sim_health(), SimHealth::Running);
    // The app learns which avatar files are in use now (the GUI stops remembering the one
    // that crashed): here the built-in one.
    assert_eq!(server.runtime().take_restarted_avatars(), Some(vec![None]));
    assert_eq!(server.runtime().take_restarted_avatars(), None, "once");
    let notices = server.runtime().drain_notices();
    assert!(
        notices
            .iter()
            .any(|n| matches!(n, Notice::Error(t) if t.contains("restarted"))),
        "{notices:?}"
    );
    // It steps again: the rate is measured afresh and throws are taken.
    std::thread::sleep(Duration::from_millis(600));
    assert!(state(&server)["sim_rate_hz"].as_f64().unwrap_or(0.0) > 30.0);
    let thrown = post_json(
        server.http_addr().expect("API up"),
        "/api/throw",
        r#"{"item": "box"}"#,
    );
    assert_eq!(thrown.status, 202, "{:?}", thrown.body);
    server.shutdown();
}

#[test]
fn repeated_crashes_end_in_failed_and_refuse_throws() {
    let server = server();
    for round in 1..=3 {
        server.runtime().send(Command::CrashForTest);
        let (_, last, _) = watch(&server, Duration::from_secs(5), |s| {
            s["sim_restarts"] == round && s["sim"] != "restarting"
        });
        eprintln!("after crash {round}: {last}");
    }
    let (_, last, _) = watch(&server, Duration::from_secs(2), |s| s["sim"] == "failed");
    assert_eq!(last["sim"], "failed", "{last}");
    assert_eq!(server.runtime().sim_health(), SimHealth::Failed);
    let thrown = post_json(
        server.http_addr().expect("API up"),
        "/api/throw",
        r#"{"item": "box"}"#,
    );
    assert_eq!(thrown.status, 503, "{:?}", thrown.body);
    // The runtime still shuts down promptly.
    let start = Instant::now();
    server.shutdown();
    assert!(start.elapsed() < Duration::from_secs(3));
}
