//! The desktop app (eframe with the wgpu backend): the control window with its panels and
//! 3-D preview, and the stream window OBS captures. [`run`] is what `cargo run --release`
//! with no arguments starts. State that persists is [`crate::settings::Settings`]; runtime
//! handles (GPU, sockets, threads) live in [`PliantApp`] beside it.

mod app;
mod camera_control;
pub mod command;
mod hotkeys;
mod jobs;
mod options;
pub mod panels;
mod startup;
mod status_line;
mod stream_window;
mod tab;
mod top_bar;
mod view3d;

pub use app::PliantApp;
pub use command::{FilePurpose, UiCommand};
pub use hotkeys::HELP as HOTKEY_HELP;
pub use options::GuiOptions;
pub use stream_window::STREAM_TITLE;

/// The control window's title, exactly.
pub const CONTROL_TITLE: &str = "pliant";

/// eframe's device, asked for what the stream renderer needs (large textures, timestamps
/// where offered) rather than egui's own minimum.
fn wgpu_configuration() -> egui_wgpu::WgpuConfiguration {
    let mut setup = egui_wgpu::WgpuSetupCreateNew::without_display_handle();
    setup.device_descriptor = std::sync::Arc::new(pliant_render::device::device_descriptor);
    egui_wgpu::WgpuConfiguration {
        wgpu_setup: egui_wgpu::WgpuSetup::CreateNew(setup),
        ..egui_wgpu::WgpuConfiguration::default()
    }
}

/// Opens the control window and runs until it is closed.
pub fn run(options: GuiOptions) -> anyhow::Result<()> {
    let native = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title(CONTROL_TITLE)
            .with_app_id("pliant")
            .with_inner_size([1280.0, 800.0])
            .with_drag_and_drop(true),
        renderer: eframe::Renderer::Wgpu,
        wgpu_options: wgpu_configuration(),
        ..eframe::NativeOptions::default()
    };
    eframe::run_native(
        CONTROL_TITLE,
        native,
        Box::new(move |cc| {
            let app = PliantApp::new(cc, options)?;
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("the window system failed: {e}"))
}
