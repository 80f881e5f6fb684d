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

use crate::SourceClock;

use super::state::{PEER_TIMEOUT_S, Shared, loss};
pub use super::state::{RemotePerformer, RemoteScene, Role};
use super::wire::{self, Message};
use crate::worker::lock_recovering;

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
        let reader = super::reader::Reader {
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
        let Some(peer) = lock_recovering(&self.shared).peer else {
            return;
        };
        let datagrams = {
            let mut seq = lock_recovering(&self.next_seq);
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
        let shared = lock_recovering(&self.shared);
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
        lock_recovering(&self.shared).peer_name.clone()
    }

    /// The guest performer's newest pose (host side), and how many have arrived.
    pub fn performer(&self) -> (Option<RemotePerformer>, u64) {
        let shared = lock_recovering(&self.shared);
        (shared.performer.clone(), shared.performer_count)
    }

    /// The host's newest scene (guest side).
    pub fn scene(&self) -> Option<RemoteScene> {
        lock_recovering(&self.shared).scene.clone()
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
