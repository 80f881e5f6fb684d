//! Contact works (paper §4.4): cubes hitting the back of the head, and two avatars' hands
//! pushed together.

mod common;

use common::{two_avatars, world_with};
use glam::{Quat, Vec3};
use pliant_avatar::{HumanoidBone, PoseVelocity, mannequin};
use pliant_sim::{AvatarConfig, Controller, GiftSpec, World, WorldConfig};

struct Hit {
    /// Largest displacement of the head's centre from the input pose, m.
    peak: f32,
    /// Displacement 1.5 s after the peak, m.
    after: f32,
    /// The cube's slowest velocity along +z (toward the face): negative if it bounced back.
    cube_vz_min: f32,
}

/// A 0.2 m cube of `mass` at 4.1 m/s into the back of the head of an avatar standing still.
fn head_hit(controller: Controller, mass: f32, k_stiff: f32) -> Hit {
    let (mut world, id, skeleton) = world_with(controller, WorldConfig::default());
    world.set_k_stiff(id, k_stiff).expect("avatar");
    let rest = skeleton.rest_pose();
    let still = PoseVelocity::default();
    let head_centre = Vec3::new(0.0, 0.085, 0.0);
    let input_head = skeleton.rest_position(HumanoidBone::Head).expect("head") + head_centre;
    let gift = world
        .spawn_gift(
            GiftSpec::cube(0.2, mass, input_head + Vec3::new(0.0, 0.0, -0.35))
                .with_velocity(Vec3::new(0.0, 0.0, 4.1))
                .with_material(0.5, 0.5),
        )
        .expect("spawn");
    let mut track = Vec::new();
    let mut cube_vz_min = f32::INFINITY;
    let steps = (3.0 / world.dt()).round() as usize;
    for _ in 0..steps {
        world.set_target(id, world.time(), &rest, &still);
        world.step();
        let head = world
            .body_pose(id, HumanoidBone::Head)
            .expect("bone has a body");
        track.push((head.transform_point(head_centre) - input_head).length());
        if let Some(g) = world.gifts().into_iter().find(|g| g.id == gift) {
            cube_vz_min = cube_vz_min.min(g.linear_velocity.z);
        }
    }
    let (peak_at, peak) = track
        .iter()
        .copied()
        .enumerate()
        .fold((0, 0.0_f32), |m, (i, d)| if d > m.1 { (i, d) } else { m });
    let later = (peak_at + (1.5 / world.dt()).round() as usize).min(track.len() - 1);
    Hit {
        peak,
        after: track[later],
        cube_vz_min,
    }
}

#[test]
fn a_heavy_cube_moves_the_head_under_pliant_and_not_under_oneway() {
    let pliant10 = head_hit(Controller::Pliant, 10.0, 1.0);
    let pliant1 = head_hit(Controller::Pliant, 1.0, 1.0);
    let strong10 = head_hit(Controller::PdStrong, 10.0, 1.0);
    let oneway10 = head_hit(Controller::Oneway, 10.0, 1.0);
    eprintln!(
        "head peak: pliant 10 kg {:.4}, 1 kg {:.4}, strong {:.4}, oneway {:.5} (cube vz min {:.2})",
        pliant10.peak, pliant1.peak, strong10.peak, oneway10.peak, oneway10.cube_vz_min
    );
    assert!(pliant10.peak >= 2.0 * strong10.peak, "PLIANT vs PD-STRONG");
    assert!(pliant10.peak >= 3.0 * pliant1.peak, "10 kg vs 1 kg");
    assert!(oneway10.peak < 1e-4, "ONEWAY never moves");
    assert!(
        oneway10.cube_vz_min < -0.5,
        "the cube bounces off a ONEWAY head"
    );
}

/// Bracing: k_stiff 9 at least halves the head's displacement under the 10 kg hit (the
/// braced body, every PD ×9, must hold; it needs a main solver that converges the ×9 chain).
#[test]
fn k_stiff_9_at_least_halves_the_heavy_hit() {
    let relaxed = head_hit(Controller::Pliant, 10.0, 1.0);
    let braced = head_hit(Controller::Pliant, 10.0, 9.0);
    eprintln!(
        "pliant 10 kg peak: k_stiff 1 {:.4}, k_stiff 9 {:.4} ({:.2}×); after 1.5 s {:.4} / {:.4}",
        relaxed.peak,
        braced.peak,
        braced.peak / relaxed.peak,
        relaxed.after,
        braced.after
    );
    assert!(
        braced.peak <= 0.5 * relaxed.peak,
        "k_stiff 9 at least halves it"
    );
    assert!(braced.after < 0.02, "the braced head is back within 2 cm");
}

/// Recovery at k_stiff 1: the head is back within 2 cm of the input pose 1.5 s after the
/// peak.
#[test]
fn the_head_recovers_within_2_cm_after_the_heavy_hit() {
    let relaxed = head_hit(Controller::Pliant, 10.0, 1.0);
    eprintln!("pliant 10 kg after 1.5 s {:.4}", relaxed.after);
    assert!(
        relaxed.after < 0.02,
        "back within 2 cm 1.5 s later: {}",
        relaxed.after
    );
}

