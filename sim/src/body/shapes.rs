//! Collision shapes of the body parts and their mass properties.
//!
//! Coordinates are a part's *bone frame*: origin at the bone's joint (its rotation centre),
//! axes the world axes of the rest T-pose (the normalized rig's bone axes).

use glam::{Mat3, Vec3};
use rapier3d::prelude::{ColliderBuilder, SharedShape};
use serde::{Deserialize, Serialize};

/// One body part's collision shape, in its bone frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum PartShape {
    /// A tapered capsule ("round cone"): a sphere at `a` and one at `b`, joined by their
    /// common tangent surface (the convex hull of the two balls).
    RoundCone {
        /// Centre of the first sphere (normally the joint, the origin).
        a: Vec3,
        /// Centre of the second sphere (normally the child joint).
        b: Vec3,
        /// Radius at `a`, metres.
        radius_a: f32,
        /// Radius at `b`, metres.
        radius_b: f32,
    },
    /// An axis-aligned ellipsoid.
    Ellipsoid {
        /// Centre.
        center: Vec3,
        /// Semi-axes along x, y, z.
        radii: Vec3,
    },
    /// An axis-aligned box with slightly rounded edges (the rounding stays inside it).
    Box {
        /// Centre.
        center: Vec3,
        /// Half extents along x, y, z.
        half_extents: Vec3,
    },
}

/// Mass properties of a part in its bone frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PartInertia {
    /// Centre of mass.
    pub com: Vec3,
    /// Inertia tensor about the centre of mass, kg·m².
    pub inertia: Mat3,
}

impl PartShape {
    /// Volume in m³.
    pub fn volume(&self) -> f32 {
        match *self {
            PartShape::RoundCone { .. } => self.round_cone_slices().0,
            PartShape::Ellipsoid { radii, .. } => {
                4.0 / 3.0 * std::f32::consts::PI * radii.x * radii.y * radii.z
            }
            PartShape::Box { half_extents, .. } => 8.0 * half_extents.element_product(),
        }
    }

    /// Centre of mass and inertia for `mass` kg spread at constant density over the shape.
    pub fn inertia(&self, mass: f32) -> PartInertia {
        match *self {
            PartShape::RoundCone { a, b, .. } => {
                let (_, com_s, axial, transverse) = self.round_cone_slices();
                let axis = (b - a).try_normalize().unwrap_or(Vec3::Y);
                let outer = Mat3::from_cols(axis * axis.x, axis * axis.y, axis * axis.z);
                PartInertia {
                    com: a + axis * com_s,
                    inertia: (Mat3::IDENTITY - outer) * (transverse * mass)
                        + outer * (axial * mass),
                }
            }
            PartShape::Ellipsoid { center, radii } => {
                let r2 = radii * radii;
                PartInertia {
                    com: center,
                    inertia: Mat3::from_diagonal(
                        Vec3::new(r2.y + r2.z, r2.x + r2.z, r2.x + r2.y) * (mass / 5.0),
                    ),
                }
            }
            PartShape::Box {
                center,
                half_extents,
            } => {
                let e2 = half_extents * half_extents * 4.0;
                PartInertia {
                    com: center,
                    inertia: Mat3::from_diagonal(
                        Vec3::new(e2.y + e2.z, e2.x + e2.z, e2.x + e2.y) * (mass / 12.0),
                    ),
                }
            }
        }
    }

    /// Integrates the round cone as thin discs along its axis: returns (volume, centre of mass
    /// along the axis from `a`, axial and transverse inertia per unit mass about the CoM).
    ///
    /// The hull of two balls is the union of the balls whose centre and radius interpolate
    /// linearly between them, so the cross-section radius at axial coordinate `s` is
    /// `max_t sqrt(r(t)² − (s − tL)²)`, a concave maximisation with a closed-form `t`.
    fn round_cone_slices(&self) -> (f32, f32, f32, f32) {
        let PartShape::RoundCone {
            a,
            b,
            radius_a,
            radius_b,
        } = *self
        else {
            return (0.0, 0.0, 0.0, 0.0);
        };
        let length = (b - a).length();
        let dr = radius_b - radius_a;
        let section_radius = |s: f32| -> f32 {
            let t = if length * length > dr * dr + 1e-12 {
                ((radius_a * dr + length * s) / (length * length - dr * dr)).clamp(0.0, 1.0)
            } else if radius_a >= radius_b {
                0.0
            } else {
                1.0
            };
            let r = radius_a + t * dr;
            let d = s - t * length;
            (r * r - d * d).max(0.0).sqrt()
        };
        let start = (-radius_a).min(length - radius_b);
        let end = radius_a.max(length + radius_b);
        const SLICES: usize = 400;
        let ds = (end - start) / SLICES as f32;
        let (mut volume, mut moment) = (0.0_f64, 0.0_f64);
        let mut sections = [(0.0_f32, 0.0_f32); SLICES];
        for (i, section) in sections.iter_mut().enumerate() {
            let s = start + (i as f32 + 0.5) * ds;
            let rho = section_radius(s);
            let area = std::f64::consts::PI * f64::from(rho * rho);
            volume += area * f64::from(ds);
            moment += area * f64::from(ds) * f64::from(s);
            *section = (s, rho);
        }
        if volume <= 0.0 {
            return (0.0, 0.0, 0.0, 0.0);
        }
        let com = (moment / volume) as f32;
        let (mut axial, mut transverse) = (0.0_f64, 0.0_f64);
        for (s, rho) in sections {
            let dm = std::f64::consts::PI * f64::from(rho * rho) * f64::from(ds) / volume;
            let r2 = f64::from(rho * rho);
            let z = f64::from(s - com);
            axial += 0.5 * r2 * dm;
            transverse += (0.25 * r2 + z * z) * dm;
        }
        (volume as f32, com, axial as f32, transverse as f32)
    }

