//! The face mesh: dark oval eyes with a white highlight, a small mouth and blush, sitting a
//! few millimetres in front of the head, with the morph targets the expressions use.
//!
//! Morph targets, in order ([`TARGET_NAMES`]): both eyes closed, left eye closed, right eye
//! closed, mouth open ("aa"), smile with squinting eyes ("happy"). Each is a displacement per
//! vertex; features a target does not move get zero displacement.

use glam::DVec3;

use super::body::Part;
use super::head_shape;
use super::materials::Paint;
use super::rig::joint;
use super::surface::{ellipsoid, reject};
use crate::HumanoidBone;

/// Names of the face mesh's morph targets (`meshes[i].extras.targetNames`).
pub(crate) const TARGET_NAMES: [&str; 5] = ["blink", "blinkLeft", "blinkRight", "aa", "happy"];

/// Index of each morph target in [`TARGET_NAMES`].
pub(crate) mod target {
    pub const BLINK: usize = 0;
    pub const BLINK_LEFT: usize = 1;
    pub const BLINK_RIGHT: usize = 2;
    pub const AA: usize = 3;
    pub const HAPPY: usize = 4;
}

/// A face part and its displacement per morph target per vertex.
pub(crate) struct FacePart {
    pub part: Part,
    pub targets: Vec<Vec<DVec3>>,
}

/// A flat oval on the face: its centre and local axes (`side` ≈ +X, `up` ≈ +Y, `normal`
/// out of the face) and semi-axes (width, height, depth).
#[derive(Clone, Copy)]
struct Feature {
    centre: DVec3,
    side: DVec3,
    up: DVec3,
    normal: DVec3,
    radii: DVec3,
}

impl Feature {
    /// An oval on the head surface at `(x, y)`, its centre lifted `lift` along the normal.
    fn on_face(x: f64, y: f64, radii: DVec3, lift: f64) -> Feature {
        let (point, normal) = head_shape::face_point(x, y).unwrap_or((
            DVec3::new(x, y, head_shape::CENTRE.z + head_shape::RADII.z),
            DVec3::Z,
        ));
        let up = reject(DVec3::Y, normal);
        Feature {
            centre: point + normal * lift,
            side: up.cross(normal),
            up,
            normal,
            radii,
        }
    }

    /// Sideways and upwards coordinates of a point relative to the centre, in units of the
    /// oval's half width and metres.
    fn local(&self, p: DVec3) -> (f64, f64) {
        let q = p - self.centre;
        (q.dot(self.side) / self.radii.x, q.dot(self.up))
    }

    fn part(&self, paint: Paint, rings: usize, segments: usize) -> Part {
        let surface = ellipsoid(
            self.centre,
            (self.side, self.up),
            self.radii,
            rings,
            segments,
            |_| 1.0,
        );
        let head = joint(HumanoidBone::Head);
        Part {
            paint,
            influences: vec![vec![(head, 1.0)]; surface.vertices.len()],
            surface,
        }
    }
}

fn eye(side: f64) -> Feature {
    Feature::on_face(
        side * 0.036,
        1.512,
        DVec3::new(0.0125, 0.019, 0.004),
        0.0015,
    )
}

fn highlight(eye: &Feature) -> Feature {
    Feature {
        centre: eye.centre + eye.side * 0.0045 + eye.up * 0.007 + eye.normal * 0.0032,
        radii: DVec3::new(0.0042, 0.0048, 0.0012),
        ..*eye
    }
}

fn mouth() -> Feature {
    Feature::on_face(0.0, 1.452, DVec3::new(0.015, 0.0055, 0.003), 0.0008)
}

fn blush(side: f64) -> Feature {
    Feature::on_face(
        side * 0.064,
        1.476,
        DVec3::new(0.017, 0.0095, 0.0022),
        0.0003,
    )
}

/// Eye closed: squashed to a line a little below its centre.
fn eye_closed(eye: &Feature, p: DVec3) -> DVec3 {
    let (_, d) = eye.local(p);
    eye.up * (d * 0.12 - 0.003 - d)
}

