//! The boundary between the API servers and the runtime: a bounded command channel the
//! runtime drains each sim step, a state snapshot the runtime publishes, and a broadcast of
//! hit events. Nothing here blocks: the server never waits for the sim and the sim never
//! waits for the server.

use std::sync::mpsc::{Receiver, SyncSender, TryRecvError, TrySendError, sync_channel};
use std::sync::{Arc, RwLock};

use pliant_avatar::HumanoidBone;
use serde::{Deserialize, Serialize};
use tokio::sync::broadcast;

use super::catalogue::{GiftItem, GiftTrigger, SharedCatalogue};
use super::command::ApiCommand;
use super::control::ActiveExpression;
use crate::sync::RwLockExt as _;
use pliant_input::collab::LinkStatus;

/// Commands that may wait for the runtime before the API answers 503 "busy".
pub const DEFAULT_COMMAND_QUEUE: usize = 1024;

/// The object cap assumed until the runtime publishes its first state.
pub const DEFAULT_OBJECT_CAP: u32 = 100;

/// Hit events buffered per slow subscriber before it starts missing some.
const HIT_BUFFER: usize = 256;

/// One avatar as `/api/state` shows it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AvatarStatus {
    /// Avatar name (from its file's meta, or "default").
    pub name: String,
    /// Controller: `ONEWAY`, `PD-WEAK`, `PD-STRONG` or `PLIANT`.
    pub method: String,
    /// The current stiffness parameter.
    pub k_stiff: f32,
    /// The avatar slot (the `{index}` of `POST /api/avatars/{index}`); a compare twin
    /// shares its performer's slot.
    #[serde(default)]
    pub slot: usize,
    /// Whether this is the ONEWAY twin shown beside its performer in compare mode.
    #[serde(default)]
    pub twin: bool,
    /// The expressions the model has, by name.
    #[serde(default)]
    pub expressions: Vec<String>,
    /// The expression set through the API that shows now, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub expression: Option<ActiveExpression>,
    /// How far the simulated body is from its tracked pose (largest joint distance), m: a
    /// push, a hit or a touch shows here.
    #[serde(default)]
    pub displacement_m: f32,
    /// The slots of the other avatars it touches now.
    #[serde(default)]
    pub touching: Vec<usize>,
}

/// Whether the simulation thread runs (`GET /api/state`'s `sim`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SimHealth {
    /// Stepping normally.
    #[default]
    Running,
    /// It crashed and is being restarted; the rest of the state is from before the crash.
    Restarting,
    /// It crashed too often and was not restarted; the rest of the state is stale.
    Failed,
}

/// What the runtime publishes for the API to read (`GET /api/state`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ApiState {
    /// Gift objects alive in the scene.
    pub objects: u32,
    /// Gifts the runtime has received but not spawned yet (the rest of a barrage).
    pub queued: u32,
    /// Most gift objects allowed at once; the API never accepts more than fit.
    pub object_cap: u32,
    /// Tracking sample to displayed frame, in milliseconds.
    pub latency_ms: f32,
    /// The simulated avatars.
    pub avatars: Vec<AvatarStatus>,
    /// Fixed physics rate.
    pub sim_rate_hz: f32,
    /// Whether the simulation runs.
    #[serde(default)]
    pub sim: SimHealth,
    /// How often the simulation was restarted after a crash.
    #[serde(default)]
    pub sim_restarts: u32,
    /// Why it last crashed (one line), if it ever did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sim_error: Option<String>,
    /// The scene preset playing (its name, `handshake`), or `None` (`null`).
    #[serde(default)]
    pub scene: Option<String>,
    /// The collab link, when this pliant hosts or joins one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub collab: Option<LinkStatus>,
}

impl Default for ApiState {
    fn default() -> Self {
        ApiState {
            objects: 0,
            queued: 0,
            object_cap: DEFAULT_OBJECT_CAP,
            latency_ms: 0.0,
            avatars: Vec::new(),
            sim_rate_hz: 0.0,
            sim: SimHealth::Running,
            sim_restarts: 0,
            sim_error: None,
            scene: None,
            collab: None,
        }
    }
}

