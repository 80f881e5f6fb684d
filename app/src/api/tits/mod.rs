//! A T.I.T.S.-compatible WebSocket server (port 42069 by default), so Streamer.bot, MixItUp,
//! Firebot, Cuebot and the C# client library, set up for T.I.T.S., throw at the pliant
//! avatar unchanged.
//!
//! Requests arrive on `/websocket` (and `/`, see `requests.rs`); broadcasts go out on
//! `/events` (see `events.rs`). Every message carries the envelope `apiName:
//! "TITSPublicApi"`, `apiVersion: "1.0"`, `requestID` (echoed) and `messageType`; responses
//! add `timestamp` (100 ns ticks since 1601, as T.I.T.S. sends) and `data`. Names are read
//! in any case, as T.I.T.S.'s .NET reader does (`fields.rs`). Refusals are `messageType:
//! "APIError"` with `data.errorID` (the HTTP status the same refusal gets on the REST API)
//! and `data.message`.

mod events;
mod fields;
mod requests;

use std::sync::Arc;
use std::time::{SystemTime, UNIX_EPOCH};

use axum::Router;
use axum::extract::State;
use axum::middleware;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use serde_json::{Value, json};

use super::desk::Desk;
use super::error::RequestError;
use super::http;

pub use events::NO_TRIGGER_ID;

/// The `apiName` of every T.I.T.S. message.
pub const API_NAME: &str = "TITSPublicApi";
/// The `apiVersion` of every T.I.T.S. message.
pub const API_VERSION: &str = "1.0";

/// Seconds between 1601-01-01 (the Windows FILETIME epoch T.I.T.S. timestamps count from)
/// and the Unix epoch.
const FILETIME_UNIX_OFFSET_S: u64 = 11_644_473_600;

/// The routes of the T.I.T.S. server. In LAN mode (`tits_lan`) it answers any `Host` and
/// needs no token, since no T.I.T.S. client can send one; rate limits and the origin check
/// stay on.
pub(crate) fn router(desk: Arc<Desk>) -> Router {
    let access = if desk.config.tits_lan {
        http::Access::OpenLan
    } else {
        http::Access::Token
    };
    Router::new()
        .route("/", get(requests::requests_upgrade))
        .route("/websocket", get(requests::requests_upgrade))
        .route("/events", get(events::events_upgrade))
        .fallback(http::not_found)
        .layer(middleware::from_fn_with_state(
            (Arc::clone(&desk), http::Origins::Any, access),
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
/// listed in `allowed_origins` (an overlay of one's own) may connect. This is also what
/// keeps DNS-rebinding pages out in LAN mode, where any `Host` is answered.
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

/// An `APIError`: `data.errorID` is the HTTP status the REST API gives the same refusal,
/// `data.message` the reason, `data.retryAfterS` the wait for a 429.
fn api_error(request_id: &str, error: &RequestError) -> Value {
    let mut data = json!({ "errorID": error.status.as_u16(), "message": error.message });
    if let Some(seconds) = error.retry_after_s {
        data["retryAfterS"] = json!(seconds);
    }
    envelope(request_id, "APIError", data)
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
}
