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

use pliant_ik::motions::Motion;
use pliant_sim::{Controller, SimConfig};
use serde::{Deserialize, Serialize};

use crate::api::{ApiConfig, ThrowFrom, UserItemSpec};

mod keep_bad;
mod validate;

use keep_bad::bad_copy_path;
pub use keep_bad::{LoadOutcome, SettingsProblem};
pub use validate::validated;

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

/// The stream window's background.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum BackgroundSetting {
    /// Transparent (premultiplied alpha) for capture that keeps alpha.
    Transparent,
    /// A chroma-key colour, sRGB bytes.
    Chroma {
        /// The key colour.
        rgb: [u8; 3],
    },
    /// A picture file, aspect-filled.
    Image {
        /// The picture.
        path: PathBuf,
    },
}

impl Default for BackgroundSetting {
    fn default() -> Self {
        BackgroundSetting::Chroma { rgb: [0, 255, 0] }
    }
}

/// The stream window (what OBS captures).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct StreamSettings {
    /// Output width in pixels.
    pub width: u32,
    /// Output height in pixels.
    pub height: u32,
    /// What is behind the avatar.
    pub background: BackgroundSetting,
    /// Draw the k_stiff meter.
    pub meter: bool,
    /// Open the stream window at start (on by default, so OBS's window capture finds it
    /// after every restart).
    pub open_at_start: bool,
    /// The camera in use.
    pub camera: CameraShot,
    /// Saved cameras, recalled with Ctrl+1..4 or the API (at most [`CAMERA_SLOTS`]).
    pub camera_slots: Vec<CameraSlot>,
}

/// A saved camera slot (TOML has no null, so an empty slot is a table without `shot`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CameraSlot {
    /// The camera saved there.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shot: Option<CameraShot>,
}

impl StreamSettings {
    /// The camera saved in slot `slot` (0-based), if any.
    pub fn camera_slot(&self, slot: usize) -> Option<CameraShot> {
        self.camera_slots.get(slot).and_then(|s| s.shot)
    }

    /// Saves `shot` in slot `slot` (0-based); false for a slot past [`CAMERA_SLOTS`].
    pub fn store_camera_slot(&mut self, slot: usize, shot: CameraShot) -> bool {
        if slot >= CAMERA_SLOTS {
            return false;
        }
        if self.camera_slots.len() <= slot {
            self.camera_slots.resize(slot + 1, CameraSlot::default());
        }
        self.camera_slots[slot].shot = Some(shot);
        true
    }
}

/// How many saved camera slots there are.
pub const CAMERA_SLOTS: usize = 4;

/// A framing preset of the stream camera.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FramingSetting {
    /// Head to toe.
    #[default]
    Full,
    /// Bust: head to hips.
    Upper,
    /// Head and a little of the neck.
    Face,
}

/// One camera: a framing preset and the streamer's orbit, zoom and pan on top of it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct CameraShot {
    /// The preset the shot starts from.
    pub framing: FramingSetting,
    /// Orbit about the vertical axis, degrees (positive: from the avatar's left).
    pub yaw_deg: f32,
    /// Tilt, degrees (positive: from above).
    pub pitch_deg: f32,
    /// Magnification (1 = the preset).
    pub zoom: f32,
    /// Shift of the picture in fractions of its height (x right, y up).
    pub pan: [f32; 2],
}

impl Default for CameraShot {
    fn default() -> Self {
        CameraShot {
            framing: FramingSetting::Full,
            yaw_deg: 0.0,
            pitch_deg: 0.0,
            zoom: 1.0,
            pan: [0.0, 0.0],
        }
    }
}

/// Hit sounds and rumble.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct FeedbackSettings {
    /// Play a sound per hit.
    pub sounds: bool,
    /// Master volume of the hit sounds, 0..=1.
    pub volume: f32,
    /// The user's sound file (WAV or OGG) per item id; others use the built-in sound.
    pub item_sounds: std::collections::BTreeMap<String, PathBuf>,
    /// Rumble the performer's gamepad when their avatar is hit.
    pub rumble: bool,
    /// Rumble strength, 0..=1 (1 = full motors for a hard hit).
    pub rumble_strength: f32,
}

impl Default for FeedbackSettings {
    fn default() -> Self {
        FeedbackSettings {
            sounds: true,
            volume: 0.6,
            item_sounds: std::collections::BTreeMap::new(),
            rumble: true,
            rumble_strength: 0.7,
        }
    }
}

impl Default for StreamSettings {
    fn default() -> Self {
        StreamSettings {
            width: 1920,
            height: 1080,
            background: BackgroundSetting::default(),
            meter: true,
            open_at_start: true,
            camera: CameraShot::default(),
            camera_slots: Vec::new(),
        }
    }
}