/// A gift hit an avatar.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HitEvent {
    /// The avatar's name.
    pub avatar: String,
    /// The bone that was hit.
    pub bone: HumanoidBone,
    /// The item's id.
    pub item: String,
    /// The item's GUID (T.I.T.S. `itemID`).
    pub item_guid: String,
    /// The item's display name (T.I.T.S. `itemName`).
    #[serde(default)]
    pub item_name: String,
    /// Impulse magnitude in N·s.
    pub impulse: f32,
    /// Unit direction of the impulse on the avatar, in world space (+Y up, avatar faces +Z).
    pub direction: [f32; 3],
    /// The GUID of the trigger that threw the item (T.I.T.S. `triggerID`); absent when no
    /// trigger did (a plain throw, the app's button, a scene).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trigger_id: Option<String>,
    /// That trigger's name (T.I.T.S. `triggerName`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trigger_name: Option<String>,
}

impl HitEvent {
    /// A hit of `item` on `bone` with impulse vector `impulse` (N·s, world space).
    pub fn new(avatar: &str, bone: HumanoidBone, item: &GiftItem, impulse: [f32; 3]) -> Self {
        let magnitude = impulse.iter().map(|c| c * c).sum::<f32>().sqrt();
        let direction = if magnitude > 1e-9 && magnitude.is_finite() {
            impulse.map(|c| c / magnitude)
        } else {
            [0.0; 3]
        };
        HitEvent {
            avatar: avatar.to_owned(),
            bone,
            item: item.id.clone(),
            item_guid: item.guid.clone(),
            item_name: item.name.clone(),
            impulse: if magnitude.is_finite() {
                magnitude
            } else {
                0.0
            },
            direction,
            trigger_id: None,
            trigger_name: None,
        }
    }

    /// The same hit, thrown by `trigger`.
    #[must_use]
    pub fn with_trigger(self, trigger: &GiftTrigger) -> Self {
        HitEvent {
            trigger_id: Some(trigger.id.clone()),
            trigger_name: Some(trigger.name.clone()),
            ..self
        }
    }
}

/// The published state plus how many gifts the runtime had drained when it published it,
/// so the API can count what is still in the channel.
#[derive(Debug, Default)]
pub(crate) struct Published {
    pub(crate) state: Arc<ApiState>,
    pub(crate) gifts_drained: u64,
}

/// Why a command could not be handed to the runtime.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum SendFailure {
    /// The queue is full: the runtime is behind.
    Busy,
    /// The runtime dropped its end.
    Gone,
}

/// The server's end of the link: give it to [`ApiServer::start`](super::ApiServer::start).
/// Cheap to clone; the app's UI may also use it to send commands ("Drop gift").
#[derive(Clone, Debug)]
pub struct ApiHandles {
    /// The shared catalogue (the UI adds items to it while the servers read it).
    pub catalogue: SharedCatalogue,
    commands: SyncSender<ApiCommand>,
    published: Arc<RwLock<Published>>,
    hits: broadcast::Sender<HitEvent>,
}

impl ApiHandles {
    /// Makes both ends of the link; `command_queue` commands may wait before the API
    /// answers "busy" (use [`DEFAULT_COMMAND_QUEUE`]).
    pub fn link(catalogue: SharedCatalogue, command_queue: usize) -> (ApiHandles, RuntimeEnd) {
        let (commands, receiver) = sync_channel(command_queue.max(1));
        let published = Arc::new(RwLock::new(Published::default()));
        let (hits, _) = broadcast::channel(HIT_BUFFER);
        let server = ApiHandles {
            catalogue,
            commands,
            published: Arc::clone(&published),
            hits: hits.clone(),
        };
        let runtime = RuntimeEnd {
            commands: receiver,
            gifts_drained: 0,
            published,
            hits,
        };
        (server, runtime)
    }

    /// The newest published state.
    pub fn state(&self) -> Arc<ApiState> {
        Arc::clone(&self.read_published().0)
    }

    /// Subscribes to hit events.
    pub fn subscribe_hits(&self) -> broadcast::Receiver<HitEvent> {
        self.hits.subscribe()
    }

    pub(crate) fn read_published(&self) -> (Arc<ApiState>, u64) {
        let published = self.published.read_unpoisoned();
        (Arc::clone(&published.state), published.gifts_drained)
    }

    pub(crate) fn try_send(&self, command: ApiCommand) -> Result<(), SendFailure> {
        self.commands.try_send(command).map_err(|e| match e {
            TrySendError::Full(_) => SendFailure::Busy,
            TrySendError::Disconnected(_) => SendFailure::Gone,
        })
    }
}

