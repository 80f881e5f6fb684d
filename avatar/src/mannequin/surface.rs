//! Closed ring surfaces: the one shape family every mannequin part is made of.
//!
//! A surface is a stack of rings (each `segments` points, closed around), optionally closed
//! by a pole at either end. Points are computed in `f64` and only rounded to `f32` when the
//! file is written, so the bytes do not depend on the summation order of tiny errors.
//!
//! Winding convention: rings advance along the local axis `a`, and within a ring the angle
//! turns from `u` towards `v` with `u × v = a`; triangles are then counter-clockwise seen
//! from outside (the glTF front face).

use glam::DVec3;

/// One vertex of a surface before skinning: where it is, its smooth normal, a simple
/// cylindrical texture coordinate and its parameter along the part (arc length of the
/// centre line, metres; used by the skin-weight functions).
#[derive(Clone, Copy, Debug)]
pub(crate) struct SurfaceVertex {
    pub position: DVec3,
    pub normal: DVec3,
    pub uv: [f64; 2],
    pub along: f64,
}

/// A triangle mesh of one part.
#[derive(Clone, Debug, Default)]
pub(crate) struct Surface {
    pub vertices: Vec<SurfaceVertex>,
    pub triangles: Vec<[u32; 3]>,
}

impl Surface {
    /// Builds a surface from rings of equal length, with optional poles before the first
    /// ring and after the last. `along[k]` is ring k's parameter; a pole takes its neighbour's.
    pub fn from_rings(
        rings: &[Vec<DVec3>],
        along: &[f64],
        start_pole: Option<DVec3>,
        end_pole: Option<DVec3>,
    ) -> Surface {
        let segments = rings.first().map_or(0, Vec::len);
        let mut surface = Surface::default();
        if segments < 3 || rings.iter().any(|r| r.len() != segments) {
            return surface;
        }
        let ring_count = rings.len();
        let v_of = |k: usize| (k as f64 + 1.0) / (ring_count as f64 + 1.0);
        let vertices = &mut surface.vertices;
        let push =
            |vertices: &mut Vec<SurfaceVertex>, position: DVec3, uv: [f64; 2], along: f64| {
                vertices.push(SurfaceVertex {
                    position,
                    normal: DVec3::ZERO,
                    uv,
                    along,
                });
                vertices.len() as u32 - 1
            };
        let first_along = along.first().copied().unwrap_or(0.0);
        let start = start_pole.map(|p| push(vertices, p, [0.5, 0.0], first_along));
        let mut ring_start = Vec::with_capacity(ring_count);
        for (k, ring) in rings.iter().enumerate() {
            ring_start.push(vertices.len() as u32);
            let s = along.get(k).copied().unwrap_or(0.0);
            for (j, &p) in ring.iter().enumerate() {
                let _ = push(vertices, p, [j as f64 / segments as f64, v_of(k)], s);
            }
        }
        let last_along = along.last().copied().unwrap_or(0.0);
        let end = end_pole.map(|p| push(vertices, p, [0.5, 1.0], last_along));
        let n = segments as u32;
        let at = |k: usize, j: u32| ring_start[k] + j % n;
        for k in 0..ring_count.saturating_sub(1) {
            for j in 0..n {
                let (a, b, c, d) = (at(k, j), at(k, j + 1), at(k + 1, j + 1), at(k + 1, j));
                surface.triangles.push([a, b, d]);
                surface.triangles.push([b, c, d]);
            }
        }
        if let Some(pole) = start {
            for j in 0..n {
                surface.triangles.push([pole, at(0, j + 1), at(0, j)]);
            }
        }
        if let Some(pole) = end {
            let last = ring_count - 1;
            for j in 0..n {
                surface.triangles.push([pole, at(last, j), at(last, j + 1)]);
            }
        }
        surface.recompute_normals();
        surface
    }

    /// Smooth normals: the area-weighted sum of the adjacent face normals.
    pub fn recompute_normals(&mut self) {
        let mut sums = vec![DVec3::ZERO; self.vertices.len()];
        for &[a, b, c] in &self.triangles {
            let (pa, pb, pc) = (
                self.vertices[a as usize].position,
                self.vertices[b as usize].position,
                self.vertices[c as usize].position,
            );
            let face = (pb - pa).cross(pc - pa);
            for i in [a, b, c] {
                sums[i as usize] += face;
            }
        }
        for (vertex, sum) in self.vertices.iter_mut().zip(sums) {
            vertex.normal = sum.try_normalize().unwrap_or(DVec3::Y);
        }
    }

