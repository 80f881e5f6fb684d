//! What the app remembers between runs: one serde struct written as TOML to the user's
//! config folder (the OS's, from the `directories` crate: `~/.config/pliant/` on Linux,
//! `%APPDATA%\pliant\config\` on Windows, `~/Library/Application Support/pliant/` on
//! macOS), atomically (a temporary file renamed over the old one), so a crash mid-write never
//! leaves a half-written file. A file that does not parse is never written over: it is
//! renamed to `settings.toml.bad-<UTC time>` and the app starts from the defaults
//! ([`Settings::load_keeping_bad`]). Runtime handles (GPU, sockets, threads) live elsewhere;
//! this is data only.

use std::io::Write;
use std::path::{Path, PathBuf};

mod keep_bad;
mod schema;
mod sim_switches;
#[cfg(test)]
mod test_dir;
mod validate;
mod vmc_out;

use keep_bad::bad_copy_path;
pub use keep_bad::{LoadOutcome, SettingsProblem};
pub use schema::{
    AvatarSettings, BackgroundSetting, CAMERA_SLOTS, CameraShot, CameraSlot, FeedbackSettings,
    FramingSetting, GiftSettings, Settings, SourceSetting, StreamSettings,
};
pub use validate::validated;
pub use vmc_out::{VmcOutProblem, VmcOutTarget, check_not_own_input, is_this_host, vmc_input_port};

/// Environment variable that overrides the settings file's path (tests, portable installs).
pub const SETTINGS_PATH_VAR: &str = "PLIANT_SETTINGS";

/// How many recent avatar files are remembered.
pub const MAX_RECENT: usize = 8;

/// Why settings could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum SettingsError {
    /// The file could not be read or written.
    #[error("settings file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The file is not valid settings TOML.
    #[error("settings file {path} is not valid: {source}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// The TOML error.
        source: toml::de::Error,
    },
    /// The file is not UTF-8 text (so not TOML either).
    #[error("settings file {path} is not text (invalid UTF-8)")]
    NotText {
        /// The file.
        path: PathBuf,
    },
    /// The settings could not be turned into TOML.
    #[error("cannot write settings: {0}")]
    Serialize(#[from] toml::ser::Error),
}

impl Settings {
    /// The settings file: `$PLIANT_SETTINGS`, else `settings.toml` in the OS's config
    /// folder for pliant (`$XDG_CONFIG_HOME/pliant/`, else `~/.config/pliant/` on Linux);
    /// `None` when the OS knows no home folder.
    pub fn default_path() -> Option<PathBuf> {
        if let Some(path) = std::env::var_os(SETTINGS_PATH_VAR).filter(|p| !p.is_empty()) {
            return Some(PathBuf::from(path));
        }
        let dirs = directories::ProjectDirs::from("", "", "pliant")?;
        Some(dirs.config_dir().join("settings.toml"))
    }

    /// Reads settings from `path` like [`Settings::load`], but a file that does not parse
    /// is renamed (byte for byte) to `settings.toml.bad-<UTC time>` and the defaults are
    /// used, so neither this run's autosave nor anything else writes over the user's file.
    /// A file that cannot be read at all is left where it is; autosave is then refused
    /// (see [`LoadOutcome::may_save`]) for the same reason.
    pub fn load_keeping_bad(path: &Path) -> LoadOutcome {
        match Settings::load(path) {
            Ok(settings) => LoadOutcome {
                settings,
                problem: None,
                may_save: true,
            },
            Err(e @ (SettingsError::Parse { .. } | SettingsError::NotText { .. })) => {
                let reason = match &e {
                    SettingsError::Parse { source, .. } => source.message().to_owned(),
                    _ => "not UTF-8 text".to_owned(),
                };
                let kept = bad_copy_path(path, std::time::SystemTime::now());
                let problem = match std::fs::rename(path, &kept) {
                    Ok(()) => SettingsProblem::KeptBad { kept, reason },
                    Err(e) => SettingsProblem::Unreadable(format!(
                        "settings file {} is not valid ({reason}) and could not be set aside: {e}",
                        path.display(),
                    )),
                };
                let may_save = matches!(problem, SettingsProblem::KeptBad { .. });
                LoadOutcome {
                    settings: Settings::default(),
                    problem: Some(problem),
                    may_save,
                }
            }
            Err(e) => LoadOutcome {
                settings: Settings::default(),
                problem: Some(SettingsProblem::Unreadable(e.to_string())),
                may_save: false,
            },
        }
    }

