//! The pliant app's library: GUI panels, the gift API, the runtime that wires input, IK, sim
//! and render. `main.rs` stays a thin command-line front over it.
pub mod api;

pub mod cli;
pub mod gui;
pub mod runtime;
pub mod settings;
