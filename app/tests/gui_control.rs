//! The control window clicked through by label with egui_kittest, on the real runtime:
//! switch the method, change k_stiff, drop a gift and see the object count rise, shove the
//! avatar and see it step, switch its balance off, load a bad file and see the error, open
//! the stream window; and
//! (with a GPU adapter, lavapipe counts) the 3-D view drawn through the wgpu paint callback.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable;
use pliant_app::gui::{GuiOptions, PliantApp, STREAM_TITLE};
use pliant_app::settings::{BackgroundSetting, CameraShot, FramingSetting};
use pliant_sim::Controller;

fn options(name: &str) -> GuiOptions {
    let dir = std::env::temp_dir().join(format!("pliant-gui-{name}-{}", std::process::id()));
    GuiOptions {
        settings_path: Some(dir.join("settings.toml")),
        save_settings: false,
        api: false,
        stream_size: Some((192, 108)),
        background: Some(BackgroundSetting::Chroma { rgb: [0, 255, 0] }),
        stream_window: Some(false),
        ..GuiOptions::default()
    }
}

fn harness(name: &str) -> Harness<'static, PliantApp> {
    let ctx = egui::Context::default();
    let app = PliantApp::with_context(&ctx, None, options(name)).expect("the app starts");
    Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut PliantApp| app.control_ui(ui), app)
}

