//! The link's state, shared by its reading thread and the sim thread's handle: who the peer
//! is, the round trips and datagram numbers measured, and the newest update of each kind.

use std::collections::{BTreeMap, VecDeque};
use std::net::SocketAddr;

use pliant_avatar::Pose;

use super::wire::{RemoteAvatar, RemoteGift};

/// Pings per second.
pub(super) const PING_HZ: f64 = 10.0;
/// Hellos per second from a guest (its keep-alive too).
pub(super) const HELLO_HZ: f64 = 1.0;
/// Round trips the RTT is the median of.
pub(super) const RTT_WINDOW: usize = 30;
/// Seconds of datagram numbers the loss is measured over.
pub(super) const LOSS_WINDOW_S: f64 = 5.0;
/// A peer silent this long is gone (a host then accepts a new guest).
pub(super) const PEER_TIMEOUT_S: f64 = 3.0;
/// Scene frames a gift may be missing from before the guest drops it (lost datagrams
/// must not make objects flicker).
pub(super) const GIFT_GRACE_FRAMES: i32 = 6;

/// Which end of the link this is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Role {
    /// Simulates both avatars and the gifts.
    Host,
    /// Sends its performer, draws the host's scene.
    Guest,
}

impl Role {
    /// `"host"` or `"guest"` (`/api/state`'s `collab.role`).
    pub fn name(self) -> &'static str {
        match self {
            Role::Host => "host",
            Role::Guest => "guest",
        }
    }
}

/// The guest performer's newest pose on the host.
#[derive(Clone, Debug)]
pub struct RemotePerformer {
    /// Its tracked pose, avatar-local.
    pub pose: Pose,
    /// The k_stiff the guest set.
    pub k_stiff: f32,
    /// When it arrived (source clock), s.
    pub arrived_s: f64,
}

/// The host's scene on the guest.
#[derive(Clone, Debug, Default)]
pub struct RemoteScene {
    /// The avatars, by host slot.
    pub avatars: BTreeMap<u32, RemoteAvatar>,
    /// Gift objects by id, with the frame they were last seen in.
    pub gifts: BTreeMap<u64, (i32, RemoteGift)>,
    /// Newest scene frame.
    pub frame: i32,
    /// When the newest avatar update arrived (source clock), s.
    pub updated_s: f64,
}

/// What the reading thread and the sim thread share.
pub(super) struct Shared {
    pub(super) peer: Option<SocketAddr>,
    pub(super) last_heard_s: f64,
    pub(super) refused: Option<String>,
    pub(super) rtts_ms: VecDeque<f32>,
    pub(super) pings_out: BTreeMap<i32, f64>,
    pub(super) received: VecDeque<(f64, u32)>,
    pub(super) performer: Option<RemotePerformer>,
    pub(super) performer_count: u64,
    pub(super) scene: Option<RemoteScene>,
    pub(super) peer_name: String,
}

impl Shared {
    /// A pong came back: one more round trip, if it answers a ping still waiting.
    pub(super) fn note_pong(&mut self, id: i32, sent_s: f64, now_s: f64) {
        if self.pings_out.remove(&id) != Some(sent_s) {
            return;
        }
        self.rtts_ms.push_back(((now_s - sent_s) * 1000.0) as f32);
        if self.rtts_ms.len() > RTT_WINDOW {
            self.rtts_ms.pop_front();
        }
    }
}

/// The fraction of datagram numbers missing among those received in the window.
pub(super) fn loss(received: &VecDeque<(f64, u32)>, now_s: f64) -> f32 {
    let recent: Vec<u32> = received
        .iter()
        .filter(|(t, _)| now_s - t <= LOSS_WINDOW_S)
        .map(|&(_, seq)| seq)
        .collect();
    if recent.len() < 10 {
        return 0.0;
    }
    let (Some(&min), Some(&max)) = (recent.iter().min(), recent.iter().max()) else {
        return 0.0;
    };
    let span = f64::from(max - min) + 1.0;
    let distinct = recent
        .iter()
        .collect::<std::collections::BTreeSet<_>>()
        .len();
    (1.0 - distinct as f64 / span).clamp(0.0, 1.0) as f32
}
