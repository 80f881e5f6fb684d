//! The collab link: one UDP socket and its reading thread (`pliant-collab`). The thread
//! answers pings at once (so the round-trip time measures the network, not the sim's step),
//! pings the peer ten times a second, counts the peer's datagram numbers for the loss, and
//! keeps only the newest update of each kind for the sim thread, which sends on the same
//! socket. A host accepts the first guest whose hello carries the right token and version;
//! every datagram from anyone else is dropped (and a hello from them refused).
//!
//! Poses travel over plain UDP on purpose: a lost pose is replaced by the next one 16 ms
//! later, and retransmitting a stale pose would only add lag.

use std::collections::{BTreeMap, VecDeque};
use std::net::{IpAddr, Ipv4Addr, Ipv6Addr, SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use pliant_avatar::Pose;
use pliant_input::SourceClock;

use super::wire::{self, Message, RemoteAvatar, RemoteGift, WIRE_VERSION};
use crate::sync::MutexExt as _;

/// Pings per second.
const PING_HZ: f64 = 10.0;
/// Hellos per second from a guest (its keep-alive too).
const HELLO_HZ: f64 = 1.0;
/// Round trips the RTT is the median of.
const RTT_WINDOW: usize = 30;
/// Seconds of datagram numbers the loss is measured over.
const LOSS_WINDOW_S: f64 = 5.0;
/// A peer silent this long is gone (a host then accepts a new guest).
const PEER_TIMEOUT_S: f64 = 3.0;
/// Scene frames a gift may be missing from before the guest drops it (lost datagrams
/// must not make objects flicker).
const GIFT_GRACE_FRAMES: i32 = 6;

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

/// Why a link could not start.
#[derive(Debug, thiserror::Error)]
pub enum CollabError {
    /// The socket could not be bound.
    #[error("cannot open the collab socket on {addr}: {source}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// The system's reason.
        source: std::io::Error,
    },
    /// Hosting beyond loopback without a token would let anyone on the network in.
    #[error(
        "hosting a collab on {0} (beyond this PC) needs the API token: set one in the API settings"
    )]
    TokenRequired(IpAddr),
    /// The host's address does not resolve.
    #[error("cannot find the collab host {host}: {why}")]
    Resolve {
        /// What was given.
        host: String,
        /// Why.
        why: String,
    },
    /// The reading thread could not start.
    #[error("cannot start the collab thread: {0}")]
    Thread(std::io::Error),
}

/// How the link is doing, for the GUIs and `/api/state` (its `collab` object).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LinkStatus {
    /// This end's role.
    pub role: Role,
    /// The other end, once known (a host learns it from the first accepted hello).
    pub peer: Option<SocketAddr>,
    /// Median round-trip time of the last pings, ms (`None` before the first pong).
    pub rtt_ms: Option<f32>,
    /// Fraction of the peer's datagrams that did not arrive over the last seconds.
    pub loss: f32,
    /// Whether the peer was heard from recently.
    pub connected: bool,
    /// The host's reason for refusing this guest, if it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub refused: Option<String>,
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

struct Shared {
    peer: Option<SocketAddr>,
    last_heard_s: f64,
    refused: Option<String>,
    rtts_ms: VecDeque<f32>,
    pings_out: BTreeMap<i32, f64>,
    received: VecDeque<(f64, u32)>,
    performer: Option<RemotePerformer>,
    performer_count: u64,
    scene: Option<RemoteScene>,
    peer_name: String,
}

impl Shared {
    /// A pong came back: one more round trip, if it answers a ping still waiting.
    fn note_pong(&mut self, id: i32, sent_s: f64, now_s: f64) {
        if self.pings_out.remove(&id) != Some(sent_s) {
            return;
        }
        self.rtts_ms.push_back(((now_s - sent_s) * 1000.0) as f32);
        if self.rtts_ms.len() > RTT_WINDOW {
            self.rtts_ms.pop_front();
        }
    }
}

/// The link. Dropping it stops the thread.
pub struct CollabLink {
    role: Role,
    socket: Arc<UdpSocket>,
    shared: Arc<Mutex<Shared>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    next_seq: Arc<Mutex<u32>>,
    clock: SourceClock,
}

impl std::fmt::Debug for CollabLink {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollabLink")
            .field("role", &self.role)
            .field("local", &self.socket.local_addr().ok())
            .finish_non_exhaustive()
    }
}

impl CollabLink {
    /// Hosts on `bind` (port 0: any free port). Beyond loopback a `token` is required, and
    /// whenever one is set a guest must present it.
    pub fn host(
        bind: SocketAddr,
        token: Option<String>,
        clock: SourceClock,
    ) -> Result<CollabLink, CollabError> {
        if !bind.ip().is_loopback() && token.as_deref().is_none_or(str::is_empty) {
            return Err(CollabError::TokenRequired(bind.ip()));
        }
        let socket =
            UdpSocket::bind(bind).map_err(|source| CollabError::Bind { addr: bind, source })?;
        CollabLink::start(Role::Host, socket, None, token, String::new(), clock)
    }

