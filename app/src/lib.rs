//! The pliant app's library: GUI panels, the gift API, the runtime that wires input, IK, sim
//! and render. `main.rs` stays a thin command-line front over it.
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
