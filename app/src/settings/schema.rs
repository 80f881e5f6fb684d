//! The data the app keeps between runs: every part of [`Settings`], as serde types with their
//! defaults. Loading, saving and checking them live beside this module.

use std::path::PathBuf;

use pliant_ik::motions::Motion;
use pliant_input::vmc::BoneSpace;
use pliant_sim::{Controller, SimConfig};
use serde::{Deserialize, Serialize};

use crate::api::{ApiConfig, ThrowFrom, UserItemSpec};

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
    /// Physics parameters (k_stiff included); a mechanism switched off is written as
    /// `balance = false` (see `sim_switches.rs`).
    #[serde(with = "super::sim_switches")]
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
    /// VMC sender target (`host:port`; receiving apps listen on 39539).
    pub vmc_out: String,
    /// Whether the VMC sender runs.
    pub vmc_out_enabled: bool,
    /// The rest the sent bone rotations are relative to: the avatar file's own
    /// (`"file_rest"`, the VMC protocol's default) or the normalized rig (`"normalized"`).
    pub vmc_out_bones: BoneSpace,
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
            vmc_out: "127.0.0.1:39539".into(),
            vmc_out_enabled: false,
            vmc_out_bones: BoneSpace::FileRest,
            auto_blink: true,
            gifts: GiftSettings::default(),
            stream: StreamSettings::default(),
            api: ApiConfig::default(),
            sim_rate_hz: 120.0,
            feedback: FeedbackSettings::default(),
        }
    }
}
