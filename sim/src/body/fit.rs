//! Fitting part shapes to an avatar: from its skinned rest vertices when it has them (inside
//! the surface), otherwise from bone lengths scaled by the avatar's height.

use glam::Vec3;
use pliant_avatar::{HumanoidBone, Skeleton};

use super::shapes::PartShape;

/// What kind of primitive a simulated bone gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    /// Tapered capsule from the joint to the chain child.
    Cone,
    /// Ellipsoid (head).
    Ellipsoid,
    /// Box (pelvis, torso, hands, feet).
    Box,
}

fn kind(bone: HumanoidBone) -> Kind {
    use HumanoidBone as B;
    match bone {
        B::Head => Kind::Ellipsoid,
        B::Hips | B::Spine | B::Chest | B::UpperChest | B::LeftHand | B::RightHand => Kind::Box,
        B::LeftFoot | B::RightFoot => Kind::Box,
        _ => Kind::Cone,
    }
}

/// Where a bone's shape ends: the chain child's joint, or for leaves a length along the
/// direction the parent bone points.
fn bone_end(skeleton: &Skeleton, bone: HumanoidBone, fallback_length: f32) -> Vec3 {
    if let Some(child) = skeleton.chain_child(bone) {
        let offset = skeleton.offset_from_parent(child);
        if offset.length() > 1e-4 {
            return offset;
        }
    }
    let direction = skeleton
        .offset_from_parent(bone)
        .try_normalize()
        .unwrap_or(Vec3::Y);
    direction * fallback_length
}

/// Shape of one bone from its length alone (the default avatar and unskinned ones).
pub fn shape_from_bone_lengths(skeleton: &Skeleton, bone: HumanoidBone) -> PartShape {
    use HumanoidBone as B;
    let s = (skeleton.height() / 1.6).max(0.1);
    let end = bone_end(skeleton, bone, 0.1 * s);
    let cone = |ra: f32, rb: f32| PartShape::RoundCone {
        a: Vec3::ZERO,
        b: end,
        radius_a: ra * s,
        radius_b: rb * s,
    };
    let torso_box = |hx: f32, hz: f32| PartShape::Box {
        center: end * 0.5,
        half_extents: Vec3::new(hx * s, (0.5 * end.length()).max(0.02 * s), hz * s),
    };
    match bone {
        B::Hips => {
            let legs = match (
                skeleton.rest_position(B::LeftUpperLeg),
                skeleton.rest_position(B::RightUpperLeg),
            ) {
                (Some(l), Some(r)) => (l - r).length(),
                _ => 0.18 * s,
            };
            PartShape::Box {
                center: Vec3::new(0.0, -0.01 * s, 0.0),
                half_extents: Vec3::new((0.5 * legs + 0.05 * s).max(0.1 * s), 0.06 * s, 0.09 * s),
            }
        }
        B::Spine => torso_box(0.12, 0.08),
        B::Chest => torso_box(0.13, 0.085),
        B::UpperChest => torso_box(0.14, 0.09),
        B::Neck => cone(0.05, 0.045),
        B::Head => PartShape::Ellipsoid {
            center: Vec3::new(0.0, 0.085 * s, 0.01 * s),
            radii: Vec3::new(0.075, 0.095, 0.09) * s,
        },
        B::LeftShoulder | B::RightShoulder => cone(0.045, 0.045),
        B::LeftUpperArm | B::RightUpperArm => cone(0.045, 0.035),
        B::LeftLowerArm | B::RightLowerArm => cone(0.035, 0.027),
        B::LeftHand | B::RightHand => {
            let along = bone_end(skeleton, bone, 0.1 * s);
            let half = match dominant_axis(along) {
                Axis::X => Vec3::new(0.05, 0.015, 0.04),
                Axis::Y => Vec3::new(0.04, 0.05, 0.015),
                Axis::Z => Vec3::new(0.04, 0.015, 0.05),
            };
            PartShape::Box {
                center: along.normalize_or_zero() * 0.05 * s,
                half_extents: half * s,
            }
        }
        B::LeftUpperLeg | B::RightUpperLeg => cone(0.07, 0.05),
        B::LeftLowerLeg | B::RightLowerLeg => cone(0.05, 0.037),
        B::LeftFoot | B::RightFoot => {
            let ankle_height = skeleton
                .rest_position(bone)
                .map_or(0.08 * s, |p| p.y.max(0.02 * s));
            let toes_z = skeleton
                .chain_child(bone)
                .map(|c| skeleton.offset_from_parent(c).z)
                .unwrap_or(0.12 * s)
                .max(0.05 * s);
            let (y0, y1) = (-0.95 * ankle_height, 0.3 * ankle_height);
            let (z0, z1) = (-0.05 * s, toes_z + 0.06 * s);
            PartShape::Box {
                center: Vec3::new(0.0, 0.5 * (y0 + y1), 0.5 * (z0 + z1)),
                half_extents: Vec3::new(0.045 * s, 0.5 * (y1 - y0), 0.5 * (z1 - z0)),
            }
        }
        _ => cone(0.03, 0.03),
    }
}

/// A coordinate axis.
enum Axis {
    X,
    Y,
    Z,
}

/// The coordinate axis closest to `v`'s direction.
fn dominant_axis(v: Vec3) -> Axis {
    let a = v.abs();
    if a.x >= a.y && a.x >= a.z {
        Axis::X
    } else if a.y >= a.z {
        Axis::Y
    } else {
        Axis::Z
    }
}

