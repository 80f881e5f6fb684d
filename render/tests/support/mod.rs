//! Shared helpers of the renderer's GPU tests.
#![allow(dead_code, reason = "each test file uses a different subset")]

pub mod golden;

use pliant_avatar::Avatar;
use pliant_render::RenderError;
use pliant_render::offscreen::OffscreenRenderer;
use pliant_testkit::require;

/// A headless renderer, or `None` (test skipped) when the machine has no adapter; with
/// `PLIANT_REQUIRE_ALL=1` a missing adapter fails the test instead.
pub fn offscreen(test: &str, width: u32, height: u32) -> Option<OffscreenRenderer> {
    match OffscreenRenderer::new(width, height) {
        Ok(r) => Some(r),
        Err(RenderError::NoAdapter) => {
            require(
                false,
                test,
                "a GPU adapter (e.g. lavapipe from mesa-vulkan-drivers)",
            );
            None
        }
        Err(e) => panic!("{test}: renderer setup failed: {e}"),
    }
}

/// The built-in default avatar.
pub fn default_avatar() -> Avatar {
    Avatar::builtin_default().expect("the default avatar loads")
}
