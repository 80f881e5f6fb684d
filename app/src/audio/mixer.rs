//! The mixer: hit sounds started by the UI side, summed into the output buffer by the audio
//! callback. Pure (no device), so a test can read the exact samples of a known hit.

use std::sync::Arc;

/// A mono sound at the mixer's sample rate, samples in −1..=1.
#[derive(Clone, Debug, PartialEq)]
pub struct Sound {
    /// The samples.
    pub samples: Arc<[f32]>,
}

/// Voices playing at once; past it the quietest gives way, so a flood of gifts never costs
/// more than this per output sample.
pub const MAX_VOICES: usize = 24;

#[derive(Clone, Debug)]
struct Voice {
    samples: Arc<[f32]>,
    at: usize,
    gain_left: f32,
    gain_right: f32,
}

/// Sums voices into interleaved output frames.
#[derive(Debug)]
pub struct Mixer {
    rate_hz: u32,
    volume: f32,
    voices: Vec<Voice>,
}

impl Mixer {
    /// A mixer producing `rate_hz` frames per second at master `volume` (0..=1).
    pub fn new(rate_hz: u32, volume: f32) -> Self {
        Mixer {
            rate_hz,
            volume: clamp_unit(volume),
            voices: Vec::with_capacity(MAX_VOICES),
        }
    }

    /// The output rate.
    pub fn rate_hz(&self) -> u32 {
        self.rate_hz
    }

    /// Sets the master volume (0..=1); applies to voices already playing.
    pub fn set_volume(&mut self, volume: f32) {
        self.volume = clamp_unit(volume);
    }

    /// How many voices are playing.
    pub fn playing(&self) -> usize {
        self.voices.len()
    }

    /// Starts `sound` at `gain` (0..=1) and `pan` (−1 left .. 1 right, equal power).
    pub fn play(&mut self, sound: &Sound, gain: f32, pan: f32) {
        let gain = clamp_unit(gain);
        if gain <= 0.0 || sound.samples.is_empty() {
            return;
        }
        let pan = if pan.is_finite() {
            pan.clamp(-1.0, 1.0)
        } else {
            0.0
        };
        let angle = (pan + 1.0) * std::f32::consts::FRAC_PI_4;
        let voice = Voice {
            samples: Arc::clone(&sound.samples),
            at: 0,
            gain_left: gain * angle.cos(),
            gain_right: gain * angle.sin(),
        };
        if self.voices.len() >= MAX_VOICES {
            let quietest = self
                .voices
                .iter()
                .enumerate()
                .min_by(|a, b| {
                    let loud = |v: &Voice| v.gain_left + v.gain_right;
                    loud(a.1).total_cmp(&loud(b.1))
                })
                .map(|(i, _)| i);
            if let Some(i) = quietest {
                self.voices.swap_remove(i);
            }
        }
        self.voices.push(voice);
    }

    /// Fills `out` (interleaved, `channels` per frame) with the sum of the voices, soft-
    /// limited so many loud hits together do not wrap around.
    pub fn mix(&mut self, out: &mut [f32], channels: usize) {
        out.fill(0.0);
        let channels = channels.max(1);
        for voice in &mut self.voices {
            for frame in out.chunks_exact_mut(channels) {
                let Some(&s) = voice.samples.get(voice.at) else {
                    break;
                };
                voice.at += 1;
                if channels == 1 {
                    frame[0] += s * 0.5 * (voice.gain_left + voice.gain_right);
                } else {
                    frame[0] += s * voice.gain_left;
                    frame[1] += s * voice.gain_right;
                }
            }
        }
        self.voices.retain(|v| v.at < v.samples.len());
        for sample in out.iter_mut() {
            *sample = soft_limit(*sample * self.volume);
        }
    }
}