#[test]
fn two_avatars_pushing_hands_together_do_not_interpenetrate() {
    let hips = mannequin::skeleton()
        .rest_position(HumanoidBone::Hips)
        .expect("hips");
    let distance = 1.0;
    let (mut world, a, b, skeleton) =
        two_avatars(WorldConfig::default(), hips + Vec3::Z * distance);
    let still = PoseVelocity::default();
    let half_turn = Quat::from_rotation_y(std::f32::consts::PI);
    let mut deepest = 0.0_f32;
    let steps = (3.0 / world.dt()).round() as usize;
    for step in 0..steps {
        let t = world.time();
        // Over 1 s both reach forward until their hand targets overlap by ~18 cm, then push.
        let reach = ((t as f32) / 1.0).min(1.0) * std::f32::consts::FRAC_PI_2;
        let mut pose_a = skeleton.rest_pose();
        pose_a.set_rotation(HumanoidBone::RightUpperArm, Quat::from_rotation_y(reach));
        let mut pose_b = skeleton.rest_pose();
        pose_b.hips_position = hips + Vec3::Z * distance;
        pose_b.set_rotation(HumanoidBone::Hips, half_turn);
        pose_b.set_rotation(HumanoidBone::LeftUpperArm, Quat::from_rotation_y(-reach));
        if step == 0 {
            // Turn B around before it starts (teleports are clamped only in position).
            world.set_target(b, t, &pose_b, &still);
        }
        world.set_target(a, t, &pose_a, &still);
        world.set_target(b, t, &pose_b, &still);
        world.step();
        deepest = deepest.max(world.max_penetration_between(a, b));
    }
    let hand = |id| {
        let bone = if id == a {
            HumanoidBone::RightHand
        } else {
            HumanoidBone::LeftHand
        };
        world
            .body_pose(id, bone)
            .expect("bone has a body")
            .translation
    };
    eprintln!(
        "deepest interpenetration {deepest:.4} m, hands {:?} {:?}",
        hand(a),
        hand(b)
    );
    // The hands must actually meet: each arm is held back from its goal by the other hand
    // (the contact solver may keep them apart without any overlap at all).
    let held_back = std::f32::consts::FRAC_PI_2
        - world
            .simulated_pose(a)
            .expect("a")
            .rotation(HumanoidBone::RightUpperArm)
            .angle_between(Quat::IDENTITY);
    eprintln!("A's arm held {held_back:.3} rad short of its goal");
    assert!(held_back > 0.05, "the hands must actually touch");
    assert!(deepest <= 0.01, "interpenetration {deepest} m");
}

/// Foot pinning (paper §5): with the extra PD on feet and shanks, a head hit that swings
/// the free legs leaves the feet much closer to their input pose.
#[test]
fn foot_pinning_keeps_the_feet_planted_under_a_head_hit() {
    let foot_drift = |pinning: Option<pliant_sim::RootGains>| {
        let skeleton = mannequin::skeleton();
        let mut world = World::new(WorldConfig::default());
        let mut config = AvatarConfig::default();
        config.sim.foot_pinning = pinning;
        // The balance would take this hit with steps; the pins are measured on their own.
        config.sim.balance = None;
        let id = world.add_avatar(&skeleton, None, config).expect("avatar");
        let head = skeleton.rest_position(HumanoidBone::Head).expect("head");
        let foot_rest = skeleton
            .rest_position(HumanoidBone::LeftFoot)
            .expect("foot");
        world
            .spawn_gift(
                GiftSpec::cube(0.2, 10.0, head + Vec3::new(0.0, 0.085, -0.35))
                    .with_velocity(Vec3::new(0.0, 0.0, 4.1)),
            )
            .expect("spawn");
        let rest = skeleton.rest_pose();
        let mut worst = 0.0_f32;
        for _ in 0..(1.5 / world.dt()) as usize {
            world.set_target(id, world.time(), &rest, &PoseVelocity::default());
            world.step();
            let foot = world
                .body_pose(id, HumanoidBone::LeftFoot)
                .expect("bone has a body")
                .translation;
            worst = worst.max((foot - foot_rest).length());
        }
        worst
    };
    let free = foot_drift(None);
    let pinned = foot_drift(Some(pliant_sim::RootGains {
        linear_p: 20_000.0,
        linear_d: 2_000.0,
        angular_p: 2_000.0,
        angular_d: 200.0,
    }));
    eprintln!("foot drift under a head hit: free {free:.4} m, pinned {pinned:.4} m");
    // With the exactly solved leg PDs the free feet move ~1 cm (16 cm with the old PGS
    // motors, which under-delivered the leg PDs).
    assert!(free > 0.005, "the free legs do swing: {free}");
    assert!(
        pinned < 0.2 * free,
        "pinning keeps the feet planted: {pinned} vs {free}"
    );
}
