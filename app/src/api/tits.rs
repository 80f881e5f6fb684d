//! A T.I.T.S.-compatible WebSocket server (port 42069 by default), so Streamer.bot, MixItUp
//! and Cuebot setups written for T.I.T.S. throw at the pliant avatar unchanged.
//!
//! Requests arrive on `/websocket` (and `/`); broadcasts go out on `/events`. Every message
//! carries the envelope `apiName: "TITSPublicApi"`, `apiVersion: "1.0"`, `requestID` (echoed)
//! and `messageType`; responses add `timestamp` (100 ns ticks since 1601, as T.I.T.S. sends)
//! and `data`. Refusals are `messageType: "APIError"` with `data.errorID` (the HTTP status
//! the same refusal gets on the REST API) and `data.message`.

use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{SystemTime, UNIX_EPOCH};

use axum::Router;
use axum::extract::ws::rejection::WebSocketUpgradeRejection;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{ConnectInfo, State};
use axum::middleware;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use base64::Engine;
use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use tokio::sync::broadcast;
use tokio::sync::broadcast::error::RecvError;

use super::desk::{Caller, Desk, TriggerEvent};
use super::error::RequestError;
use super::link::HitEvent;
use super::{http, ws};
use crate::sync::RwLockExt as _;

/// The `apiName` of every T.I.T.S. message.
pub const API_NAME: &str = "TITSPublicApi";
/// The `apiVersion` of every T.I.T.S. message.
pub const API_VERSION: &str = "1.0";

/// Seconds between 1601-01-01 (the Windows FILETIME epoch T.I.T.S. timestamps count from)
/// and the Unix epoch.
const FILETIME_UNIX_OFFSET_S: u64 = 11_644_473_600;

/// The routes of the T.I.T.S. server.
pub(crate) fn router(desk: Arc<Desk>) -> Router {
    Router::new()
        .route("/", get(requests_upgrade))
        .route("/websocket", get(requests_upgrade))
        .route("/events", get(events_upgrade))
        .fallback(http::not_found)
        .layer(middleware::from_fn_with_state(
            (Arc::clone(&desk), http::Origins::Any),
            http::guard,
        ))
        .layer(middleware::from_fn_with_state(
            Arc::clone(&desk),
            origin_guard,
        ))
        .with_state(desk)
}

/// Refuses browser pages: T.I.T.S. clients (Streamer.bot, MixItUp, bots) send no `Origin`,
/// while a page the streamer happens to open does, and must not be able to throw. Origins
/// listed in `allowed_origins` (an overlay of one's own) may connect.
async fn origin_guard(
    State(desk): State<Arc<Desk>>,
    request: axum::extract::Request,
    next: middleware::Next,
) -> Response {
    match request.headers().get(axum::http::header::ORIGIN) {
        None => next.run(request).await,
        Some(origin) => {
            let origin = origin.to_str().unwrap_or("");
            let allowed = desk
                .config
                .allowed_origins
                .iter()
                .any(|a| a == "*" || a.eq_ignore_ascii_case(origin));
            if allowed {
                next.run(request).await
            } else {
                RequestError::new(
                    axum::http::StatusCode::FORBIDDEN,
                    format!(
                        "browser origin {origin:?} refused: add it to allowed_origins to let a page use the T.I.T.S. socket"
                    ),
                )
                .into_response()
            }
        }
    }
}

/// Now as T.I.T.S. stamps it: 100 ns ticks since 1601-01-01 UTC.
pub fn timestamp_now() -> u64 {
    let since_unix = SystemTime::now()
        .duration_since(UNIX_EPOCH)
        .unwrap_or_default();
    (since_unix.as_secs() + FILETIME_UNIX_OFFSET_S) * 10_000_000
        + u64::from(since_unix.subsec_nanos() / 100)
}

fn envelope(request_id: &str, message_type: &str, data: Value) -> Value {
    json!({
        "apiName": API_NAME,
        "apiVersion": API_VERSION,
        "timestamp": timestamp_now(),
        "requestID": request_id,
        "messageType": message_type,
        "data": data,
    })
}

fn api_error(request_id: &str, error: &RequestError) -> Value {
    let mut data = json!({ "errorID": error.status.as_u16(), "message": error.message });
    if let Some(seconds) = error.retry_after_s {
        data["retryAfterS"] = json!(seconds);
    }
    envelope(request_id, "APIError", data)
}

