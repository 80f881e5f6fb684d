//! Collab over two PCs: one pliant hosts the scene, a second one joins it. The guest sends
//! its performer's tracked pose; the host simulates both avatars and the gifts in one world
//! (contact between two performers needs both bodies in the same solver) and sends the
//! simulated scene back, so both stream windows show the same scene, each from its own
//! camera. The guest's own avatar is drawn from the host's result.
//!
//! [`wire`] is the datagram format (OSC over UDP, as VMC), [`link`] the socket and its
//! thread (round-trip time, loss, the newest update of each kind). The runtime's
//! `collab_session` puts them into the sim loop. This module knows nothing of the runtime.

pub mod link;
pub mod wire;

pub use link::{CollabError, CollabLink, LinkStatus, RemotePerformer, RemoteScene, Role};
pub use wire::{RemoteAvatar, RemoteGift};