fn clamp_unit(v: f32) -> f32 {
    if v.is_finite() {
        v.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

/// Linear below 0.8, then a smooth knee towards ±1 (never past it).
fn soft_limit(x: f32) -> f32 {
    const KNEE: f32 = 0.8;
    let a = x.abs();
    if a <= KNEE {
        x
    } else {
        let over = (a - KNEE) / (1.0 - KNEE);
        (KNEE + (1.0 - KNEE) * over.tanh()).copysign(x)
    }
}

/// The gain of a hit of `impulse` N·s: silent below [`QUIET_IMPULSE`], full at
/// [`FULL_IMPULSE`], in between by the square root (perceived loudness grows slower than
/// the impulse).
pub fn gain_for_impulse(impulse: f32) -> f32 {
    if !impulse.is_finite() || impulse < QUIET_IMPULSE {
        return 0.0;
    }
    ((impulse - QUIET_IMPULSE) / (FULL_IMPULSE - QUIET_IMPULSE))
        .clamp(0.0, 1.0)
        .sqrt()
        .max(0.05)
}

/// Impulses below this (N·s) make no sound: resting contact, grazes.
pub const QUIET_IMPULSE: f32 = 0.02;
/// An impulse this large (N·s) or more plays at full gain (a 1 kg box at about 5 m/s).
pub const FULL_IMPULSE: f32 = 5.0;

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp() -> Sound {
        Sound {
            samples: (1..=8).map(|i| i as f32 / 10.0).collect::<Vec<_>>().into(),
        }
    }

    #[test]
    fn a_known_hit_lands_in_the_output_buffer_exactly() {
        let mut mixer = Mixer::new(48_000, 1.0);
        mixer.play(&ramp(), 0.5, 0.0);
        let mut out = [9.0_f32; 12];
        mixer.mix(&mut out, 2);
        let centre = 0.5 * std::f32::consts::FRAC_1_SQRT_2;
        for frame in 0..6 {
            let expected = (frame + 1) as f32 / 10.0 * centre;
            assert!((out[2 * frame] - expected).abs() < 1e-6, "{out:?}");
            assert!((out[2 * frame + 1] - expected).abs() < 1e-6);
        }
        // The rest of the sound follows in the next buffer, then silence.
        let mut next = [9.0_f32; 8];
        mixer.mix(&mut next, 2);
        assert!((next[0] - 0.7 * centre).abs() < 1e-6);
        assert!((next[2] - 0.8 * centre).abs() < 1e-6);
        assert_eq!(&next[4..], &[0.0; 4]);
        assert_eq!(mixer.playing(), 0);
    }

    #[test]
    fn pan_and_volume_shape_the_channels() {
        let mut mixer = Mixer::new(48_000, 0.5);
        mixer.play(&ramp(), 1.0, -1.0);
        let mut out = [0.0_f32; 4];
        mixer.mix(&mut out, 2);
        assert!(
            (out[0] - 0.1 * 0.5).abs() < 1e-6 && out[1].abs() < 1e-6,
            "{out:?}"
        );
        mixer.set_volume(0.0);
        mixer.mix(&mut out, 2);
        assert_eq!(out, [0.0; 4]);
    }

    #[test]
    fn many_loud_hits_stay_within_full_scale_and_voices_are_capped() {
        let loud = Sound {
            samples: vec![1.0; 64].into(),
        };
        let mut mixer = Mixer::new(48_000, 1.0);
        for _ in 0..100 {
            mixer.play(&loud, 1.0, 0.0);
        }
        assert_eq!(mixer.playing(), MAX_VOICES);
        let mut out = [0.0_f32; 32];
        mixer.mix(&mut out, 2);
        assert!(out.iter().all(|s| s.abs() <= 1.0 && *s > 0.9), "{out:?}");
    }

    #[test]
    fn impulse_sets_the_gain() {
        assert_eq!(gain_for_impulse(0.0), 0.0);
        assert_eq!(gain_for_impulse(f32::NAN), 0.0);
        assert_eq!(gain_for_impulse(50.0), 1.0);
        let soft = gain_for_impulse(0.5);
        let hard = gain_for_impulse(2.0);
        assert!(0.0 < soft && soft < hard && hard < 1.0, "{soft} {hard}");
    }
}