async fn requests_upgrade(
    State(desk): State<Arc<Desk>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    upgrade: Result<WebSocketUpgrade, WebSocketUpgradeRejection>,
) -> Response {
    match ws::upgrade_or_error(upgrade, desk.config.max_body_bytes) {
        Ok(upgrade) => upgrade.on_upgrade(move |socket| serve_requests(desk, peer.ip(), socket)),
        Err(refusal) => refusal.into_response(),
    }
}

async fn events_upgrade(
    State(desk): State<Arc<Desk>>,
    upgrade: Result<WebSocketUpgrade, WebSocketUpgradeRejection>,
) -> Response {
    match ws::upgrade_or_error(upgrade, desk.config.max_body_bytes) {
        Ok(upgrade) => {
            // Subscribe before the handshake completes, so nothing sent after it is missed.
            let hits = desk.handles.subscribe_hits();
            let triggers = desk.trigger_events.subscribe();
            upgrade.on_upgrade(move |socket| serve_events(hits, triggers, socket))
        }
        Err(refusal) => refusal.into_response(),
    }
}

async fn serve_requests(desk: Arc<Desk>, client: IpAddr, mut socket: WebSocket) {
    let mut strikes = ws::Strikes::default();
    loop {
        let message = match socket.recv().await {
            Some(Ok(message)) => message,
            Some(Err(e)) if ws::is_too_big(&e) => {
                let _ = socket
                    .send(ws::close(ws::CLOSE_TOO_BIG, "message too big"))
                    .await;
                break;
            }
            Some(Err(_)) | None => break,
        };
        let reply = match message {
            Message::Text(text) => handle_request(&desk, client, text.as_str()),
            Message::Binary(bytes) => match std::str::from_utf8(&bytes) {
                Ok(text) => handle_request(&desk, client, text),
                Err(_) => match desk.charge_request(client) {
                    Err(refusal) => api_error("", &refusal),
                    Ok(()) => api_error(
                        "",
                        &RequestError::bad_request("messages must be UTF-8 JSON"),
                    ),
                },
            },
            Message::Ping(_) | Message::Pong(_) => continue,
            Message::Close(_) => break,
        };
        let status = reply["data"]["errorID"].as_u64().map(|s| s as u16);
        if strikes.note(status) {
            let _ = socket
                .send(ws::close(ws::CLOSE_POLICY, "rate limit exceeded"))
                .await;
            break;
        }
        if socket
            .send(Message::Text(reply.to_string().into()))
            .await
            .is_err()
        {
            break;
        }
    }
}

async fn serve_events(
    mut hits: broadcast::Receiver<HitEvent>,
    mut triggers: broadcast::Receiver<TriggerEvent>,
    socket: WebSocket,
) {
    static NEXT_EVENT: AtomicU64 = AtomicU64::new(1);
    let (mut outgoing, mut incoming) = socket.split();
    loop {
        let event = tokio::select! {
            message = incoming.next() => match message {
                // Clients only listen here; anything they send is ignored.
                Some(Ok(Message::Close(_)) | Err(_)) | None => break,
                Some(Ok(_)) => continue,
            },
            hit = hits.recv() => match hit {
                Ok(hit) => ("TITSHitEvent", hit_data(&hit)),
                Err(RecvError::Lagged(_)) => continue,
                Err(RecvError::Closed) => break,
            },
            trigger = triggers.recv() => match trigger {
                Ok(TriggerEvent::Activated(id)) => ("TITSTriggerActivatedEvent", json!({ "triggerID": id })),
                Ok(TriggerEvent::Ended(id)) => ("TITSTriggerEndedEvent", json!({ "triggerID": id })),
                Err(RecvError::Lagged(_)) => continue,
                Err(RecvError::Closed) => break,
            },
        };
        let id = format!(
            "pliant-event-{}",
            NEXT_EVENT.fetch_add(1, Ordering::Relaxed)
        );
        let message = envelope(&id, event.0, event.1);
        if outgoing
            .send(Message::Text(message.to_string().into()))
            .await
            .is_err()
        {
            break;
        }
    }
}

/// `TITSHitEvent.data`: the item's GUID, the impulse as `strength`, and the direction as a
/// Unity-style vector with its magnitude.
fn hit_data(hit: &HitEvent) -> Value {
    let [x, y, z] = hit.direction;
    let sqr = x * x + y * y + z * z;
    json!({
        "itemID": hit.item_guid,
        "strength": decimal(hit.impulse),
        "direction": {
            "x": decimal(x),
            "y": decimal(y),
            "z": decimal(z),
            "magnitude": decimal(sqr.sqrt()),
            "sqrMagnitude": decimal(sqr),
        },
    })
}

