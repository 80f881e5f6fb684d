//! What a hit does outside the picture: a sound for the viewers, rumble for the performer
//! whose avatar was hit (on their DualShock 4 / DualSense, left or right motor by the side
//! of the body that was hit) and the control window's contact indicator. Driven from the
//! hit events the runtime already publishes; polled once per UI frame.

use std::path::PathBuf;
use std::time::{Duration, Instant};

use pliant_avatar::{HumanoidBone, Side};
use pliant_input::hid::{Motors, PadRumble, open_rumble};
use tokio::sync::broadcast;

use crate::api::{HitEvent, SharedCatalogue};
use crate::audio::{HitSounds, gain_for_impulse};
use crate::runtime::Snapshot;
use crate::settings::{FeedbackSettings, SourceSetting};
use crate::sync::RwLockExt as _;

/// How fast rumble and the indicator fade after a hit (time constant, seconds).
pub const FADE_S: f32 = 0.15;
/// A pad that could not be opened is tried again after this long.
const RETRY: Duration = Duration::from_secs(5);

/// Per performer slot: what their avatar feels right now.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Contact {
    /// Left and right intensity, 0..=1, fading.
    pub motors: Motors,
    /// The last bone hit.
    pub bone: Option<HumanoidBone>,
}

impl Contact {
    /// The stronger side, for the indicator.
    pub fn level(&self) -> f32 {
        self.motors.left.max(self.motors.right)
    }

    fn add_hit(&mut self, bone: HumanoidBone, gain: f32) {
        let (left, right) = match bone.side() {
            Side::Left => (gain, 0.3 * gain),
            Side::Right => (0.3 * gain, gain),
            _ => (gain, gain),
        };
        self.motors.left = self.motors.left.max(left).min(1.0);
        self.motors.right = self.motors.right.max(right).min(1.0);
        self.bone = Some(bone);
    }

    fn fade(&mut self, dt_s: f32) {
        let k = (-dt_s.max(0.0) / FADE_S).exp();
        for m in [&mut self.motors.left, &mut self.motors.right] {
            *m *= k;
            if *m < 0.01 {
                *m = 0.0;
            }
        }
    }
}

/// One slot's open pad.
struct Pad {
    path: String,
    rumble: PadRumble,
}

/// Sounds, rumble and contact levels from the hit events.
pub struct HitFeedback {
    hits: broadcast::Receiver<HitEvent>,
    sounds: Option<HitSounds>,
    pads: [Option<Pad>; 2],
    failed: [Option<(String, Instant)>; 2],
    contact: [Contact; 2],
    last_poll: Instant,
    started: Instant,
}

impl std::fmt::Debug for HitFeedback {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("HitFeedback")
            .field("contact", &self.contact)
            .finish_non_exhaustive()
    }
}

impl HitFeedback {
    /// Listens to `hits`; the sound device opens on the first poll with sounds on.
    pub fn new(hits: broadcast::Receiver<HitEvent>) -> Self {
        HitFeedback {
            hits,
            sounds: None,
            pads: [None, None],
            failed: [None, None],
            contact: [Contact::default(); 2],
            last_poll: Instant::now(),
            started: Instant::now(),
        }
    }

    /// Uses `sounds` instead of opening the default device (tests).
    pub fn with_sounds(mut self, sounds: HitSounds) -> Self {
        self.sounds = Some(sounds);
        self
    }

    /// The contact of a slot, for the indicator.
    pub fn contact(&self, slot: usize) -> Contact {
        self.contact.get(slot).copied().unwrap_or_default()
    }

    /// The hit sounds, once opened.
    pub fn sounds(&self) -> Option<&HitSounds> {
        self.sounds.as_ref()
    }

