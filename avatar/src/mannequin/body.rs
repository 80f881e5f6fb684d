//! The body mesh: torso, pelvis, limbs, hands, shoes, neck, head, hair and ponytail, each a
//! smooth swept surface around the bones of [`super::rig`], with skin weights that blend
//! across joints.
//!
//! Shapes are measured in the world rest frame (T-pose, facing +Z, left at +X). The right
//! side is built by the same code with `side = -1`.

use glam::DVec3;

use super::head_shape;
use super::materials::Paint;
use super::rig::{PONYTAIL, joint, ponytail_joint, rest};
use super::skin_weights::{Influences, blend_in, chain, smoothstep};
use super::surface::{Surface, SurfaceVertex, Sweep, section};
use crate::HumanoidBone as B;

/// A surface with one paint and per-vertex influences.
pub(crate) struct Part {
    pub paint: Paint,
    pub surface: Surface,
    pub influences: Vec<Influences>,
}

impl Part {
    fn new(paint: Paint, surface: Surface, weigh: impl Fn(&SurfaceVertex) -> Influences) -> Self {
        let influences = surface.vertices.iter().map(weigh).collect();
        Part {
            paint,
            surface,
            influences,
        }
    }
}

/// Every body part, in a fixed order.
pub(crate) fn parts() -> Vec<Part> {
    let mut parts = vec![
        torso(),
        pelvis(),
        neck(),
        head(),
        hair_cap(),
        ponytail(),
        hair_tie(),
    ];
    for side in [1.0, -1.0] {
        parts.push(arm(side));
        parts.push(hand(side));
        parts.push(thumb(side));
        parts.push(leg(side));
        parts.push(shoe(side));
    }
    parts
}

/// Bones of one side: the left one for `side > 0`.
fn sided(side: f64, left: B) -> B {
    if side > 0.0 { left } else { left.mirrored() }
}

fn y_at(y: f64, ru_z: f64, rv_x: f64) -> super::surface::Section {
    section(DVec3::new(0.0, y, 0.0), ru_z, rv_x)
}

/// Torso weights along y: hips → spine → chest → upper chest → neck, with the shoulder
/// bones taking the sides of the upper chest so a shrug lifts the top of the shirt.
fn torso_weights(p: DVec3) -> Influences {
    let spine = [B::Hips, B::Spine, B::Chest, B::UpperChest, B::Neck];
    let joints = spine.map(joint);
    let boundaries = spine[1..].iter().map(|&b| rest(b).y).collect::<Vec<_>>();
    let along_spine = chain(p.y, &joints, &boundaries, 0.035);
    let shoulder = if p.x > 0.0 {
        B::LeftShoulder
    } else {
        B::RightShoulder
    };
    let fraction = smoothstep(0.07, 0.15, p.x.abs()) * smoothstep(1.20, 1.30, p.y);
    blend_in(along_spine, joint(shoulder), fraction)
}

fn torso() -> Part {
    let keys = vec![
        y_at(0.90, 0.104, 0.150),
        y_at(0.97, 0.094, 0.134),
        y_at(1.08, 0.097, 0.140),
        y_at(1.20, 0.103, 0.152),
        y_at(1.29, 0.094, 0.160),
        y_at(1.35, 0.074, 0.140),
    ];
    let surface = Sweep::new(keys, DVec3::Z, 30, 0.018)
        .caps(0.015, 0.045)
        .squareness(2.4)
        .build();
    Part::new(Paint::Top, surface, |v| torso_weights(v.position))
}

fn pelvis() -> Part {
    let keys = vec![
        y_at(0.80, 0.088, 0.125),
        y_at(0.86, 0.097, 0.140),
        y_at(0.93, 0.096, 0.140),
        y_at(1.00, 0.088, 0.128),
    ];
    let surface = Sweep::new(keys, DVec3::Z, 30, 0.018)
        .caps(0.05, 0.02)
        .squareness(2.3)
        .build();
    Part::new(Paint::Trousers, surface, |v| {
        let p = v.position;
        let base = torso_weights(p);
        // The seat and crotch follow the thighs a little so a raised leg does not crease.
        let leg = if p.x > 0.0 {
            B::LeftUpperLeg
        } else {
            B::RightUpperLeg
        };
        let fraction = 0.5 * smoothstep(0.88, 0.78, p.y) * smoothstep(0.03, 0.09, p.x.abs());
        blend_in(base, joint(leg), fraction)
    })
}

fn neck() -> Part {
    let keys = vec![
        y_at(1.31, 0.041, 0.041),
        y_at(1.40, 0.039, 0.039),
        y_at(1.46, 0.040, 0.040),
    ];
    let surface = Sweep::new(keys, DVec3::Z, 18, 0.012)
        .caps(0.02, 0.02)
        .build();
    let joints = [B::UpperChest, B::Neck, B::Head].map(joint);
    let boundaries = [rest(B::Neck).y, rest(B::Head).y];
    Part::new(Paint::Skin, surface, move |v| {
        chain(v.position.y, &joints, &boundaries, 0.03)
    })
}

