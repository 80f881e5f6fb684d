//! The gift desk: the one place every surface (HTTP, `/ws`, T.I.T.S., the app itself) sends
//! its throws through, so rate limits, cooldowns, clamping and the object cap are applied
//! the same way everywhere.

use std::collections::VecDeque;
use std::net::IpAddr;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::http::StatusCode;
use pliant_avatar::HumanoidBone;
use serde::Deserialize;
use tokio::sync::broadcast;

use super::catalogue::{GiftItem, GiftTrigger, ThrowFrom};
use super::command::{ApiCommand, ThrowOrder, orders_from_picks};
use super::config::ApiConfig;
use super::control::AvatarControl;
use super::control_request::parse_control;
use super::error::RequestError;
use super::guard::{Cooldowns, RateLimiter};
use super::link::{ApiHandles, HitEvent, SendFailure};
use super::scene::SceneOrder;
use super::scene_request::parse_scene;
use crate::sync::{MutexExt as _, RwLockExt as _};

/// The body of `POST /api/throw` (and of a `/ws` `throw` message).
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
pub struct ThrowRequest {
    /// Item id, GUID or name.
    pub item: String,
    /// How many (default 1, clamped to `max_count`).
    pub count: Option<u32>,
    /// Seconds between throws (default 0.05, clamped).
    pub interval_s: Option<f32>,
    /// A humanoid bone name (VRM 1.0 or VRM 0.x, any case); default `head`.
    pub target: Option<String>,
    /// Where from; default `above`.
    pub from: Option<ThrowFrom>,
}

/// How many of a throw were accepted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ThrowOutcome {
    /// Gifts that will be thrown (may be fewer than asked: clamping, object cap).
    pub accepted: u32,
    /// Gifts asked for, after clamping to `max_count`.
    pub requested: u32,
}

/// Broadcasts the T.I.T.S. `/events` socket sends besides hits.
#[derive(Clone, Debug, PartialEq)]
pub(crate) enum TriggerEvent {
    /// A trigger fired (`TITSTriggerActivatedEvent`).
    Activated(TriggerName),
    /// A trigger threw its last item (`TITSTriggerEndedEvent`).
    Ended(TriggerName),
}

/// A trigger as its events name it.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct TriggerName {
    /// Its GUID.
    pub(crate) id: String,
    /// Its display name.
    pub(crate) name: String,
}

/// Who is asking: a remote client (rate limited) or the app itself (not).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Caller {
    Client(IpAddr),
    App,
}

pub(crate) struct Desk {
    pub(crate) config: ApiConfig,
    pub(crate) handles: ApiHandles,
    pub(crate) token: Option<String>,
    request_limiter: RateLimiter,
    command_limiter: RateLimiter,
    item_cooldowns: Cooldowns,
    trigger_cooldowns: Cooldowns,
    /// Gifts handed to the channel so far; with the runtime's drained count this tells
    /// how many are still in flight.
    gifts_sent: Mutex<u64>,
    recent_hits: Mutex<VecDeque<HitEvent>>,
    pub(crate) trigger_events: broadcast::Sender<TriggerEvent>,
    runtime: tokio::runtime::Handle,
}

impl Desk {
    pub(crate) fn new(
        config: ApiConfig,
        handles: ApiHandles,
        token: Option<String>,
        runtime: tokio::runtime::Handle,
    ) -> Self {
        Desk {
            request_limiter: RateLimiter::new(config.request_rate),
            command_limiter: RateLimiter::new(config.command_rate),
            item_cooldowns: Cooldowns::default(),
            trigger_cooldowns: Cooldowns::default(),
            gifts_sent: Mutex::new(0),
            recent_hits: Mutex::new(VecDeque::new()),
            trigger_events: broadcast::channel(64).0,
            config,
            handles,
            token,
            runtime,
        }
    }

    /// Charges one request (any HTTP request or WebSocket message) to `client`.
    pub(crate) fn charge_request(&self, client: IpAddr) -> Result<(), RequestError> {
        self.request_limiter
            .check(client, Instant::now())
            .map_err(|wait| RequestError::too_many("too many requests", wait))
    }

    fn charge_command(&self, caller: Caller) -> Result<(), RequestError> {
        match caller {
            Caller::App => Ok(()),
            Caller::Client(ip) => self
                .command_limiter
                .check(ip, Instant::now())
                .map_err(|wait| RequestError::too_many("too many gifts: slow down", wait)),
        }
    }

    /// Seconds before `item` may be thrown again.
    pub(crate) fn item_cooldown_left(&self, item: &GiftItem) -> f32 {
        self.item_cooldowns.remaining(&item.id, Instant::now())
    }

    /// The cooldown that applies to `item`.
    pub(crate) fn item_cooldown(&self, item: &GiftItem) -> f32 {
        self.config.item_cooldown_s.max(item.cooldown_s)
    }

    fn find_item(&self, key: &str) -> Option<Arc<GiftItem>> {
        let catalogue = self.handles.catalogue.read_unpoisoned();
        catalogue.find_item(key).cloned()
    }

