//! The HTTP server's routes: the REST endpoints, item pictures, the viewer page and the
//! guard (token + request rate) in front of all of them. Every error is JSON.

use std::net::SocketAddr;
use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::rejection::{BytesRejection, PathRejection};
use axum::extract::{ConnectInfo, DefaultBodyLimit, Path, Request, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, Uri, header};
use axum::middleware::{self, Next};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use serde::{Deserialize, Serialize};
use serde_json::json;

use super::catalogue::GiftTrigger;
use super::desk::{Caller, Desk, ThrowRequest};
use super::error::RequestError;
use super::gift_shape::GiftShape;
use super::guard::{bearer_token, constant_time_eq, query_token};
use super::link::HitEvent;
use super::ws;
use crate::sync::RwLockExt as _;

/// The viewer page, embedded so the binary needs no files beside it.
const VIEWER_PAGE: &str = include_str!("../../static/viewer.html");

/// The routes of the HTTP server (port 8787 by default).
pub(crate) fn router(desk: Arc<Desk>) -> Router {
    let limit = desk.config.max_body_bytes;
    Router::new()
        .route("/", get(viewer_page))
        .route("/api/items", get(list_items))
        .route("/api/items/{id}/image.png", get(item_image))
        .route("/api/throw", post(throw))
        .route("/api/state", get(state))
        .route("/api/clear", post(clear))
        .route("/api/triggers", get(list_triggers))
        .route("/api/trigger", post(activate_trigger))
        .route("/api/hits", get(recent_hits))
        .route("/api/camera/{slot}", post(switch_camera))
        .route("/api/avatars/{index}", post(control_avatar))
        .route("/api/scene", post(scene))
        .route("/ws", get(ws::upgrade))
        .fallback(not_found)
        .method_not_allowed_fallback(method_not_allowed)
        .layer(middleware::from_fn_with_state(
            (Arc::clone(&desk), Origins::Configured, Access::Token),
            guard,
        ))
        .layer(DefaultBodyLimit::max(limit))
        .with_state(desk)
}

/// Which pages the guard lets in by their `Origin` header.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Origins {
    /// Only the origins the configuration allows (the HTTP and WebSocket API).
    Configured,
    /// Any origin (the T.I.T.S. server: browser overlays written for T.I.T.S. connect from
    /// their own pages, and its own origin check runs after this guard).
    Any,
}

/// Who may connect besides by origin.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Access {
    /// The token when one is set; without one only loopback `Host` names.
    Token,
    /// Anyone on the network, without a token (the T.I.T.S. socket's LAN mode: T.I.T.S.
    /// clients cannot send a token). Rate limits still apply.
    OpenLan,
}

/// Checks the host and the token (as `access` says), the origin (as `origins` says) and
/// charges the client's request budget before any handler runs, WebSocket upgrades
/// included.
pub(crate) async fn guard(
    State((desk, origins, access)): State<(Arc<Desk>, Origins, Access)>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    request: Request,
    next: Next,
) -> Response {
    let open = access == Access::OpenLan;
    let checks = (if open {
        Ok(())
    } else {
        check_host(&desk, request.headers())
    })
    .and_then(|()| match origins {
        Origins::Configured => check_origin(&desk, request.headers()),
        Origins::Any => Ok(()),
    })
    .and_then(|()| {
        if open {
            Ok(())
        } else {
            authorize(&desk, request.headers(), request.uri())
        }
    })
    .and_then(|()| desk.charge_request(peer.ip()));
    match checks {
        Ok(()) => next.run(request).await,
        Err(refusal) => refusal.into_response(),
    }
}

/// The host part of a `Host` header value or an origin's authority (`[::1]:80` → `[::1]`).
fn host_name(authority: &str) -> &str {
    if authority.starts_with('[') {
        return authority.split_inclusive(']').next().unwrap_or(authority);
    }
    authority.split(':').next().unwrap_or(authority)
}

/// Without a token the API is reachable only from this machine, and only under a loopback
/// name: a `Host` such as `evil.example` means a DNS-rebinding page, so it is refused.
fn check_host(desk: &Desk, headers: &HeaderMap) -> Result<(), RequestError> {
    if desk.token.is_some() {
        return Ok(());
    }
    let host = headers
        .get(header::HOST)
        .and_then(|v| v.to_str().ok())
        .map(host_name);
    match host {
        None | Some("localhost" | "127.0.0.1" | "[::1]") => Ok(()),
        Some(other) if other.starts_with("127.") && other.parse::<std::net::Ipv4Addr>().is_ok() => {
            Ok(())
        }
        Some(other) => Err(RequestError::new(
            StatusCode::FORBIDDEN,
            format!("host {other:?} refused: without a token the API answers loopback names only"),
        )),
    }
}

