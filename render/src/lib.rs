//! What the stream's audience sees: skinned, morphed VRM avatars shaded with MToon (with
//! outlines), gift objects (boxes, balls, the "10 t" weight, viewers' item images, glTF
//! props), soft blob shadows, debug overlays, and the k_stiff meter, rendered with wgpu
//! into a fixed-resolution stream view with a transparent (premultiplied), exact chroma-key
//! or image background; headless capture to RGBA/PNG.
//!
//! Reads the avatar crate's model ([`pliant_avatar::Avatar`]) and per-frame node world
//! matrices; knows nothing of physics, IK, input or UI, and must not depend on the sim, ik,
//! input or app crates, nor on egui (the app hosts the [`Renderer`] through egui-wgpu's
//! prepare/paint callback or by showing [`Renderer::stream_view`] as a texture).
//!
//! Shaders live in the workspace's `shaders/` folder (one `.wgsl` per pass, shared pieces in
//! `shaders/common/`), embedded at build time and validated by a unit test.
//!
//! # Quick start
//! ```no_run
//! use pliant_render::offscreen::{render_png, RenderRequest};
//! use pliant_render::Background;
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let avatar = pliant_avatar::Avatar::from_slice(pliant_avatar::mannequin::DEFAULT_VRM)?;
//! let request = RenderRequest { width: 640, height: 360, background: Background::Chroma([0, 255, 0]), ..Default::default() };
//! render_png(&avatar, &request)?.save("avatar.png")?;
//! # Ok(()) }
//! ```
#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod background;
pub mod body_bounds;
pub mod camera;
pub mod debug_overlay;
pub mod device;
mod error;
mod expressions;
mod font;
pub mod frame_data;
mod fullscreen_pass;
pub mod lighting;
pub mod mesh;
pub mod meter;
mod model;
pub mod mtoon;
pub mod objects;
pub mod offscreen;
mod outline;
mod pipeline;
mod renderer;
mod scene_target;
mod shader;
mod shadow;
mod skinning;
pub mod stream_view;
pub mod texture;
mod timing;

pub use background::Background;
pub use body_bounds::{Aabb, BodyBounds, PosedBounds};
pub use camera::{Camera, CameraFraming, CameraView};
pub use debug_overlay::DebugOverlay;
pub use device::GpuContext;
pub use error::RenderError;
pub use frame_data::{AvatarFrame, FrameData, GiftMesh, GiftObject, ItemTextureId, ModelId};
pub use lighting::Lighting;
pub use meter::MeterConfig;
pub use renderer::Renderer;
pub use timing::GpuTimer;
