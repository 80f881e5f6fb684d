//! `pliant [OPTIONS]` with no subcommand: the desktop app, with a few settings overridden
//! at start. They become the settings in use, so the next save (after any change in the
//! app) keeps them; `--no-stream-window` is the exception and only affects this start.

use std::path::PathBuf;

use crate::gui::GuiOptions;
use crate::settings::BackgroundSetting;

use super::output::CliError;
use super::render::parse_size;

/// Options of the desktop app (used when no subcommand is given).
#[derive(Debug, Default, clap::Args)]
pub struct GuiArgs {
    /// Load this `.vrm`/`.glb` avatar instead of the remembered one.
    #[arg(long, value_name = "FILE")]
    pub avatar: Option<PathBuf>,
    /// The stream window's output size in physical pixels, `WIDTHxHEIGHT`.
    #[arg(long, value_name = "WxH")]
    pub stream_size: Option<String>,
    /// The stream background: `transparent` or a chroma key colour `#RRGGBB`.
    #[arg(long, value_name = "transparent|#RRGGBB")]
    pub background: Option<String>,
    /// Do not open the stream window at start (this run only).
    #[arg(long)]
    pub no_stream_window: bool,
    /// Read and write this settings file instead of the default one.
    #[arg(long, value_name = "FILE")]
    pub settings: Option<PathBuf>,
}

impl GuiArgs {
    /// The [`GuiOptions`] these flags ask for; a malformed value is a usage error.
    pub fn options(&self) -> Result<GuiOptions, CliError> {
        let stream_size = self
            .stream_size
            .as_deref()
            .map(|text| {
                parse_size(text).ok_or_else(|| {
                    CliError::usage(format!(
                        "--stream-size {text:?}: expected WIDTHxHEIGHT, e.g. 1280x720"
                    ))
                })
            })
            .transpose()?;
        let background = self
            .background
            .as_deref()
            .map(|text| {
                parse_background(text).ok_or_else(|| {
                    CliError::usage(format!(
                        "--background {text:?}: expected transparent or #RRGGBB"
                    ))
                })
            })
            .transpose()?;
        Ok(GuiOptions {
            settings_path: self.settings.clone(),
            avatar: self.avatar.clone(),
            stream_size,
            background,
            stream_window: self.no_stream_window.then_some(false),
            ..GuiOptions::default()
        })
    }
}

/// `transparent` or `#RRGGBB` (the `#` optional).
fn parse_background(text: &str) -> Option<BackgroundSetting> {
    if text.eq_ignore_ascii_case("transparent") {
        return Some(BackgroundSetting::Transparent);
    }
    let hex = text.strip_prefix('#').unwrap_or(text);
    if hex.len() != 6 || !hex.is_ascii() {
        return None;
    }
    let byte = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).ok();
    Some(BackgroundSetting::Chroma {
        rgb: [byte(0)?, byte(2)?, byte(4)?],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flags_become_gui_options() {
        let args = GuiArgs {
            avatar: Some("me.vrm".into()),
            stream_size: Some("1280x720".into()),
            background: Some("#FF00aa".into()),
            no_stream_window: true,
            settings: Some("/tmp/s.toml".into()),
        };
        let options = args.options().expect("valid flags");
        assert_eq!(options.stream_size, Some((1280, 720)));
        assert_eq!(
            options.background,
            Some(BackgroundSetting::Chroma { rgb: [255, 0, 170] })
        );
        assert_eq!(options.stream_window, Some(false));
        assert_eq!(options.avatar, Some(PathBuf::from("me.vrm")));
        assert_eq!(options.settings_path, Some(PathBuf::from("/tmp/s.toml")));
        assert_eq!(
            GuiArgs::default().options().expect("none").stream_window,
            None
        );
    }

    #[test]
    fn bad_values_are_usage_errors() {
        for (size, background) in [
            (Some("wide"), None),
            (None, Some("#12345")),
            (None, Some("#GG0000")),
        ] {
            let args = GuiArgs {
                stream_size: size.map(str::to_owned),
                background: background.map(str::to_owned),
                ..GuiArgs::default()
            };
            assert!(args.options().is_err(), "{size:?} {background:?}");
        }
        assert_eq!(
            parse_background("transparent"),
            Some(BackgroundSetting::Transparent)
        );
    }
}
