//! Collab over two PCs: one pliant hosts the scene, a second one joins it. The guest sends
//! its performer's tracked pose; the host simulates both avatars and the gifts in one world
//! (contact between two performers needs both bodies in the same solver) and sends the
//! simulated scene back, so both stream windows show the same scene, each from its own
//! camera. The guest's own avatar is drawn from the host's result.
//!
//! [`wire`] is the datagram format (OSC over UDP, as VMC), [`link`] the socket and
//! (in `reader`) its thread (round-trip time, loss, the newest update of each kind). The app's runtime puts
//! them into its sim loop; nothing here knows the sim or the app.

pub mod link;
mod reader;
mod state;
pub mod wire;

pub use link::{CollabError, CollabLink, LinkStatus, RemotePerformer, RemoteScene, Role};
pub use wire::{RemoteAvatar, RemoteGift};