/// Refuses browser requests from other web origins (unless allowed in the config).
fn check_origin(desk: &Desk, headers: &HeaderMap) -> Result<(), RequestError> {
    let Some(origin) = headers.get(header::ORIGIN).and_then(|v| v.to_str().ok()) else {
        return Ok(());
    };
    let host = headers.get(header::HOST).and_then(|v| v.to_str().ok());
    let same_origin = origin
        .split_once("://")
        .is_some_and(|(_, authority)| Some(authority) == host);
    let allowed = desk
        .config
        .allowed_origins
        .iter()
        .any(|a| a == "*" || a.eq_ignore_ascii_case(origin));
    if same_origin || allowed {
        Ok(())
    } else {
        Err(RequestError::new(
            StatusCode::FORBIDDEN,
            format!("cross-origin request from {origin:?} refused (see allowed_origins)"),
        ))
    }
}

/// The token check: `Authorization: Bearer <token>` or `?token=<token>`, compared in
/// constant time.
pub(crate) fn authorize(desk: &Desk, headers: &HeaderMap, uri: &Uri) -> Result<(), RequestError> {
    let Some(expected) = desk.token.as_deref() else {
        return Ok(());
    };
    let from_header = headers
        .get(header::AUTHORIZATION)
        .and_then(|v| v.to_str().ok())
        .and_then(bearer_token);
    let offered = from_header.or_else(|| uri.query().and_then(query_token));
    match offered {
        Some(token) if constant_time_eq(token.as_bytes(), expected.as_bytes()) => Ok(()),
        Some(_) => Err(RequestError::new(StatusCode::UNAUTHORIZED, "wrong token")),
        None => Err(RequestError::new(
            StatusCode::UNAUTHORIZED,
            "a token is required: send Authorization: Bearer <token> or ?token=<token>",
        )),
    }
}

async fn viewer_page() -> Html<&'static str> {
    Html(VIEWER_PAGE)
}

/// `http://host` as the client reached us, so picture URLs work from a phone too; falls
/// back to a relative URL when the Host header is missing or odd.
fn base_url(headers: &HeaderMap) -> String {
    headers
        .get(header::HOST)
        .and_then(|v| v.to_str().ok())
        .filter(|host| {
            !host.is_empty()
                && host
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || ".:-[]".contains(c))
        })
        .map(|host| format!("http://{host}"))
        .unwrap_or_default()
}

/// One entry of `GET /api/items` (serialized directly so `f32`s print as written).
#[derive(Serialize)]
struct ItemView<'a> {
    id: &'a str,
    guid: &'a str,
    name: &'a str,
    mass_kg: f32,
    size_m: f32,
    bounciness: f32,
    shape: GiftShape,
    image: String,
    cooldown_s: f32,
    cooldown_left_s: f32,
}

async fn list_items(State(desk): State<Arc<Desk>>, headers: HeaderMap) -> Response {
    let base = base_url(&headers);
    let catalogue = desk.handles.catalogue.read_unpoisoned();
    let items: Vec<ItemView<'_>> = catalogue
        .items()
        .iter()
        .map(|item| ItemView {
            id: &item.id,
            guid: &item.guid,
            name: &item.name,
            mass_kg: item.mass_kg,
            size_m: item.size_m,
            bounciness: item.bounciness,
            shape: item.shape,
            image: format!("{base}/api/items/{}/image.png", item.id),
            cooldown_s: desk.item_cooldown(item),
            cooldown_left_s: desk.item_cooldown_left(item),
        })
        .collect();
    Json(items).into_response()
}

async fn item_image(
    State(desk): State<Arc<Desk>>,
    id: Result<Path<String>, PathRejection>,
) -> Result<Response, RequestError> {
    let Path(id) = id.map_err(|e| RequestError::new(e.status(), e.body_text()))?;
    let catalogue = desk.handles.catalogue.read_unpoisoned();
    let item = catalogue
        .items()
        .iter()
        .find(|i| i.id == id)
        .ok_or_else(|| RequestError::not_found(format!("unknown item {id:?}")))?;
    let mut response = Bytes::copy_from_slice(&item.png).into_response();
    let headers = response.headers_mut();
    headers.insert(header::CONTENT_TYPE, HeaderValue::from_static("image/png"));
    headers.insert(
        header::CACHE_CONTROL,
        HeaderValue::from_static("max-age=60"),
    );
    Ok(response)
}