    /// `POST /api/throw`: one run of one item.
    pub(crate) fn throw(
        &self,
        caller: Caller,
        request: &ThrowRequest,
    ) -> Result<ThrowOutcome, RequestError> {
        let target = parse_target(request.target.as_deref())?;
        let requested = self.config.clamp_count(request.count.unwrap_or(1));
        let interval_s = self
            .config
            .clamp_interval(request.interval_s.unwrap_or(0.05));
        self.charge_command(caller)?;
        let item = self
            .find_item(&request.item)
            .ok_or_else(|| RequestError::not_found(format!("unknown item {:?}", request.item)))?;
        let from = request.from.unwrap_or_default();
        let cooldown = self.item_cooldown(&item);
        let accepted = self.admit(requested, |n| {
            self.item_cooldowns
                .try_start(&item.id, cooldown, Instant::now())
                .map_err(|left| {
                    RequestError::too_many(format!("{} is cooling down", item.name), left)
                })?;
            Ok(ApiCommand::Throw(ThrowOrder {
                item: Arc::clone(&item),
                count: n,
                interval_s,
                delay_s: 0.0,
                target,
                from,
            }))
        })?;
        Ok(ThrowOutcome {
            accepted,
            requested,
        })
    }

    /// `TITSThrowItemsRequest`: `amount` throws, each picking one of `keys` at random.
    pub(crate) fn throw_picks(
        &self,
        caller: Caller,
        keys: &[String],
        amount: u32,
        delay_s: f32,
        error_on_missing: bool,
    ) -> Result<u32, RequestError> {
        let requested = self.config.clamp_count(amount);
        let interval_s = self.config.clamp_interval(delay_s);
        self.charge_command(caller)?;
        let mut known = Vec::with_capacity(keys.len());
        for key in keys {
            match self.find_item(key) {
                Some(item) => known.push(item),
                None if error_on_missing => {
                    return Err(RequestError::not_found(format!("unknown item ID {key:?}")));
                }
                None => {}
            }
        }
        // Items cooling down drop out of the draw; if all are, the throw is refused.
        let now = Instant::now();
        let mut shortest_wait = f32::INFINITY;
        known.retain(|item| {
            let left = self.item_cooldowns.remaining(&item.id, now);
            shortest_wait = shortest_wait.min(left);
            left <= 0.0
        });
        if known.is_empty() {
            return if shortest_wait.is_finite() {
                Err(RequestError::too_many(
                    "every item is cooling down",
                    shortest_wait,
                ))
            } else {
                Ok(0)
            };
        }
        self.admit(requested, |n| {
            let picks = pick(&known, n);
            for item in &picks {
                // Another request may have started it meanwhile: restarting is harmless.
                let _ = self
                    .item_cooldowns
                    .try_start(&item.id, self.item_cooldown(item), now);
            }
            let orders =
                orders_from_picks(&picks, interval_s, HumanoidBone::Head, ThrowFrom::Random);
            Ok(match <[ThrowOrder; 1]>::try_from(orders) {
                Ok([order]) => ApiCommand::Throw(order),
                Err(orders) => ApiCommand::Barrage(orders),
            })
        })
    }

    /// Fires a trigger by GUID or name; returns it and how many gifts it will throw.
    pub(crate) fn activate_trigger(
        &self,
        caller: Caller,
        key: &str,
    ) -> Result<(Arc<GiftTrigger>, u32), RequestError> {
        self.charge_command(caller)?;
        let (trigger, items) = {
            let catalogue = self.handles.catalogue.read_unpoisoned();
            let trigger = catalogue
                .find_trigger(key)
                .cloned()
                .ok_or_else(|| RequestError::not_found(format!("unknown trigger {key:?}")))?;
            let items: Vec<_> = trigger
                .items
                .iter()
                .filter_map(|id| catalogue.find_item(id).cloned())
                .collect();
            (trigger, items)
        };
        if items.is_empty() {
            return Err(RequestError::not_found(format!(
                "trigger {:?} names no known item",
                trigger.name
            )));
        }
        let requested = self.config.clamp_count(trigger.count);
        let interval_s = self.config.clamp_interval(trigger.interval_s);
        let cooldown = self.config.trigger_cooldown_s.max(trigger.cooldown_s);
        let accepted = self.admit(requested, |n| {
            self.trigger_cooldowns
                .try_start(&trigger.id, cooldown, Instant::now())
                .map_err(|left| {
                    RequestError::too_many(format!("{} is cooling down", trigger.name), left)
                })?;
            let picks = pick(&items, n);
            Ok(ApiCommand::ActivateTrigger {
                trigger: Arc::clone(&trigger),
                throws: orders_from_picks(&picks, interval_s, trigger.target, trigger.from),
            })
        })?;
        if accepted > 0 {
            self.announce_trigger(&trigger, accepted, interval_s);
        }
        Ok((trigger, accepted))
    }

