//! The body model fitted to the built-in default avatar's skinned vertices.

use glam::Vec3;
use pliant_avatar::{Avatar, HumanoidBone, PoseVelocity};
use pliant_sim::body::PartShape;
use pliant_sim::{AvatarConfig, World, WorldConfig};

#[test]
fn shapes_fit_inside_the_default_avatars_skin_and_the_body_stands_still() {
    let avatar = Avatar::builtin_default().expect("the built-in avatar loads");
    let vertices = avatar.rest_vertices_by_bone();
    let skeleton = &avatar.skeleton;
    let mut world = World::new(WorldConfig::default());
    let id = world
        .add_avatar(skeleton, Some(&vertices), AvatarConfig::default())
        .expect("add avatar");
    let mut fitted_cones = 0;
    for (bone, shape) in world.body_shapes(id).expect("avatar") {
        let PartShape::RoundCone {
            b,
            radius_a,
            radius_b,
            ..
        } = shape
        else {
            continue;
        };
        let joint = skeleton.rest_position(bone).expect("present");
        let own = &vertices[bone.index()];
        if own.len() < 8 {
            continue;
        }
        fitted_cones += 1;
        // Inside the surface: most of the bone's own vertices lie outside the cone's radius.
        let axis = b.normalize_or_zero();
        let inside = own
            .iter()
            .filter(|v| {
                let d = **v - joint;
                let s = d.dot(axis).clamp(0.0, b.length());
                let r = radius_a + (radius_b - radius_a) * s / b.length().max(1e-6);
                (d - axis * d.dot(axis)).length() < r * 0.98
            })
            .count();
        let fraction = inside as f32 / own.len() as f32;
        assert!(
            fraction < 0.35,
            "{bone}: {fraction} of its skin is inside the cone"
        );
        assert!((0.008..0.2).contains(&radius_a), "{bone}: {radius_a}");
    }
    assert!(
        fitted_cones >= 8,
        "only {fitted_cones} cones fitted to vertices"
    );
    let rest = skeleton.rest_pose();
    for _ in 0..120 {
        world.set_target(id, world.time(), &rest, &PoseVelocity::default());
        world.step();
    }
    let pose = world.simulated_pose(id).expect("avatar");
    let head = HumanoidBone::Head.index();
    assert!(pose.rotations[head].angle_between(rest.rotations[head]) < 0.01);
    assert!((pose.hips_position - rest.hips_position).length() < 0.01);
    let _ = Vec3::ZERO;
}