    /// Joins the host at `host` (`"192.168.1.20:40900"`), presenting `token` and `name`.
    pub fn join(
        host: &str,
        token: Option<String>,
        name: String,
        clock: SourceClock,
    ) -> Result<CollabLink, CollabError> {
        use std::net::ToSocketAddrs as _;
        let peer = host
            .to_socket_addrs()
            .map_err(|e| CollabError::Resolve {
                host: host.to_owned(),
                why: e.to_string(),
            })?
            .next()
            .ok_or_else(|| CollabError::Resolve {
                host: host.to_owned(),
                why: "no address".into(),
            })?;
        let local = match peer.ip() {
            IpAddr::V4(ip) if ip.is_loopback() => SocketAddr::from((Ipv4Addr::LOCALHOST, 0)),
            IpAddr::V4(_) => SocketAddr::from((Ipv4Addr::UNSPECIFIED, 0)),
            IpAddr::V6(ip) if ip.is_loopback() => SocketAddr::from((Ipv6Addr::LOCALHOST, 0)),
            IpAddr::V6(_) => SocketAddr::from((Ipv6Addr::UNSPECIFIED, 0)),
        };
        let socket = UdpSocket::bind(local).map_err(|source| CollabError::Bind {
            addr: local,
            source,
        })?;
        CollabLink::start(Role::Guest, socket, Some(peer), token, name, clock)
    }

    fn start(
        role: Role,
        socket: UdpSocket,
        peer: Option<SocketAddr>,
        token: Option<String>,
        name: String,
        clock: SourceClock,
    ) -> Result<CollabLink, CollabError> {
        socket
            .set_read_timeout(Some(Duration::from_millis(10)))
            .map_err(CollabError::Thread)?;
        let socket = Arc::new(socket);
        let shared = Arc::new(Mutex::new(Shared {
            peer,
            last_heard_s: f64::NEG_INFINITY,
            refused: None,
            rtts_ms: VecDeque::new(),
            pings_out: BTreeMap::new(),
            received: VecDeque::new(),
            performer: None,
            performer_count: 0,
            scene: None,
            peer_name: String::new(),
        }));
        let stop = Arc::new(AtomicBool::new(false));
        let next_seq = Arc::new(Mutex::new(0));
        let mut link = CollabLink {
            role,
            socket: Arc::clone(&socket),
            shared: Arc::clone(&shared),
            stop: Arc::clone(&stop),
            thread: None,
            next_seq: Arc::clone(&next_seq),
            clock,
        };
        let reader = Reader {
            role,
            socket,
            shared,
            stop,
            token: token.unwrap_or_default(),
            name,
            clock,
            seq: next_seq,
        };
        link.thread = Some(
            std::thread::Builder::new()
                .name("pliant-collab".into())
                .spawn(move || reader.run())
                .map_err(CollabError::Thread)?,
        );
        Ok(link)
    }

    /// This end's role.
    pub fn role(&self) -> Role {
        self.role
    }

    /// Where the socket is bound.
    pub fn local_addr(&self) -> Option<SocketAddr> {
        self.socket.local_addr().ok()
    }

    /// Sends messages to the peer (nothing while no peer is known). A send error (the
    /// network went away) is logged, not fatal: the next update tries again.
    pub fn send(&self, messages: &[Message]) {
        let Some(peer) = self.shared.lock_unpoisoned().peer else {
            return;
        };
        let datagrams = {
            let mut seq = self.next_seq.lock_unpoisoned();
            wire::encode(messages, &mut seq)
        };
        for bytes in datagrams {
            if let Err(e) = self.socket.send_to(&bytes, peer) {
                tracing::debug!("collab send to {peer} failed: {e}");
            }
        }
    }

    /// How the link is doing now.
    pub fn status(&self) -> LinkStatus {
        let now_s = self.clock.now();
        let shared = self.shared.lock_unpoisoned();
        let mut rtts: Vec<f32> = shared.rtts_ms.iter().copied().collect();
        rtts.sort_by(f32::total_cmp);
        LinkStatus {
            role: self.role,
            peer: shared.peer,
            rtt_ms: rtts.get(rtts.len() / 2).copied(),
            loss: loss(&shared.received, now_s),
            connected: now_s - shared.last_heard_s < PEER_TIMEOUT_S,
            refused: shared.refused.clone(),
        }
    }

    /// The peer's display name (a guest's hello), empty when unknown.
    pub fn peer_name(&self) -> String {
        self.shared.lock_unpoisoned().peer_name.clone()
    }