    /// The rapier collider for this shape, placed in the bone frame, massless (the body's
    /// mass properties are set from [`PartShape::inertia`] so both simulations agree).
    pub fn collider(&self) -> ColliderBuilder {
        let builder = match *self {
            PartShape::RoundCone {
                a,
                b,
                radius_a,
                radius_b,
            } => round_cone_collider(a, b, radius_a, radius_b),
            PartShape::Ellipsoid { center, radii } => {
                let border = 0.6 * radii.min_element();
                let inner: Vec<Vec3> = fibonacci_sphere(64)
                    .map(|p| center + p * (radii - Vec3::splat(border)))
                    .collect();
                ColliderBuilder::round_convex_hull(&inner, border).unwrap_or_else(|| {
                    ColliderBuilder::ball(radii.min_element()).translation(center)
                })
            }
            PartShape::Box {
                center,
                half_extents,
            } => {
                let border = 0.2 * half_extents.min_element();
                let inner = half_extents - Vec3::splat(border);
                ColliderBuilder::round_cuboid(inner.x, inner.y, inner.z, border).translation(center)
            }
        };
        builder.density(0.0)
    }

    /// The rapier shape of [`PartShape::collider`] (for queries and the renderer).
    pub fn shared_shape(&self) -> SharedShape {
        self.collider().build().shared_shape().clone()
    }
}

/// A real tapered capsule: the rounded hull of the big end's sphere shrunk by the small
/// radius and the small end's centre, inflated by the small radius.
fn round_cone_collider(a: Vec3, b: Vec3, radius_a: f32, radius_b: f32) -> ColliderBuilder {
    let (big, big_r, small, small_r) = if radius_a >= radius_b {
        (a, radius_a, b, radius_b)
    } else {
        (b, radius_b, a, radius_a)
    };
    let core_r = big_r - small_r;
    if core_r < 1e-3 || (big - small).length() <= core_r {
        if (big - small).length() <= core_r {
            return ColliderBuilder::ball(big_r).translation(big);
        }
        return ColliderBuilder::capsule_from_endpoints(a, b, 0.5 * (radius_a + radius_b));
    }
    let mut points: Vec<Vec3> = fibonacci_sphere(48).map(|p| big + p * core_r).collect();
    points.push(small);
    ColliderBuilder::round_convex_hull(&points, small_r)
        .unwrap_or_else(|| ColliderBuilder::capsule_from_endpoints(a, b, small_r))
}

/// `n` nearly uniform unit vectors (a Fibonacci lattice); deterministic.
fn fibonacci_sphere(n: usize) -> impl Iterator<Item = Vec3> {
    let golden = std::f32::consts::PI * (3.0 - 5.0_f32.sqrt());
    (0..n).map(move |i| {
        let y = 1.0 - 2.0 * (i as f32 + 0.5) / n as f32;
        let r = (1.0 - y * y).max(0.0).sqrt();
        let phi = golden * i as f32;
        Vec3::new(r * phi.cos(), y, r * phi.sin())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_cone_with_equal_radii_matches_a_capsule() {
        let (r, l) = (0.05_f32, 0.3_f32);
        let shape = PartShape::RoundCone {
            a: Vec3::ZERO,
            b: Vec3::X * l,
            radius_a: r,
            radius_b: r,
        };
        let pi = std::f32::consts::PI;
        let expected = pi * r * r * l + 4.0 / 3.0 * pi * r * r * r;
        assert!((shape.volume() - expected).abs() / expected < 2e-3);
        let i = shape.inertia(1.0);
        assert!((i.com - Vec3::X * 0.15).length() < 1e-4);
        // Axial inertia of a capsule per unit mass: cylinder 0.5 r² and ball 0.4 r², by mass.
        let (mc, mb) = (
            pi * r * r * l / expected,
            4.0 / 3.0 * pi * r.powi(3) / expected,
        );
        let axial = mc * 0.5 * r * r + mb * 0.4 * r * r;
        assert!(
            (i.inertia.x_axis.x - axial).abs() / axial < 5e-3,
            "{}",
            i.inertia
        );
    }

    #[test]
    fn round_cone_centre_of_mass_sits_towards_the_thick_end() {
        let shape = PartShape::RoundCone {
            a: Vec3::ZERO,
            b: Vec3::new(0.0, -0.4, 0.0),
            radius_a: 0.07,
            radius_b: 0.04,
        };
        let i = shape.inertia(5.0);
        assert!(i.com.y > -0.2 && i.com.y < -0.1, "{}", i.com);
        // The collider's support along -y reaches the small sphere's far point.
        let collider = shape.collider().build();
        let aabb = collider.compute_aabb();
        assert!((aabb.mins.y - (-0.44)).abs() < 2e-3, "{:?}", aabb);
        assert!((aabb.maxs.y - 0.07).abs() < 4e-3, "{:?}", aabb);
        assert!((aabb.maxs.x - 0.07).abs() < 4e-3, "{:?}", aabb);
    }

    #[test]
    fn ellipsoid_and_box_inertia_are_textbook() {
        let e = PartShape::Ellipsoid {
            center: Vec3::Y,
            radii: Vec3::new(0.1, 0.2, 0.3),
        };
        let i = e.inertia(2.0);
        assert!((i.inertia.x_axis.x - 2.0 / 5.0 * (0.04 + 0.09)).abs() < 1e-6);
        let b = PartShape::Box {
            center: Vec3::ZERO,
            half_extents: Vec3::new(0.1, 0.2, 0.3),
        };
        let i = b.inertia(12.0);
        assert!((i.inertia.y_axis.y - (0.04 + 0.36)).abs() < 1e-5);
    }
}