    /// Moves every vertex by `f` and recomputes the normals.
    pub fn map_positions(&mut self, f: impl Fn(DVec3) -> DVec3) {
        for v in &mut self.vertices {
            v.position = f(v.position);
        }
        self.recompute_normals();
    }
}

/// Cross-section of a swept part at one key point of its centre line.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Section {
    /// Centre of the ring.
    pub centre: DVec3,
    /// Radius along the ring frame's `u` direction.
    pub ru: f64,
    /// Radius along the ring frame's `v` direction.
    pub rv: f64,
}

/// Shorthand for a [`Section`].
pub(crate) fn section(centre: DVec3, ru: f64, rv: f64) -> Section {
    Section { centre, ru, rv }
}

/// A tube swept along a smooth curve through key sections, with rounded ends.
#[derive(Clone, Debug)]
pub(crate) struct Sweep {
    /// Key sections; the centre line is a Catmull–Rom spline through their centres and the
    /// radii are interpolated the same way.
    pub keys: Vec<Section>,
    /// Direction the first ring's `u` axis should point to (made perpendicular to the curve).
    pub u_hint: DVec3,
    /// Points per ring.
    pub segments: usize,
    /// Wanted distance between rings along the curve, metres.
    pub ring_spacing: f64,
    /// Cross-section exponent: 2 is an ellipse, larger is boxier.
    pub squareness: f64,
    /// Length of the rounded cap before the first key (0 = flat disc).
    pub start_cap: f64,
    /// Length of the rounded cap after the last key (0 = flat disc).
    pub end_cap: f64,
}

impl Sweep {
    /// A sweep with 2 (elliptical) cross-sections, caps as long as the end radii.
    pub fn new(keys: Vec<Section>, u_hint: DVec3, segments: usize, ring_spacing: f64) -> Self {
        let start_cap = keys.first().map_or(0.0, |k| k.ru.min(k.rv));
        let end_cap = keys.last().map_or(0.0, |k| k.ru.min(k.rv));
        Sweep {
            keys,
            u_hint,
            segments,
            ring_spacing,
            squareness: 2.0,
            start_cap,
            end_cap,
        }
    }

    /// Sets the cap lengths.
    pub fn caps(mut self, start: f64, end: f64) -> Self {
        self.start_cap = start;
        self.end_cap = end;
        self
    }

    /// Sets the cross-section exponent.
    pub fn squareness(mut self, exponent: f64) -> Self {
        self.squareness = exponent;
        self
    }

    /// Samples the spline densely: (centre, ru, rv, arc length) per ring.
    fn samples(&self) -> Vec<(DVec3, f64, f64, f64)> {
        let keys = &self.keys;
        let mut out = Vec::new();
        if keys.len() < 2 {
            return out;
        }
        let get = |i: isize| -> Section {
            let last = keys.len() as isize - 1;
            let clamped = i.clamp(0, last) as usize;
            if i < 0 {
                // Reflect so the spline starts with the first segment's direction.
                let (a, b) = (keys[0], keys[1]);
                return section(
                    a.centre * 2.0 - b.centre,
                    a.ru * 2.0 - b.ru,
                    a.rv * 2.0 - b.rv,
                );
            }
            if i > last {
                let (a, b) = (keys[keys.len() - 1], keys[keys.len() - 2]);
                return section(
                    a.centre * 2.0 - b.centre,
                    a.ru * 2.0 - b.ru,
                    a.rv * 2.0 - b.rv,
                );
            }
            keys[clamped]
        };
        let mut travelled = 0.0;
        let mut previous: Option<DVec3> = None;
        for seg in 0..keys.len() - 1 {
            let i = seg as isize;
            let (p0, p1, p2, p3) = (get(i - 1), get(i), get(i + 1), get(i + 2));
            let length = (p2.centre - p1.centre).length();
            let steps = ((length / self.ring_spacing).ceil() as usize).max(1);
            let first = if seg == 0 { 0 } else { 1 };
            for step in first..=steps {
                let t = step as f64 / steps as f64;
                let centre = catmull_rom(p0.centre, p1.centre, p2.centre, p3.centre, t);
                let ru = catmull_rom_scalar(p0.ru, p1.ru, p2.ru, p3.ru, t).max(1e-4);
                let rv = catmull_rom_scalar(p0.rv, p1.rv, p2.rv, p3.rv, t).max(1e-4);
                if let Some(prev) = previous {
                    travelled += (centre - prev).length();
                }
                previous = Some(centre);
                out.push((centre, ru, rv, travelled));
            }
        }
        out
    }

