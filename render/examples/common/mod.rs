//! What the examples share: the output size argument and the gift objects beside the avatar.

use glam::{Vec3, Vec4};
use pliant_render::{GiftMesh, GiftObject};

/// `WIDTHxHEIGHT`, or 1920×1080 when absent or malformed.
pub fn stream_size(arg: Option<String>) -> (u32, u32) {
    arg.and_then(|s| {
        let (w, h) = s.split_once('x')?;
        Some((w.parse().ok()?, h.parse().ok()?))
    })
    .unwrap_or((1920, 1080))
}

/// A ten-ton weight to the avatar's left and a ball to its right, on the floor.
pub fn floor_gifts() -> Vec<GiftObject> {
    vec![
        GiftObject::new(
            GiftMesh::TenTonWeight,
            Vec3::new(0.55, 0.2, 0.25),
            Vec3::new(0.4, 0.4, 0.27),
            Vec4::new(0.5, 0.5, 0.53, 1.0),
        ),
        GiftObject::new(
            GiftMesh::Ball,
            Vec3::new(-0.5, 0.12, 0.3),
            Vec3::splat(0.24),
            Vec4::new(0.95, 0.75, 0.2, 1.0),
        ),
    ]
}
