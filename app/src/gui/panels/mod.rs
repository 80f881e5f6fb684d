//! The control window's panels: each a struct with its own UI state and a `ui` method that
//! draws it and pushes [`UiCommand`](crate::gui::UiCommand)s; none changes the simulation
//! directly.

mod avatar;
mod collab;
mod context;
mod feedback;
mod gifts;
mod input;
mod log;
mod output;
mod physics;
mod scenes;
mod stats;

pub use avatar::AvatarPanel;
pub use collab::CollabPanel;
pub use context::{PanelCx, balance_label, method_label, slot_title};
pub use feedback::{contact_indicator_ui, feedback_ui};
pub use gifts::GiftsPanel;
pub use input::InputPanel;
pub use log::LogPanel;
pub use output::OutputPanel;
pub use physics::{PhysicsPanel, controller_selector};
pub use scenes::{ScenesPanel, preset_label};
pub use stats::StatsPanel;