    /// Builds the surface.
    pub fn build(&self) -> Surface {
        let samples = self.samples();
        if samples.len() < 2 {
            return Surface::default();
        }
        let tangents: Vec<DVec3> = (0..samples.len())
            .map(|i| {
                let a = samples[i.saturating_sub(1)].0;
                let b = samples[(i + 1).min(samples.len() - 1)].0;
                (b - a).try_normalize().unwrap_or(DVec3::Y)
            })
            .collect();
        // Parallel transport keeps the rings from twisting along a curved centre line.
        let mut u = reject(self.u_hint, tangents[0]);
        let mut frames = Vec::with_capacity(samples.len());
        for &t in &tangents {
            u = reject(u, t);
            frames.push((u, t.cross(u), t));
        }
        let ring_at = |centre: DVec3, ru: f64, rv: f64, (u, v, _): (DVec3, DVec3, DVec3)| {
            (0..self.segments)
                .map(|j| {
                    let phi = std::f64::consts::TAU * j as f64 / self.segments as f64;
                    let (c, s) = superellipse(phi, self.squareness);
                    centre + u * (c * ru) + v * (s * rv)
                })
                .collect::<Vec<_>>()
        };
        let mut rings = Vec::new();
        let mut along = Vec::new();
        let cap_rings = 5;
        let (c0, ru0, rv0, _) = samples[0];
        let first_frame = frames[0];
        if self.start_cap > 0.0 {
            for k in (1..cap_rings).rev() {
                let angle = std::f64::consts::FRAC_PI_2 * k as f64 / cap_rings as f64;
                let centre = c0 - first_frame.2 * (self.start_cap * angle.sin());
                rings.push(ring_at(
                    centre,
                    ru0 * angle.cos(),
                    rv0 * angle.cos(),
                    first_frame,
                ));
                along.push(-self.start_cap * angle.sin());
            }
        }
        for (&(centre, ru, rv, s), &frame) in samples.iter().zip(&frames) {
            rings.push(ring_at(centre, ru, rv, frame));
            along.push(s);
        }
        let (cn, run, rvn, sn) = samples[samples.len() - 1];
        let last_frame = frames[frames.len() - 1];
        if self.end_cap > 0.0 {
            for k in 1..cap_rings {
                let angle = std::f64::consts::FRAC_PI_2 * k as f64 / cap_rings as f64;
                let centre = cn + last_frame.2 * (self.end_cap * angle.sin());
                rings.push(ring_at(
                    centre,
                    run * angle.cos(),
                    rvn * angle.cos(),
                    last_frame,
                ));
                along.push(sn + self.end_cap * angle.sin());
            }
        }
        let start_pole = c0 - first_frame.2 * self.start_cap;
        let end_pole = cn + last_frame.2 * self.end_cap;
        Surface::from_rings(&rings, &along, Some(start_pole), Some(end_pole))
    }
}

/// An ellipsoid with semi-axes `radii` along `(u, v, a)` (`a = u × v` is the pole axis);
/// `ring_scale(cos θ)` scales each ring's `u`/`v` radii (θ measured from the +a pole), which
/// lets the head taper towards the chin.
pub(crate) fn ellipsoid(
    centre: DVec3,
    (u, v): (DVec3, DVec3),
    radii: DVec3,
    rings: usize,
    segments: usize,
    ring_scale: impl Fn(f64) -> f64,
) -> Surface {
    let a = u.cross(v);
    let mut ring_points = Vec::with_capacity(rings);
    let mut along = Vec::with_capacity(rings);
    for k in 1..=rings {
        // From the −a pole (θ = π) to the +a pole (θ = 0).
        let theta = std::f64::consts::PI * (1.0 - k as f64 / (rings as f64 + 1.0));
        let (sin_t, cos_t) = theta.sin_cos();
        let scale = ring_scale(cos_t);
        let ring = (0..segments)
            .map(|j| {
                let phi = std::f64::consts::TAU * j as f64 / segments as f64;
                centre
                    + u * (radii.x * sin_t * scale * phi.cos())
                    + v * (radii.y * sin_t * scale * phi.sin())
                    + a * (radii.z * cos_t)
            })
            .collect();
        ring_points.push(ring);
        along.push(radii.z * cos_t);
    }
    Surface::from_rings(
        &ring_points,
        &along,
        Some(centre - a * radii.z),
        Some(centre + a * radii.z),
    )
}

