//! End-to-end latency: from a tracking sample's arrival (its source-clock timestamp) to the
//! frame that shows it. Whoever draws a frame (the control window, the stream window)
//! reports the age of the newest sample in it; the sim thread smooths the reports and
//! publishes them. With nothing drawing (headless), the sim reports sample → step instead.

use std::sync::atomic::{AtomicU32, AtomicU64, Ordering};

/// Reports from the drawing side; lock-free.
#[derive(Debug, Default)]
pub struct LatencyProbe {
    latest_ms_bits: AtomicU32,
    reported_at_ms: AtomicU64,
}

impl LatencyProbe {
    /// Records that a frame drawn at source time `drawn_at_s` shows a sample that arrived at
    /// `sample_at_s` (both on the runtime's [`pliant_input::SourceClock`]).
    pub fn report(&self, sample_at_s: f64, drawn_at_s: f64) {
        let latency_ms = ((drawn_at_s - sample_at_s) * 1000.0) as f32;
        if latency_ms.is_finite() && latency_ms >= 0.0 {
            self.latest_ms_bits
                .store(latency_ms.to_bits(), Ordering::Relaxed);
            self.reported_at_ms
                .store((drawn_at_s * 1000.0).max(0.0) as u64, Ordering::Relaxed);
        }
    }

    /// The newest frame latency if a frame was drawn within `fresh_s` of `now_s`.
    pub fn frame_latency_ms(&self, now_s: f64, fresh_s: f64) -> Option<f32> {
        let at_ms = self.reported_at_ms.load(Ordering::Relaxed);
        if at_ms == 0 || now_s * 1000.0 - at_ms as f64 > fresh_s * 1000.0 {
            return None;
        }
        Some(f32::from_bits(self.latest_ms_bits.load(Ordering::Relaxed)))
    }
}

/// An exponential moving average over about `n` samples.
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct Smoothed {
    value: Option<f32>,
}

impl Smoothed {
    /// Adds a sample and returns the average.
    pub(crate) fn add(&mut self, sample: f32, n: f32) -> f32 {
        let k = 1.0 / n.max(1.0);
        let next = match self.value {
            Some(v) if sample.is_finite() => v + k * (sample - v),
            Some(v) => v,
            None if sample.is_finite() => sample,
            None => 0.0,
        };
        self.value = Some(next);
        next
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reports_go_stale_and_averages_follow() {
        let probe = LatencyProbe::default();
        assert_eq!(probe.frame_latency_ms(1.0, 0.5), None);
        probe.report(10.0, 10.02);
        let ms = probe.frame_latency_ms(10.1, 0.5).expect("fresh");
        assert!((ms - 20.0).abs() < 0.01);
        assert_eq!(probe.frame_latency_ms(11.0, 0.5), None, "stale");
        let mut s = Smoothed::default();
        assert_eq!(s.add(10.0, 4.0), 10.0);
        assert!((s.add(20.0, 4.0) - 12.5).abs() < 1e-6);
        assert!((s.add(f32::NAN, 4.0) - 12.5).abs() < 1e-6);
    }
}