    /// Broadcasts the trigger's start now and its end after its last throw.
    fn announce_trigger(&self, trigger: &GiftTrigger, count: u32, interval_s: f32) {
        let named = TriggerName {
            id: trigger.id.clone(),
            name: trigger.name.clone(),
        };
        let _ = self
            .trigger_events
            .send(TriggerEvent::Activated(named.clone()));
        let events = self.trigger_events.clone();
        let last_throw_s = interval_s * count.saturating_sub(1) as f32;
        self.runtime.spawn(async move {
            // Intervals are clamped, so this is finite; an odd config just ends it at once.
            let wait = Duration::try_from_secs_f32(last_throw_s).unwrap_or_default();
            tokio::time::sleep(wait).await;
            let _ = events.send(TriggerEvent::Ended(named));
        });
    }

    /// `POST /api/clear`.
    pub(crate) fn clear(&self, caller: Caller) -> Result<(), RequestError> {
        self.charge_command(caller)?;
        // Clear carries no gifts, so the cap accounting is untouched; the room it makes
        // shows once the runtime publishes the emptied scene.
        self.handles.try_send(ApiCommand::Clear).map_err(send_error)
    }

    /// `POST /api/avatars/{index}` (and `/ws` `avatar`): checks `body` against the newest
    /// state and hands the change to the runtime; returns what will be applied.
    pub(crate) fn control_avatar(
        &self,
        caller: Caller,
        index: usize,
        body: &serde_json::Map<String, serde_json::Value>,
    ) -> Result<AvatarControl, RequestError> {
        self.charge_command(caller)?;
        let control = parse_control(index, body, &self.handles.state())?;
        self.handles
            .try_send(ApiCommand::Avatar(control.clone()))
            .map_err(send_error)?;
        Ok(control)
    }

    /// `POST /api/scene` (and `/ws` `scene`): checks `body` and hands the start or stop of
    /// a scene preset to the runtime; returns what will be applied.
    pub(crate) fn scene(
        &self,
        caller: Caller,
        body: &serde_json::Map<String, serde_json::Value>,
    ) -> Result<SceneOrder, RequestError> {
        self.charge_command(caller)?;
        let order = parse_scene(body)?;
        self.handles
            .try_send(ApiCommand::Scene(order))
            .map_err(send_error)?;
        Ok(order)
    }

    /// Hands a command of at most `requested` gifts to the runtime, clamped to the room
    /// under the object cap: `cap - (objects + queued + still in the channel)` from the
    /// newest published state. Holding `gifts_sent` makes concurrent requests see each
    /// other, so together they never exceed the cap.
    fn admit(
        &self,
        requested: u32,
        build: impl FnOnce(u32) -> Result<ApiCommand, RequestError>,
    ) -> Result<u32, RequestError> {
        let mut gifts_sent = self.gifts_sent.lock_unpoisoned();
        let (state, drained) = self.handles.read_published();
        if state.sim != super::link::SimHealth::Running {
            // Gifts queued now would land in a world that is about to be rebuilt.
            return Err(RequestError::new(
                StatusCode::SERVICE_UNAVAILABLE,
                "the simulation is restarting after a crash; try again shortly",
            ));
        }
        let in_channel = gifts_sent.saturating_sub(drained);
        let used = u64::from(state.objects) + u64::from(state.queued) + in_channel;
        let room = u64::from(state.object_cap).saturating_sub(used);
        let accepted = u64::from(requested).min(room) as u32;
        if accepted == 0 {
            return Ok(0);
        }
        let command = build(accepted)?;
        let count = command.gift_count();
        self.handles.try_send(command).map_err(send_error)?;
        *gifts_sent += count;
        Ok(accepted)
    }

    /// Remembers a hit for `/api/hits` and the viewer page.
    pub(crate) fn record_hit(&self, hit: HitEvent) {
        let mut hits = self.recent_hits.lock_unpoisoned();
        hits.push_back(hit);
        while hits.len() > self.config.hit_history {
            hits.pop_front();
        }
    }

    /// The most recent hits, newest last.
    pub(crate) fn recent_hits(&self) -> Vec<HitEvent> {
        let hits = self.recent_hits.lock_unpoisoned();
        hits.iter().cloned().collect()
    }
}

impl std::fmt::Debug for Desk {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Desk").finish_non_exhaustive()
    }
}

fn send_error(failure: SendFailure) -> RequestError {
    match failure {
        SendFailure::Busy => RequestError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "the simulation is busy; try again shortly",
        ),
        SendFailure::Gone => RequestError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "the simulation is not running",
        ),
    }
}

/// Parses a target bone name; `None` means the head.
pub(crate) fn parse_target(name: Option<&str>) -> Result<HumanoidBone, RequestError> {
    match name {
        None => Ok(HumanoidBone::Head),
        Some(name) => HumanoidBone::from_vrm1_name(name)
            .or_else(|| HumanoidBone::from_vrm0_name(name))
            .ok_or_else(|| RequestError::bad_request(format!("unknown target bone {name:?}"))),
    }
}

/// `count` uniform random picks from `items` (repeats in `items` weight the draw).
fn pick(items: &[Arc<GiftItem>], count: u32) -> Vec<Arc<GiftItem>> {
    if items.is_empty() {
        return Vec::new();
    }
    let mut rng = fastrand::Rng::new();
    (0..count)
        .filter_map(|_| items.get(rng.usize(..items.len())).cloned())
        .collect()
}
