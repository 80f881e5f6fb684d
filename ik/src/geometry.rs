//! Vector and rotation helpers that never produce NaN: every division and normalization has
//! an explicit fallback, because IK inputs (trackers, user data) can be degenerate.

use glam::{Mat3, Quat, Vec3};

/// Lengths below this count as zero.
pub(crate) const EPSILON: f32 = 1e-6;

/// `v` normalized, or `fallback` when `v` is (near) zero or not finite.
pub(crate) fn unit_or(v: Vec3, fallback: Vec3) -> Vec3 {
    v.try_normalize().unwrap_or(fallback)
}

/// The part of `v` perpendicular to the unit vector `axis`.
pub(crate) fn perpendicular(v: Vec3, axis: Vec3) -> Vec3 {
    v - axis * v.dot(axis)
}

/// `v` if every component is finite, else `fallback`.
pub(crate) fn finite_or(v: Vec3, fallback: Vec3) -> Vec3 {
    if v.is_finite() { v } else { fallback }
}

/// `q` renormalized, or `fallback` if it is not finite or has (near) zero length.
pub(crate) fn unit_quat_or(q: Quat, fallback: Quat) -> Quat {
    let length = q.length();
    if q.is_finite() && length > EPSILON {
        q / length
    } else {
        fallback
    }
}

/// The shortest rotation taking direction `from` onto direction `to` (identity when either is
/// zero). Antipodal directions turn about an arbitrary perpendicular axis.
///
/// Built as the normalized `(a × b, 1 + a·b)`, which stays exact for tiny angles (glam's
/// `from_rotation_arc` returns the identity below about 5·10⁻⁴ rad, which would drop
/// sub-millimetre corrections along a spine).
pub(crate) fn rotation_arc(from: Vec3, to: Vec3) -> Quat {
    let (Some(a), Some(b)) = (from.try_normalize(), to.try_normalize()) else {
        return Quat::IDENTITY;
    };
    let w = 1.0 + a.dot(b);
    if w < 1e-6 {
        return Quat::from_axis_angle(a.any_orthonormal_vector(), std::f32::consts::PI);
    }
    let axis = a.cross(b);
    unit_quat_or(Quat::from_xyzw(axis.x, axis.y, axis.z, w), Quat::IDENTITY)
}

/// An orthonormal basis whose first column is `primary` and whose second lies in the plane of
/// `primary` and `secondary`.
fn basis(primary: Vec3, secondary: Vec3) -> Mat3 {
    let a = unit_or(primary, Vec3::X);
    let b = unit_or(perpendicular(secondary, a), a.any_orthonormal_vector());
    Mat3::from_cols(a, b, a.cross(b))
}

/// The rotation that carries the frame (`from_primary`, `from_secondary`) onto
/// (`to_primary`, `to_secondary`): primaries map exactly, secondaries as far as the
/// orthogonalization allows. Used to fix a bone's twist from a second direction.
pub(crate) fn frame_rotation(
    from_primary: Vec3,
    from_secondary: Vec3,
    to_primary: Vec3,
    to_secondary: Vec3,
) -> Quat {
    let from = basis(from_primary, from_secondary);
    let to = basis(to_primary, to_secondary);
    unit_quat_or(Quat::from_mat3(&(to * from.transpose())), Quat::IDENTITY)
}

/// The twist of `q` about the unit `axis` (swing–twist decomposition, `q = swing · twist`
/// with the same twist for `q = twist · swing'`), in the hemisphere `w ≥ 0`.
pub(crate) fn twist_about(q: Quat, axis: Vec3) -> Quat {
    let along = axis * Vec3::new(q.x, q.y, q.z).dot(axis);
    let twist = unit_quat_or(
        Quat::from_xyzw(along.x, along.y, along.z, q.w),
        Quat::IDENTITY,
    );
    if twist.w < 0.0 { -twist } else { twist }
}

/// The signed twist angle of `q` about the unit `axis`, in `[-π, π]`.
pub(crate) fn twist_angle(q: Quat, axis: Vec3) -> f32 {
    let twist = twist_about(q, axis);
    2.0 * Vec3::new(twist.x, twist.y, twist.z)
        .dot(axis)
        .atan2(twist.w)
}