    /// Handles the hits since the last call; returns messages for the user (a sound file
    /// that does not decode, a pad that cannot be opened), each said once.
    pub fn poll(
        &mut self,
        settings: &FeedbackSettings,
        sources: [Option<&SourceSetting>; 2],
        snapshot: Option<&Snapshot>,
        catalogue: &SharedCatalogue,
    ) -> Vec<String> {
        let mut messages = Vec::new();
        let now = Instant::now();
        let dt = now.duration_since(self.last_poll).as_secs_f32();
        self.last_poll = now;
        for c in &mut self.contact {
            c.fade(dt);
        }
        if settings.sounds && self.sounds.is_none() {
            self.sounds = Some(HitSounds::start(settings.volume));
        }
        if let Some(sounds) = &self.sounds {
            sounds.set_volume(if settings.sounds {
                settings.volume
            } else {
                0.0
            });
        }
        loop {
            let hit = match self.hits.try_recv() {
                Ok(hit) => hit,
                Err(broadcast::error::TryRecvError::Lagged(_)) => continue,
                Err(_) => break,
            };
            let gain = gain_for_impulse(hit.impulse);
            if let Some(slot) = slot_of(snapshot, &hit.avatar) {
                self.contact[slot].add_hit(hit.bone, gain);
            }
            if settings.sounds
                && let Some(sounds) = &mut self.sounds
            {
                let item = catalogue
                    .read_unpoisoned()
                    .find_item(&hit.item)
                    .map(|i| (**i).clone());
                if let Some(item) = item {
                    let file = settings.item_sounds.get(&item.id).map(PathBuf::as_path);
                    let pan = match hit.bone.side() {
                        Side::Left => 0.4,
                        Side::Right => -0.4,
                        _ => 0.0,
                    };
                    if let Err(e) = sounds.play_hit(&item, file, hit.impulse, pan) {
                        tracing::warn!("{e}");
                        messages.push(e.to_string());
                    }
                }
            }
        }
        let t = self.started.elapsed().as_secs_f64();
        for (slot, source) in sources.iter().enumerate() {
            let path = match source {
                Some(SourceSetting::Hid { path, .. }) if settings.rumble => Some(path.as_str()),
                _ => None,
            };
            if let Some(m) = self.drive_pad(slot, path, settings.rumble_strength, t, now) {
                messages.push(m);
            }
        }
        messages
    }

    /// Opens, drives or closes slot `slot`'s pad; returns a message when it cannot.
    fn drive_pad(
        &mut self,
        slot: usize,
        path: Option<&str>,
        strength: f32,
        t: f64,
        now: Instant,
    ) -> Option<String> {
        let Some(path) = path else {
            // Off, or not a pad any more: dropping the pad stops its motors.
            self.pads[slot] = None;
            return None;
        };
        if self.pads[slot].as_ref().is_some_and(|p| p.path != path) {
            self.pads[slot] = None;
        }
        let mut message = None;
        if self.pads[slot].is_none() {
            let retry = self.failed[slot]
                .as_ref()
                .is_none_or(|(p, at)| p != path || now.duration_since(*at) >= RETRY);
            if retry {
                match open_rumble(path) {
                    Ok(Some(rumble)) => {
                        self.failed[slot] = None;
                        self.pads[slot] = Some(Pad {
                            path: path.to_owned(),
                            rumble,
                        });
                    }
                    Ok(None) => self.failed[slot] = Some((path.to_owned(), now)),
                    Err(e) => {
                        if self.failed[slot].as_ref().is_none_or(|(p, _)| p != path) {
                            let text = format!("rumble on {path}: {e}");
                            tracing::warn!("{text}");
                            message = Some(text);
                        }
                        self.failed[slot] = Some((path.to_owned(), now));
                    }
                }
            }
        }
        if let Some(pad) = &mut self.pads[slot] {
            let c = self.contact[slot].motors;
            let s = strength.clamp(0.0, 1.0);
            let motors = Motors {
                left: c.left * s,
                right: c.right * s,
            };
            if let Err(e) = pad.rumble.set(motors, t) {
                tracing::warn!("rumble on {}: {e}", pad.path);
                self.pads[slot] = None;
                self.failed[slot] = Some((path.to_owned(), now));
            }
        }
        message
    }
}

/// The performer slot whose (non-twin) avatar has this name.
fn slot_of(snapshot: Option<&Snapshot>, avatar: &str) -> Option<usize> {
    snapshot?
        .avatars
        .iter()
        .find(|a| !a.twin && a.name == avatar)
        .map(|a| a.slot)
        .filter(|s| *s < 2)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_hit_on_the_left_drives_the_left_motor_and_fades() {
        let mut c = Contact::default();
        c.add_hit(HumanoidBone::LeftUpperArm, 0.8);
        assert!((c.motors.left - 0.8).abs() < 1e-6);
        assert!(c.motors.right < c.motors.left);
        c.add_hit(HumanoidBone::Head, 0.5);
        assert!(
            (c.motors.right - 0.5).abs() < 1e-6,
            "centre hits drive both"
        );
        c.fade(FADE_S);
        assert!((c.motors.left - 0.8 * (-1.0_f32).exp()).abs() < 1e-4);
        c.fade(2.0);
        assert_eq!(c.level(), 0.0);
    }
}
