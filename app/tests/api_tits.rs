//! The T.I.T.S.-compatible WebSocket over a real tokio-tungstenite client: item list,
//! throw and trigger round trips on `/websocket` (and `/`), and `TITSHitEvent` plus trigger
//! events on `/events`.

mod api_support;

use api_support::ws::{self, Socket, WAIT, first_hit_message, next_json, send_json};
use api_support::{Rig, unlimited};
use base64::Engine;
use futures_util::SinkExt;
use pliant_app::api::{ApiCommand, ApiConfig, HitEvent, RateLimit};
use pliant_avatar::HumanoidBone;
use serde_json::{Value, json};
use tokio_tungstenite::tungstenite::Message;

async fn connect(rig: &Rig, path: &str) -> Socket {
    ws::connect(&format!("ws://{}{path}", rig.tits())).await
}

/// Sends a T.I.T.S. request and returns the response.
async fn ask(socket: &mut Socket, request_id: &str, message_type: &str, data: Value) -> Value {
    let request = json!({
        "apiName": "TITSPublicApi",
        "apiVersion": "1.0",
        "requestID": request_id,
        "messageType": message_type,
        "data": data,
    });
    send_json(socket, &request).await;
    let response = next_json(socket).await.expect("a response");
    assert_eq!(response["apiName"], "TITSPublicApi");
    assert_eq!(response["apiVersion"], "1.0");
    assert_eq!(response["requestID"], request_id, "requestID echoed");
    assert!(
        response["timestamp"]
            .as_u64()
            .is_some_and(|t| t > 133_000_000_000_000_000)
    );
    response
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn item_list_round_trip() {
    let rig = Rig::start(unlimited(), 100);
    for path in ["/websocket", "/"] {
        let mut socket = connect(&rig, path).await;
        let response = ask(&mut socket, "list-1", "TITSItemListRequest", json!({})).await;
        assert_eq!(response["messageType"], "TITSItemListResponse");
        let items = response["data"]["items"].as_array().expect("items");
        assert_eq!(items.len(), 4);
        assert_eq!(items[0]["ID"], rig.guid("box"));
        assert_eq!(items[0]["name"], "Box");
        for item in items {
            let encoded = item["encodedImage"].as_str().expect("encodedImage");
            let png = base64::engine::general_purpose::STANDARD
                .decode(encoded)
                .expect("base64");
            let picture =
                image::load_from_memory_with_format(&png, image::ImageFormat::Png).expect("a PNG");
            assert_eq!((picture.width(), picture.height()), (256, 256));
        }
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn throw_round_trip_picks_among_the_ids() {
    let rig = Rig::start(unlimited(), 100);
    let mut socket = connect(&rig, "/websocket").await;
    let (box_id, ball_id) = (rig.guid("box"), rig.guid("ball"));
    let response = ask(
        &mut socket,
        "throw-1",
        "TITSThrowItemsRequest",
        json!({ "items": [box_id, ball_id], "delayTime": 0.1, "amountOfThrows": 10, "errorOnMissingID": false }),
    )
    .await;
    assert_eq!(response["messageType"], "TITSThrowItemsResponse");
    assert_eq!(response["data"]["numberOfThrownItems"], 10);
    assert!(rig.sim.wait_for(WAIT, |c| !c.is_empty()));
    let received = rig.sim.received();
    assert_eq!(received.len(), 1, "one command per request");
    assert_eq!(received[0].gift_count(), 10);
    let mut next_slot = 0.0f32;
    for order in received[0].orders() {
        assert!(["box", "ball"].contains(&order.item.id.as_str()));
        assert!((order.interval_s - 0.1).abs() < 1e-6);
        // Runs follow each other: each starts where the previous one ended.
        assert!(
            (order.delay_s - next_slot).abs() < 1e-4,
            "{} vs {next_slot}",
            order.delay_s
        );
        next_slot = order.delay_s + order.count as f32 * order.interval_s;
    }

    // Missing IDs: ignored by default, an APIError when asked for.
    let response = ask(
        &mut socket,
        "throw-2",
        "TITSThrowItemsRequest",
        json!({ "items": ["00000000-0000-0000-0000-000000000000", rig.guid("plushie")], "amountOfThrows": 2 }),
    )
    .await;
    assert_eq!(response["data"]["numberOfThrownItems"], 2);
    let response = ask(
        &mut socket,
        "throw-3",
        "TITSThrowItemsRequest",
        json!({ "items": ["00000000-0000-0000-0000-000000000000"], "errorOnMissingID": true }),
    )
    .await;
    assert_eq!(response["messageType"], "APIError");
    assert_eq!(response["data"]["errorID"], 404);
    assert!(response["data"]["message"].as_str().is_some());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_requests_get_api_errors() {
    let rig = Rig::start(unlimited(), 100);
    let mut socket = connect(&rig, "/websocket").await;
    socket
        .send(Message::Text("{{{ nope".into()))
        .await
        .expect("sent");
    let response = next_json(&mut socket).await.expect("a response");
    assert_eq!(response["messageType"], "APIError");
    assert_eq!(response["data"]["errorID"], 400);
    let response = ask(&mut socket, "x", "TITSDanceRequest", json!({})).await;
    assert_eq!(response["messageType"], "APIError");
    let response = ask(
        &mut socket,
        "y",
        "TITSThrowItemsRequest",
        json!({ "items": "box" }),
    )
    .await;
    assert_eq!(response["data"]["errorID"], 400);
    let response = ask(&mut socket, "z", "TITSTriggerActivateRequest", json!({})).await;
    assert_eq!(response["data"]["errorID"], 400);
    // The connection survives all of it.
    let response = ask(&mut socket, "ok", "TITSTriggerListRequest", json!({})).await;
    assert_eq!(response["messageType"], "TITSTriggerListResponse");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn trigger_round_trip_with_events() {
    let rig = Rig::start(unlimited(), 100);
    let mut events = connect(&rig, "/events").await;
    let mut socket = connect(&rig, "/websocket").await;
    let response = ask(&mut socket, "t-1", "TITSTriggerListRequest", json!({})).await;
    assert_eq!(response["triggerCount"], 3);
    let triggers = response["data"]["triggers"].as_array().expect("triggers");
    let barrage = triggers
        .iter()
        .find(|t| t["name"] == "Barrage")
        .expect("the Barrage trigger");
    let id = barrage["ID"].as_str().expect("ID").to_owned();

    let response = ask(
        &mut socket,
        "t-2",
        "TITSTriggerActivateRequest",
        json!({ "triggerID": id }),
    )
    .await;
    assert_eq!(response["messageType"], "TITSTriggerActivateResponse");
    assert!(rig.sim.wait_for(WAIT, |c| !c.is_empty()));
    let received = rig.sim.received();
    let ApiCommand::ActivateTrigger { trigger, throws } = &received[0] else {
        panic!("expected ActivateTrigger, got {received:?}");
    };
    assert_eq!(trigger.id, id);
    assert_eq!(throws.iter().map(|t| t.count).sum::<u32>(), 20);

    let activated = next_json(&mut events).await.expect("activated event");
    assert_eq!(activated["messageType"], "TITSTriggerActivatedEvent");
    assert_eq!(activated["data"]["triggerID"], id);
    // 20 throws 0.05 s apart: the last is 0.95 s after the first.
    let ended = next_json(&mut events).await.expect("ended event");
    assert_eq!(ended["messageType"], "TITSTriggerEndedEvent");
    assert_eq!(ended["data"]["triggerID"], id);

    let response = ask(
        &mut socket,
        "t-3",
        "TITSTriggerActivateRequest",
        json!({ "triggerID": "nope" }),
    )
    .await;
    assert_eq!(response["data"]["errorID"], 404);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn hit_events_are_broadcast_as_tits_hit_events() {
    let rig = Rig::start(unlimited(), 100);
    let mut events = connect(&rig, "/events").await;
    let item = rig.catalogue.read().expect("lock").items()[3].clone();
    let hit = HitEvent::new("fox", HumanoidBone::Head, &item, [0.0, 24.5, 0.0]);
    let event = first_hit_message(&rig, &mut events, &hit)
        .await
        .expect("a TITSHitEvent within 5 s");
    assert_eq!(event["apiName"], "TITSPublicApi");
    assert_eq!(event["messageType"], "TITSHitEvent");
    assert_eq!(event["data"]["itemID"], rig.guid("plushie"));
    assert_eq!(event["data"]["strength"], 24.5);
    assert_eq!(
        event["data"]["direction"],
        json!({ "x": 0.0, "y": 1.0, "z": 0.0, "magnitude": 1.0, "sqrMagnitude": 1.0 })
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn tits_throws_are_rate_limited_and_token_guarded() {
    let config = ApiConfig {
        token: Some("tits-token-99".into()),
        command_rate: RateLimit {
            per_second: 0.5,
            burst: 1.0,
        },
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    let refused = tokio_tungstenite::connect_async(format!("ws://{}/websocket", rig.tits())).await;
    assert!(
        matches!(&refused, Err(tokio_tungstenite::tungstenite::Error::Http(r)) if r.status() == 401),
        "{refused:?}"
    );
    let mut socket = connect(&rig, "/websocket?token=tits-token-99").await;
    let throw = json!({ "items": [rig.guid("box")], "amountOfThrows": 1 });
    let first = ask(&mut socket, "1", "TITSThrowItemsRequest", throw.clone()).await;
    assert_eq!(first["data"]["numberOfThrownItems"], 1);
    let second = ask(&mut socket, "2", "TITSThrowItemsRequest", throw).await;
    assert_eq!(second["messageType"], "APIError");
    assert_eq!(second["data"]["errorID"], 429);
    assert!(
        second["data"]["retryAfterS"]
            .as_f64()
            .is_some_and(|s| s > 0.0)
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn browser_overlays_connect_when_their_origin_is_allowed() {
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    let config = ApiConfig {
        allowed_origins: vec!["https://overlay.example".into()],
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    let mut request = format!("ws://{}/websocket", rig.tits())
        .into_client_request()
        .expect("request");
    request.headers_mut().insert(
        "Origin",
        "https://overlay.example".parse().expect("header value"),
    );
    let (mut socket, _) = tokio_tungstenite::connect_async(request)
        .await
        .expect("T.I.T.S. accepts an allowed origin");
    let response = ask(&mut socket, "o", "TITSTriggerListRequest", json!({})).await;
    assert_eq!(response["messageType"], "TITSTriggerListResponse");
}