/// Shape of one bone fitted inside its skinned rest vertices (world positions of the
/// vertices whose dominant skin weight is this bone). Returns `None` when there are too few
/// vertices to fit anything; the caller then uses [`shape_from_bone_lengths`].
pub fn shape_from_vertices(
    skeleton: &Skeleton,
    bone: HumanoidBone,
    vertices_in_world: &[Vec3],
) -> Option<PartShape> {
    const MIN_VERTICES: usize = 8;
    let joint = skeleton.rest_position(bone)?;
    let local: Vec<Vec3> = vertices_in_world
        .iter()
        .filter(|v| v.is_finite())
        .map(|v| *v - joint)
        .collect();
    if local.len() < MIN_VERTICES {
        return None;
    }
    match kind(bone) {
        Kind::Cone => {
            let end = bone_end(skeleton, bone, 0.1);
            let length = end.length();
            let axis = end.try_normalize()?;
            // Axial position (fraction of the bone) and distance from the axis per vertex.
            let samples: Vec<(f32, f32)> = local
                .iter()
                .map(|v| {
                    let s = v.dot(axis);
                    ((s / length), (*v - axis * s).length())
                })
                .collect();
            let near = |lo: f32, hi: f32| -> Option<f32> {
                let d: Vec<f32> = samples
                    .iter()
                    .filter(|(t, _)| (lo..=hi).contains(t))
                    .map(|(_, d)| *d)
                    .collect();
                percentile(d, 0.2)
            };
            let all = percentile(samples.iter().map(|(_, d)| *d).collect(), 0.2)?;
            let limit = 0.45 * length.max(0.05);
            let radius_a = near(-0.05, 0.35).unwrap_or(all).clamp(0.01, limit);
            let radius_b = near(0.65, 1.05).unwrap_or(all).clamp(0.008, limit);
            Some(PartShape::RoundCone {
                a: Vec3::ZERO,
                b: end,
                radius_a,
                radius_b,
            })
        }
        Kind::Ellipsoid | Kind::Box => {
            let (lo, hi) = robust_bounds(&local)?;
            let center = 0.5 * (lo + hi);
            let half = (0.5 * (hi - lo)).max(Vec3::splat(0.01));
            Some(match kind(bone) {
                Kind::Ellipsoid => PartShape::Ellipsoid {
                    center,
                    radii: half * 0.92,
                },
                _ => PartShape::Box {
                    center,
                    half_extents: half * 0.85,
                },
            })
        }
    }
}

/// The `q`-quantile of `values` (sorting a copy); `None` when empty.
fn percentile(mut values: Vec<f32>, q: f32) -> Option<f32> {
    if values.is_empty() {
        return None;
    }
    values.sort_by(f32::total_cmp);
    let i = ((values.len() - 1) as f32 * q).round() as usize;
    values.get(i).copied()
}

/// Per-axis 5 % and 95 % quantiles: a bounding box that ignores stray vertices.
fn robust_bounds(points: &[Vec3]) -> Option<(Vec3, Vec3)> {
    let axis = |f: fn(&Vec3) -> f32| -> Option<(f32, f32)> {
        let v: Vec<f32> = points.iter().map(f).collect();
        Some((percentile(v.clone(), 0.05)?, percentile(v, 0.95)?))
    };
    let (x0, x1) = axis(|p| p.x)?;
    let (y0, y1) = axis(|p| p.y)?;
    let (z0, z1) = axis(|p| p.z)?;
    Some((Vec3::new(x0, y0, z0), Vec3::new(x1, y1, z1)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use pliant_avatar::mannequin;

    /// Points on a cylinder of radius `r` around the segment from `a` to `b`.
    fn cylinder_points(a: Vec3, b: Vec3, r: f32) -> Vec<Vec3> {
        let axis = (b - a).normalize_or_zero();
        let u = axis.any_orthonormal_vector();
        let w = axis.cross(u);
        let mut points = Vec::new();
        for i in 0..=20 {
            for k in 0..16 {
                let phi = k as f32 / 16.0 * std::f32::consts::TAU;
                let c = a + (b - a) * (i as f32 / 20.0);
                points.push(c + (u * phi.cos() + w * phi.sin()) * r);
            }
        }
        points
    }

    #[test]
    fn a_cone_fitted_to_a_limb_surface_stays_inside_it() {
        let s = mannequin::skeleton();
        let a = s
            .rest_position(HumanoidBone::LeftUpperArm)
            .expect("present");
        let b = s
            .rest_position(HumanoidBone::LeftLowerArm)
            .expect("present");
        let points = cylinder_points(a, b, 0.05);
        let Some(PartShape::RoundCone {
            radius_a, radius_b, ..
        }) = shape_from_vertices(&s, HumanoidBone::LeftUpperArm, &points)
        else {
            panic!("expected a round cone");
        };
        assert!(radius_a <= 0.0501 && radius_a > 0.045, "{radius_a}");
        assert!(radius_b <= 0.0501 && radius_b > 0.045, "{radius_b}");
    }

    #[test]
    fn too_few_vertices_fall_back() {
        let s = mannequin::skeleton();
        assert!(shape_from_vertices(&s, HumanoidBone::Head, &[Vec3::ZERO; 3]).is_none());
    }

    #[test]
    fn bone_length_feet_rest_just_above_the_floor() {
        let s = mannequin::skeleton();
        let ankle = s.rest_position(HumanoidBone::LeftFoot).expect("present");
        let PartShape::Box {
            center,
            half_extents,
        } = shape_from_bone_lengths(&s, HumanoidBone::LeftFoot)
        else {
            panic!("feet are boxes");
        };
        let sole = ankle.y + center.y - half_extents.y;
        assert!((0.0..0.01).contains(&sole), "sole at {sole}");
    }
}