/// Steps the UI (the sim runs on its own thread) until `done` or `timeout`.
fn step_until(
    harness: &mut Harness<'static, PliantApp>,
    timeout: Duration,
    done: impl Fn(&PliantApp) -> bool,
) -> bool {
    let deadline = Instant::now() + timeout;
    loop {
        harness.step();
        if done(harness.state()) {
            return true;
        }
        if Instant::now() > deadline {
            return false;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn main_avatar(app: &PliantApp) -> Option<(Controller, f32)> {
    let snapshot = app.runtime().snapshot()?;
    snapshot
        .avatars
        .iter()
        .find(|a| a.slot == 0 && !a.twin)
        .map(|a| (a.controller, a.k_stiff))
}

#[test]
fn the_method_selector_switches_the_controller() {
    let mut harness = harness("method");
    harness.step();
    assert_eq!(
        main_avatar(harness.state()).map(|a| a.0),
        Some(Controller::Pliant)
    );
    // First run: the default avatar beside its ONEWAY twin.
    let snapshot = harness.state().runtime().snapshot().expect("published");
    assert_eq!(snapshot.avatars.len(), 2);
    assert!(
        snapshot
            .avatars
            .iter()
            .any(|a| a.twin && a.controller == Controller::Oneway)
    );

    harness.get_by_label("PD-STRONG").click();
    assert!(step_until(&mut harness, Duration::from_secs(5), |app| {
        main_avatar(app).map(|a| a.0) == Some(Controller::PdStrong)
    }));
    assert_eq!(
        harness.state().settings().avatar.controller,
        Controller::PdStrong
    );
    harness.get_by_label("ONEWAY").click();
    assert!(step_until(&mut harness, Duration::from_secs(5), |app| {
        main_avatar(app).map(|a| a.0) == Some(Controller::Oneway)
    }));
}

#[test]
fn stiffer_and_softer_change_k_stiff() {
    let mut harness = harness("kstiff");
    harness.step();
    let start = main_avatar(harness.state()).expect("avatar").1;
    assert!(
        (start - 1.0).abs() < 1e-3,
        "the paper's relaxed default, got {start}"
    );
    harness.get_by_label("Stiffer").click();
    harness.step();
    harness.get_by_label("Stiffer").click();
    assert!(step_until(&mut harness, Duration::from_secs(5), |app| {
        main_avatar(app).is_some_and(|a| (a.1 - 3.0).abs() < 1e-3)
    }));
    harness.get_by_label("Softer").click();
    assert!(step_until(&mut harness, Duration::from_secs(5), |app| {
        main_avatar(app).is_some_and(|a| (a.1 - 2.0).abs() < 1e-3)
    }));
    assert!(harness.query_by_label("k_stiff 2.0").is_some());
}

#[test]
fn drop_gift_raises_the_object_count() {
    let mut harness = harness("drop");
    harness.step();
    let objects = |app: &PliantApp| app.runtime().snapshot().map_or(0, |s| s.stats.objects);
    assert_eq!(objects(harness.state()), 0);
    harness.get_by_label("Drop gift").click();
    assert!(
        step_until(&mut harness, Duration::from_secs(5), |app| objects(app)
            >= 2),
        "a box on each avatar's head (compare mode shows two)"
    );
    harness.get_by_label("Clear gifts").click();
    assert!(step_until(
        &mut harness,
        Duration::from_secs(5),
        |app| objects(app) == 0
    ));
}

#[test]
fn a_bad_avatar_file_shows_an_error_and_keeps_running() {
    let mut harness = harness("badfile");
    harness.step();
    let name_of = |app: &PliantApp| {
        app.runtime()
            .snapshot()
            .and_then(|s| s.avatars.first().map(|a| a.name.clone()))
    };
    let before = name_of(harness.state());
    assert!(before.is_some());
    harness.get_by_label("Avatar").click();
    harness.step();
    let bad: PathBuf =
        std::env::temp_dir().join(format!("pliant-not-an-avatar-{}.vrm", std::process::id()));
    std::fs::write(&bad, b"<!DOCTYPE html> certainly not glTF").expect("writes");
    let field = harness.get_by_role(egui::accesskit::Role::TextInput);
    field.click();
    harness.step();
    harness
        .get_by_role(egui::accesskit::Role::TextInput)
        .type_text(&bad.display().to_string());
    harness.step();
    harness.get_by_label("Load").click();
    assert!(step_until(&mut harness, Duration::from_secs(10), |app| app
        .load_error(0)
        .is_some()));
    harness.step();
    assert!(harness.query_by_label_contains("Could not load").is_some());
    // The avatar in use is still the built-in one, still simulated.
    assert_eq!(name_of(harness.state()), before);
    let _ = std::fs::remove_file(&bad);
}

#[test]
fn the_stream_window_opens_with_its_title() {
    let mut harness = harness("stream");
    harness.step();
    assert!(harness.query_by_label(STREAM_TITLE).is_none());
    harness.get_by_label("Open stream window").click();
    // One frame to run the click, one for the window's sizing pass, one to show it.
    harness.run_steps(4);
    assert!(harness.state().stream_window_open());
    assert!(
        harness.query_by_label(STREAM_TITLE).is_some(),
        "a viewport titled {STREAM_TITLE:?}"
    );
    harness.get_by_label("Close stream window").click();
    harness.run_steps(4);
    assert!(!harness.state().stream_window_open());
}

#[test]
fn the_camera_follows_the_mouse_on_the_preview_and_slots_recall_it() {
    let mut harness = harness("camera");
    harness.run_steps(2);
    let camera = |h: &Harness<'static, PliantApp>| h.state().settings().stream.camera;
    assert_eq!(camera(&harness), CameraShot::default());
    // Orbit: a left-button drag across the preview.
    harness.hover_at(egui::pos2(900.0, 400.0));
    harness.drag_at(egui::pos2(900.0, 400.0));
    harness.run_steps(1);
    for x in [920.0, 960.0, 1000.0] {
        harness.hover_at(egui::pos2(x, 400.0));
        harness.run_steps(1);
    }
    harness.drop_at(egui::pos2(1000.0, 400.0));
    harness.run_steps(2);
    let orbited = camera(&harness);
    assert!(
        orbited.yaw_deg < -10.0,
        "dragging right orbits: {orbited:?}"
    );
    // Zoom: scrolling over the preview.
    harness.hover_at(egui::pos2(900.0, 400.0));
    harness.event(egui::Event::MouseWheel {
        unit: egui::MouseWheelUnit::Point,
        delta: egui::vec2(0.0, 120.0),
        phase: egui::TouchPhase::Move,
        source: egui::MouseWheelSource::Wheel,
        modifiers: egui::Modifiers::NONE,
    });
    harness.run_steps(6);
    assert!(camera(&harness).zoom > 1.05, "{:?}", camera(&harness));
    // Store in slot 2, pick the face preset, recall slot 2 by key (the API's path is in
    // gui_camera_api.rs, a process of its own, since its mailbox is process-wide).
    harness.key_press_modifiers(
        egui::Modifiers::COMMAND | egui::Modifiers::SHIFT,
        egui::Key::Num2,
    );
    harness.run_steps(2);
    let stored = camera(&harness);
    assert_eq!(
        harness.state().settings().stream.camera_slot(1),
        Some(stored)
    );
    harness.get_by_label("Output").click();
    harness.run_steps(2);
    harness.get_by_label("Face").click();
    harness.run_steps(2);
    assert_eq!(camera(&harness).framing, FramingSetting::Face);
    harness.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::Num2);
    harness.run_steps(2);
    assert_eq!(camera(&harness), stored);
}

#[test]
fn a_settings_file_that_does_not_parse_is_kept_and_named_in_a_banner() {
    let mut opts = options("badsettings");
    let path = opts.settings_path.clone().expect("a path");
    let dir = path.parent().expect("dir").to_owned();
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let garbage = b"[avatar\npath = 'my avatar.vrm'\n";
    std::fs::write(&path, garbage).expect("writes");
    opts.save_settings = true;
    let ctx = egui::Context::default();
    let app = PliantApp::with_context(&ctx, None, opts).expect("the app starts");
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut PliantApp| app.control_ui(ui), app);
    harness.run_steps(2);
    let banner = harness.state().banner().expect("a banner").to_owned();
    assert!(banner.contains("settings.toml.bad-"), "{banner}");
    assert!(
        harness
            .query_by_label_contains("settings.toml.bad-")
            .is_some()
    );
    let kept: Vec<_> = std::fs::read_dir(&dir)
        .expect("lists")
        .filter_map(Result::ok)
        .filter(|e| {
            e.file_name()
                .to_string_lossy()
                .starts_with("settings.toml.bad-")
        })
        .collect();
    assert_eq!(kept.len(), 1);
    assert_eq!(std::fs::read(kept[0].path()).expect("reads"), garbage);
    harness.get_by_label("Dismiss").click();
    harness.run_steps(2);
    assert!(harness.state().banner().is_none());
    drop(harness);
    assert_eq!(std::fs::read(kept[0].path()).expect("reads"), garbage);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_3d_view_draws_the_avatar_through_the_paint_callback() {
    let gpu = pliant_render::GpuContext::headless().is_ok();
    if !pliant_testkit::require(
        gpu,
        "the_3d_view_draws_the_avatar",
        "a GPU adapter (lavapipe counts)",
    ) {
        return;
    }
    let render_state = egui_kittest::wgpu::create_render_state(
        egui_kittest::wgpu::default_wgpu_setup(),
        egui_wgpu::RendererOptions::PREDICTABLE,
    );
    let ctx = egui::Context::default();
    let app = PliantApp::with_context(&ctx, Some(&render_state), options("gpu")).expect("starts");
    assert!(app.has_gpu());
    let mut harness = Harness::builder()
        .with_size(egui::vec2(900.0, 500.0))
        .renderer(egui_kittest::wgpu::WgpuTestRenderer::from_render_state(
            render_state,
        ))
        .build_ui_state(|ui, app: &mut PliantApp| app.control_ui(ui), app);
    harness.run_steps(3);
    let image = harness.render().expect("renders");
    let green = |p: &image::Rgba<u8>| p[0] < 40 && p[1] > 215 && p[2] < 40;
    let greens: Vec<(u32, u32)> = image
        .enumerate_pixels()
        .filter(|(_, _, p)| green(p))
        .map(|(x, y, _)| (x, y))
        .collect();
    assert!(
        greens.len() > 2000,
        "the chroma background is visible ({} px)",
        greens.len()
    );
    let (x0, x1) = greens
        .iter()
        .fold((u32::MAX, 0), |(a, b), (x, _)| (a.min(*x), b.max(*x)));
    let (y0, y1) = greens
        .iter()
        .fold((u32::MAX, 0), |(a, b), (_, y)| (a.min(*y), b.max(*y)));
    let inside = image
        .enumerate_pixels()
        .filter(|(x, y, p)| (x0..=x1).contains(x) && (y0..=y1).contains(y) && !green(p))
        .count();
    assert!(
        inside > 200,
        "the avatar covers part of the view ({inside} px)"
    );
}

#[test]
fn a_scene_preset_brings_the_scripted_partner_and_stop_puts_the_stage_back() {
    let mut harness = harness("scenes");
    harness.step();
    harness.get_by_label("Scenes").click();
    harness.step();
    harness.get_by_label("Handshake").click();
    // The entrance takes a second of sim time, then the script plays.
    let partner_in_place = step_until(&mut harness, Duration::from_secs(20), |app| {
        app.runtime().snapshot().is_some_and(|s| {
            s.avatars.iter().any(|a| {
                a.slot == 1
                    && a.name.contains("Handshake")
                    && a.controller == Controller::Pliant
                    // Turned round to face the subject: its hips face −Z.
                    && (a.pose.rotations[pliant_avatar::HumanoidBone::Hips.index()]
                        * glam::Vec3::Z)
                        .z
                        < -0.9
            })
        })
    });
    assert!(partner_in_place, "the scripted partner faces the subject");
    let snapshot = harness.state().runtime().snapshot().expect("published");
    assert_eq!(snapshot.avatars.len(), 2, "subject and partner, no twins");
    harness.get_by_label("Stop scene").click();
    let back = step_until(&mut harness, Duration::from_secs(10), |app| {
        app.runtime()
            .snapshot()
            .is_some_and(|s| s.avatars.iter().all(|a| !a.name.contains("Handshake")))
    });
    assert!(back, "stopping the scene removes the partner");
}

#[test]
fn the_shove_throws_a_heavy_cube_into_the_chest_and_the_avatar_steps() {
    let mut harness = harness("shove");
    harness.step();
    harness.get_by_label("Scenes").click();
    harness.step();
    let subject = |app: &PliantApp| {
        let snapshot = app.runtime().snapshot()?;
        let view = snapshot
            .avatars
            .iter()
            .find(|a| a.slot == 0 && !a.twin)?
            .clone();
        Some((snapshot.sim_time_s, view))
    };
    assert!(
        step_until(&mut harness, Duration::from_secs(5), |app| {
            subject(app).is_some_and(|(_, v)| v.balance.as_ref().is_some_and(|b| !b.active))
        }),
        "the default avatar has an idle balance"
    );
    let (_, before) = subject(harness.state()).expect("published");
    let chest_height = before.pose.hips_position.y + 0.3;
    harness.get_by_label("Shove").click();
    // The 0.3 m cube, at the subject's chest height, half a metre in front of it (+Z).
    let shove = |app: &PliantApp| {
        app.runtime().snapshot().and_then(|s| {
            s.gifts
                .iter()
                .find(|g| {
                    (g.half_extents - glam::Vec3::splat(0.15))
                        .abs()
                        .max_element()
                        < 1e-3
                })
                .map(|g| g.transform.translation)
        })
    };
    assert!(
        step_until(&mut harness, Duration::from_secs(5), |app| shove(app)
            .is_some()),
        "the shove spawns its cube"
    );
    let cube = shove(harness.state()).expect("spawned");
    let hips = before.pose.hips_position;
    assert!(
        (cube.x - hips.x).abs() < 0.3 && cube.z > hips.z + 0.1 && cube.z < hips.z + 0.7,
        "in front of the subject ({hips}), not its twin: {cube}"
    );
    assert!((cube.y - chest_height).abs() < 0.35, "at the chest: {cube}");
    let (thrown_at, _) = subject(harness.state()).expect("published");
    let done = step_until(&mut harness, Duration::from_secs(30), |app| {
        subject(app).is_some_and(|(t, _)| t >= thrown_at + 2.0)
    });
    assert!(done, "two seconds of simulation");
    let (_, after) = subject(harness.state()).expect("published");
    let balance = after.balance.expect("the balance is on by default");
    let steps = balance.steps - before.balance.map_or(0, |b| b.steps);
    eprintln!(
        "shove: {steps} steps in 2 s, still holding: {}",
        balance.active
    );
    assert!(steps >= 1, "the shove makes the avatar step");
    harness.step();
    assert!(
        harness
            .query_by_label_contains("steps taken")
            .or_else(|| harness.query_by_label_contains("step taken"))
            .is_some(),
        "the panel shows the balance"
    );
}

#[test]
fn the_balance_checkbox_switches_the_balance_off_once_applied() {
    let mut harness = harness("balance");
    harness.step();
    harness.get_by_label("Physics").click();
    let balance = |app: &PliantApp| {
        app.runtime().snapshot().and_then(|s| {
            s.avatars
                .iter()
                .find(|a| a.slot == 0 && !a.twin)
                .map(|a| a.balance.is_some())
        })
    };
    assert!(step_until(&mut harness, Duration::from_secs(5), |app| {
        balance(app) == Some(true)
    }));
    harness.step();
    assert!(
        harness.query_by_label_contains("balance: idle").is_some(),
        "the live state beside the checkbox"
    );
    harness
        .get_by_label("Balance (step under heavy pushes)")
        .click();
    harness.step();
    assert!(harness.state().settings().avatar.sim.balance.is_none());
    harness.get_by_label("Apply physics").click();
    assert!(step_until(&mut harness, Duration::from_secs(10), |app| {
        balance(app) == Some(false)
    }));
    harness.step();
    assert!(harness.query_by_label("balance: off").is_some());
    harness
        .get_by_label("Balance (step under heavy pushes)")
        .click();
    harness.step();
    assert_eq!(
        harness.state().settings().avatar.sim.balance,
        Some(pliant_sim::Balance::default())
    );
}

#[test]
fn the_collab_tab_hosts_shows_the_link_and_ends_it() {
    let mut harness = harness("collab");
    harness.step();
    harness.get_by_label("Collab").click();
    harness.step();
    harness.get_by_label("Host").click();
    let hosting = |app: &PliantApp| {
        app.runtime()
            .snapshot()
            .is_some_and(|s| s.stats.collab.is_some() && s.avatars.iter().any(|a| a.slot == 1))
    };
    assert!(
        step_until(&mut harness, Duration::from_secs(10), hosting),
        "hosting adds the guest's slot and the link"
    );
    harness.step();
    assert!(harness.query_by_label("This pliant is the host.").is_some());
    assert!(harness.query_by_label_contains("Round trip").is_some());
    harness.get_by_label("End the collab").click();
    assert!(step_until(&mut harness, Duration::from_secs(10), |app| {
        app.runtime().snapshot().is_some_and(|s| {
            s.stats.collab.is_none()
                && s.avatars
                    .iter()
                    .all(|a| !a.source.description.contains("collab"))
        })
    }));
    harness.step();
    assert!(harness.query_by_label("Join").is_some());
}