/// Reads a JSON body; malformed JSON or fields are 400, an oversized body 413.
pub(crate) fn parse_body<T: serde::de::DeserializeOwned>(
    body: Result<Bytes, BytesRejection>,
) -> Result<T, RequestError> {
    let bytes = body.map_err(|e| RequestError::new(e.status(), e.body_text()))?;
    serde_json::from_slice(&bytes)
        .map_err(|e| RequestError::bad_request(format!("invalid JSON: {e}")))
}

async fn throw(
    State(desk): State<Arc<Desk>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, RequestError> {
    let request: ThrowRequest = parse_body(body)?;
    let outcome = desk.throw(Caller::Client(peer.ip()), &request)?;
    let body = json!({ "accepted": outcome.accepted, "requested": outcome.requested });
    Ok((StatusCode::ACCEPTED, Json(body)).into_response())
}

async fn state(State(desk): State<Arc<Desk>>) -> Response {
    Json(desk.handles.state().as_ref()).into_response()
}

async fn clear(
    State(desk): State<Arc<Desk>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
) -> Result<Response, RequestError> {
    desk.clear(Caller::Client(peer.ip()))?;
    Ok((StatusCode::ACCEPTED, Json(json!({ "cleared": true }))).into_response())
}

async fn list_triggers(State(desk): State<Arc<Desk>>) -> Response {
    let catalogue = desk.handles.catalogue.read_unpoisoned();
    let triggers: Vec<&GiftTrigger> = catalogue.triggers().iter().map(AsRef::as_ref).collect();
    Json(triggers).into_response()
}

#[derive(Deserialize)]
struct TriggerRequest {
    trigger: String,
}

async fn activate_trigger(
    State(desk): State<Arc<Desk>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, RequestError> {
    let request: TriggerRequest = parse_body(body)?;
    let (trigger, accepted) = desk.activate_trigger(Caller::Client(peer.ip()), &request.trigger)?;
    let body = json!({ "trigger": trigger.id, "name": trigger.name, "accepted": accepted });
    Ok((StatusCode::ACCEPTED, Json(body)).into_response())
}

async fn recent_hits(State(desk): State<Arc<Desk>>) -> Json<Vec<HitEvent>> {
    Json(desk.recent_hits())
}

/// `POST /api/avatars/{index}`: k_stiff, method and expression of one avatar.
async fn control_avatar(
    State(desk): State<Arc<Desk>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    index: Result<Path<String>, PathRejection>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, RequestError> {
    let Path(index) = index.map_err(|e| RequestError::bad_request(e.body_text()))?;
    let index: usize = index
        .parse()
        .map_err(|_| RequestError::bad_field("index", format!("{index:?} is not a number")))?;
    let body: serde_json::Value = parse_body(body)?;
    let fields = body
        .as_object()
        .ok_or_else(|| RequestError::bad_request("expected a JSON object"))?;
    let control = desk.control_avatar(Caller::Client(peer.ip()), index, fields)?;
    Ok((StatusCode::ACCEPTED, Json(control.applied())).into_response())
}

/// `POST /api/scene`: start a live scene preset, or stop the one playing.
async fn scene(
    State(desk): State<Arc<Desk>>,
    ConnectInfo(peer): ConnectInfo<SocketAddr>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, RequestError> {
    let body: serde_json::Value = parse_body(body)?;
    let fields = body
        .as_object()
        .ok_or_else(|| RequestError::bad_request("expected a JSON object"))?;
    let order = desk.scene(Caller::Client(peer.ip()), fields)?;
    Ok((StatusCode::ACCEPTED, Json(order.applied())).into_response())
}

/// `POST /api/camera/{slot}`: the stream camera switches to saved slot 1..=4.
async fn switch_camera(
    slot: Result<Path<String>, PathRejection>,
) -> Result<Response, RequestError> {
    let Path(slot) = slot.map_err(|e| RequestError::bad_request(e.body_text()))?;
    let slot: usize = slot
        .parse()
        .map_err(|_| RequestError::bad_request(format!("camera slot {slot:?} is not a number")))?;
    crate::camera_requests::request(slot).map_err(|e| match e {
        crate::camera_requests::CameraRequestError::NoSuchSlot(_) => {
            RequestError::not_found(e.to_string())
        }
        crate::camera_requests::CameraRequestError::NoCamera => {
            RequestError::new(StatusCode::CONFLICT, e.to_string())
        }
    })?;
    Ok((StatusCode::ACCEPTED, Json(json!({ "camera_slot": slot }))).into_response())
}

pub(crate) async fn not_found(uri: Uri) -> RequestError {
    RequestError::not_found(format!("no route {}", uri.path()))
}

async fn method_not_allowed() -> RequestError {
    RequestError::new(
        StatusCode::METHOD_NOT_ALLOWED,
        "method not allowed on this route",
    )
}
