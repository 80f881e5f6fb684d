//! The first-run promise on the real runtime: a weight dropped on the head moves the PLIANT
//! avatar, while its ONEWAY twin beside it, on the same input, does not budge; commands
//! from any thread change the controller and k_stiff between steps.

use std::sync::Arc;
use std::time::{Duration, Instant};

use glam::Vec3;
use pliant_app::runtime::{AvatarView, Command, FallingObject, Runtime, RuntimeOptions};
use pliant_app::settings::SourceSetting;
use pliant_avatar::{Avatar, HumanoidBone};
use pliant_sim::Controller;

fn head_in_world(view: &AvatarView) -> Vec3 {
    let world = view.model.skeleton.world_transforms(&view.pose);
    world[HumanoidBone::Head.index()].translation
}

fn runtime() -> Runtime {
    let avatar = Arc::new(Avatar::builtin_default().expect("built-in avatar"));
    let mut options = RuntimeOptions::demo(avatar);
    options.api = None;
    options.compare = true;
    options.avatar_settings.source = SourceSetting::Idle;
    Runtime::start(options).expect("runtime starts")
}

fn wait(
    runtime: &Runtime,
    timeout: Duration,
    done: impl Fn(&pliant_app::runtime::Snapshot) -> bool,
) -> bool {
    let deadline = Instant::now() + timeout;
    while Instant::now() < deadline {
        if runtime.snapshot().is_some_and(|s| done(&s)) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    false
}

#[test]
fn a_dropped_weight_moves_pliant_but_not_its_oneway_twin() {
    let runtime = runtime();
    // Let the bodies settle on the rest pose.
    std::thread::sleep(Duration::from_millis(500));
    let before = runtime.snapshot().expect("published");
    assert_eq!(before.avatars.len(), 2, "the avatar and its ONEWAY twin");
    let start: Vec<Vec3> = before.avatars.iter().map(head_in_world).collect();
    runtime.send(Command::DropObject(FallingObject::Weight10Kg));
    assert!(wait(&runtime, Duration::from_secs(2), |s| s.stats.objects == 2));
    let mut moved = [0.0f32; 2];
    let until = Instant::now() + Duration::from_secs(2);
    while Instant::now() < until {
        let snapshot = runtime.snapshot().expect("published");
        for (k, view) in snapshot.avatars.iter().enumerate() {
            moved[k] = moved[k].max((head_in_world(view) - start[k]).length());
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    let snapshot = runtime.snapshot().expect("published");
    let pliant = snapshot.avatars.iter().position(|a| !a.twin).expect("main");
    let oneway = snapshot.avatars.iter().position(|a| a.twin).expect("twin");
    assert_eq!(snapshot.avatars[oneway].controller, Controller::Oneway);
    assert!(snapshot.stats.hits >= 1, "the weight hit someone");
    eprintln!(
        "head moved: PLIANT {:.3} m, ONEWAY {:.3} m",
        moved[pliant], moved[oneway]
    );
    assert!(
        moved[pliant] > 0.01,
        "PLIANT reacts ({:.4} m)",
        moved[pliant]
    );
    assert!(
        moved[oneway] < 0.005,
        "ONEWAY is never moved ({:.4} m)",
        moved[oneway]
    );
}

#[test]
fn commands_change_controller_and_stiffness_between_steps() {
    let runtime = runtime();
    let main = |s: &pliant_app::runtime::Snapshot| {
        s.avatars
            .iter()
            .find(|a| !a.twin)
            .map(|a| (a.controller, a.k_stiff))
    };
    runtime.send(Command::SetController(0, Controller::PdWeak));
    runtime.send(Command::SetKStiff(0, 7.0));
    assert!(wait(&runtime, Duration::from_secs(2), |s| {
        main(s) == Some((Controller::PdWeak, 7.0))
    }));
    runtime.send(Command::SetKStiff(0, 42.0));
    assert!(wait(&runtime, Duration::from_secs(2), |s| main(s)
        .map(|m| m.1)
        == Some(9.0)));
    runtime.send(Command::ToggleMethod);
    assert!(wait(&runtime, Duration::from_secs(2), |s| main(s)
        .map(|m| m.0)
        == Some(Controller::Oneway)));
    runtime.send(Command::SetCompare(false));
    assert!(wait(&runtime, Duration::from_secs(2), |s| s.avatars.len() == 1));
    let steps = runtime.snapshot().expect("published").stats.steps;
    assert!(
        wait(&runtime, Duration::from_secs(2), |s| s.stats.steps
            > steps + 10),
        "still stepping"
    );
}
