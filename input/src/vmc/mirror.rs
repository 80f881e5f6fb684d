//! The one basis change between Unity's left-handed frame (VMC) and our right-handed world.
//!
//! Unity: +X right, +Y up, +Z forward, left-handed; an avatar faces +Z with its *left* hand at
//! −X. Ours: right-handed, +Y up, the avatar faces +Z with its left hand at +X. Negating X maps
//! one onto the other (UniVRM 1.0's `ReverseX`): positions `(x, y, z) → (−x, y, z)`, rotations
//! `(qx, qy, qz, qw) → (qx, −qy, −qz, qw)`. The same mirror is used for the root, every bone
//! and every device, in both directions (it is its own inverse), so forward stays +Z and the
//! performer's left stays the avatar's left.

use glam::{Quat, Vec3};
use pliant_avatar::RigidTransform;

/// A Unity position in our world.
pub fn position_from_unity(p: Vec3) -> Vec3 {
    Vec3::new(-p.x, p.y, p.z)
}

/// A Unity rotation (`x, y, z, w`) in our world.
pub fn rotation_from_unity(q: Quat) -> Quat {
    Quat::from_xyzw(q.x, -q.y, -q.z, q.w)
}

/// A Unity pose in our world.
pub fn transform_from_unity(p: Vec3, q: Quat) -> RigidTransform {
    RigidTransform::new(position_from_unity(p), rotation_from_unity(q))
}

/// Our position in Unity's frame (the same mirror).
pub fn position_to_unity(p: Vec3) -> Vec3 {
    position_from_unity(p)
}

/// Our rotation in Unity's frame (the same mirror).
pub fn rotation_to_unity(q: Quat) -> Quat {
    rotation_from_unity(q)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mirror_is_an_involution_and_keeps_rotated_vectors_consistent() {
        let q = Quat::from_xyzw(0.1, 0.7, -0.3, 0.6).normalize();
        let v = Vec3::new(0.3, -1.2, 0.8);
        assert!(rotation_from_unity(rotation_to_unity(q)).abs_diff_eq(q, 1e-7));
        // Mirroring the rotated vector equals rotating the mirrored vector by the mirrored
        // rotation: the mirror is a basis change.
        let a = position_from_unity(q * v);
        let b = rotation_from_unity(q) * position_from_unity(v);
        assert!(a.abs_diff_eq(b, 1e-6), "{a} vs {b}");
    }

    #[test]
    fn unity_left_side_is_our_left_side() {
        // A Unity avatar's left hand sits at −X; ours at +X (mannequin left hand 0.64, 1.33).
        let ours = position_from_unity(Vec3::new(-0.64, 1.33, 0.0));
        assert!(ours.x > 0.0);
        // Forward stays forward.
        assert_eq!(position_from_unity(Vec3::Z), Vec3::Z);
    }
}
