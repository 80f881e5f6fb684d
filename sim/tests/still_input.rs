//! Under a still input the tracking sim sits exactly on the goal, so PLIANT's feedforward is
//! zero and PLIANT is PD-WEAK exactly — also when the avatar was made as ONEWAY and switched
//! (the tracking sim restarts at the input on every controller change).

use glam::Vec3;
use pliant_avatar::{HumanoidBone, PoseVelocity, mannequin};
use pliant_sim::{AvatarConfig, Controller, GiftSpec, SimConfig, World, WorldConfig};

/// The head's world position at every step of a 10 kg hit on the back of the head, with the
/// avatar made as ONEWAY, held, then switched to `controller`.
fn head_path(controller: Controller) -> Vec<Vec3> {
    let skeleton = mannequin::skeleton();
    let mut world = World::new(WorldConfig::default());
    let id = world
        .add_avatar(
            &skeleton,
            None,
            AvatarConfig {
                controller: Controller::Oneway,
                sim: SimConfig::paper(),
                start_hips_position: None,
            },
        )
        .expect("avatar");
    // A stance with every arm and spine joint turned, so the goal's world rotations are
    // products of non-trivial rotations.
    let mut rest = skeleton.rest_pose();
    for (bone, angle) in [
        (HumanoidBone::Spine, 0.1),
        (HumanoidBone::Chest, 0.07),
        (HumanoidBone::LeftUpperArm, -1.1),
        (HumanoidBone::RightUpperArm, 1.1),
        (HumanoidBone::LeftLowerArm, 0.4),
        (HumanoidBone::RightLowerArm, -0.4),
        (HumanoidBone::Neck, 0.05),
    ] {
        rest.set_rotation(
            bone,
            glam::Quat::from_euler(glam::EulerRot::XYZ, angle, 0.3 * angle, angle),
        );
    }
    let still = PoseVelocity::default();
    for step in 0..240 {
        if step == 12 {
            world.set_controller(id, controller).expect("switch");
        }
        world.set_live_target(id, &rest, &still);
        world.step();
    }
    let head = skeleton.world_transforms(&rest)[HumanoidBone::Head.index()].translation;
    world
        .spawn_gift(
            GiftSpec::cube(0.2, 10.0, head + Vec3::new(0.0, 0.05, -0.35))
                .with_velocity(Vec3::new(0.0, 0.0, 4.1)),
        )
        .expect("cube");
    (0..360)
        .map(|_| {
            world.set_live_target(id, &rest, &still);
            world.step();
            world
                .body_poses(id)
                .expect("avatar")
                .into_iter()
                .find(|(b, _)| *b == HumanoidBone::Head)
                .map(|(_, t)| t.translation)
                .expect("head")
        })
        .collect()
}

#[test]
fn pliant_equals_pd_weak_exactly_under_a_still_input() {
    let pliant = head_path(Controller::Pliant);
    let weak = head_path(Controller::PdWeak);
    let moved = pliant
        .iter()
        .map(|p| (*p - pliant[0]).length())
        .fold(0.0, f32::max);
    assert!(moved > 0.05, "the cube moved the head: {moved}");
    for (step, (a, b)) in pliant.iter().zip(&weak).enumerate() {
        assert!(
            (*a - *b).length() <= 1e-5,
            "step {step}: PLIANT {a:?} vs PD-WEAK {b:?}"
        );
    }
}