/// The `f64` closest to the shortest decimal that reads back as `x`, so 0.6f32 goes out
/// as 0.6 rather than 0.6000000238418579.
fn decimal(x: f32) -> f64 {
    x.to_string().parse().unwrap_or(f64::from(x))
}

/// Answers one request message; never panics on any input.
pub(crate) fn handle_request(desk: &Desk, client: IpAddr, text: &str) -> Value {
    // Every message is charged, so a flood of garbage is limited like a flood of requests.
    if let Err(refusal) = desk.charge_request(client) {
        return api_error("", &refusal);
    }
    let message: Value = match serde_json::from_str(text) {
        Ok(message) => message,
        Err(e) => return api_error("", &RequestError::bad_request(format!("invalid JSON: {e}"))),
    };
    let request_id = match message.get("requestID") {
        Some(Value::String(id)) => id.clone(),
        Some(Value::Number(n)) => n.to_string(),
        _ => String::new(),
    };
    match respond(desk, client, &message) {
        Ok((message_type, data)) => {
            let mut reply = envelope(&request_id, message_type, data);
            if message_type == "TITSTriggerListResponse" {
                // T.I.T.S. also puts the count beside `data`.
                reply["triggerCount"] =
                    json!(reply["data"]["triggers"].as_array().map_or(0, Vec::len));
            }
            reply
        }
        Err(error) => api_error(&request_id, &error),
    }
}

/// A request field, looked up in `data` and, for clients that put it beside `data`, at the
/// top level.
fn field<'a>(message: &'a Value, name: &str) -> Option<&'a Value> {
    message
        .get("data")
        .and_then(|d| d.get(name))
        .or_else(|| message.get(name))
}

fn respond(
    desk: &Desk,
    client: IpAddr,
    message: &Value,
) -> Result<(&'static str, Value), RequestError> {
    if let Some(name) = message.get("apiName")
        && name.as_str() != Some(API_NAME)
    {
        return Err(RequestError::bad_request(format!(
            "apiName must be {API_NAME:?}"
        )));
    }
    let message_type = message
        .get("messageType")
        .and_then(Value::as_str)
        .ok_or_else(|| RequestError::bad_request("missing messageType"))?;
    let caller = Caller::Client(client);
    match message_type {
        "TITSItemListRequest" => {
            let send_image = field(message, "sendImage")
                .and_then(Value::as_bool)
                .unwrap_or(true);
            Ok(("TITSItemListResponse", item_list(desk, send_image)))
        }
        "TITSThrowItemsRequest" => {
            let keys: Vec<String> = match field(message, "items") {
                Some(Value::Array(items)) => items
                    .iter()
                    .map(|v| match v {
                        Value::String(s) => s.clone(),
                        other => other.to_string(),
                    })
                    .collect(),
                Some(_) => return Err(RequestError::bad_request("items must be a list of IDs")),
                None => return Err(RequestError::bad_request("missing items")),
            };
            let amount = match field(message, "amountOfThrows") {
                None | Some(Value::Null) => 1,
                Some(v) => v
                    .as_f64()
                    .filter(|n| n.is_finite())
                    .map(|n| n.clamp(0.0, f64::from(u32::MAX)) as u32)
                    .ok_or_else(|| RequestError::bad_request("amountOfThrows must be a number"))?,
            };
            let delay_s = match field(message, "delayTime") {
                None | Some(Value::Null) => 0.05,
                Some(v) => v
                    .as_f64()
                    .ok_or_else(|| RequestError::bad_request("delayTime must be a number"))?
                    as f32,
            };
            let error_on_missing = field(message, "errorOnMissingID")
                .and_then(Value::as_bool)
                .unwrap_or(false);
            let thrown = desk.throw_picks(caller, &keys, amount, delay_s, error_on_missing)?;
            Ok((
                "TITSThrowItemsResponse",
                json!({ "numberOfThrownItems": thrown }),
            ))
        }
        "TITSTriggerListRequest" => {
            let catalogue = desk.handles.catalogue.read_unpoisoned();
            let triggers: Vec<Value> = catalogue
                .triggers()
                .iter()
                .map(|t| json!({ "ID": t.id, "name": t.name }))
                .collect();
            Ok(("TITSTriggerListResponse", json!({ "triggers": triggers })))
        }
        "TITSTriggerActivateRequest" => {
            let key = field(message, "triggerID")
                .and_then(Value::as_str)
                .filter(|s| !s.is_empty())
                .or_else(|| field(message, "triggerName").and_then(Value::as_str))
                .ok_or_else(|| RequestError::bad_request("missing triggerID"))?;
            let (trigger, _) = desk.activate_trigger(caller, key)?;
            Ok((
                "TITSTriggerActivateResponse",
                json!({ "triggerID": trigger.id }),
            ))
        }
        other => Err(RequestError::bad_request(format!(
            "unsupported messageType {other:?}"
        ))),
    }
}

