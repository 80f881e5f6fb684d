//! The head: an ellipsoid that narrows towards the chin. The body uses it for the skin and
//! the hair shell, the face to sit eyes and mouth on its surface.

use glam::DVec3;

use super::skin_weights::smoothstep;
use super::surface::{Surface, ellipsoid};

/// Centre of the head ellipsoid (metres, world rest frame).
pub(crate) const CENTRE: DVec3 = DVec3::new(0.0, 1.525, 0.005);
/// Semi-axes of the head ellipsoid along x, y, z.
pub(crate) const RADII: DVec3 = DVec3::new(0.100, 0.115, 0.104);

/// Ring scale at height `cos_theta` (+1 crown, −1 chin): 1 down to the eyes, then narrowing
/// to 82 % at the chin for a softer jaw.
pub(crate) fn taper(cos_theta: f64) -> f64 {
    1.0 - 0.18 * smoothstep(0.15, 0.95, -cos_theta)
}

/// The head skin surface.
pub(crate) fn skin_surface() -> Surface {
    // u = +Z, v = +X, pole axis +Y; radii are given along (u, v, pole).
    ellipsoid(
        CENTRE,
        (DVec3::Z, DVec3::X),
        DVec3::new(RADII.z, RADII.x, RADII.y),
        22,
        32,
        taper,
    )
}

/// Inside/outside function: negative inside the head, zero on its surface.
fn implicit(p: DVec3) -> f64 {
    let q = p - CENTRE;
    let cos_theta = (q.y / RADII.y).clamp(-1.0, 1.0);
    let t = taper(cos_theta);
    (q.x / (RADII.x * t)).powi(2) + (q.z / (RADII.z * t)).powi(2) + (q.y / RADII.y).powi(2) - 1.0
}

/// The point of the face (the +Z side of the head) at height `y` and sideways offset `x`,
/// and the outward surface normal there. `None` if `(x, y)` is off the head.
pub(crate) fn face_point(x: f64, y: f64) -> Option<(DVec3, DVec3)> {
    let q_y = y - CENTRE.y;
    let cos_theta = q_y / RADII.y;
    if cos_theta.abs() >= 1.0 {
        return None;
    }
    let t = taper(cos_theta);
    let sin2 = 1.0 - cos_theta * cos_theta;
    let rest = sin2 - (x / (RADII.x * t)).powi(2);
    if rest <= 0.0 {
        return None;
    }
    let point = DVec3::new(x, y, CENTRE.z + RADII.z * t * rest.sqrt());
    // Central differences of the implicit function give the normal.
    let h = 1e-5;
    let gradient = DVec3::new(
        implicit(point + DVec3::X * h) - implicit(point - DVec3::X * h),
        implicit(point + DVec3::Y * h) - implicit(point - DVec3::Y * h),
        implicit(point + DVec3::Z * h) - implicit(point - DVec3::Z * h),
    );
    gradient.try_normalize().map(|n| (point, n))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn face_points_lie_on_the_skin_surface() {
        for (x, y) in [(0.0, 1.45), (0.036, 1.512), (-0.06, 1.48)] {
            let (p, n) = face_point(x, y).expect("on the face");
            assert!(implicit(p).abs() < 1e-9, "{p}");
            assert!(n.z > 0.5, "{n}");
        }
        assert!(face_point(0.2, 1.5).is_none());
        let skin = skin_surface();
        let worst = skin
            .vertices
            .iter()
            .map(|v| implicit(v.position).abs())
            .fold(0.0, f64::max);
        assert!(worst < 1e-9, "{worst}");
    }
}
