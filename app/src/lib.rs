//! The pliant desktop app: it puts the library crates together into the program a VTuber
//! runs. It owns the performers' avatars and input sources, the physics world they drive,
//! the gift API viewers throw through, the control window, the stream window OBS captures,
//! the hit sounds and rumble, and the saved settings. `main.rs` is a thin command-line front
//! over this library ([`cli`]).
//!
//! # Threads
//! - **GUI thread** ([`gui`]): the eframe event loop. It owns the [`runtime::Runtime`] handle,
//!   the [`settings::Settings`], the renderer and the windows; it draws the newest snapshot
//!   each frame and turns panels and hotkeys into commands. Without a GUI
//!   (`pliant serve --headless`), [`runtime::HeadlessServer`] owns the handle instead.
//! - **Sim thread** (`pliant-sim`, [`runtime`]): the only owner of the physics world and the
//!   performers. At its fixed rate it applies waiting commands, reads the inputs, solves IK,
//!   steps the dual simulation, spawns gifts and publishes. A supervisor restarts it if a step
//!   panics.
//! - **API server** (`pliant-api`, [`api`]): a tokio runtime serving HTTP, the WebSocket, the
//!   T.I.T.S.-compatible socket and the viewer page. It checks and rate-limits requests and
//!   queues them for the sim thread; it never touches the world.
//! - **Input threads** (from `pliant-input`): a VMC receiver's socket, a HID device's reader;
//!   each keeps only its newest sample, which the sim thread copies. BVH files and recordings
//!   are read on the sim thread from memory.
//! - **Collab link** (`pliant-collab`, `pliant_input::collab`): while this pliant hosts or
//!   joins a two-PC collab, one UDP socket's reader answers pings and keeps the peer's
//!   newest pose or scene, which the sim thread copies; the sim thread sends on the same
//!   socket.
//! - **Short-lived workers** ([`gui`]): avatar loading and file dialogs, reporting back
//!   through a channel the GUI drains.
//!
//! # Channels and who owns what
//! - **Snapshot** (sim → GUI, renderer, headless): after every step the sim thread publishes
//!   an immutable [`runtime::Snapshot`] (poses, gifts, stats) into a
//!   [`runtime::SnapshotCell`]; readers clone the newest `Arc`. Neither side waits on the
//!   other, so a slow frame never slows physics.
//! - **Command** (GUI, hotkeys, command line → sim): [`runtime::Command`]s go through an
//!   unbounded channel and take effect between two steps, in one place on the sim thread.
//! - **API commands and state** (API ↔ sim): [`api::ApiCommand`]s through a bounded queue the
//!   sim drains without blocking; the sim publishes [`api::ApiState`] and
//!   [`api::HitEvent`]s back through the same link. The [`api::SharedCatalogue`] of gift
//!   items is shared by the GUI, the API and the sim behind one lock.
//! - **Notices** (sim, runtime → GUI): one-line [`runtime::Notice`]s for the status line.
//!
//! # What it must not depend on
//! The app sits on top: it uses `pliant-avatar`, `pliant-ik`, `pliant-sim`, `pliant-input`,
//! `pliant-render` and `pliant-scenes`, and none of them knows the app. The runtime and the
//! GUI play the live scenes through `pliant-scenes`; only the command line ([`cli`]) runs the
//! evaluations of `pliant-eval`. The gift API does not know the physics engine: it speaks in
//! catalogue items and commands, and the runtime turns those into bodies.
pub mod api;
pub mod audio;
pub mod camera_requests;
pub mod cli;
pub mod feedback;
pub mod gui;
pub mod logging;
pub mod runtime;
pub mod settings;
pub mod source_watch;
mod sync;