    /// The guest performer's newest pose (host side), and how many have arrived.
    pub fn performer(&self) -> (Option<RemotePerformer>, u64) {
        let shared = self.shared.lock_unpoisoned();
        (shared.performer.clone(), shared.performer_count)
    }

    /// The host's newest scene (guest side).
    pub fn scene(&self) -> Option<RemoteScene> {
        self.shared.lock_unpoisoned().scene.clone()
    }
}

impl Drop for CollabLink {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The fraction of datagram numbers missing among those received in the window.
fn loss(received: &VecDeque<(f64, u32)>, now_s: f64) -> f32 {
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

/// The reading thread's state.
struct Reader {
    role: Role,
    socket: Arc<UdpSocket>,
    shared: Arc<Mutex<Shared>>,
    stop: Arc<AtomicBool>,
    token: String,
    name: String,
    clock: SourceClock,
    /// The datagram counter, shared with the sim thread's sends: the peer measures loss
    /// from gaps in one sequence.
    seq: Arc<Mutex<u32>>,
}

impl Reader {
    fn run(mut self) {
        let mut buffer = vec![0_u8; 65_536];
        let mut next_ping_s = 0.0;
        let mut next_hello_s = 0.0;
        let mut ping_id = 0_i32;
        while !self.stop.load(Ordering::Relaxed) {
            match self.socket.recv_from(&mut buffer) {
                Ok((n, from)) => self.receive(&buffer[..n], from),
                Err(e)
                    if matches!(
                        e.kind(),
                        std::io::ErrorKind::WouldBlock | std::io::ErrorKind::TimedOut
                    ) => {}
                Err(e) => {
                    // ICMP "port unreachable" surfaces here while the peer is not up yet.
                    tracing::trace!("collab receive: {e}");
                    std::thread::sleep(Duration::from_millis(10));
                }
            }
            let now_s = self.clock.now();
            if self.role == Role::Guest && now_s >= next_hello_s {
                next_hello_s = now_s + 1.0 / HELLO_HZ;
                self.send(&[Message::Hello {
                    name: self.name.clone(),
                    token: self.token.clone(),
                    version: WIRE_VERSION,
                }]);
            }
            if now_s >= next_ping_s {
                next_ping_s = now_s + 1.0 / PING_HZ;
                ping_id = ping_id.wrapping_add(1);
                {
                    let mut shared = self.shared.lock_unpoisoned();
                    shared.pings_out.insert(ping_id, now_s);
                    // Pings older than any plausible round trip are lost.
                    shared.pings_out.retain(|_, sent| now_s - *sent < 5.0);
                }
                self.send(&[Message::Ping {
                    id: ping_id,
                    sent_s: now_s,
                }]);
            }
        }
    }

    fn send(&mut self, messages: &[Message]) {
        let Some(peer) = self.shared.lock_unpoisoned().peer else {
            return;
        };
        self.send_to(messages, peer);
    }

    fn send_to(&mut self, messages: &[Message], to: SocketAddr) {
        let datagrams = wire::encode(messages, &mut self.seq.lock_unpoisoned());
        for bytes in datagrams {
            let _ = self.socket.send_to(&bytes, to);
        }
    }

    fn receive(&mut self, bytes: &[u8], from: SocketAddr) {
        let Ok(datagram) = wire::decode(bytes) else {
            tracing::debug!("collab: dropped a datagram from {from} that is not pliant's");
            return;
        };
        let now_s = self.clock.now();
        if !self.accept(&datagram, from, now_s) {
            return;
        }
        let mut replies = Vec::new();
        {
            let mut shared = self.shared.lock_unpoisoned();
            shared.last_heard_s = now_s;
            shared.received.push_back((now_s, datagram.seq));
            while shared
                .received
                .front()
                .is_some_and(|(t, _)| now_s - t > LOSS_WINDOW_S)
            {
                shared.received.pop_front();
            }
            for message in datagram.messages {
                match message {
                    Message::Ping { id, sent_s } => replies.push(Message::Pong { id, sent_s }),
                    Message::Pong { id, sent_s } => shared.note_pong(id, sent_s, now_s),
                    Message::Refused(why) => shared.refused = Some(why),
                    Message::Performer { pose, k_stiff } if self.role == Role::Host => {
                        shared.performer = Some(RemotePerformer {
                            pose,
                            k_stiff,
                            arrived_s: now_s,
                        });
                        shared.performer_count += 1;
                    }
                    Message::Avatar(avatar) if self.role == Role::Guest => {
                        let scene = shared.scene.get_or_insert_with(RemoteScene::default);
                        scene.updated_s = now_s;
                        scene.avatars.insert(avatar.slot, avatar);
                    }
                    Message::Frame { frame, .. } if self.role == Role::Guest => {
                        let scene = shared.scene.get_or_insert_with(RemoteScene::default);
                        if frame.wrapping_sub(scene.frame) > 0 || scene.gifts.is_empty() {
                            scene.frame = frame;
                            scene.gifts.retain(|_, (seen, _)| {
                                frame.wrapping_sub(*seen) <= GIFT_GRACE_FRAMES
                            });
                        }
                    }
                    Message::Gift { frame, gift } if self.role == Role::Guest => {
                        let scene = shared.scene.get_or_insert_with(RemoteScene::default);
                        let newer = scene
                            .gifts
                            .get(&gift.id)
                            .is_none_or(|(seen, _)| frame.wrapping_sub(*seen) >= 0);
                        if newer {
                            scene.gifts.insert(gift.id, (frame, gift));
                        }
                    }
                    _ => {}
                }
            }
        }
        if !replies.is_empty() {
            self.send_to(&replies, from);
        }
    }

    /// Whether a datagram comes from the peer; a host takes a new guest here.
    fn accept(&mut self, datagram: &wire::Datagram, from: SocketAddr, now_s: f64) -> bool {
        let (peer, last_heard_s) = {
            let shared = self.shared.lock_unpoisoned();
            (shared.peer, shared.last_heard_s)
        };
        if peer == Some(from) {
            return true;
        }
        if self.role == Role::Guest {
            return false;
        }
        let hello = datagram.messages.iter().find_map(|m| match m {
            Message::Hello {
                name,
                token,
                version,
            } => Some((name, token, *version)),
            _ => None,
        });
        let Some((name, token, version)) = hello else {
            return false;
        };
        let why = if version != WIRE_VERSION {
            Some(format!(
                "the host speaks collab version {WIRE_VERSION}, this guest {version}: update both"
            ))
        } else if !self.token.is_empty() && *token != self.token {
            Some("wrong or missing token (use the host's API token)".to_owned())
        } else if peer.is_some() && now_s - last_heard_s < PEER_TIMEOUT_S {
            Some("the host already has a guest".to_owned())
        } else {
            None
        };
        if let Some(why) = why {
            tracing::warn!("collab: refused a guest at {from}: {why}");
            self.send_to(&[Message::Refused(why)], from);
            return false;
        }
        tracing::info!("collab: guest {name:?} joined from {from}");
        let mut shared = self.shared.lock_unpoisoned();
        shared.peer = Some(from);
        shared.peer_name = name.clone();
        shared.received.clear();
        shared.rtts_ms.clear();
        shared.performer = None;
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn loss_counts_missing_numbers_in_the_window() {
        let mut received = VecDeque::new();
        for seq in 0..100_u32 {
            if seq % 10 != 3 {
                received.push_back((1.0, seq));
            }
        }
        assert!((loss(&received, 2.0) - 0.10).abs() < 0.011);
        assert_eq!(loss(&received, 10.0), 0.0, "all outside the window");
    }

    #[test]
    fn a_host_takes_a_guest_measures_the_round_trip_and_refuses_a_bad_token() {
        let clock = SourceClock::start();
        let host = CollabLink::host(
            "127.0.0.1:0".parse().expect("address"),
            Some("secret".into()),
            clock,
        )
        .expect("hosts");
        let addr = host.local_addr().expect("bound").to_string();
        let intruder =
            CollabLink::join(&addr, Some("guess".into()), "x".into(), clock).expect("joins");
        let guest =
            CollabLink::join(&addr, Some("secret".into()), "g".into(), clock).expect("joins");
        let deadline = std::time::Instant::now() + Duration::from_secs(5);
        while (guest.status().rtt_ms.is_none() || intruder.status().refused.is_none())
            && std::time::Instant::now() < deadline
        {
            std::thread::sleep(Duration::from_millis(20));
        }
        assert_eq!(host.status().peer, guest.local_addr());
        assert_eq!(host.peer_name(), "g");
        let rtt = guest.status().rtt_ms.expect("pongs came back");
        assert!(rtt < 50.0, "loopback round trip {rtt} ms");
        let refused = intruder.status().refused.expect("refused");
        assert!(refused.contains("token"), "{refused}");
        let pose = pliant_avatar::mannequin::skeleton().rest_pose();
        guest.send(&[Message::Performer { pose, k_stiff: 4.0 }]);
        while host.performer().1 == 0 && std::time::Instant::now() < deadline {
            std::thread::sleep(Duration::from_millis(10));
        }
        assert_eq!(host.performer().0.map(|p| p.k_stiff), Some(4.0));
    }

    #[test]
    fn hosting_beyond_loopback_needs_a_token() {
        let err = CollabLink::host(
            "0.0.0.0:0".parse().expect("address"),
            None,
            SourceClock::start(),
        )
        .expect_err("refused");
        assert!(err.to_string().contains("token"), "{err}");
    }
}
