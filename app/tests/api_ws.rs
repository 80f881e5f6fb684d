//! The `/ws` WebSocket over a real tokio-tungstenite client: hit events stream out after
//! the runtime publishes one, and commands sent as JSON messages reach the runtime.

mod api_support;

use std::time::Duration;

use api_support::ws::{Socket, WAIT, connect, first_hit_message, next_json, send_json};
use api_support::{Rig, unlimited};
use futures_util::SinkExt;
use pliant_app::api::{ApiCommand, ApiConfig, HitEvent};
use pliant_avatar::HumanoidBone;
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;
use tokio_tungstenite::tungstenite::client::IntoClientRequest;

async fn send(socket: &mut Socket, message: Value) {
    send_json(socket, &message).await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn hit_events_arrive_on_ws() {
    let rig = Rig::start(unlimited(), 100);
    let mut socket = connect(&format!("ws://{}/ws", rig.http())).await;
    let item = rig.catalogue.read().expect("lock").items()[0].clone();
    let hit = HitEvent::new("fox", HumanoidBone::Head, &item, [3.0, 4.0, 0.0]);
    let event = first_hit_message(&rig, &mut socket, &hit)
        .await
        .expect("a hit event within 5 s");
    assert_eq!(event["type"], "hit");
    assert_eq!(event["avatar"], "fox");
    assert_eq!(event["bone"], "head");
    assert_eq!(event["item"], "box");
    assert_eq!(event["impulse"], 5.0);
    let direction = event["direction"].as_array().expect("direction");
    assert!((direction[0].as_f64().expect("x") - 0.6).abs() < 1e-6);
    assert!((direction[1].as_f64().expect("y") - 0.8).abs() < 1e-6);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn commands_over_ws_reach_the_runtime() {
    let rig = Rig::start(unlimited(), 100);
    let mut socket = connect(&format!("ws://{}/ws", rig.http())).await;

    send(
        &mut socket,
        json!({ "type": "throw", "item": "plushie", "count": 2, "id": 7 }),
    )
    .await;
    let reply = next_json(&mut socket).await.expect("reply");
    assert_eq!(
        reply,
        json!({ "type": "accepted", "accepted": 2, "requested": 2, "id": 7 })
    );

    socket
        .send(Message::Text("{definitely not json".into()))
        .await
        .expect("sent");
    let reply = next_json(&mut socket).await.expect("reply");
    assert_eq!(
        (reply["type"].clone(), reply["status"].clone()),
        (json!("error"), json!(400))
    );

    send(
        &mut socket,
        json!({ "type": "throw", "item": "anvil", "id": "a" }),
    )
    .await;
    let reply = next_json(&mut socket).await.expect("reply");
    assert_eq!(
        (reply["status"].clone(), reply["id"].clone()),
        (json!(404), json!("a"))
    );

    send(&mut socket, json!({ "type": "dance" })).await;
    assert_eq!(next_json(&mut socket).await.expect("reply")["status"], 400);

    send(
        &mut socket,
        json!({ "type": "trigger", "trigger": "Drop box" }),
    )
    .await;
    assert_eq!(next_json(&mut socket).await.expect("reply")["accepted"], 1);

    send(&mut socket, json!({ "type": "clear" })).await;
    assert_eq!(
        next_json(&mut socket).await.expect("reply")["type"],
        "cleared"
    );

    assert!(rig.sim.wait_for(WAIT, |c| c.len() == 3));
    let received = rig.sim.received();
    assert!(matches!(&received[0], ApiCommand::Throw(o) if o.item.id == "plushie" && o.count == 2));
    assert!(matches!(&received[1], ApiCommand::ActivateTrigger { .. }));
    assert!(matches!(&received[2], ApiCommand::Clear));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn ws_upgrade_needs_the_token_when_one_is_set() {
    let config = ApiConfig {
        token: Some("ws-token-1234".into()),
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    let refused = tokio_tungstenite::connect_async(format!("ws://{}/ws", rig.http())).await;
    match refused {
        Err(tokio_tungstenite::tungstenite::Error::Http(response)) => {
            assert_eq!(response.status().as_u16(), 401);
        }
        other => panic!("expected a 401 refusal, got {other:?}"),
    }
    let _by_query = connect(&format!("ws://{}/ws?token=ws-token-1234", rig.http())).await;
    let mut request = format!("ws://{}/ws", rig.http())
        .into_client_request()
        .expect("request");
    request.headers_mut().insert(
        "Authorization",
        "Bearer ws-token-1234".parse().expect("header value"),
    );
    let (mut socket, _) = tokio_tungstenite::connect_async(request)
        .await
        .expect("bearer works");
    send(&mut socket, json!({ "type": "throw", "item": "box" })).await;
    assert_eq!(next_json(&mut socket).await.expect("reply")["accepted"], 1);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shutdown_is_prompt_with_sockets_open_and_frees_the_ports() {
    let rig = Rig::start(unlimited(), 100);
    let (http, tits) = (rig.http(), rig.tits());
    let _ws = connect(&format!("ws://{http}/ws")).await;
    let _events = connect(&format!("ws://{tits}/events")).await;
    let api_support::Rig { server, sim, .. } = rig;
    let started = std::time::Instant::now();
    tokio::task::spawn_blocking(move || server.shutdown())
        .await
        .expect("shutdown");
    let took = started.elapsed();
    assert!(took < Duration::from_secs(4), "shutdown took {took:?}");
    std::net::TcpListener::bind(http).expect("HTTP port free again");
    std::net::TcpListener::bind(tits).expect("T.I.T.S. port free again");
    drop(sim);
}
