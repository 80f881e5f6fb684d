//! Hit sounds: the built-in ones, which pliant synthesizes at start (nothing to license),
//! and the user's WAV or OGG Vorbis files, decoded, mixed down to mono and resampled to the
//! output rate once, when chosen.

use std::path::Path;
use std::sync::Arc;

use super::mixer::Sound;
use crate::api::GiftShape;

/// Why a sound file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum SoundError {
    /// The file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Not a WAV or OGG file we can decode.
    #[error("{path}: {reason}")]
    Decode {
        /// The file.
        path: String,
        /// What the decoder said.
        reason: DecodeError,
    },
}

/// Why a sound file's bytes did not decode.
#[derive(Debug, thiserror::Error)]
pub enum DecodeError {
    /// The WAV decoder's reason.
    #[error("{0}")]
    Wav(#[from] hound::Error),
    /// The OGG Vorbis decoder's reason.
    #[error("{0}")]
    Ogg(#[from] lewton::VorbisError),
    /// Neither a WAV nor an OGG header.
    #[error("not a WAV or OGG Vorbis file")]
    UnknownFormat,
    /// The file decoded to nothing.
    #[error("no samples")]
    Empty,
}

/// Longest user sound kept, seconds (a hit, not a song).
pub const MAX_SOUND_S: f32 = 4.0;

/// The built-in sound of an item shape at `rate_hz`.
pub fn builtin(shape: GiftShape, rate_hz: u32) -> Sound {
    let rate = rate_hz.max(8_000) as f32;
    let mut noise = Noise(0x9E37_79B9);
    let samples: Vec<f32> = match shape {
        // A cardboard thud: a falling low tone and a short noise burst.
        GiftShape::Box | GiftShape::PngBox => synth(rate, 0.18, |t| {
            let tone = sweep(t, 150.0, 60.0, 0.18) * (-t / 0.05).exp();
            let burst = noise.next() * (-t / 0.012).exp() * 0.5;
            0.8 * tone + burst
        }),
        // A rubber ball: a bright tone that bends up a little.
        GiftShape::Ball => synth(rate, 0.25, |t| {
            sweep(t, 320.0, 420.0, 0.25) * (-t / 0.07).exp() * 0.8
        }),
        // A plushie: a soft, dull puff.
        GiftShape::Plushie => {
            let mut low = 0.0_f32;
            synth(rate, 0.12, |t| {
                low += 0.08 * (noise.next() - low);
                3.0 * low * (-t / 0.03).exp()
            })
        }
        // The ten-ton weight: a deep clang with inharmonic partials that ring.
        GiftShape::Weight => synth(rate, 0.9, |t| {
            let tau = std::f32::consts::TAU;
            let partials = [(55.0, 0.6, 0.35), (138.0, 0.3, 0.25), (347.0, 0.2, 0.12)];
            let ring: f32 = partials
                .iter()
                .map(|(f, a, d)| a * (tau * f * t).sin() * (-t / d).exp())
                .sum();
            ring + noise.next() * (-t / 0.01).exp() * 0.4
        }),
    };
    Sound {
        samples: samples.into(),
    }
}

fn synth(rate: f32, seconds: f32, mut f: impl FnMut(f32) -> f32) -> Vec<f32> {
    let n = (rate * seconds) as usize;
    let fade = (rate * 0.005) as usize;
    (0..n)
        .map(|i| {
            // A 5 ms fade-out so the end never clicks.
            let tail = ((n - i) as f32 / fade.max(1) as f32).min(1.0);
            (f(i as f32 / rate) * tail).clamp(-1.0, 1.0)
        })
        .collect()
}

/// A sine whose frequency moves linearly from `f0` to `f1` over `span` seconds.
fn sweep(t: f32, f0: f32, f1: f32, span: f32) -> f32 {
    let phase = f0 * t + 0.5 * (f1 - f0) / span * t * t;
    (std::f32::consts::TAU * phase).sin()
}

/// xorshift32 white noise in −1..1: deterministic, so the built-in sounds are too.
struct Noise(u32);

impl Noise {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 17;
        self.0 ^= self.0 << 5;
        self.0 as f32 / u32::MAX as f32 * 2.0 - 1.0
    }
}

/// Decodes a `.wav` or `.ogg` file to a [`Sound`] at `rate_hz`.
pub fn load(path: &Path, rate_hz: u32) -> Result<Sound, SoundError> {
    let name = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| SoundError::Io {
        path: name.clone(),
        source,
    })?;
    let decode = |reason: DecodeError| SoundError::Decode {
        path: name.clone(),
        reason,
    };
    let (mono, source_rate) = if bytes.starts_with(b"OggS") {
        decode_ogg(&bytes).map_err(decode)?
    } else if bytes.starts_with(b"RIFF") {
        decode_wav(&bytes).map_err(decode)?
    } else {
        return Err(decode(DecodeError::UnknownFormat));
    };
    if mono.is_empty() {
        return Err(decode(DecodeError::Empty));
    }
    let mut samples = resample(&mono, source_rate, rate_hz);
    samples.truncate((MAX_SOUND_S * rate_hz as f32) as usize);
    Ok(Sound {
        samples: Arc::from(samples),
    })
}

