//! The collab link's reading thread: answers pings at once, pings the peer ten times a
//! second (a guest also says hello once a second), counts the peer's datagram numbers and
//! keeps the newest update of each kind in the state it shares with the sim thread. A host
//! accepts its guest here.

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use super::state::{
    GIFT_GRACE_FRAMES, HELLO_HZ, LOSS_WINDOW_S, PEER_TIMEOUT_S, PING_HZ, RemotePerformer,
    RemoteScene, Role, Shared,
};
use super::wire::{self, Message, WIRE_VERSION};
use crate::SourceClock;
use crate::worker::lock_recovering;

/// The reading thread's state.
pub(super) struct Reader {
    pub(super) role: Role,
    pub(super) socket: Arc<UdpSocket>,
    pub(super) shared: Arc<Mutex<Shared>>,
    pub(super) stop: Arc<AtomicBool>,
    pub(super) token: String,
    pub(super) name: String,
    pub(super) clock: SourceClock,
    /// The datagram counter, shared with the sim thread's sends: the peer measures loss
    /// from gaps in one sequence.
    pub(super) seq: Arc<Mutex<u32>>,
}

impl Reader {
    pub(super) fn run(mut self) {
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
                    let mut shared = lock_recovering(&self.shared);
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
        let Some(peer) = lock_recovering(&self.shared).peer else {
            return;
        };
        self.send_to(messages, peer);
    }

    fn send_to(&mut self, messages: &[Message], to: SocketAddr) {
        let datagrams = wire::encode(messages, &mut lock_recovering(&self.seq));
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
            let mut shared = lock_recovering(&self.shared);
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
            let shared = lock_recovering(&self.shared);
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
        let mut shared = lock_recovering(&self.shared);
        shared.peer = Some(from);
        shared.peer_name = name.clone();
        shared.received.clear();
        shared.rtts_ms.clear();
        shared.performer = None;
        true
    }
}
