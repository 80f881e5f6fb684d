//! The runtime that wires input → IK → sim → (render, API): the simulation runs on its own
//! named thread at its fixed rate (restarted by a supervisor if it ever crashes), live
//! inputs on their own threads, the gift API on its own tokio runtime. The UI and the
//! renderer read the newest [`Snapshot`] through a [`SnapshotCell`] and send [`Command`]s;
//! nothing here ever waits on a frame.
//!
//! The [`Runtime`] handle (owned by the GUI thread or the headless server) starts everything
//! and holds the channels' far ends. On the sim thread, the sim loop sequences parts that
//! each own their state: the stage (the performer slots: avatar, input source, IK,
//! calibration, recording, bodies), the gift director (throw queue, object cap, hits), the
//! live scene (a §4.2 preset while one plays), the collab session (host or guest of a
//! two-PC collab), the VMC output and the stats publisher (rates,
//! latency, the snapshot and the API state). [`Command`] and the snapshot types are plain
//! data that import nothing from the sim thread's parts.
//!
//! # Quick start
//! ```no_run
//! use pliant_app::runtime::{Command, Runtime, RuntimeOptions};
//! use std::sync::Arc;
//! # fn main() -> anyhow::Result<()> {
//! let avatar = Arc::new(pliant_avatar::Avatar::builtin_default()?);
//! let runtime = Runtime::start(RuntimeOptions::demo(avatar))?;
//! runtime.send(Command::ClearGifts);
//! if let Some(snapshot) = runtime.snapshot() {
//!     println!("{} avatars, {} objects", snapshot.avatars.len(), snapshot.stats.objects);
//! }
//! # Ok(()) }
//! ```

mod avatar_file;
mod collab_session;
mod command;
mod contact;
mod expressions;
mod gift_director;
mod gifts;
mod handle;
mod headless;
mod latency;
mod notice;
mod performer;
mod recorder;
mod scene;
mod sim_loop;
mod snapshot;
mod source;
mod stage;
mod stats_publisher;
mod supervisor;
mod vmc_output;

pub use avatar_file::{AvatarLoadError, file_label, load_avatar};
pub use command::{Command, FallingObject, Playback, ScenePreset, Slot, SubjectMotion};
pub use handle::{ApiNotStarted, Runtime, RuntimeOptions};
pub use headless::{
    AvatarChoice, CollabChoice, HeadlessServer, ServeOptions, UnusableAvatar, serve_headless,
};
pub use latency::LatencyProbe;
pub use notice::Notice;
pub use snapshot::{
    AvatarView, GiftView, PlaybackView, RuntimeStats, Snapshot, SnapshotCell, SourceView,
    blend_poses,
};
