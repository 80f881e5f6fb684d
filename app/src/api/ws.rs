//! The `/ws` WebSocket: streams hit events and takes the same commands as the REST API.
//!
//! Client → server (text JSON): `{"type": "throw", "item": "box", "count": 3, ...}` (the
//! fields of `POST /api/throw`), `{"type": "clear"}`, `{"type": "trigger", "trigger": "..."}`,
//! `{"type": "avatar", "index": 0, "k_stiff": 5}` (the fields of `POST /api/avatars/{index}`),
//! `{"type": "scene", "preset": "handshake"}` (the fields of `POST /api/scene`); an optional
//! `"id"` is echoed in the reply. Server → client: `{"type": "accepted", ...}`,
//! `{"type": "error", "status": 429, "error": "...", "retry_after_s": 0.2}` and
//! `{"type": "hit", "avatar": ..., "bone": ..., "item": ..., "impulse": ..., "direction": [x, y, z]}`.

use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;

use axum::extract::ws::rejection::WebSocketUpgradeRejection;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::extract::{ConnectInfo, State};
use axum::response::{IntoResponse, Response};
use futures_util::{SinkExt, StreamExt};
use serde::Serialize;
use serde_json::{Value, json};
use tokio::sync::broadcast;
use tokio::sync::broadcast::error::RecvError;

use super::desk::{Caller, Desk, ThrowRequest};
use super::error::RequestError;
use super::link::HitEvent;

/// Maps axum's upgrade rejection (not a WebSocket request) to a JSON error.
pub(crate) fn upgrade_or_error(
    upgrade: Result<WebSocketUpgrade, WebSocketUpgradeRejection>,
    max_message_bytes: usize,
) -> Result<WebSocketUpgrade, RequestError> {
    upgrade
        .map(|u| {
            u.max_message_size(max_message_bytes)
                .max_frame_size(max_message_bytes)
        })
        .map_err(|e| RequestError::new(e.status(), e.body_text()))
}

pub(crate) async fn upgrade(
    State(desk): State<Arc<Desk>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    upgrade: Result<WebSocketUpgrade, WebSocketUpgradeRejection>,
) -> Response {
    match upgrade_or_error(upgrade, desk.config.max_body_bytes) {
        Ok(upgrade) => {
            // Subscribe before the handshake completes, so no hit after it is missed.
            let hits = desk.handles.subscribe_hits();
            upgrade.on_upgrade(move |socket| serve(desk, hits, peer.ip(), socket))
        }
        Err(refusal) => refusal.into_response(),
    }
}

async fn serve(
    desk: Arc<Desk>,
    mut hits: broadcast::Receiver<HitEvent>,
    client: IpAddr,
    socket: WebSocket,
) {
    let (mut outgoing, mut incoming) = socket.split();
    let mut strikes = Strikes::default();
    loop {
        let reply = tokio::select! {
            message = incoming.next() => {
                let reply = match message {
                    Some(Ok(Message::Text(text))) => handle_message(&desk, client, text.as_str()),
                    Some(Ok(Message::Binary(_))) => match desk.charge_request(client) {
                        Err(refusal) => error_reply(&refusal, None),
                        Ok(()) => error_reply(
                            &RequestError::bad_request("send commands as text JSON messages"),
                            None,
                        ),
                    },
                    Some(Ok(Message::Ping(_) | Message::Pong(_))) => continue,
                    Some(Err(e)) if is_too_big(&e) => {
                        let _ = outgoing.send(close(CLOSE_TOO_BIG, "message too big")).await;
                        break;
                    }
                    Some(Ok(Message::Close(_)) | Err(_)) | None => break,
                };
                let status = reply.get("status").and_then(Value::as_u64).map(|s| s as u16);
                if strikes.note(status) {
                    let _ = outgoing.send(close(CLOSE_POLICY, "rate limit exceeded")).await;
                    break;
                }
                reply.to_string()
            },
            hit = hits.recv() => match hit {
                Ok(hit) => match serde_json::to_string(&HitMessage { kind: "hit", hit: &hit }) {
                    Ok(text) => text,
                    Err(_) => continue,
                },
                // A slow reader misses some hits rather than slowing anyone down.
                Err(RecvError::Lagged(_)) => continue,
                Err(RecvError::Closed) => break,
            },
        };
        if outgoing.send(Message::Text(reply.into())).await.is_err() {
            break;
        }
    }
}

/// A hit as `/ws` sends it: the event's fields plus `"type": "hit"`. Serialized straight to
/// text so `f32`s print as written.
#[derive(Serialize)]
struct HitMessage<'a> {
    #[serde(rename = "type")]
    kind: &'static str,
    #[serde(flatten)]
    hit: &'a HitEvent,
}