/// The "Drop gift" button and the app's own throws.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct GiftSettings {
    /// Item id the button drops.
    pub item: String,
    /// Where it comes from.
    pub from: ThrowFrom,
    /// Target bone (VRM 1.0 name).
    pub target: String,
    /// How many per press.
    pub count: u32,
    /// Seconds between them.
    pub interval_s: f32,
    /// Seconds before the button may drop again (0 = off).
    pub cooldown_s: f32,
    /// Most gift objects alive at once.
    pub object_cap: u32,
    /// User items made from pictures.
    pub user_items: Vec<UserItemSpec>,
}

impl Default for GiftSettings {
    fn default() -> Self {
        GiftSettings {
            item: "box".into(),
            from: ThrowFrom::Above,
            target: "head".into(),
            count: 1,
            interval_s: 0.1,
            cooldown_s: 0.0,
            object_cap: crate::api::DEFAULT_OBJECT_CAP,
            user_items: Vec::new(),
        }
    }
}

/// Where one avatar slot's motion comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum SourceSetting {
    /// A built-in scripted motion, looped.
    Scripted {
        /// Which motion.
        motion: Motion,
    },
    /// The VMC protocol on a UDP port.
    Vmc {
        /// The port.
        port: u16,
        /// Listen on every network interface (senders on another PC), not only on
        /// `127.0.0.1`. VMC has no authentication, so this is off by default.
        #[serde(default)]
        lan: bool,
    },
    /// A BVH file.
    Bvh {
        /// The file.
        path: PathBuf,
    },
    /// A recording made by pliant.
    Recording {
        /// The file.
        path: PathBuf,
    },
    /// A HID device (gamepad or headset IMU) around a standing pose. Found again by `path`,
    /// or, when the path changed (replugged), by its vendor and product IDs.
    Hid {
        /// The platform path it was enumerated at.
        path: String,
        /// USB vendor ID.
        vendor_id: u16,
        /// USB product ID.
        product_id: u16,
    },
    /// Stand still in the rest pose.
    Idle,
}

impl Default for SourceSetting {
    fn default() -> Self {
        SourceSetting::Scripted {
            motion: Motion::Wave,
        }
    }
}

/// One avatar slot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct AvatarSettings {
    /// The avatar file; `None` = the built-in default avatar.
    pub path: Option<PathBuf>,
    /// Its motion source.
    pub source: SourceSetting,
    /// Its controller.
    pub controller: Controller,
    /// Physics parameters (k_stiff included).
    pub sim: SimConfig,
    /// Take k_stiff from the input's trigger when it has one.
    pub k_from_trigger: bool,
}

impl Default for AvatarSettings {
    fn default() -> Self {
        AvatarSettings {
            path: None,
            source: SourceSetting::default(),
            controller: Controller::Pliant,
            sim: SimConfig::default(),
            k_from_trigger: true,
        }
    }
}

/// Everything persisted.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// The first performer's avatar.
    pub avatar: AvatarSettings,
    /// The second performer's avatar, when that slot is used.
    pub second_avatar: Option<AvatarSettings>,
    /// Show ONEWAY beside the chosen method on the same motion.
    pub compare: bool,
    /// Recently opened avatar files, newest first.
    pub recent_avatars: Vec<PathBuf>,
    /// VMC sender target (`host:port`) and whether it runs.
    pub vmc_out: String,
    /// Whether the VMC sender runs.
    pub vmc_out_enabled: bool,
    /// Automatic blinking.
    pub auto_blink: bool,
    /// Gift button settings.
    pub gifts: GiftSettings,
    /// The stream window.
    pub stream: StreamSettings,
    /// The gift API servers.
    pub api: ApiConfig,
    /// Physics rate, Hz.
    pub sim_rate_hz: f32,
    /// Hit sounds and rumble.
    pub feedback: FeedbackSettings,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            avatar: AvatarSettings::default(),
            second_avatar: None,
            compare: true,
            recent_avatars: Vec::new(),
            vmc_out: "127.0.0.1:39540".into(),
            vmc_out_enabled: false,
            auto_blink: true,
            gifts: GiftSettings::default(),
            stream: StreamSettings::default(),
            api: ApiConfig::default(),
            sim_rate_hz: 120.0,
            feedback: FeedbackSettings::default(),
        }
    }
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
pub(crate) mod tests {
    use super::*;

    /// A fresh temporary folder for one test.
    pub(crate) fn temp_dir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("pliant-settings-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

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
