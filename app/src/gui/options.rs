//! How the GUI is started: the command line's flags as plain options.

use std::path::PathBuf;

use crate::settings::BackgroundSetting;

/// How to start the GUI (clap-free; the CLI maps its flags onto these).
#[derive(Clone, Debug)]
pub struct GuiOptions {
    /// The settings file (`None` = [`crate::settings::Settings::default_path`]).
    pub settings_path: Option<PathBuf>,
    /// Write settings back when they change.
    pub save_settings: bool,
    /// Start the gift API.
    pub api: bool,
    /// Override of the HTTP port (0 = any free port).
    pub http_port: Option<u16>,
    /// Override of the T.I.T.S. port (0 = any free port).
    pub tits_port: Option<u16>,
    /// Override of the avatar file.
    pub avatar: Option<PathBuf>,
    /// Override of the stream resolution.
    pub stream_size: Option<(u32, u32)>,
    /// Override of the stream background.
    pub background: Option<BackgroundSetting>,
    /// Open (`Some(true)`) or keep closed (`Some(false)`) the stream window at start, this
    /// run only; `None` = the remembered choice (`stream.open_at_start`).
    pub stream_window: Option<bool>,
}

impl Default for GuiOptions {
    fn default() -> Self {
        GuiOptions {
            settings_path: None,
            save_settings: true,
            api: true,
            http_port: None,
            tits_port: None,
            avatar: None,
            stream_size: None,
            background: None,
            stream_window: None,
        }
    }
}