/// The runtime's end of the link. The sim thread owns it and, once per step, drains
/// commands with [`RuntimeEnd::try_next_command`] and publishes its state.
#[derive(Debug)]
pub struct RuntimeEnd {
    commands: Receiver<ApiCommand>,
    gifts_drained: u64,
    published: Arc<RwLock<Published>>,
    hits: broadcast::Sender<HitEvent>,
}

impl RuntimeEnd {
    /// The state published last (the supervisor republishes it with a new health).
    pub fn last_state(&self) -> Arc<ApiState> {
        let published = self.published.read_unpoisoned();
        Arc::clone(&published.state)
    }

    /// The next waiting command, without blocking; `None` when there is none.
    pub fn try_next_command(&mut self) -> Option<ApiCommand> {
        match self.commands.try_recv() {
            Ok(command) => {
                self.gifts_drained += command.gift_count();
                Some(command)
            }
            Err(TryRecvError::Empty | TryRecvError::Disconnected) => None,
        }
    }

    /// Publishes the runtime's state. Call after applying the drained commands, with
    /// `queued` counting gifts received but not yet spawned, so the API's cap arithmetic
    /// (`objects + queued + still in the channel`) stays exact.
    pub fn publish_state(&mut self, state: ApiState) {
        let mut published = self.published.write_unpoisoned();
        published.state = Arc::new(state);
        published.gifts_drained = self.gifts_drained;
    }

    /// Broadcasts a hit to `/ws` and T.I.T.S. `/events` subscribers; never blocks.
    pub fn publish_hit(&self, hit: HitEvent) {
        // No subscriber is not an error: nobody is watching.
        let _ = self.hits.send(hit);
    }

    /// A cloneable hit sender for other threads (e.g. a contact callback).
    pub fn hit_publisher(&self) -> HitPublisher {
        HitPublisher(self.hits.clone())
    }
}

/// Sends hit events from any thread; never blocks.
#[derive(Clone, Debug)]
pub struct HitPublisher(broadcast::Sender<HitEvent>);

impl HitPublisher {
    /// Broadcasts a hit.
    pub fn publish(&self, hit: HitEvent) {
        let _ = self.0.send(hit);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::catalogue::{GiftCatalogue, ThrowFrom};
    use crate::api::command::ThrowOrder;

    #[test]
    fn drained_gifts_are_stamped_on_publish() {
        let catalogue = GiftCatalogue::builtin().expect("builtins");
        let item = Arc::clone(catalogue.find_item("box").expect("box"));
        let (server, mut runtime) = ApiHandles::link(catalogue.into_shared(), 2);
        let order = ThrowOrder {
            item,
            count: 3,
            interval_s: 0.05,
            delay_s: 0.0,
            target: HumanoidBone::Head,
            from: ThrowFrom::Above,
        };
        server
            .try_send(ApiCommand::Throw(order.clone()))
            .expect("room");
        server.try_send(ApiCommand::Clear).expect("room");
        assert_eq!(
            server.try_send(ApiCommand::Throw(order)),
            Err(SendFailure::Busy)
        );
        assert_eq!(server.read_published().1, 0);
        let drained: Vec<_> = std::iter::from_fn(|| runtime.try_next_command()).collect();
        assert_eq!(drained.len(), 2);
        assert_eq!(server.read_published().1, 0, "not published yet");
        runtime.publish_state(ApiState {
            queued: 3,
            ..ApiState::default()
        });
        let (state, drained) = server.read_published();
        assert_eq!((state.queued, drained), (3, 3));
        drop(runtime);
        assert_eq!(server.try_send(ApiCommand::Clear), Err(SendFailure::Gone));
    }

    #[test]
    fn hit_direction_is_unit_and_impulse_is_magnitude() {
        let catalogue = GiftCatalogue::builtin().expect("builtins");
        let item = catalogue.find_item("ball").expect("ball");
        let hit = HitEvent::new("fox", HumanoidBone::Head, item, [0.0, -3.0, 4.0]);
        assert!((hit.impulse - 5.0).abs() < 1e-6);
        assert!((hit.direction[1] + 0.6).abs() < 1e-6);
        assert!((hit.direction[2] - 0.8).abs() < 1e-6);
        let still = HitEvent::new("fox", HumanoidBone::Head, item, [0.0; 3]);
        assert_eq!(still.direction, [0.0; 3]);
    }
}