/// Happy eye: an upturned arc (^).
fn eye_happy(eye: &Feature, p: DVec3) -> DVec3 {
    let (l, d) = eye.local(p);
    eye.up * (0.3 * d + 0.004 - 0.007 * l * l - d)
}

/// A highlight disappears behind its eye when the eye closes.
fn highlight_hidden(eye: &Feature, p: DVec3) -> DVec3 {
    eye.centre - eye.normal * 0.002 - p
}

/// "aa": the mouth opens downwards.
fn mouth_open(m: &Feature, p: DVec3) -> DVec3 {
    let (l, d) = m.local(p);
    m.side * (l * m.radii.x * -0.15) + m.up * (3.0 * d - 0.004 - d)
}

/// Smile: wider, corners up.
fn mouth_smile(m: &Feature, p: DVec3) -> DVec3 {
    let (l, d) = m.local(p);
    m.side * (l * m.radii.x * 0.25) + m.up * (-0.2 * d + 0.0055 * l * l - 0.001)
}

/// Builds a part and its targets; `displace(target, p)` is the displacement of point `p`.
fn with_targets(part: Part, displace: impl Fn(usize, DVec3) -> DVec3) -> FacePart {
    let targets = (0..TARGET_NAMES.len())
        .map(|t| {
            part.surface
                .vertices
                .iter()
                .map(|v| displace(t, v.position))
                .collect()
        })
        .collect();
    FacePart { part, targets }
}

/// Every face part, in a fixed order: eyes, highlights, mouth, blush.
pub(crate) fn parts() -> Vec<FacePart> {
    let mut out = Vec::new();
    for side in [1.0, -1.0] {
        let e = eye(side);
        let own_blink = if side > 0.0 {
            target::BLINK_LEFT
        } else {
            target::BLINK_RIGHT
        };
        out.push(with_targets(e.part(Paint::Eyes, 8, 16), |t, p| match t {
            target::BLINK => eye_closed(&e, p),
            target::HAPPY => eye_happy(&e, p),
            t if t == own_blink => eye_closed(&e, p),
            _ => DVec3::ZERO,
        }));
        let h = highlight(&e);
        out.push(with_targets(
            h.part(Paint::EyeHighlight, 4, 10),
            |t, p| match t {
                target::BLINK | target::HAPPY => highlight_hidden(&e, p),
                t if t == own_blink => highlight_hidden(&e, p),
                _ => DVec3::ZERO,
            },
        ));
    }
    let m = mouth();
    out.push(with_targets(m.part(Paint::Mouth, 6, 20), |t, p| match t {
        target::AA => mouth_open(&m, p),
        target::HAPPY => mouth_smile(&m, p),
        _ => DVec3::ZERO,
    }));
    for side in [1.0, -1.0] {
        let b = blush(side);
        out.push(with_targets(b.part(Paint::Blush, 5, 16), |_, _| {
            DVec3::ZERO
        }));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blink_closes_both_eyes_and_hides_highlights() {
        let parts = parts();
        for face in parts.iter().filter(|f| f.part.paint == Paint::Eyes) {
            let closed_height = |target: usize| {
                let ys: Vec<f64> = face
                    .part
                    .surface
                    .vertices
                    .iter()
                    .zip(&face.targets[target])
                    .map(|(v, d)| (v.position + *d).y)
                    .collect();
                ys.iter().copied().fold(f64::MIN, f64::max)
                    - ys.iter().copied().fold(f64::MAX, f64::min)
            };
            let open = closed_height(target::AA); // aa leaves the eyes alone
            assert!(open > 0.035, "open eye {open}");
            assert!(closed_height(target::BLINK) < 0.2 * open);
        }
        for face in parts.iter().filter(|f| f.part.paint == Paint::EyeHighlight) {
            let hidden = face
                .part
                .surface
                .vertices
                .iter()
                .zip(&face.targets[target::BLINK])
                .all(|(v, d)| (v.position + *d).z < v.position.z);
            assert!(hidden);
        }
    }
}
