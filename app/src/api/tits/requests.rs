//! The request socket (`/websocket`, `/`): item list, item info, throws, trigger list and
//! trigger activation, each answered with its `…Response` or an `APIError`.

use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;

use axum::extract::ws::rejection::WebSocketUpgradeRejection;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{ConnectInfo, State};
use axum::response::{IntoResponse, Response};
use base64::Engine;
use serde_json::{Value, json};

use super::fields::{field, member, text_field};
use super::{API_NAME, api_error, envelope};
use crate::api::catalogue::GiftItem;
use crate::api::desk::{Caller, Desk};
use crate::api::error::RequestError;
use crate::api::ws;
use crate::sync::RwLockExt as _;

pub(super) async fn requests_upgrade(
    State(desk): State<Arc<Desk>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    upgrade: Result<WebSocketUpgrade, WebSocketUpgradeRejection>,
) -> Response {
    match ws::upgrade_or_error(upgrade, desk.config.max_body_bytes) {
        Ok(upgrade) => upgrade.on_upgrade(move |socket| serve_requests(desk, peer.ip(), socket)),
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

/// Answers one request message; never panics on any input.
fn handle_request(desk: &Desk, client: IpAddr, text: &str) -> Value {
    // Every message is charged, so a flood of garbage is limited like a flood of requests.
    if let Err(refusal) = desk.charge_request(client) {
        return api_error("", &refusal);
    }
    let message: Value = match serde_json::from_str(text) {
        Ok(message) => message,
        Err(e) => return api_error("", &RequestError::bad_request(format!("invalid JSON: {e}"))),
    };
    let request_id = match member(&message, "requestID") {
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

/// The request types, as T.I.T.S. names them.
const REQUESTS: [&str; 5] = [
    "TITSItemListRequest",
    "TITSItemInfoRequest",
    "TITSThrowItemsRequest",
    "TITSTriggerListRequest",
    "TITSTriggerActivateRequest",
];

fn respond(
    desk: &Desk,
    client: IpAddr,
    message: &Value,
) -> Result<(&'static str, Value), RequestError> {
    if let Some(name) = member(message, "apiName")
        && !name
            .as_str()
            .is_some_and(|n| n.eq_ignore_ascii_case(API_NAME))
    {
        return Err(RequestError::bad_request(format!(
            "apiName must be {API_NAME:?}"
        )));
    }
    let asked = member(message, "messageType")
        .and_then(Value::as_str)
        .ok_or_else(|| RequestError::bad_request("missing messageType"))?;
    let message_type = REQUESTS
        .into_iter()
        .find(|r| r.eq_ignore_ascii_case(asked.trim()))
        .ok_or_else(|| {
            RequestError::bad_request(format!(
                "unsupported messageType {asked:?}: use {}",
                REQUESTS.join(", ")
            ))
        })?;
    let caller = Caller::Client(client);
    let send_image = || {
        field(message, "sendImage")
            .and_then(Value::as_bool)
            .unwrap_or(true)
    };
    match message_type {
        "TITSItemListRequest" => Ok(("TITSItemListResponse", item_list(desk, send_image()))),
        "TITSItemInfoRequest" => {
            let key = text_field(message, "itemID")
                .ok_or_else(|| RequestError::bad_request("missing itemID"))?;
            let item = {
                let catalogue = desk.handles.catalogue.read_unpoisoned();
                catalogue.find_item(key).cloned()
            }
            .ok_or_else(|| RequestError::not_found(format!("unknown item ID {key:?}")))?;
            Ok(("TITSItemInfoResponse", item_info(desk, &item, send_image())))
        }
        "TITSThrowItemsRequest" => throw_items(desk, caller, message),
        "TITSTriggerListRequest" => {
            let catalogue = desk.handles.catalogue.read_unpoisoned();
            let triggers: Vec<Value> = catalogue
                .triggers()
                .iter()
                .map(|t| json!({ "ID": t.id, "name": t.name }))
                .collect();
            Ok(("TITSTriggerListResponse", json!({ "triggers": triggers })))
        }
        _ => {
            // T.I.T.S. looks the ID up first and falls back to the name when the ID is empty
            // or unknown.
            let by_id = text_field(message, "triggerID");
            let by_name = text_field(message, "triggerName");
            let key = match (by_id, by_name) {
                (Some(id), Some(name)) => {
                    let known = desk
                        .handles
                        .catalogue
                        .read_unpoisoned()
                        .find_trigger(id)
                        .is_some();
                    if known { id } else { name }
                }
                (Some(key), None) | (None, Some(key)) => key,
                (None, None) => {
                    return Err(RequestError::bad_request(
                        "missing triggerID (or triggerName)",
                    ));
                }
            };
            let (trigger, _) = desk.activate_trigger(caller, key)?;
            Ok((
                "TITSTriggerActivateResponse",
                json!({ "triggerID": trigger.id, "triggerName": trigger.name }),
            ))
        }
    }
}

fn throw_items(
    desk: &Desk,
    caller: Caller,
    message: &Value,
) -> Result<(&'static str, Value), RequestError> {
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

/// The picture as T.I.T.S. sends it: base64 of the 256×256 PNG, or `""` when not asked for.
fn encoded_image(item: &GiftItem, send_image: bool) -> String {
    if send_image {
        base64::engine::general_purpose::STANDARD.encode(&item.png)
    } else {
        String::new()
    }
}

fn item_list(desk: &Desk, send_image: bool) -> Value {
    let catalogue = desk.handles.catalogue.read_unpoisoned();
    let items: Vec<Value> = catalogue
        .items()
        .iter()
        .map(|item| {
            json!({ "ID": item.guid, "name": item.name, "encodedImage": encoded_image(item, send_image) })
        })
        .collect();
    json!({ "items": items })
}

/// `TITSItemInfoResponse.data`: T.I.T.S.'s `ID`, `name` and `encodedImage`, then what else
/// pliant knows about the item (clients that do not know these fields skip them).
fn item_info(desk: &Desk, item: &GiftItem, send_image: bool) -> Value {
    json!({
        "ID": item.guid,
        "name": item.name,
        "encodedImage": encoded_image(item, send_image),
        "pliantID": item.id,
        "shape": item.shape,
        "massKg": item.mass_kg,
        "sizeM": item.size_m,
        "bounciness": item.bounciness,
        "cooldownS": desk.item_cooldown(item),
        "cooldownLeftS": desk.item_cooldown_left(item),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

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
                    "data": { "triggerID": "Barrage", "triggerName": "Rain" } }),
            json!({ "messageType": "TITSItemListRequest", "data": { "sendImage": false } }),
            json!({ "messageType": "TITSItemInfoRequest", "data": { "itemID": guid, "sendImage": false } }),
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
                "triggerName",
                "itemID",
                "sendImage",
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
}