/// The rotation angle of a unit quaternion, in `[0, π]` (the solver's tests measure with it).
#[cfg(test)]
pub(crate) fn rotation_angle(q: Quat) -> f32 {
    2.0 * q.w.abs().clamp(0.0, 1.0).acos()
}

/// Hermite smoothstep of `x` between `edge0` and `edge1` (0 below, 1 above).
pub(crate) fn smoothstep(edge0: f32, edge1: f32, x: f32) -> f32 {
    let span = edge1 - edge0;
    if span.abs() < EPSILON {
        return if x < edge0 { 0.0 } else { 1.0 };
    }
    let t = ((x - edge0) / span).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Yaw (rotation about +Y) of a rotation: the twist about the vertical, in `[-π, π]`.
/// `None` when the rotation has no defined yaw (turned 180° about a horizontal axis).
pub(crate) fn yaw_of(q: Quat) -> Option<f32> {
    let along = q.y;
    if along.abs() < 1e-4 && q.w.abs() < 1e-4 {
        return None;
    }
    Some(twist_angle(q, Vec3::Y))
}

/// Wraps an angle into `(-π, π]`.
pub(crate) fn wrap_angle(angle: f32) -> f32 {
    let two_pi = std::f32::consts::TAU;
    let wrapped = (angle + std::f32::consts::PI).rem_euclid(two_pi) - std::f32::consts::PI;
    if wrapped.is_finite() { wrapped } else { 0.0 }
}

/// Rotates `direction` toward `limit_axis` so that the angle between them is at most
/// `max_angle` (radians). Both inputs are unit vectors.
pub(crate) fn clamp_to_cone(direction: Vec3, limit_axis: Vec3, max_angle: f32) -> Vec3 {
    let cos = direction.dot(limit_axis).clamp(-1.0, 1.0);
    if cos.acos() <= max_angle {
        return direction;
    }
    let side = unit_or(
        perpendicular(direction, limit_axis),
        limit_axis.any_orthonormal_vector(),
    );
    limit_axis * max_angle.cos() + side * max_angle.sin()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twist_and_swing_recompose() {
        let q = Quat::from_rotation_x(0.4) * Quat::from_rotation_y(1.1);
        let t = twist_about(q, Vec3::Y);
        let swing = q * t.inverse();
        // The swing has no component about the axis.
        assert!(Vec3::new(swing.x, swing.y, swing.z).dot(Vec3::Y).abs() < 1e-6);
        assert!((twist_angle(q, Vec3::Y) - 1.1).abs() < 1e-5);
    }

    #[test]
    fn frame_rotation_maps_primary_and_secondary() {
        let r = frame_rotation(Vec3::X, Vec3::Y, Vec3::Z, Vec3::X);
        assert!((r * Vec3::X - Vec3::Z).length() < 1e-6);
        assert!((r * Vec3::Y - Vec3::X).length() < 1e-6);
        let degenerate = frame_rotation(Vec3::ZERO, Vec3::ZERO, Vec3::X, Vec3::X);
        assert!(degenerate.is_finite());
    }

    #[test]
    fn rotation_arc_is_exact_for_tiny_and_opposite_angles() {
        let to = Vec3::new(1e-4, 1.0, 0.0).normalize_or_zero();
        let q = rotation_arc(Vec3::Y, to);
        assert!((q * Vec3::Y - to).length() < 1e-7);
        let flip = rotation_arc(Vec3::X, -Vec3::X);
        assert!((flip * Vec3::X + Vec3::X).length() < 1e-5);
    }

    #[test]
    fn cone_clamp_limits_the_angle() {
        let d = clamp_to_cone(Vec3::X, Vec3::Y, 0.3);
        assert!((d.dot(Vec3::Y).acos() - 0.3).abs() < 1e-5);
        let opposite = clamp_to_cone(-Vec3::Y, Vec3::Y, 0.3);
        assert!(opposite.is_finite() && (opposite.dot(Vec3::Y).acos() - 0.3).abs() < 1e-4);
    }

    #[test]
    fn wrap_and_yaw() {
        assert!((wrap_angle(3.0 * std::f32::consts::PI).abs() - std::f32::consts::PI).abs() < 1e-5);
        let yaw = yaw_of(Quat::from_rotation_y(-2.0) * Quat::from_rotation_x(0.3));
        assert!((yaw.unwrap_or(0.0) + 2.0).abs() < 1e-5);
    }
}
