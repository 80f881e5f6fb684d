//! The summary numbers of one tracking run, computed from its per-step samples.

use glam::Vec3;

/// One physics step of a tracking run (sweep time `t`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HandSample {
    /// Seconds from the sweep's start.
    pub t: f64,
    /// Simulated right wrist, world, m.
    pub hand_sim: Vec3,
    /// Reference right wrist (FK of the IK's solved pose), world, m.
    pub hand_ref: Vec3,
}

impl HandSample {
    /// d(t) = |hand_sim − hand_ref|, m.
    pub fn error(&self) -> f64 {
        f64::from((self.hand_sim - self.hand_ref).length())
    }
}

/// The motion the summary refers to: when the target moves and in which direction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotionWindow {
    /// The target leaves its start point, s.
    pub move_start_s: f64,
    /// The target reaches its stop point, s.
    pub move_stop_s: f64,
    /// Unit direction of the motion.
    pub direction: Vec3,
}

/// d(t) below which the hand counts as settled, m.
pub const SETTLED_M: f64 = 0.005;
/// Shifts searched for the lag, s (negative = the simulation leads).
const LAG_SEARCH_S: (f64, f64) = (-0.05, 0.15);
/// Resolution of the lag search, s.
const LAG_STEP_S: f64 = 0.0005;

/// Largest d(t), m.
pub fn peak_error(samples: &[HandSample]) -> f64 {
    samples.iter().map(HandSample::error).fold(0.0, f64::max)
}

/// Mean d(t) over the constant-speed part, m.
pub fn moving_error(samples: &[HandSample], window: &MotionWindow) -> f64 {
    let moving: Vec<f64> = samples
        .iter()
        .filter(|s| s.t >= window.move_start_s && s.t <= window.move_stop_s)
        .map(HandSample::error)
        .collect();
    if moving.is_empty() {
        0.0
    } else {
        moving.iter().sum::<f64>() / moving.len() as f64
    }
}

/// Largest distance of the simulated hand past the (reference) stop point along the motion
/// direction once the target has stopped, m (0 if it never passes it).
pub fn overshoot(samples: &[HandSample], window: &MotionWindow) -> f64 {
    samples
        .iter()
        .filter(|s| s.t >= window.move_stop_s)
        .map(|s| f64::from((s.hand_sim - s.hand_ref).dot(window.direction)))
        .fold(0.0, f64::max)
}

/// Seconds after the target stops until d(t) stays below [`SETTLED_M`]; `None` if it is
/// still above at the end of the recording.
pub fn settle_time(samples: &[HandSample], window: &MotionWindow) -> Option<f64> {
    let after: Vec<&HandSample> = samples
        .iter()
        .filter(|s| s.t >= window.move_stop_s)
        .collect();
    match after.iter().rposition(|s| s.error() >= SETTLED_M) {
        None => Some(0.0),
        Some(last) => after
            .get(last + 1)
            .map(|s| (s.t - window.move_stop_s).max(0.0)),
    }
}

/// The time shift τ minimising the mean squared distance between the simulated hand at t
/// and the reference at t − τ over the moving part (positive = the simulation lags), s.
pub fn lag(samples: &[HandSample], window: &MotionWindow) -> f64 {
    let (Some(first), Some(second)) = (samples.first(), samples.get(1)) else {
        return 0.0;
    };
    let dt = second.t - first.t;
    if !(dt.is_finite() && dt > 0.0) {
        return 0.0;
    }
    // The reference at any time, by linear interpolation of the uniform samples.
    let reference_at = |t: f64| {
        let x = ((t - first.t) / dt).clamp(0.0, (samples.len() - 1) as f64);
        let i = (x.floor() as usize).min(samples.len() - 1);
        let j = (i + 1).min(samples.len() - 1);
        let w = (x - i as f64) as f32;
        samples[i].hand_ref.lerp(samples[j].hand_ref, w)
    };
    let moving: Vec<&HandSample> = samples
        .iter()
        .filter(|s| s.t >= window.move_start_s && s.t <= window.move_stop_s)
        .collect();
    if moving.is_empty() {
        return 0.0;
    }
    let cost = |tau: f64| {
        moving
            .iter()
            .map(|s| f64::from((s.hand_sim - reference_at(s.t - tau)).length_squared()))
            .sum::<f64>()
    };
    let n = ((LAG_SEARCH_S.1 - LAG_SEARCH_S.0) / LAG_STEP_S).round() as usize;
    let mut best = (f64::INFINITY, 0.0_f64);
    for k in 0..=n {
        let tau = LAG_SEARCH_S.0 + k as f64 * LAG_STEP_S;
        let c = cost(tau);
        // Ties go to the smaller |τ|.
        if c < best.0 - 1e-15 || ((c - best.0).abs() <= 1e-15 && tau.abs() < best.1.abs()) {
            best = (c, tau);
        }
    }
    best.1
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A reference moving at 5 m/s along +X from t = 0.5 to 0.7 s and a simulated hand
    /// that follows it `delay` seconds late.
    fn delayed(delay: f64, wobble_after: f32) -> (Vec<HandSample>, MotionWindow) {
        let reference = |t: f64| Vec3::X * (5.0 * (t.clamp(0.5, 0.7) - 0.5)) as f32;
        let samples = (0..=240)
            .map(|k| {
                let t = k as f64 / 240.0;
                let mut hand_sim = reference(t - delay);
                if t > 0.7 && t < 0.75 {
                    hand_sim.x += wobble_after;
                }
                HandSample {
                    t,
                    hand_sim,
                    hand_ref: reference(t),
                }
            })
            .collect();
        let window = MotionWindow {
            move_start_s: 0.5,
            move_stop_s: 0.7,
            direction: Vec3::X,
        };
        (samples, window)
    }

    #[test]
    fn a_pure_delay_is_found_as_lag_and_gives_the_expected_errors() {
        let (samples, window) = delayed(0.02, 0.0);
        assert!((lag(&samples, &window) - 0.02).abs() < 1e-3);
        // 5 m/s × 20 ms = 10 cm behind while moving.
        assert!((peak_error(&samples) - 0.1).abs() < 1e-3);
        assert!(moving_error(&samples, &window) > 0.08);
        // It never passes the stop point, and is back 20 ms after the stop.
        assert!(overshoot(&samples, &window) < 1e-6);
        let settle = settle_time(&samples, &window).unwrap();
        assert!((settle - 0.02).abs() < 0.005, "{settle}");
    }

    #[test]
    fn overshoot_and_settling_see_a_wobble_past_the_stop() {
        let (samples, window) = delayed(0.0, 0.03);
        assert_eq!(lag(&samples, &window), 0.0);
        assert!((overshoot(&samples, &window) - 0.03).abs() < 1e-6);
        let settle = settle_time(&samples, &window).unwrap();
        assert!((settle - 0.05).abs() < 0.005, "{settle}");
        let (mut samples, window) = delayed(0.0, 0.0);
        let last = samples.len() - 1;
        samples[last].hand_sim.y += 0.01;
        assert_eq!(settle_time(&samples, &window), None);
    }
}
