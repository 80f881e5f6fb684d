//! Hit sounds: one impact sound per gift item (a built-in one per shape that pliant
//! synthesizes, or the user's WAV/OGG file), as loud as the hit's impulse, through the
//! default sound device ([`output`], cpal). Without a device pliant runs silently and says
//! so once.

pub mod mixer;
pub mod output;
pub mod sounds;

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex};

pub use mixer::{Mixer, Sound, gain_for_impulse};
pub use output::{AudioOut, AudioOutError};

use crate::api::GiftItem;
use crate::sync::MutexExt as _;

/// The sounds of hits, and the device they play on.
#[derive(Debug)]
pub struct HitSounds {
    out: Option<AudioOut>,
    mixer: Arc<Mutex<Mixer>>,
    /// Sounds by item id and the file they came from (`None`: built in).
    cache: HashMap<String, (Option<PathBuf>, Sound)>,
}

/// A user's hit sound that did not load; the built-in one plays instead.
#[derive(Debug, thiserror::Error)]
#[error("hit sound for {item}: {source}; using the built-in one")]
pub struct SoundFallback {
    /// The item's id.
    pub item: String,
    /// Why the file did not load.
    pub source: sounds::SoundError,
}

impl HitSounds {
    /// Opens the default sound device at `volume` (0..=1). Without one, the sounds are
    /// silent: a warning is logged once, here.
    pub fn start(volume: f32) -> HitSounds {
        match AudioOut::open(|rate| Arc::new(Mutex::new(Mixer::new(rate, volume)))) {
            Ok((out, mixer)) => {
                tracing::info!(
                    "hit sounds on the default audio device at {} Hz",
                    out.rate_hz
                );
                HitSounds {
                    out: Some(out),
                    mixer,
                    cache: HashMap::new(),
                }
            }
            Err(e) => {
                tracing::warn!("{e}: hit sounds are off");
                HitSounds::silent(volume)
            }
        }
    }

    /// Hit sounds with no device (tests, or after [`HitSounds::start`] found none): the
    /// mixer runs, nothing drains it.
    pub fn silent(volume: f32) -> HitSounds {
        HitSounds {
            out: None,
            mixer: Arc::new(Mutex::new(Mixer::new(48_000, volume))),
            cache: HashMap::new(),
        }
    }

    /// Whether a device plays the sounds.
    pub fn has_device(&self) -> bool {
        self.out.is_some()
    }

    /// The mixer (tests mix from it directly).
    pub fn mixer(&self) -> &Arc<Mutex<Mixer>> {
        &self.mixer
    }

    /// Sets the master volume.
    pub fn set_volume(&self, volume: f32) {
        self.lock().set_volume(volume);
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Mixer> {
        self.mixer.lock_unpoisoned()
    }

    /// Plays `item`'s sound for a hit of `impulse` N·s at `pan` (−1 left .. 1 right).
    /// `file` is the user's sound for the item, if any; one that does not decode falls back
    /// to the built-in sound (the error is returned once, when the file is first tried).
    pub fn play_hit(
        &mut self,
        item: &GiftItem,
        file: Option<&Path>,
        impulse: f32,
        pan: f32,
    ) -> Result<(), SoundFallback> {
        let gain = gain_for_impulse(impulse);
        if gain <= 0.0 {
            return Ok(());
        }
        let mut error = None;
        let fresh = self
            .cache
            .get(&item.id)
            .is_none_or(|(from, _)| from.as_deref() != file);
        if fresh {
            let rate = self.lock().rate_hz();
            let sound = match file.map(|f| sounds::load(f, rate)) {
                Some(Ok(sound)) => sound,
                Some(Err(source)) => {
                    error = Some(SoundFallback {
                        item: item.id.clone(),
                        source,
                    });
                    sounds::builtin(item.shape, rate)
                }
                None => sounds::builtin(item.shape, rate),
            };
            self.cache
                .insert(item.id.clone(), (file.map(Path::to_owned), sound));
        }
        if let Some((_, sound)) = self.cache.get(&item.id) {
            let sound = sound.clone();
            self.lock().play(&sound, gain, pan);
        }
        error.map_or(Ok(()), Err)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::GiftCatalogue;

    #[test]
    fn a_hit_plays_the_items_sound_as_loud_as_its_impulse() {
        let catalogue = GiftCatalogue::builtin().expect("built-in items");
        let item = (**catalogue.find_item("box").expect("a box")).clone();
        let mut soft = HitSounds::silent(1.0);
        soft.play_hit(&item, None, 0.5, 0.0).expect("plays");
        let mut hard = HitSounds::silent(1.0);
        hard.play_hit(&item, None, 4.0, 0.0).expect("plays");
        let peak = |s: &HitSounds| {
            let mut out = vec![0.0_f32; 2 * 4096];
            s.lock().mix(&mut out, 2);
            out.iter().fold(0.0_f32, |m, v| m.max(v.abs()))
        };
        let (p_soft, p_hard) = (peak(&soft), peak(&hard));
        assert!(p_soft > 0.01 && p_hard > 1.5 * p_soft, "{p_soft} {p_hard}");
        // A graze makes no sound.
        let mut graze = HitSounds::silent(1.0);
        graze.play_hit(&item, None, 0.001, 0.0).expect("nothing");
        assert_eq!(graze.lock().playing(), 0);
    }

    #[test]
    fn a_broken_user_file_falls_back_to_the_builtin_sound() {
        let catalogue = GiftCatalogue::builtin().expect("built-in items");
        let item = (**catalogue.find_item("ball").expect("a ball")).clone();
        let mut sounds = HitSounds::silent(1.0);
        let missing = Path::new("/nonexistent/boing.ogg");
        let first = sounds.play_hit(&item, Some(missing), 2.0, 0.0);
        assert!(first.is_err_and(|e| e.to_string().contains("boing.ogg")));
        assert!(
            sounds.play_hit(&item, Some(missing), 2.0, 0.0).is_ok(),
            "said once"
        );
        assert_eq!(sounds.lock().playing(), 2);
    }
}
