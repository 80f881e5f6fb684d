//! The world's counters, as the app's status line and the tests read them.

use serde::Serialize;

/// Counters for the app's status line and the tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
pub struct WorldStats {
    /// Fixed steps taken.
    pub steps: u64,
    /// Simulated time, s.
    pub time_s: f64,
    /// Avatars in the world.
    pub avatars: usize,
    /// Targets refused (NaN/inf/degenerate/out of order), all avatars.
    pub rejected_targets: u64,
    /// Targets clamped (teleports, absurd speeds), all avatars.
    pub clamped_targets: u64,
    /// Avatar resets after a blow-up, all avatars.
    pub resets: u64,
    /// Live gift objects.
    pub live_gifts: usize,
    /// Gifts despawned (lifetime, fell, flew away, non-finite).
    pub despawned_gifts: u64,
    /// Gifts removed to keep the cap.
    pub capped_gifts: u64,
    /// Attached springs.
    pub springs: usize,
}