fn head() -> Part {
    Part::new(Paint::Skin, head_shape::skin_surface(), |_| {
        vec![(joint(B::Head), 1.0)]
    })
}

/// How far down the hair reaches at azimuth `phi` (0 = face, π = back), as the polar angle
/// from the crown: a fringe over the forehead, lower at the sides, down to the nape behind,
/// with a gentle scallop along the fringe.
fn hairline(phi: f64) -> f64 {
    let back = (1.0 - phi.cos()) / 2.0;
    let front = (1.0 + phi.cos()) / 2.0;
    let scallop = 0.07 * (0.5 - 0.5 * (9.0 * phi).cos()) * front * front;
    1.12 + 1.18 * back.powf(0.8) + scallop
}

fn hair_cap() -> Part {
    let (rings, segments) = (16, 48);
    let grow = |r: f64| r * 1.05 + 0.004;
    let (rx, ry, rz) = (
        grow(head_shape::RADII.x),
        grow(head_shape::RADII.y),
        grow(head_shape::RADII.z),
    );
    let c = head_shape::CENTRE;
    // Rings go down from the crown (axis −Y), angle from +Z (u) towards −X (v): u × v = −Y.
    let ring_points: Vec<Vec<DVec3>> = (1..=rings)
        .map(|k| {
            (0..segments)
                .map(|j| {
                    let phi = std::f64::consts::TAU * j as f64 / segments as f64;
                    let theta = hairline(phi) * k as f64 / rings as f64;
                    let (sin_t, cos_t) = theta.sin_cos();
                    let t = head_shape::taper(cos_t);
                    c + DVec3::new(
                        -rx * sin_t * t * phi.sin(),
                        ry * cos_t,
                        rz * sin_t * t * phi.cos(),
                    )
                })
                .collect()
        })
        .collect();
    let along: Vec<f64> = (1..=rings).map(|k| k as f64 / rings as f64).collect();
    let surface = Surface::from_rings(&ring_points, &along, Some(c + DVec3::Y * ry), None);
    Part::new(Paint::Hair, surface, |_| vec![(joint(B::Head), 1.0)])
}

/// Arc length from the ponytail's root inside the head to each ponytail joint.
fn ponytail_lengths() -> ([DVec3; 5], [f64; 5]) {
    let root = DVec3::new(0.0, 1.595, -0.075);
    let points = [root, PONYTAIL[0], PONYTAIL[1], PONYTAIL[2], PONYTAIL[3]];
    let mut lengths = [0.0; 5];
    for i in 1..5 {
        lengths[i] = lengths[i - 1] + (points[i] - points[i - 1]).length();
    }
    (points, lengths)
}

/// Ponytail weights by arc length: head up to the hair tie, then each ponytail joint owns
/// the stretch towards the next (the tip joint is the spring's tail only).
fn ponytail_weights(along: f64) -> Influences {
    let (_, lengths) = ponytail_lengths();
    let joints = [
        joint(B::Head),
        ponytail_joint(0),
        ponytail_joint(1),
        ponytail_joint(2),
    ];
    chain(along, &joints, &lengths[1..4], 0.02)
}

fn ponytail() -> Part {
    let (points, _) = ponytail_lengths();
    let radii = [0.026, 0.030, 0.044, 0.037, 0.020];
    let keys = points
        .iter()
        .zip(radii)
        .map(|(&p, r)| section(p, r, r))
        .collect();
    let surface = Sweep::new(keys, DVec3::X, 16, 0.014)
        .caps(0.02, 0.035)
        .build();
    Part::new(Paint::Hair, surface, |v| ponytail_weights(v.along))
}

fn hair_tie() -> Part {
    let (points, lengths) = ponytail_lengths();
    let direction = (points[2] - points[0]).normalize_or(DVec3::NEG_Y);
    let keys = vec![
        section(points[1] - direction * 0.011, 0.036, 0.036),
        section(points[1] + direction * 0.011, 0.036, 0.036),
    ];
    let surface = Sweep::new(keys, DVec3::X, 18, 0.01)
        .caps(0.008, 0.008)
        .build();
    Part::new(Paint::HairTie, surface, move |v| {
        ponytail_weights(lengths[1] + (v.position - points[1]).dot(direction))
    })
}

/// Arm and hand weights by distance along the arm from the body's midline, so sleeve and
/// hand deform identically where they overlap at the cuff.
fn arm_weights(side: f64, p: DVec3) -> Influences {
    let bones = [
        B::LeftShoulder,
        B::LeftUpperArm,
        B::LeftLowerArm,
        B::LeftHand,
    ]
    .map(|b| sided(side, b));
    let joints = bones.map(joint);
    let boundaries = [
        rest(bones[1]).x.abs(),
        rest(bones[2]).x.abs(),
        rest(bones[3]).x.abs(),
    ];
    let along = p.x * side;
    // Narrower blend at the wrist: the forearm is short and the cuff sits close to it.
    let mut w = chain(along, &joints[..3], &boundaries[..2], 0.04);
    let wrist = smoothstep(boundaries[2] - 0.025, boundaries[2] + 0.025, along);
    w = w.into_iter().map(|(j, x)| (j, x * (1.0 - wrist))).collect();
    if wrist > 0.0 {
        w.push((joints[3], wrist));
    }
    w
}

