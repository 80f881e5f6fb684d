//! The T.I.T.S. socket as the clients streamers use talk to it: message sets replayed in
//! the shapes Streamer.bot and Cuebot (the public API README's), MixItUp (`sendImage` also
//! at the top level, no `errorOnMissingID`), Firebot (no `data` on list requests; reads
//! every hit field) and the C# client library (`data.triggerId`, `data` before the
//! envelope) send; envelope and data names in other cases (T.I.T.S. reads names ignoring
//! case); hit events with every field, from a fake sim and from the real runtime; the
//! socket on both `127.0.0.1` and `[::1]`; and the LAN mode without a token.

mod api_support;

use std::net::SocketAddr;

use api_support::ws::{self, Socket, WAIT, first_hit_message, next_json, send_json};
use api_support::{Rig, post_json, unlimited};
use base64::Engine;
use pliant_app::api::tits::NO_TRIGGER_ID;
use pliant_app::api::{ApiCommand, ApiConfig, HitEvent, RateLimit};
use pliant_avatar::HumanoidBone;
use serde_json::{Value, json};

/// Sends `message` as it is (each client's own envelope) and returns the reply.
async fn replay(socket: &mut Socket, message: Value) -> Value {
    send_json(socket, &message).await;
    let reply = next_json(socket).await.expect("a reply");
    assert_eq!(reply["apiName"], "TITSPublicApi", "{reply}");
    reply
}

/// The README's envelope (Streamer.bot, Cuebot, Firebot).
fn readme(request_id: &str, message_type: &str, data: Value) -> Value {
    json!({
        "apiName": "TITSPublicApi",
        "apiVersion": "1.0",
        "requestID": request_id,
        "messageType": message_type,
        "data": data,
    })
}

/// The C# client library's envelope: `data` first, as its records serialize.
fn csharp(request_id: &str, message_type: &str, data: Value) -> Value {
    let text = format!(
        r#"{{"data":{data},"requestID":"{request_id}","messageType":"{message_type}","apiName":"TITSPublicApi","apiVersion":"1.0"}}"#
    );
    serde_json::from_str(&text).expect("valid JSON")
}

