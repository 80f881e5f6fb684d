//! The `/events` socket: every hit as a `TITSHitEvent` and every trigger's start and end as
//! `TITSTriggerActivatedEvent` / `TITSTriggerEndedEvent`, in the fields the public API
//! README lists and the clients (Streamer.bot, MixItUp, Firebot, Cuebot, the C# client
//! library) read.

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

use axum::extract::State;
use axum::extract::ws::rejection::WebSocketUpgradeRejection;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::response::{IntoResponse, Response};
use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use tokio::sync::broadcast;
use tokio::sync::broadcast::error::RecvError;

use super::envelope;
use crate::api::desk::{Desk, TriggerEvent, TriggerName};
use crate::api::link::HitEvent;
use crate::api::ws;

/// The `triggerID` of a hit no trigger threw: the empty GUID, as T.I.T.S. sends it.
pub const NO_TRIGGER_ID: &str = "00000000-0000-0000-0000-000000000000";

pub(super) async fn events_upgrade(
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
                Ok(TriggerEvent::Activated(t)) => ("TITSTriggerActivatedEvent", trigger_data(&t)),
                Ok(TriggerEvent::Ended(t)) => ("TITSTriggerEndedEvent", trigger_data(&t)),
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

/// `TITSTriggerActivatedEvent.data` and `TITSTriggerEndedEvent.data`.
fn trigger_data(trigger: &TriggerName) -> Value {
    json!({ "triggerID": trigger.id, "triggerName": trigger.name })
}

/// `TITSHitEvent.data`: the item's GUID and name, the trigger that threw it (the empty GUID
/// and `""` when none did), the impulse in N·s as `strength`, and the direction as a
/// Unity-style vector with its magnitude.
fn hit_data(hit: &HitEvent) -> Value {
    let [x, y, z] = hit.direction;
    let sqr = x * x + y * y + z * z;
    json!({
        "itemID": hit.item_guid,
        "itemName": hit.item_name,
        "triggerID": hit.trigger_id.as_deref().unwrap_or(NO_TRIGGER_ID),
        "triggerName": hit.trigger_name.as_deref().unwrap_or(""),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::catalogue::{GiftCatalogue, GiftTrigger, ThrowFrom};
    use pliant_avatar::HumanoidBone;

    #[test]
    fn hits_name_their_item_and_trigger() {
        let catalogue = GiftCatalogue::builtin().expect("builtins");
        let item = catalogue.find_item("ball").expect("ball");
        let plain = hit_data(&HitEvent::new(
            "fox",
            HumanoidBone::Head,
            item,
            [0.0, 0.0, 2.0],
        ));
        assert_eq!(plain["itemID"], json!(item.guid));
        assert_eq!(plain["itemName"], json!(item.name));
        assert_eq!(plain["triggerID"], NO_TRIGGER_ID);
        assert_eq!(plain["triggerName"], "");
        assert_eq!(plain["strength"], 2.0);
        let trigger = GiftTrigger::new("Rain", &["ball"], 3, 0.1, ThrowFrom::Above);
        let thrown = hit_data(
            &HitEvent::new("fox", HumanoidBone::Head, item, [0.0, 0.0, 2.0]).with_trigger(&trigger),
        );
        assert_eq!(thrown["triggerID"], json!(trigger.id));
        assert_eq!(thrown["triggerName"], "Rain");
    }
}