fn along_x(side: f64, s: f64, y: f64, z: f64, ru: f64, rv: f64) -> super::surface::Section {
    section(DVec3::new(side * s, y, z), ru, rv)
}

fn arm(side: f64) -> Part {
    let y = rest(B::LeftUpperArm).y;
    let keys = [
        (0.07, 0.050),
        (0.15, 0.050),
        (0.28, 0.045),
        (0.41, 0.039),
        (0.52, 0.037),
        (0.615, 0.038),
    ]
    .map(|(s, r)| along_x(side, s, y, 0.0, r, r))
    .to_vec();
    let surface = Sweep::new(keys, DVec3::Y, 18, 0.016)
        .caps(0.04, 0.006)
        .build();
    Part::new(Paint::Top, surface, move |v| arm_weights(side, v.position))
}

fn hand(side: f64) -> Part {
    let y = rest(B::LeftHand).y;
    // A mitten: thin along y (palm down), wide along z.
    let keys = [
        (0.59, 0.022, 0.027),
        (0.64, 0.021, 0.030),
        (0.69, 0.024, 0.043),
        (0.74, 0.023, 0.045),
        (0.78, 0.019, 0.040),
    ]
    .map(|(s, thick, wide)| along_x(side, s, y - 0.002, 0.0, thick, wide))
    .to_vec();
    let surface = Sweep::new(keys, DVec3::Y, 18, 0.012)
        .caps(0.02, 0.03)
        .build();
    Part::new(Paint::Skin, surface, move |v| arm_weights(side, v.position))
}

fn thumb(side: f64) -> Part {
    let y = rest(B::LeftHand).y;
    let base = DVec3::new(side * 0.655, y - 0.004, 0.028);
    // VRM 1.0 T-pose: the thumb points 45° between the arm (±X) and forward (+Z).
    let direction = DVec3::new(side, 0.0, 1.0).normalize_or(DVec3::Z);
    let keys = vec![
        section(base, 0.0145, 0.0145),
        section(base + direction * 0.04, 0.012, 0.012),
    ];
    let surface = Sweep::new(keys, DVec3::Y, 12, 0.01)
        .caps(0.012, 0.013)
        .build();
    Part::new(Paint::Skin, surface, move |v| arm_weights(side, v.position))
}

fn leg(side: f64) -> Part {
    let x = rest(B::LeftUpperLeg).x * side;
    let keys = [
        (0.93, 0.068),
        (0.86, 0.078),
        (0.70, 0.066),
        (0.50, 0.054),
        (0.42, 0.053),
        (0.30, 0.054),
        (0.16, 0.047),
        (0.10, 0.049),
    ]
    .map(|(y, r)| section(DVec3::new(x, y, 0.0), r, r))
    .to_vec();
    let surface = Sweep::new(keys, DVec3::Z, 20, 0.018)
        .caps(0.03, 0.008)
        .build();
    let bones = [B::Hips, B::LeftUpperLeg, B::LeftLowerLeg, B::LeftFoot].map(|b| sided(side, b));
    let joints = bones.map(joint);
    let boundaries = [rest(bones[1]).y, rest(bones[2]).y, rest(bones[3]).y];
    Part::new(Paint::Trousers, surface, move |v| {
        // Measured downwards from the hip joint, so the chain runs in increasing order.
        let down = |y: f64| boundaries[0] - y;
        let b = [
            down(boundaries[0]),
            down(boundaries[1]),
            down(boundaries[2]),
        ];
        chain(down(v.position.y), &joints, &b, 0.045)
    })
}

fn shoe(side: f64) -> Part {
    let x = rest(B::LeftFoot).x * side;
    // (z, centre height, half height, half width)
    let keys = [
        (-0.05, 0.042, 0.050, 0.040),
        (0.02, 0.044, 0.053, 0.046),
        (0.10, 0.036, 0.043, 0.048),
        (0.16, 0.031, 0.035, 0.042),
    ]
    .map(|(z, cy, ry, rx)| section(DVec3::new(x, cy, z), ry, rx))
    .to_vec();
    let mut surface = Sweep::new(keys, DVec3::Y, 18, 0.016)
        .caps(0.03, 0.035)
        .build();
    // A flat sole standing on the floor.
    surface.map_positions(|p| DVec3::new(p.x, p.y.max(0.0), p.z));
    let foot = joint(sided(side, B::LeftFoot));
    let toes = joint(sided(side, B::LeftToes));
    let toes_z = rest(B::LeftToes).z;
    Part::new(Paint::Shoes, surface, move |v| {
        chain(v.position.z, &[foot, toes], &[toes_z], 0.03)
    })
}