/// `v` with its component along `axis` removed, normalized (any perpendicular if parallel).
pub(crate) fn reject(v: DVec3, axis: DVec3) -> DVec3 {
    (v - axis * v.dot(axis))
        .try_normalize()
        .unwrap_or_else(|| axis.any_orthonormal_vector())
}

/// Point on a unit superellipse at angle `phi`: exponent 2 is the circle.
fn superellipse(phi: f64, exponent: f64) -> (f64, f64) {
    let (s, c) = phi.sin_cos();
    let power = 2.0 / exponent;
    (
        c.signum() * c.abs().powf(power),
        s.signum() * s.abs().powf(power),
    )
}

fn catmull_rom(p0: DVec3, p1: DVec3, p2: DVec3, p3: DVec3, t: f64) -> DVec3 {
    let t2 = t * t;
    let t3 = t2 * t;
    (p1 * 2.0
        + (p2 - p0) * t
        + (p0 * 2.0 - p1 * 5.0 + p2 * 4.0 - p3) * t2
        + (p1 * 3.0 - p0 - p2 * 3.0 + p3) * t3)
        * 0.5
}

fn catmull_rom_scalar(p0: f64, p1: f64, p2: f64, p3: f64, t: f64) -> f64 {
    catmull_rom(
        DVec3::splat(p0),
        DVec3::splat(p1),
        DVec3::splat(p2),
        DVec3::splat(p3),
        t,
    )
    .x
}

#[cfg(test)]
mod tests {
    use super::*;

    fn outward_fraction(surface: &Surface, centre: DVec3) -> f64 {
        let outward = surface
            .triangles
            .iter()
            .filter(|&&[a, b, c]| {
                let p = |i: u32| surface.vertices[i as usize].position;
                let normal = (p(b) - p(a)).cross(p(c) - p(a));
                let mid = (p(a) + p(b) + p(c)) / 3.0;
                normal.dot(mid - centre) > 0.0
            })
            .count();
        outward as f64 / surface.triangles.len() as f64
    }

    #[test]
    fn swept_tube_faces_outward_and_is_closed() {
        let sweep = Sweep::new(
            vec![
                section(DVec3::ZERO, 0.05, 0.04),
                section(DVec3::X * 0.3, 0.04, 0.03),
            ],
            DVec3::Y,
            12,
            0.02,
        );
        let surface = sweep.build();
        assert!(outward_fraction(&surface, DVec3::X * 0.15) > 0.99);
        // Closed: every edge is shared by exactly two triangles.
        let mut edges = std::collections::BTreeMap::new();
        for &[a, b, c] in &surface.triangles {
            for (x, y) in [(a, b), (b, c), (c, a)] {
                *edges.entry((x.min(y), x.max(y))).or_insert(0) += 1;
            }
        }
        assert!(edges.values().all(|&n| n == 2));
        // Ends: caps reach the requested lengths.
        let min_x = surface
            .vertices
            .iter()
            .map(|v| v.position.x)
            .fold(f64::MAX, f64::min);
        let max_x = surface
            .vertices
            .iter()
            .map(|v| v.position.x)
            .fold(f64::MIN, f64::max);
        assert!((min_x + 0.04).abs() < 1e-9, "{min_x}");
        assert!((max_x - 0.33).abs() < 1e-9, "{max_x}");
    }

    #[test]
    fn ellipsoid_faces_outward_with_unit_normals() {
        let surface = ellipsoid(
            DVec3::new(0.0, 1.0, 0.0),
            (DVec3::Z, DVec3::X),
            DVec3::new(0.1, 0.12, 0.11),
            10,
            16,
            |_| 1.0,
        );
        assert!(outward_fraction(&surface, DVec3::Y) > 0.99);
        for v in &surface.vertices {
            assert!((v.normal.length() - 1.0).abs() < 1e-9);
            assert!(v.normal.dot(v.position - DVec3::Y) > 0.0);
        }
    }
}
