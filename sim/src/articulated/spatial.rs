//! Spatial (6-D) vectors and inertias for the articulated-body solver, in f64, all
//! expressed in world axes about the world origin (Featherstone's Plücker coordinates with
//! one common frame, so no coordinate transforms are ever needed between bodies).
//!
//! A motion vector is `(ω, v₀)`: angular velocity and the velocity of the body point that
//! is at the world origin right now. A force vector is `(n₀, f)`: moment about the origin
//! and force.

use glam::{DMat3, DVec3};

/// A spatial motion vector (velocity or acceleration).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motion {
    /// Angular part, rad/s (or rad/s²).
    pub angular: DVec3,
    /// Linear part at the origin, m/s (or m/s²).
    pub linear: DVec3,
}

/// A spatial force vector (force or momentum).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Force {
    /// Moment about the origin, N·m.
    pub moment: DVec3,
    /// Force, N.
    pub force: DVec3,
}

impl Motion {
    /// A motion vector.
    pub fn new(angular: DVec3, linear: DVec3) -> Self {
        Self { angular, linear }
    }

    /// The spatial velocity of a body turning at `angular` whose point `at` moves at
    /// `velocity_at`.
    pub fn of_point(angular: DVec3, at: DVec3, velocity_at: DVec3) -> Self {
        // The body point at the origin moves at v(at) + ω × (0 − at).
        Self::new(angular, velocity_at + at.cross(angular))
    }

    /// Classical velocity of the body point at `at`.
    pub fn velocity_at(self, at: DVec3) -> DVec3 {
        self.linear + self.angular.cross(at)
    }

    /// `self ×* f`: the cross product of a motion and a force vector.
    pub fn cross_force(self, f: Force) -> Force {
        Force {
            moment: self.angular.cross(f.moment) + self.linear.cross(f.force),
            force: self.angular.cross(f.force),
        }
    }
}

impl std::ops::Add for Motion {
    type Output = Motion;
    fn add(self, o: Motion) -> Motion {
        Motion::new(self.angular + o.angular, self.linear + o.linear)
    }
}

impl std::ops::Add for Force {
    type Output = Force;
    fn add(self, o: Force) -> Force {
        Force {
            moment: self.moment + o.moment,
            force: self.force + o.force,
        }
    }
}

impl std::ops::Sub for Force {
    type Output = Force;
    fn sub(self, o: Force) -> Force {
        Force {
            moment: self.moment - o.moment,
            force: self.force - o.force,
        }
    }
}

impl Force {
    /// The moment about the point `at` (what a ball joint at `at` feels: `Sᵀ f`).
    pub fn moment_about(self, at: DVec3) -> DVec3 {
        self.moment - at.cross(self.force)
    }
}

/// A symmetric 6×6 spatial (articulated) inertia `[[a, b], [bᵀ, c]]`, mapping a motion
/// `(ω, v)` to the force `(a ω + b v, bᵀ ω + c v)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Angular–angular block (symmetric).
    pub a: DMat3,
    /// Angular–linear block.
    pub b: DMat3,
    /// Linear–linear block (symmetric).
    pub c: DMat3,
}

/// The cross-product matrix `[x]×` with `[x]× y = x × y`.
pub fn skew(x: DVec3) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(0.0, x.z, -x.y),
        DVec3::new(-x.z, 0.0, x.x),
        DVec3::new(x.y, -x.x, 0.0),
    )
}

impl Inertia {
    /// The zero inertia.
    pub const ZERO: Inertia = Inertia {
        a: DMat3::ZERO,
        b: DMat3::ZERO,
        c: DMat3::ZERO,
    };

    /// The spatial inertia about the origin of a rigid body of `mass` with its centre of
    /// mass at `com` (world) and rotational inertia `inertia_at_com` (world axes).
    pub fn rigid(mass: f64, com: DVec3, inertia_at_com: DMat3) -> Self {
        let cx = skew(com);
        Self {
            a: inertia_at_com + cx * cx.transpose() * mass,
            b: cx * mass,
            c: DMat3::from_diagonal(DVec3::splat(mass)),
        }
    }

    /// `I · m`.
    pub fn mul_motion(&self, m: Motion) -> Force {
        Force {
            moment: self.a * m.angular + self.b * m.linear,
            force: self.b.transpose() * m.angular + self.c * m.linear,
        }
    }

    /// Block-wise sum.
    pub fn add(&self, o: &Inertia) -> Inertia {
        Inertia {
            a: self.a + o.a,
            b: self.b + o.b,
            c: self.c + o.c,
        }
    }

    /// Block-wise difference.
    pub fn sub(&self, o: &Inertia) -> Inertia {
        Inertia {
            a: self.a - o.a,
            b: self.b - o.b,
            c: self.c - o.c,
        }
    }
}

/// Solves the symmetric positive definite 6×6 system `[[a, b], [bᵀ, c]] x = r` by block
/// elimination (Schur complement on the linear block). Returns `None` if it is singular.
pub fn solve6(m: &Inertia, r_angular: DVec3, r_linear: DVec3) -> Option<(DVec3, DVec3)> {
    let invertible = |d: f64| d.is_finite() && d.abs() >= 1e-300;
    if !invertible(m.c.determinant()) {
        return None;
    }
    let c_inv = m.c.inverse();
    let schur = m.a - m.b * c_inv * m.b.transpose();
    if !invertible(schur.determinant()) {
        return None;
    }
    let angular = schur.inverse() * (r_angular - m.b * (c_inv * r_linear));
    let linear = c_inv * (r_linear - m.b.transpose() * angular);
    Some((angular, linear))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_inertia_gives_the_momentum_of_a_moving_body() {
        let mass = 2.0;
        let com = DVec3::new(0.3, -0.2, 1.1);
        let ic = DMat3::from_diagonal(DVec3::new(0.02, 0.05, 0.03));
        let omega = DVec3::new(0.5, -1.0, 2.0);
        let v_com = DVec3::new(1.0, 0.2, -0.4);
        let h = Inertia::rigid(mass, com, ic).mul_motion(Motion::of_point(omega, com, v_com));
        assert!((h.force - v_com * mass).length() < 1e-12);
        let l = ic * omega + com.cross(v_com * mass);
        assert!((h.moment - l).length() < 1e-12);
    }

    #[test]
    fn solve6_inverts_a_spatial_inertia() {
        let m = Inertia::rigid(
            3.0,
            DVec3::new(0.1, 1.0, 0.2),
            DMat3::from_diagonal(DVec3::new(0.1, 0.2, 0.3)),
        );
        let x = Motion::new(DVec3::new(1.0, 2.0, 3.0), DVec3::new(-1.0, 0.5, 0.25));
        let r = m.mul_motion(x);
        let (a, l) = solve6(&m, r.moment, r.force).expect("solvable");
        assert!((a - x.angular).length() < 1e-9 && (l - x.linear).length() < 1e-9);
    }

    #[test]
    fn skew_is_the_cross_product() {
        let x = DVec3::new(1.0, -2.0, 0.5);
        let y = DVec3::new(0.3, 0.7, -1.1);
        assert!((skew(x) * y - x.cross(y)).length() < 1e-15);
    }
}
