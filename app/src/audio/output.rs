//! The sound device: a cpal output stream on the default device whose callback runs the
//! [`Mixer`]. No device, or one that refuses every format we offer, means silence and one
//! warning; the app runs the same.

use std::sync::{Arc, Mutex};

use cpal::traits::{DeviceTrait as _, HostTrait as _, StreamTrait as _};

use super::mixer::Mixer;
use crate::sync::MutexExt as _;

/// Why there is no sound output.
#[derive(Debug, thiserror::Error)]
pub enum AudioOutError {
    /// No sound card and no sound server.
    #[error("no audio output device (no sound card, no sound server)")]
    NoSoundSystem,
    /// The host has no default output device.
    #[error("no audio output device")]
    NoDevice,
    /// The device offers no output format.
    #[error("the audio device offers no output format: {0}")]
    NoFormat(cpal::Error),
    /// The device's sample format is not one we mix to.
    #[error("audio sample format {0:?} is not supported")]
    SampleFormat(cpal::SampleFormat),
    /// The stream could not be built.
    #[error("cannot open the audio stream: {0}")]
    Open(cpal::Error),
    /// The stream could not be started.
    #[error("cannot start the audio stream: {0}")]
    Start(cpal::Error),
}

/// A playing output stream (dropping it stops the sound).
pub struct AudioOut {
    _stream: cpal::Stream,
    /// Frames per second of the device.
    pub rate_hz: u32,
}

/// Whether ALSA has a card, or a sound server (PulseAudio, PipeWire) has a socket that
/// ALSA's default device could reach.
#[cfg(target_os = "linux")]
fn linux_may_have_sound() -> bool {
    let cards = std::fs::read_to_string("/proc/asound/cards")
        .is_ok_and(|text| !text.contains("no soundcards"));
    let runtime = std::env::var_os("XDG_RUNTIME_DIR").map(std::path::PathBuf::from);
    let server = std::env::var_os("PULSE_SERVER").is_some()
        || runtime.is_some_and(|dir| {
            dir.join("pulse/native").exists() || dir.join("pipewire-0").exists()
        });
    cards || server
}

impl std::fmt::Debug for AudioOut {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("AudioOut")
            .field("rate_hz", &self.rate_hz)
            .finish_non_exhaustive()
    }
}

impl AudioOut {
    /// Opens the default output device. `mixer` is made at the device's rate by `make`.
    pub fn open(
        make: impl FnOnce(u32) -> Arc<Mutex<Mixer>>,
    ) -> Result<(AudioOut, Arc<Mutex<Mixer>>), AudioOutError> {
        #[cfg(target_os = "linux")]
        if !linux_may_have_sound() {
            // Opening ALSA's default device here would only make libasound print its own
            // errors to stderr; say it once, ourselves.
            return Err(AudioOutError::NoSoundSystem);
        }
        let host = cpal::default_host();
        let device = host
            .default_output_device()
            .ok_or(AudioOutError::NoDevice)?;
        let supported = device
            .default_output_config()
            .map_err(AudioOutError::NoFormat)?;
        let config: cpal::StreamConfig = supported.config();
        let rate_hz = config.sample_rate;
        let channels = usize::from(config.channels);
        let mixer = make(rate_hz);
        let shared = Arc::clone(&mixer);
        let on_error = |e| tracing::warn!("audio stream: {e}");
        let stream = match supported.sample_format() {
            cpal::SampleFormat::F32 => device.build_output_stream(
                config,
                move |out: &mut [f32], _| {
                    shared.lock_unpoisoned().mix(out, channels);
                },
                on_error,
                None,
            ),
            cpal::SampleFormat::I16 => {
                let mut scratch = Vec::new();
                device.build_output_stream(
                    config,
                    move |out: &mut [i16], _| {
                        scratch.resize(out.len(), 0.0);
                        shared.lock_unpoisoned().mix(&mut scratch, channels);
                        for (o, s) in out.iter_mut().zip(&scratch) {
                            *o = (s * f32::from(i16::MAX)) as i16;
                        }
                    },
                    on_error,
                    None,
                )
            }
            other => return Err(AudioOutError::SampleFormat(other)),
        }
        .map_err(AudioOutError::Open)?;
        stream.play().map_err(AudioOutError::Start)?;
        Ok((
            AudioOut {
                _stream: stream,
                rate_hz,
            },
            mixer,
        ))
    }
}