fn error_reply(error: &RequestError, id: Option<&Value>) -> Value {
    let mut reply = error.body();
    reply["type"] = json!("error");
    reply["status"] = json!(error.status.as_u16());
    if let Some(id) = id {
        reply["id"] = id.clone();
    }
    reply
}

/// Close code for a message larger than the limit (RFC 6455 §7.4.1).
pub(crate) const CLOSE_TOO_BIG: u16 = 1009;
/// Close code for a client that breaks the rules (here: keeps sending while refused).
pub(crate) const CLOSE_POLICY: u16 = 1008;
/// Refusals in a row (rate limited) after which a WebSocket client is closed with 1008.
pub(crate) const MAX_REFUSALS_IN_A_ROW: u32 = 200;

/// Whether a receive error is tungstenite's "message too long" (its capacity error).
pub(crate) fn is_too_big(error: &axum::Error) -> bool {
    let text = error.to_string();
    text.contains("Message too long") || text.contains("Space limit exceeded")
}

/// The close frame a session ends with.
pub(crate) fn close(code: u16, reason: &'static str) -> Message {
    Message::Close(Some(axum::extract::ws::CloseFrame {
        code,
        reason: reason.into(),
    }))
}

/// Counts a client's refusals in a row; `true` once it should be closed with 1008.
#[derive(Debug, Default)]
pub(crate) struct Strikes(u32);

impl Strikes {
    /// Notes a reply with `status`; `true` when the client exceeded the limit.
    pub(crate) fn note(&mut self, status: Option<u16>) -> bool {
        if status == Some(429) {
            self.0 += 1;
        } else {
            self.0 = 0;
        }
        self.0 > MAX_REFUSALS_IN_A_ROW
    }
}

/// Answers one client message; never panics on any input. Every message, valid or not,
/// is charged to the client's request budget first.
pub(crate) fn handle_message(desk: &Desk, client: IpAddr, text: &str) -> Value {
    if let Err(refusal) = desk.charge_request(client) {
        return error_reply(&refusal, None);
    }
    let message: Value = match serde_json::from_str(text) {
        Ok(message) => message,
        Err(e) => {
            return error_reply(
                &RequestError::bad_request(format!("invalid JSON: {e}")),
                None,
            );
        }
    };
    let id = message.get("id").cloned();
    match command_reply(desk, client, &message) {
        Ok(mut reply) => {
            if let Some(id) = id {
                reply["id"] = id;
            }
            reply
        }
        Err(error) => error_reply(&error, id.as_ref()),
    }
}

fn command_reply(desk: &Desk, client: IpAddr, message: &Value) -> Result<Value, RequestError> {
    let caller = Caller::Client(client);
    match message.get("type").and_then(Value::as_str) {
        Some("throw") => {
            let request: ThrowRequest = serde_json::from_value(message.clone())
                .map_err(|e| RequestError::bad_request(format!("invalid throw: {e}")))?;
            let outcome = desk.throw(caller, &request)?;
            Ok(json!({
                "type": "accepted",
                "accepted": outcome.accepted,
                "requested": outcome.requested,
            }))
        }
        Some("clear") => {
            desk.clear(caller)?;
            Ok(json!({ "type": "cleared" }))
        }
        Some("trigger") => {
            let key = message
                .get("trigger")
                .and_then(Value::as_str)
                .ok_or_else(|| RequestError::bad_request("a trigger message needs \"trigger\""))?;
            let (trigger, accepted) = desk.activate_trigger(caller, key)?;
            Ok(json!({ "type": "accepted", "trigger": trigger.id, "accepted": accepted }))
        }
        Some("avatar") => {
            let index = message
                .get("index")
                .and_then(Value::as_u64)
                .and_then(|i| usize::try_from(i).ok())
                .ok_or_else(|| RequestError::bad_field("index", "expected an avatar number"))?;
            let mut fields = message.as_object().cloned().unwrap_or_default();
            for envelope in ["type", "index", "id"] {
                fields.remove(envelope);
            }
            let control = desk.control_avatar(caller, index, &fields)?;
            let mut reply = control.applied();
            reply["type"] = json!("avatar");
            Ok(reply)
        }
        Some("scene") => {
            let mut fields = message.as_object().cloned().unwrap_or_default();
            for envelope in ["type", "id"] {
                fields.remove(envelope);
            }
            let mut reply = desk.scene(caller, &fields)?.applied();
            reply["type"] = json!("scene");
            Ok(reply)
        }
        Some(other) => Err(RequestError::bad_request(format!(
            "unknown message type {other:?}: use throw, clear, trigger, avatar or scene"
        ))),
        None => Err(RequestError::bad_request(
            "a message needs a string \"type\"",
        )),
    }
}
