//! Spring-bone colliders in the world: spheres and capsules placed by their node's world
//! matrix, and pushing a tail out of them.

use glam::{Mat4, Vec3};

use crate::spring_bone::{ColliderShape, SpringCollider};

/// A collider shape in world space.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum WorldShape {
    /// A sphere.
    Sphere { centre: Vec3, radius: f32 },
    /// A capsule around the segment `a`–`b`.
    Capsule { a: Vec3, b: Vec3, radius: f32 },
}

/// Mean length of a matrix's three axes: its uniform scale.
pub(crate) fn uniform_scale(m: &Mat4) -> f32 {
    (m.x_axis.truncate().length() + m.y_axis.truncate().length() + m.z_axis.truncate().length())
        / 3.0
}

/// Places a collider with its node's world matrix (offsets and radius scale with the node).
pub(crate) fn world_shape(collider: &SpringCollider, world_from_node: &Mat4) -> WorldShape {
    let scale = uniform_scale(world_from_node);
    match collider.shape {
        ColliderShape::Sphere { offset, radius } => WorldShape::Sphere {
            centre: world_from_node.transform_point3(offset),
            radius: radius * scale,
        },
        ColliderShape::Capsule {
            offset,
            radius,
            tail,
        } => WorldShape::Capsule {
            a: world_from_node.transform_point3(offset),
            b: world_from_node.transform_point3(tail),
            radius: radius * scale,
        },
    }
}

impl WorldShape {
    /// The point of the shape's core (sphere centre or capsule segment) nearest to `p`, and
    /// the shape's radius.
    pub fn nearest_core_point(&self, p: Vec3) -> (Vec3, f32) {
        match *self {
            WorldShape::Sphere { centre, radius } => (centre, radius),
            WorldShape::Capsule { a, b, radius } => {
                let ab = b - a;
                let length2 = ab.length_squared();
                let t = if length2 > 0.0 {
                    ((p - a).dot(ab) / length2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                (a + ab * t, radius)
            }
        }
    }

    /// How far `p` (a tail of radius `hit_radius`) is outside the shape; negative inside.
    #[cfg(test)]
    pub fn clearance(&self, p: Vec3, hit_radius: f32) -> f32 {
        let (core, radius) = self.nearest_core_point(p);
        (p - core).length() - radius - hit_radius
    }

    /// `p` moved out of the shape along the direction from its core, if it was inside.
    pub fn push_out(&self, p: Vec3, hit_radius: f32) -> Option<Vec3> {
        let (core, radius) = self.nearest_core_point(p);
        let from_core = p - core;
        let distance = from_core.length();
        let wanted = radius + hit_radius;
        if distance >= wanted {
            return None;
        }
        // A tail exactly on the core has no direction out; leave it (the length constraint
        // will move it next step).
        let direction = from_core.try_normalize()?;
        Some(core + direction * wanted)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn capsule_pushes_out_perpendicular_to_its_segment() {
        let capsule = WorldShape::Capsule {
            a: Vec3::ZERO,
            b: Vec3::Y,
            radius: 0.1,
        };
        let pushed = capsule
            .push_out(Vec3::new(0.05, 0.5, 0.0), 0.02)
            .expect("inside");
        assert!((pushed - Vec3::new(0.12, 0.5, 0.0)).length() < 1e-6);
        assert!(capsule.push_out(Vec3::new(0.2, 0.5, 0.0), 0.02).is_none());
        // Beyond the ends it is a sphere around the end point.
        assert!((capsule.clearance(Vec3::new(0.0, 1.3, 0.0), 0.0) - 0.2).abs() < 1e-6);
    }

    #[test]
    fn world_shape_follows_node_scale() {
        let world =
            Mat4::from_scale_rotation_translation(Vec3::splat(2.0), glam::Quat::IDENTITY, Vec3::X);
        let collider = SpringCollider {
            node: 0,
            shape: ColliderShape::Sphere {
                offset: Vec3::Y,
                radius: 0.1,
            },
        };
        assert_eq!(
            world_shape(&collider, &world),
            WorldShape::Sphere {
                centre: Vec3::new(1.0, 2.0, 0.0),
                radius: 0.2
            }
        );
    }
}
