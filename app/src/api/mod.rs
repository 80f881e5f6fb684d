//! The gift API for viewers and bots: HTTP (`/api/*`), a `/ws` WebSocket, a
//! T.I.T.S.-compatible WebSocket and a viewer page, served by axum on a background runtime.
//!
//! It does not know the physics engine. The boundary is:
//! - a [`GiftCatalogue`] of items (shape kind, mass, size, bounciness, 256×256 PNG, stable
//!   GUID) and triggers (named presets), shared with the app as a [`SharedCatalogue`];
//! - [`ApiCommand`]s the runtime drains each sim step from its [`RuntimeEnd`], never blocking;
//! - an [`ApiState`] snapshot and [`HitEvent`]s the runtime publishes through the same end.
//!
//! # Quick start
//! ```no_run
//! use pliant_app::api::{ApiConfig, ApiHandles, ApiServer, ApiState, GiftCatalogue, DEFAULT_COMMAND_QUEUE};
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let catalogue = GiftCatalogue::builtin()?.into_shared();
//! let (handles, mut runtime) = ApiHandles::link(catalogue, DEFAULT_COMMAND_QUEUE);
//! let server = ApiServer::start(ApiConfig::default(), handles)?;
//! println!("viewer page: {}", server.viewer_url());
//! // Each sim step, on the sim thread:
//! while let Some(command) = runtime.try_next_command() {
//!     // spawn command.orders(), or clear ...
//!     let _ = command;
//! }
//! runtime.publish_state(ApiState { objects: 0, ..ApiState::default() });
//! # Ok(()) }
//! ```

mod bind;
mod catalogue;
mod command;
mod config;
mod control;
mod control_request;
mod desk;
mod error;
mod gift_shape;
mod guard;
mod http;
mod icons;
mod link;
mod listener;
mod scene;
mod scene_request;
mod server;
pub mod tits;
mod ws;

pub use catalogue::{
    CatalogueError, GiftCatalogue, GiftItem, GiftTrigger, SharedCatalogue, ThrowFrom, UserItemSpec,
    stable_guid,
};
pub use command::{ApiCommand, ThrowOrder};
pub use config::{ApiConfig, RateLimit};
pub use control::{ActiveExpression, AvatarControl, ExpressionOrder, K_STIFF_RANGE};
pub use desk::{ThrowOutcome, ThrowRequest};
pub use error::{ApiError, RequestError};
pub use gift_shape::GiftShape;
pub use icons::ICON_SIZE;
pub use link::{
    ApiHandles, ApiState, AvatarStatus, DEFAULT_COMMAND_QUEUE, DEFAULT_OBJECT_CAP, HitEvent,
    HitPublisher, RuntimeEnd, SimHealth,
};
pub use listener::{HEADER_READ_TIMEOUT, IDLE_TIMEOUT, MAX_CONNECTIONS_PER_IP};
pub use scene::{SceneOrder, ScenePlay};
pub use server::ApiServer;
