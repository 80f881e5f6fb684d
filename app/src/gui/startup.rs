//! What the desktop app starts from: the settings file (kept aside, never overwritten, when
//! it does not parse) with this run's command-line overrides on top.

use std::path::PathBuf;

use super::options::GuiOptions;
use crate::settings::{Settings, SettingsProblem};

/// The settings a run starts with, and what the user must be told about them.
#[derive(Debug)]
pub(crate) struct StartSettings {
    /// The settings, overrides applied.
    pub settings: Settings,
    /// The file they are saved to (`None`: nowhere, no home folder).
    pub path: Option<PathBuf>,
    /// A problem with the file, for the banner.
    pub problem: Option<SettingsProblem>,
    /// Whether saving may write the file.
    pub may_save: bool,
    /// Whether the stream window opens now.
    pub open_stream: bool,
}

impl StartSettings {
    /// Reads the settings file of `options` (or the default one) and applies the overrides.
    pub(crate) fn read(options: &GuiOptions) -> StartSettings {
        let path = options
            .settings_path
            .clone()
            .or_else(Settings::default_path);
        let (mut settings, problem, may_save) = match &path {
            Some(path) => {
                let outcome = Settings::load_keeping_bad(path);
                if let Some(problem) = &outcome.problem {
                    tracing::warn!("{problem}");
                }
                (outcome.settings, outcome.problem, outcome.may_save)
            }
            None => {
                tracing::warn!("no home folder known: settings are not saved");
                (Settings::default(), None, false)
            }
        };
        if let Some((width, height)) = options.stream_size {
            settings.stream.width = width;
            settings.stream.height = height;
        }
        if let Some(background) = options.background.clone() {
            settings.stream.background = background;
        }
        if let Some(path) = &options.avatar {
            settings.avatar.path = Some(path.clone());
        }
        if let Some(port) = options.http_port {
            settings.api.http_port = port;
        }
        if let Some(port) = options.tits_port {
            settings.api.tits_port = port;
        }
        let open_stream = options
            .stream_window
            .unwrap_or(settings.stream.open_at_start);
        StartSettings {
            settings,
            path,
            problem,
            may_save,
            open_stream,
        }
    }
}