fn decode_wav(bytes: &[u8]) -> Result<(Vec<f32>, u32), DecodeError> {
    let reader = hound::WavReader::new(std::io::Cursor::new(bytes))?;
    let spec = reader.spec();
    let channels = usize::from(spec.channels.max(1));
    let limit = (MAX_SOUND_S * spec.sample_rate as f32) as usize * channels;
    let interleaved: Vec<f32> = match spec.sample_format {
        hound::SampleFormat::Float => reader
            .into_samples::<f32>()
            .take(limit)
            .collect::<Result<_, _>>()?,
        hound::SampleFormat::Int => {
            let scale = 1.0 / (1_i64 << (spec.bits_per_sample.clamp(1, 32) - 1)) as f32;
            reader
                .into_samples::<i32>()
                .take(limit)
                .map(|s| s.map(|s| s as f32 * scale))
                .collect::<Result<_, _>>()?
        }
    };
    Ok((to_mono(&interleaved, channels), spec.sample_rate))
}

fn decode_ogg(bytes: &[u8]) -> Result<(Vec<f32>, u32), DecodeError> {
    let mut reader = lewton::inside_ogg::OggStreamReader::new(std::io::Cursor::new(bytes))?;
    let rate = reader.ident_hdr.audio_sample_rate;
    let channels = usize::from(reader.ident_hdr.audio_channels.max(1));
    let limit = (MAX_SOUND_S * rate as f32) as usize * channels;
    let mut interleaved = Vec::new();
    while interleaved.len() < limit {
        match reader.read_dec_packet_itl() {
            Ok(Some(packet)) => {
                interleaved.extend(packet.iter().map(|&s| f32::from(s) / 32_768.0));
            }
            Ok(None) => break,
            Err(e) => return Err(e.into()),
        }
    }
    interleaved.truncate(limit);
    Ok((to_mono(&interleaved, channels), rate))
}

fn to_mono(interleaved: &[f32], channels: usize) -> Vec<f32> {
    interleaved
        .chunks(channels)
        .map(|frame| frame.iter().sum::<f32>() / frame.len() as f32)
        .collect()
}

/// Linear-interpolation resampling: enough for short percussive sounds.
fn resample(samples: &[f32], from_hz: u32, to_hz: u32) -> Vec<f32> {
    if from_hz == to_hz || from_hz == 0 || samples.len() < 2 {
        return samples.to_vec();
    }
    let step = from_hz as f64 / to_hz as f64;
    let n = ((samples.len() - 1) as f64 / step) as usize + 1;
    (0..n)
        .map(|i| {
            let x = i as f64 * step;
            let k = x as usize;
            let frac = (x - k as f64) as f32;
            let a = samples[k];
            let b = samples.get(k + 1).copied().unwrap_or(a);
            a + (b - a) * frac
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_sounds_are_short_bounded_and_not_silent() {
        for shape in [
            GiftShape::Box,
            GiftShape::Ball,
            GiftShape::Plushie,
            GiftShape::Weight,
        ] {
            let sound = builtin(shape, 48_000);
            assert!(
                !sound.samples.is_empty() && sound.samples.len() < 48_000,
                "{shape:?}"
            );
            assert!(sound.samples.iter().all(|s| s.abs() <= 1.0));
            let peak = sound.samples.iter().fold(0.0_f32, |m, s| m.max(s.abs()));
            assert!(peak > 0.2, "{shape:?} peak {peak}");
            assert!(sound.samples.last().is_some_and(|s| s.abs() < 0.05));
        }
        assert_eq!(
            builtin(GiftShape::Ball, 48_000),
            builtin(GiftShape::Ball, 48_000)
        );
    }

    #[test]
    fn a_user_wav_is_decoded_to_mono_at_the_output_rate() {
        let dir = std::env::temp_dir().join(format!("pliant-sound-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("hit.wav");
        let spec = hound::WavSpec {
            channels: 2,
            sample_rate: 24_000,
            bits_per_sample: 16,
            sample_format: hound::SampleFormat::Int,
        };
        let mut writer = hound::WavWriter::create(&path, spec).expect("creates");
        for i in 0..2400 {
            let v = if i % 2 == 0 { 16_384 } else { 0 };
            writer.write_sample(v as i16).expect("left");
            writer.write_sample(v as i16).expect("right");
        }
        writer.finalize().expect("finalizes");
        let sound = load(&path, 48_000).expect("decodes");
        // 0.1 s at 24 kHz becomes about 0.1 s at 48 kHz.
        assert!(
            (sound.samples.len() as i64 - 4799).abs() <= 1,
            "{}",
            sound.samples.len()
        );
        assert!((sound.samples[0] - 0.5).abs() < 1e-3);
        assert!((sound.samples[1] - 0.25).abs() < 1e-3, "interpolated");
        std::fs::write(dir.join("junk.wav"), b"RIFF....nope").expect("writes");
        assert!(matches!(
            load(&dir.join("junk.wav"), 48_000),
            Err(SoundError::Decode { .. })
        ));
        assert!(matches!(
            load(&dir.join("missing.ogg"), 48_000),
            Err(SoundError::Io { .. })
        ));
        let _ = std::fs::remove_dir_all(&dir);
    }
}
