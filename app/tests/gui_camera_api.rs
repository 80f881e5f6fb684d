//! `POST /api/camera/{slot}` switches the control window's stream camera to a saved slot,
//! end to end: the real runtime and gift API on a free port, the GUI stepped by
//! egui_kittest. Its own test binary, because the request mailbox is process-wide.

mod api_support;

use egui_kittest::Harness;
use pliant_app::gui::{GuiOptions, PliantApp};
use pliant_app::settings::{CameraShot, FramingSetting};

#[test]
fn the_api_switches_the_camera_to_a_saved_slot() {
    let dir = std::env::temp_dir().join(format!("pliant-gui-camera-api-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("dir");
    let saved = CameraShot {
        framing: FramingSetting::Face,
        yaw_deg: 30.0,
        zoom: 1.5,
        ..CameraShot::default()
    };
    let mut settings = pliant_app::settings::Settings::default();
    assert!(settings.stream.store_camera_slot(2, saved));
    let path = dir.join("settings.toml");
    settings.save(&path).expect("saves");
    let options = GuiOptions {
        settings_path: Some(path),
        save_settings: false,
        http_port: Some(0),
        tits_port: Some(0),
        stream_window: Some(false),
        ..GuiOptions::default()
    };
    let ctx = egui::Context::default();
    let app = PliantApp::with_context(&ctx, None, options).expect("the app starts");
    let addr = app
        .runtime()
        .api()
        .map(|api| api.http_addr())
        .expect("the API runs");
    let mut harness = Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .build_ui_state(|ui, app: &mut PliantApp| app.control_ui(ui), app);
    harness.run_steps(2);
    assert_eq!(
        harness.state().settings().stream.camera,
        CameraShot::default()
    );

    let empty = api_support::post_json(addr, "/api/camera/1", "");
    assert_eq!(empty.status, 202, "an empty slot is accepted and ignored");
    let answer = api_support::post_json(addr, "/api/camera/3", "");
    assert_eq!(
        answer.status,
        202,
        "{:?}",
        String::from_utf8_lossy(&answer.body)
    );
    assert_eq!(answer.json()["camera_slot"], 3);
    harness.run_steps(2);
    assert_eq!(harness.state().settings().stream.camera, saved);

    for bad in ["/api/camera/0", "/api/camera/5", "/api/camera/two"] {
        let answer = api_support::post_json(addr, bad, "");
        assert!(
            answer.status == 404 || answer.status == 400,
            "{bad}: {}",
            answer.status
        );
    }
    drop(harness);
    let _ = std::fs::remove_dir_all(&dir);
}