fn item_list(desk: &Desk, send_image: bool) -> Value {
    let catalogue = desk.handles.catalogue.read_unpoisoned();
    let items: Vec<Value> = catalogue
        .items()
        .iter()
        .map(|item| {
            let image = if send_image {
                base64::engine::general_purpose::STANDARD.encode(&item.png)
            } else {
                String::new()
            };
            json!({ "ID": item.guid, "name": item.name, "encodedImage": image })
        })
        .collect();
    json!({ "items": items })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn timestamp_counts_ticks_since_1601() {
        // The README's example, 133173178563183532, is early January 2023.
        let now = timestamp_now();
        let year_2023 = 133_173_178_563_183_532u64;
        assert!(now > year_2023);
        assert!(now < year_2023 + 100 * 365 * 24 * 3600 * 10_000_000);
    }

    /// Every prefix of valid requests, and values of the wrong type in every field, get an
    /// answer (a response or an `APIError`) and never a panic.
    #[test]
    fn malformed_requests_never_panic() {
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .expect("runtime");
        let catalogue = crate::api::catalogue::GiftCatalogue::builtin().expect("builtins");
        let guid = catalogue.items()[0].guid.clone();
        let (handles, _runtime_end) =
            crate::api::link::ApiHandles::link(catalogue.into_shared(), 1024);
        let config = crate::api::config::ApiConfig {
            request_rate: crate::api::config::RateLimit::OFF,
            command_rate: crate::api::config::RateLimit::OFF,
            ..crate::api::config::ApiConfig::ephemeral()
        };
        let desk = Desk::new(config, handles, None, runtime.handle().clone());
        let client = IpAddr::from([127, 0, 0, 1]);
        let valid = [
            json!({ "apiName": API_NAME, "apiVersion": "1.0", "requestID": "a",
                    "messageType": "TITSThrowItemsRequest",
                    "data": { "items": [guid], "delayTime": 0.05, "amountOfThrows": 3, "errorOnMissingID": true } }),
            json!({ "apiName": API_NAME, "requestID": 5, "messageType": "TITSTriggerActivateRequest",
                    "data": { "triggerID": "Barrage" } }),
            json!({ "messageType": "TITSItemListRequest", "data": { "sendImage": false } }),
        ];
        let odd_values = [
            json!(null),
            json!(-1),
            json!(1e300),
            json!("x"),
            json!([]),
            json!({}),
            json!(true),
        ];
        let mut inputs: Vec<String> = Vec::new();
        for request in &valid {
            let text = request.to_string();
            inputs.extend((0..text.len()).filter_map(|n| text.get(..n).map(str::to_owned)));
            for key in ["apiName", "requestID", "messageType", "data"] {
                for odd in &odd_values {
                    let mut changed = request.clone();
                    changed[key] = odd.clone();
                    inputs.push(changed.to_string());
                }
            }
            for key in [
                "items",
                "delayTime",
                "amountOfThrows",
                "errorOnMissingID",
                "triggerID",
            ] {
                for odd in &odd_values {
                    let mut changed = request.clone();
                    changed["data"][key] = odd.clone();
                    inputs.push(changed.to_string());
                }
            }
        }
        inputs.extend([
            "".into(),
            "\u{0}".into(),
            "[]".into(),
            "null".into(),
            "\"str\"".into(),
        ]);
        let mut errors = 0;
        for input in &inputs {
            let reply = runtime.block_on(async { handle_request(&desk, client, input) });
            assert_eq!(reply["apiName"], API_NAME, "{input}");
            let kind = reply["messageType"].as_str().expect("messageType");
            if kind == "APIError" {
                errors += 1;
                assert!(
                    reply["data"]["errorID"]
                        .as_u64()
                        .is_some_and(|e| (400..600).contains(&e))
                );
            }
        }
        assert!(
            errors > inputs.len() / 2,
            "most of these are malformed: {errors}/{}",
            inputs.len()
        );
    }

    #[test]
    fn fields_are_found_in_data_or_beside_it() {
        let message = json!({ "data": { "items": [1] }, "delayTime": 0.1 });
        assert_eq!(field(&message, "items"), Some(&json!([1])));
        assert_eq!(field(&message, "delayTime"), Some(&json!(0.1)));
        assert_eq!(field(&message, "amountOfThrows"), None);
    }
}