async fn connect(addr: SocketAddr, path: &str) -> Socket {
    ws::connect(&format!("ws://{addr}{path}")).await
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn item_info_in_every_clients_shape() {
    let rig = Rig::start(unlimited(), 100);
    let mut socket = connect(rig.tits(), "/websocket").await;
    let guid = rig.guid("ball");
    for (shape, message) in [
        (
            "README",
            readme("i-1", "TITSItemInfoRequest", json!({ "itemID": guid })),
        ),
        (
            "C# client",
            csharp("i-2", "TITSItemInfoRequest", json!({ "itemID": guid })),
        ),
        (
            "lower case",
            readme("i-3", "TITSItemInfoRequest", json!({ "itemid": guid })),
        ),
        (
            "other-case envelope",
            json!({ "ApiName": "TITSPublicApi", "RequestID": "i-4",
                    "MessageType": "TITSItemInfoRequest", "Data": { "ItemId": guid } }),
        ),
    ] {
        let reply = replay(&mut socket, message).await;
        assert_eq!(
            reply["messageType"], "TITSItemInfoResponse",
            "{shape}: {reply}"
        );
        assert!(
            reply["requestID"]
                .as_str()
                .is_some_and(|id| id.starts_with("i-")),
            "{shape}"
        );
        let data = &reply["data"];
        assert_eq!(data["ID"], guid, "{shape}");
        assert_eq!(data["name"], "Ball", "{shape}");
        let png = base64::engine::general_purpose::STANDARD
            .decode(data["encodedImage"].as_str().expect("encodedImage"))
            .expect("base64");
        let picture =
            image::load_from_memory_with_format(&png, image::ImageFormat::Png).expect("a PNG");
        assert_eq!((picture.width(), picture.height()), (256, 256), "{shape}");
        assert_eq!(data["pliantID"], "ball");
        assert!(data["massKg"].as_f64().is_some_and(|m| m > 0.0));
        assert!(data["sizeM"].as_f64().is_some_and(|m| m > 0.0));
    }
    let without = replay(
        &mut socket,
        readme(
            "i-5",
            "TITSItemInfoRequest",
            json!({ "itemID": guid, "sendImage": false }),
        ),
    )
    .await;
    assert_eq!(without["data"]["encodedImage"], "");
    let unknown = replay(
        &mut socket,
        readme(
            "i-6",
            "TITSItemInfoRequest",
            json!({ "itemID": NO_TRIGGER_ID }),
        ),
    )
    .await;
    assert_eq!(unknown["messageType"], "APIError");
    assert_eq!(unknown["requestID"], "i-6");
    assert_eq!(unknown["data"]["errorID"], 404);
    let missing = replay(&mut socket, readme("i-7", "TITSItemInfoRequest", json!({}))).await;
    assert_eq!(missing["data"]["errorID"], 400);
    assert!(
        missing["data"]["message"]
            .as_str()
            .is_some_and(|m| m.contains("itemID"))
    );
}

/// Firebot's integration sends the list and trigger requests without `data`, `sendImage`
/// beside the envelope.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn firebot_requests_without_data() {
    let rig = Rig::start(unlimited(), 100);
    let mut socket = connect(rig.tits(), "/websocket").await;
    let list = json!({ "apiName": "TITSPublicApi", "apiVersion": "1.0", "requestID": "f-1",
                       "messageType": "TITSItemListRequest", "sendImage": false });
    let reply = replay(&mut socket, list).await;
    assert_eq!(reply["messageType"], "TITSItemListResponse", "{reply}");
    let items = reply["data"]["items"].as_array().expect("items");
    assert!(!items.is_empty() && items.iter().all(|i| i["encodedImage"] == ""));
    let triggers = json!({ "apiName": "TITSPublicApi", "apiVersion": "1.0", "requestID": "f-2",
                           "messageType": "TITSTriggerListRequest" });
    let reply = replay(&mut socket, triggers).await;
    assert_eq!(reply["messageType"], "TITSTriggerListResponse", "{reply}");
    assert_eq!(reply["triggerCount"], 3);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn throws_in_every_clients_shape() {
    let rig = Rig::start(unlimited(), 1000);
    let mut socket = connect(rig.tits(), "/websocket").await;
    let (box_id, ball_id) = (rig.guid("box"), rig.guid("ball"));
    // MixItUp reads the list without pictures, `sendImage` in and beside `data`.
    let mut list = readme("m-0", "TITSItemListRequest", json!({ "sendImage": false }));
    list["sendImage"] = json!(false);
    let reply = replay(&mut socket, list).await;
    assert_eq!(reply["messageType"], "TITSItemListResponse");
    let items = reply["data"]["items"].as_array().expect("items");
    assert!(items.iter().all(|i| i["encodedImage"] == ""));
    let messages = [
        // MixItUp: one ID, no errorOnMissingID.
        readme(
            "m-1",
            "TITSThrowItemsRequest",
            json!({ "items": [box_id], "delayTime": 0.1, "amountOfThrows": 3 }),
        ),
        // The C# client: every field, data first.
        csharp(
            "c-1",
            "TITSThrowItemsRequest",
            json!({ "items": [box_id, ball_id], "delayTime": 0.05, "amountOfThrows": 4, "errorOnMissingID": true }),
        ),
        // Streamer.bot / Cuebot: the README's example.
        readme(
            "s-1",
            "TITSThrowItemsRequest",
            json!({ "items": [ball_id], "delayTime": 0.05, "amountOfThrows": 2, "errorOnMissingID": false }),
        ),
        // A client writing names in its own case.
        json!({ "apiname": "TITSPublicApi", "requestid": "x-1", "messagetype": "TITSThrowItemsRequest",
                "DATA": { "Items": [box_id], "DelayTime": 0.2, "AmountOfThrows": 1 } }),
    ];
    let expected = [3, 4, 2, 1];
    for (message, want) in messages.into_iter().zip(expected) {
        let id = message
            .as_object()
            .and_then(|m| m.iter().find(|(k, _)| k.eq_ignore_ascii_case("requestID")))
            .map(|(_, v)| v.clone())
            .expect("a requestID");
        let reply = replay(&mut socket, message).await;
        assert_eq!(reply["messageType"], "TITSThrowItemsResponse", "{reply}");
        assert_eq!(reply["requestID"], id);
        assert_eq!(reply["data"]["numberOfThrownItems"], want, "{reply}");
    }
    assert!(rig.sim.wait_for(WAIT, |c| c.len() == 4));
    let received = rig.sim.received();
    let counts: Vec<u64> = received.iter().map(ApiCommand::gift_count).collect();
    assert_eq!(counts, [3, 4, 2, 1]);
    let last = received[3].orders();
    assert!(
        (last[0].interval_s - 0.2).abs() < 1e-6,
        "DelayTime read in any case"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn triggers_by_trigger_id_in_any_case() {
    let rig = Rig::start(unlimited(), 1000);
    let mut events = connect(rig.tits(), "/events").await;
    let mut socket = connect(rig.tits(), "/websocket").await;
    let list = replay(
        &mut socket,
        csharp("t-0", "TITSTriggerListRequest", json!({})),
    )
    .await;
    let triggers = list["data"]["triggers"].as_array().expect("triggers");
    let drop_box = triggers
        .iter()
        .find(|t| t["name"] == "Drop box")
        .expect("the Drop box trigger");
    let id = drop_box["ID"].as_str().expect("ID").to_owned();
    // The C# client sends `triggerId`.
    let reply = replay(
        &mut socket,
        csharp(
            "t-1",
            "TITSTriggerActivateRequest",
            json!({ "triggerId": id }),
        ),
    )
    .await;
    assert_eq!(
        reply["messageType"], "TITSTriggerActivateResponse",
        "{reply}"
    );
    assert_eq!(reply["requestID"], "t-1");
    let activated = next_json(&mut events).await.expect("activated event");
    assert_eq!(activated["messageType"], "TITSTriggerActivatedEvent");
    assert_eq!(activated["data"]["triggerID"], id);
    assert_eq!(activated["data"]["triggerName"], "Drop box");
    let ended = next_json(&mut events).await.expect("ended event");
    assert_eq!(ended["messageType"], "TITSTriggerEndedEvent");
    assert_eq!(ended["data"]["triggerName"], "Drop box");
    // Cuebot sends an unknown id with a known name: the name is used, as T.I.T.S. does.
    let reply = replay(
        &mut socket,
        readme(
            "t-2",
            "TITSTriggerActivateRequest",
            json!({ "triggerID": "a0ce3831-3c3e-4474-b4e4-19ab98dc73dd", "triggerName": "barrage" }),
        ),
    )
    .await;
    assert_eq!(
        reply["messageType"], "TITSTriggerActivateResponse",
        "{reply}"
    );
    assert_eq!(reply["data"]["triggerName"], "Barrage");
    // An empty id with a name (the README's fallback), and `TriggerID` in other cases.
    for data in [
        json!({ "triggerID": "", "triggerName": "Drop box" }),
        json!({ "TRIGGERID": id }),
        json!({ "TriggerName": "drop box" }),
    ] {
        let reply = replay(
            &mut socket,
            readme("t-3", "TITSTriggerActivateRequest", data.clone()),
        )
        .await;
        assert_eq!(
            reply["messageType"], "TITSTriggerActivateResponse",
            "{data}: {reply}"
        );
    }
    assert!(rig.sim.wait_for(WAIT, |c| c.len() == 5));
    let names: Vec<String> = rig
        .sim
        .received()
        .iter()
        .filter_map(|c| c.trigger().map(|t| t.name.clone()))
        .collect();
    assert_eq!(
        names,
        ["Drop box", "Barrage", "Drop box", "Drop box", "Drop box"]
    );
    let unknown = replay(
        &mut socket,
        csharp(
            "t-4",
            "TITSTriggerActivateRequest",
            json!({ "triggerId": NO_TRIGGER_ID }),
        ),
    )
    .await;
    assert_eq!(unknown["messageType"], "APIError");
    assert_eq!(unknown["data"]["errorID"], 404);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn hit_events_carry_every_field() {
    let rig = Rig::start(unlimited(), 100);
    let mut events = connect(rig.tits(), "/events").await;
    let (item, trigger) = {
        let catalogue = rig.catalogue.read().expect("lock");
        let item = catalogue.find_item("plushie").expect("plushie").clone();
        let trigger = catalogue.find_trigger("Barrage").expect("Barrage").clone();
        (item, trigger)
    };
    let thrown =
        HitEvent::new("fox", HumanoidBone::Head, &item, [0.0, 0.0, 3.5]).with_trigger(&trigger);
    let event = first_hit_message(&rig, &mut events, &thrown)
        .await
        .expect("a TITSHitEvent within 5 s");
    assert_eq!(event["messageType"], "TITSHitEvent");
    let data = &event["data"];
    // What Firebot's integration reads, field by field.
    assert_eq!(data["itemID"], item.guid);
    assert_eq!(data["itemName"], item.name);
    assert_eq!(data["triggerID"], trigger.id);
    assert_eq!(data["triggerName"], "Barrage");
    assert_eq!(data["strength"], 3.5, "strength is the impulse in N·s");
    assert_eq!(data["direction"]["x"], 0.0);
    assert_eq!(data["direction"]["y"], 0.0);
    assert_eq!(data["direction"]["z"], 1.0);
    // A hit no trigger threw: the empty GUID and "".
    let plain = HitEvent::new("fox", HumanoidBone::Head, &item, [2.0, 0.0, 0.0]);
    rig.sim.hits.publish(plain);
    let event = next_json(&mut events).await.expect("a second TITSHitEvent");
    assert_eq!(event["data"]["triggerID"], NO_TRIGGER_ID);
    assert_eq!(event["data"]["triggerName"], "");
    assert_eq!(event["data"]["itemName"], item.name);
}

/// Whether this machine can listen on `[::1]` at all.
fn ipv6_loopback() -> Result<(), std::io::Error> {
    std::net::TcpListener::bind("[::1]:0").map(drop)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_socket_answers_on_both_loopbacks() {
    let rig = Rig::start(unlimited(), 100);
    let addrs = rig.server.tits_addrs().to_vec();
    assert!(
        addrs[0].ip().is_loopback() && addrs[0].is_ipv4(),
        "{addrs:?}"
    );
    let v6 = addrs.iter().find(|a| a.is_ipv6()).copied();
    if let Err(e) = ipv6_loopback() {
        assert!(v6.is_none(), "no IPv6 here, yet the server claims {v6:?}");
        let why = format!("an IPv6 loopback ([::1] cannot be bound: {e})");
        if !pliant_testkit::require(false, "the_socket_answers_on_both_loopbacks", &why) {
            return;
        }
    }
    let v6 = v6.expect("IPv6 works here, so the T.I.T.S. socket listens on [::1] too");
    assert_eq!(v6.port(), addrs[0].port(), "one port for both families");
    assert!(
        rig.server.http_addrs().iter().any(SocketAddr::is_ipv6),
        "the HTTP server listens on [::1] too: {:?}",
        rig.server.http_addrs()
    );
    for addr in [addrs[0], v6] {
        let mut events = connect(addr, "/events").await;
        let mut socket = connect(addr, "/websocket").await;
        let reply = replay(
            &mut socket,
            readme(
                "l-1",
                "TITSItemInfoRequest",
                json!({ "itemID": rig.guid("box") }),
            ),
        )
        .await;
        assert_eq!(reply["messageType"], "TITSItemInfoResponse", "on {addr}");
        let reply = replay(
            &mut socket,
            csharp(
                "l-2",
                "TITSTriggerActivateRequest",
                json!({ "triggerId": "Drop box" }),
            ),
        )
        .await;
        assert_eq!(
            reply["messageType"], "TITSTriggerActivateResponse",
            "on {addr}"
        );
        let activated = next_json(&mut events).await.expect("an event");
        assert_eq!(activated["data"]["triggerName"], "Drop box", "on {addr}");
    }
    let http_v6 = rig
        .server
        .http_addrs()
        .iter()
        .find(|a| a.is_ipv6())
        .copied()
        .expect("HTTP on [::1]");
    let response = post_json(http_v6, "/api/throw", r#"{"item": "box"}"#);
    assert_eq!(response.status, 202, "HTTP on {http_v6}");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lan_mode_needs_no_token_and_keeps_the_rate_limit() {
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    let config = ApiConfig {
        tits_lan: true,
        command_rate: RateLimit {
            per_second: 0.5,
            burst: 1.0,
        },
        ..unlimited()
    };
    let rig = Rig::start(config, 100);
    assert!(rig.server.tits_lan());
    assert!(
        rig.server.token().is_none(),
        "HTTP stays on loopback, without a token"
    );
    let tits = rig.tits();
    assert!(tits.ip().is_unspecified(), "every interface: {tits}");
    // A client on the LAN reaches the socket under the machine's LAN address.
    let local = SocketAddr::from(([127, 0, 0, 1], tits.port()));
    let mut request = format!("ws://{local}/websocket")
        .into_client_request()
        .expect("request");
    request.headers_mut().insert(
        "Host",
        format!("192.168.1.20:{}", tits.port())
            .parse()
            .expect("header"),
    );
    let (mut socket, _) = tokio_tungstenite::connect_async(request)
        .await
        .expect("LAN mode answers any Host without a token");
    let throw = readme(
        "n-1",
        "TITSThrowItemsRequest",
        json!({ "items": [rig.guid("box")] }),
    );
    let first = replay(&mut socket, throw.clone()).await;
    assert_eq!(first["data"]["numberOfThrownItems"], 1, "{first}");
    let second = replay(&mut socket, throw).await;
    assert_eq!(second["messageType"], "APIError");
    assert_eq!(second["data"]["errorID"], 429, "rate limits stay on");
    // Browser pages are still refused.
    let mut page = format!("ws://{local}/websocket")
        .into_client_request()
        .expect("request");
    page.headers_mut()
        .insert("Origin", "https://evil.example".parse().expect("header"));
    let refused = tokio_tungstenite::connect_async(page).await;
    assert!(
        matches!(&refused, Err(tokio_tungstenite::tungstenite::Error::Http(r)) if r.status() == 403),
        "{refused:?}"
    );
    // The HTTP server keeps refusing names that are not loopback.
    let response = api_support::request(
        rig.http(),
        "GET",
        "/api/state",
        &[("Host", "192.168.1.20:8787")],
        b"",
    );
    assert_eq!(response.status, 403);
}

/// The real runtime: a trigger's box falls on the avatar's head, and the hit on `/events`
/// names the trigger that threw it.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_runtime_names_the_trigger_on_its_hits() {
    let settings = pliant_app::settings::Settings {
        api: unlimited(),
        ..pliant_app::settings::Settings::default()
    };
    let server = tokio::task::spawn_blocking(move || api_support::headless(settings))
        .await
        .expect("starts");
    let tits = server.tits_addr().expect("T.I.T.S. up");
    let mut events = connect(tits, "/events").await;
    let mut socket = connect(tits, "/websocket").await;
    let reply = replay(
        &mut socket,
        csharp(
            "r-1",
            "TITSTriggerActivateRequest",
            json!({ "triggerId": "Drop box" }),
        ),
    )
    .await;
    assert_eq!(
        reply["messageType"], "TITSTriggerActivateResponse",
        "{reply}"
    );
    let deadline = tokio::time::Instant::now() + std::time::Duration::from_secs(20);
    let hit = loop {
        let left = deadline.saturating_duration_since(tokio::time::Instant::now());
        let Ok(Some(event)) = tokio::time::timeout(left, next_json(&mut events)).await else {
            break None;
        };
        if event["messageType"] == "TITSHitEvent" {
            break Some(event);
        }
    };
    let hit = hit.expect("the dropped box hits within 20 s");
    assert_eq!(hit["data"]["itemName"], "Box");
    assert_eq!(hit["data"]["triggerName"], "Drop box");
    assert_ne!(hit["data"]["triggerID"], NO_TRIGGER_ID);
    assert!(hit["data"]["strength"].as_f64().is_some_and(|s| s > 0.0));
    tokio::task::spawn_blocking(move || server.shutdown())
        .await
        .expect("stops");
}