    /// Reads settings from `path`; a missing file gives the defaults.
    pub fn load(path: &Path) -> Result<Settings, SettingsError> {
        let bytes = match std::fs::read(path) {
            Ok(bytes) => bytes,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Settings::default()),
            Err(source) => {
                return Err(SettingsError::Io {
                    path: path.to_owned(),
                    source,
                });
            }
        };
        let text = String::from_utf8(bytes).map_err(|_| SettingsError::NotText {
            path: path.to_owned(),
        })?;
        let settings: Settings = toml::from_str(&text).map_err(|source| SettingsError::Parse {
            path: path.to_owned(),
            source,
        })?;
        let (settings, notices) = validated(settings);
        for notice in notices {
            tracing::warn!("{}: {notice}", path.display());
        }
        Ok(settings)
    }

    /// Writes settings to `path` atomically: a temporary file beside it, flushed to disk,
    /// then renamed over the old one. Creates the folder if needed.
    pub fn save(&self, path: &Path) -> Result<(), SettingsError> {
        let text = toml::to_string_pretty(self)?;
        let io = |source| SettingsError::Io {
            path: path.to_owned(),
            source,
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let mut temp_name = path.file_name().unwrap_or_default().to_owned();
        temp_name.push(format!(".tmp{}", std::process::id()));
        let temp = path.with_file_name(temp_name);
        let write = || -> std::io::Result<()> {
            let mut file = std::fs::File::create(&temp)?;
            file.write_all(text.as_bytes())?;
            file.sync_all()?;
            std::fs::rename(&temp, path)
        };
        write().map_err(|e| {
            let _ = std::fs::remove_file(&temp);
            io(e)
        })
    }

    /// Puts `path` first in the recent files (once), keeping at most [`MAX_RECENT`].
    pub fn remember_recent(&mut self, path: &Path) {
        self.recent_avatars.retain(|p| p != path);
        self.recent_avatars.insert(0, path.to_owned());
        self.recent_avatars.truncate(MAX_RECENT);
    }
}

#[cfg(test)]
mod tests {
    use pliant_sim::Controller;

    use super::*;
    use crate::api::ThrowFrom;
    use crate::settings::test_dir::temp_dir;

    #[test]
    fn round_trips_through_toml_atomically() {
        let dir = temp_dir("roundtrip");
        let path = dir.join("nested").join("settings.toml");
        let mut settings = Settings::default();
        settings.avatar.controller = Controller::PdStrong;
        settings.avatar.sim.k_stiff = 7.5;
        settings.stream.background = BackgroundSetting::Image {
            path: "/tmp/bg.png".into(),
        };
        settings.gifts.from = ThrowFrom::Left;
        let shot = CameraShot {
            framing: FramingSetting::Face,
            yaw_deg: 20.0,
            ..CameraShot::default()
        };
        assert!(settings.stream.store_camera_slot(2, shot));
        assert!(!settings.stream.store_camera_slot(CAMERA_SLOTS, shot));
        settings
            .feedback
            .item_sounds
            .insert("box".into(), "/tmp/thud.ogg".into());
        settings.second_avatar = Some(AvatarSettings {
            source: SourceSetting::Vmc {
                port: 39540,
                lan: false,
            },
            ..AvatarSettings::default()
        });
        settings.save(&path).expect("saves");
        let leftovers: Vec<_> = std::fs::read_dir(path.parent().expect("dir"))
            .expect("lists")
            .filter_map(Result::ok)
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "temporary file left behind");
        let back = Settings::load(&path).expect("loads");
        assert_eq!(back, settings);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn missing_file_is_defaults_and_garbage_is_an_error() {
        let dir = temp_dir("garbage");
        let path = dir.join("settings.toml");
        assert_eq!(
            Settings::load(&path).expect("defaults"),
            Settings::default()
        );
        std::fs::create_dir_all(&dir).expect("dir");
        std::fs::write(&path, "compare = \"yes please\"").expect("writes");
        assert!(matches!(
            Settings::load(&path),
            Err(SettingsError::Parse { .. })
        ));
        std::fs::write(&path, "compare = false\n").expect("writes");
        let partial = Settings::load(&path).expect("partial file fills in");
        assert!(!partial.compare);
        assert_eq!(partial.stream.width, 1920);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn recent_files_are_unique_newest_first_and_bounded() {
        let mut settings = Settings::default();
        for i in 0..12 {
            settings.remember_recent(Path::new(&format!("/a/{i}.vrm")));
        }
        settings.remember_recent(Path::new("/a/5.vrm"));
        assert_eq!(settings.recent_avatars.len(), MAX_RECENT);
        assert_eq!(settings.recent_avatars[0], PathBuf::from("/a/5.vrm"));
        assert_eq!(
            settings
                .recent_avatars
                .iter()
                .filter(|p| p.ends_with("5.vrm"))
                .count(),
            1
        );
    }
}
