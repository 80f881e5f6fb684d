//! Errors: [`ApiError`] for starting the servers, [`RequestError`] for a refused request
//! (shown to clients as JSON `{"error": ...}` with the matching HTTP status).

use std::net::SocketAddr;

use axum::http::{HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde_json::json;

/// Why the API servers could not start.
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// A port could not be bound (in use, or no permission).
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The background runtime or its thread could not be made.
    #[error("cannot start the API runtime: {0}")]
    Runtime(std::io::Error),
    /// A token was required but none could be generated.
    #[error("cannot generate an access token: {0}")]
    Token(getrandom::Error),
    /// The configured token is unusable.
    #[error("invalid token: {0}")]
    BadToken(&'static str),
}

/// Longest error message a client gets back, in bytes.
pub const MAX_MESSAGE_BYTES: usize = 200;

/// A refused request: an HTTP status, a message, and for 429 how long to wait.
#[derive(Debug, Clone, PartialEq)]
pub struct RequestError {
    /// HTTP status (also the T.I.T.S. `errorID`).
    pub status: StatusCode,
    /// Human-readable reason.
    pub message: String,
    /// Seconds until retrying can succeed (rate limits and cooldowns), rounded up to ms.
    pub retry_after_s: Option<f64>,
    /// The request field that was refused (`"k_stiff"`, `"expression.name"`), if one was.
    pub field: Option<String>,
}

impl RequestError {
    /// An error with `status` and `message`; the message is cut to `MAX_MESSAGE_BYTES`
    /// (it may quote the request, which must not come back in full).
    pub fn new(status: StatusCode, message: impl Into<String>) -> Self {
        let mut message = message.into();
        if message.len() > MAX_MESSAGE_BYTES {
            let mut end = MAX_MESSAGE_BYTES - '…'.len_utf8();
            while !message.is_char_boundary(end) {
                end -= 1;
            }
            message.truncate(end);
            message.push('…');
        }
        RequestError {
            status,
            message,
            retry_after_s: None,
            field: None,
        }
    }

    /// 400 about one field: the message starts with the field's name, and the JSON body
    /// names it in `field`.
    pub fn bad_field(field: &str, message: impl std::fmt::Display) -> Self {
        RequestError {
            field: Some(field.to_owned()),
            ..Self::bad_request(format!("{field}: {message}"))
        }
    }

    /// 400: malformed JSON or fields.
    pub fn bad_request(message: impl Into<String>) -> Self {
        Self::new(StatusCode::BAD_REQUEST, message)
    }

    /// 404: no such item, trigger or route.
    pub fn not_found(message: impl Into<String>) -> Self {
        Self::new(StatusCode::NOT_FOUND, message)
    }

    /// 429: rate limited or cooling down; retry after `seconds`.
    pub fn too_many(message: impl Into<String>, seconds: f32) -> Self {
        RequestError {
            retry_after_s: Some((f64::from(seconds) * 1000.0).ceil() / 1000.0),
            ..Self::new(StatusCode::TOO_MANY_REQUESTS, message)
        }
    }

    /// The JSON body clients see.
    pub fn body(&self) -> serde_json::Value {
        let mut body = json!({ "error": self.message });
        if let Some(seconds) = self.retry_after_s {
            body["retry_after_s"] = json!(seconds);
        }
        if let Some(field) = &self.field {
            body["field"] = json!(field);
        }
        body
    }
}

impl std::fmt::Display for RequestError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}: {}", self.status.as_u16(), self.message)
    }
}

impl std::error::Error for RequestError {}

impl IntoResponse for RequestError {
    fn into_response(self) -> Response {
        let mut response = (self.status, axum::Json(self.body())).into_response();
        if let Some(seconds) = self.retry_after_s {
            let whole = seconds.ceil().max(1.0) as u64;
            if let Ok(value) = HeaderValue::from_str(&whole.to_string()) {
                response.headers_mut().insert(header::RETRY_AFTER, value);
            }
        }
        response
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn body_carries_retry_after_for_429_only() {
        let limited = RequestError::too_many("slow down", 0.25);
        assert_eq!(limited.body()["retry_after_s"], json!(0.25));
        assert_eq!(limited.body()["error"], json!("slow down"));
        assert!(
            RequestError::not_found("no")
                .body()
                .get("retry_after_s")
                .is_none()
        );
    }
}
