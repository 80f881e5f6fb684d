//! A complementary filter for head orientation from a gyro and an accelerometer: integrate
//! the gyro, then pull the tilt a little toward gravity each step. Yaw drifts (no
//! magnetometer or camera); [`ComplementaryFilter::recentre`] zeroes it.

use glam::{Quat, Vec3};

/// One IMU sample in the device's frame.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ImuSample {
    /// Device tick in µs (wraps; see the device module for its width).
    pub tick: u32,
    /// Angular velocity, rad/s.
    pub gyro: Vec3,
    /// Specific force, m/s² (reads +g along "up" at rest).
    pub accel: Vec3,
}

const GRAVITY: f32 = 9.80665;

/// Orientation estimate `world_from_device`; world +Y is up.
#[derive(Clone, Debug, PartialEq)]
pub struct ComplementaryFilter {
    orientation: Quat,
    /// Fraction of the tilt error corrected per second (default 2: about a 0.5 s time
    /// constant, slow enough to ignore head accelerations, fast enough to cancel drift).
    pub tilt_gain_per_s: f32,
    /// Tick counter width in bits (24 for PS VR, 32 for Rift).
    pub tick_bits: u32,
    last_tick: Option<u32>,
}

impl ComplementaryFilter {
    /// A filter starting at the identity orientation.
    pub fn new(tick_bits: u32) -> Self {
        Self {
            orientation: Quat::IDENTITY,
            tilt_gain_per_s: 2.0,
            tick_bits: tick_bits.clamp(1, 32),
            last_tick: None,
        }
    }

    /// The current estimate.
    pub fn orientation(&self) -> Quat {
        self.orientation
    }

    /// Removes the current yaw (about world +Y), keeping pitch and roll.
    pub fn recentre(&mut self) {
        let forward = self.orientation * Vec3::Z;
        let yaw = forward.x.atan2(forward.z);
        if yaw.is_finite() {
            self.orientation = (Quat::from_rotation_y(-yaw) * self.orientation).normalize();
        }
    }

    /// Feeds a sample; the time step comes from the tick difference (the first sample only
    /// sets the reference). Steps over 0.1 s (gaps, resets) are skipped for integration.
    pub fn update_sample(&mut self, sample: &ImuSample) {
        let Some(last) = self.last_tick.replace(sample.tick) else {
            self.correct_tilt(sample.accel, 0.0);
            return;
        };
        let mask = if self.tick_bits >= 32 {
            u32::MAX
        } else {
            (1_u32 << self.tick_bits) - 1
        };
        let dt = f64::from(sample.tick.wrapping_sub(last) & mask) * 1e-6;
        if dt > 0.1 {
            return;
        }
        self.update(sample.gyro, sample.accel, dt as f32);
    }

    /// One step with an explicit `dt` (s). Non-finite input is ignored.
    pub fn update(&mut self, gyro: Vec3, accel: Vec3, dt: f32) {
        if !(gyro.is_finite() && accel.is_finite() && dt.is_finite() && dt >= 0.0) {
            return;
        }
        let angle = gyro.length() * dt;
        if angle > 0.0 {
            // Body-frame rates: apply on the right.
            self.orientation =
                (self.orientation * Quat::from_axis_angle(gyro / gyro.length(), angle)).normalize();
        }
        self.correct_tilt(accel, dt);
    }

    /// Rotates a fraction of the way from the measured "up" to world +Y. With `dt = 0`
    /// (first sample) it snaps fully, so the filter starts level.
    fn correct_tilt(&mut self, accel: Vec3, dt: f32) {
        let magnitude = accel.length();
        // Only trust the accelerometer when it mostly measures gravity.
        if !(0.8 * GRAVITY..1.2 * GRAVITY).contains(&magnitude) {
            return;
        }
        let up_measured = self.orientation * (accel / magnitude);
        let error = Quat::from_rotation_arc(up_measured, Vec3::Y);
        let fraction = if dt == 0.0 {
            1.0
        } else {
            (self.tilt_gain_per_s * dt).clamp(0.0, 1.0)
        };
        let step = Quat::IDENTITY.slerp(error, fraction);
        self.orientation = (step * self.orientation).normalize();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gyro_integrates_to_the_expected_angle() {
        let mut f = ComplementaryFilter::new(32);
        f.tilt_gain_per_s = 0.0;
        // 1 rad/s about +Y for 1 s in 1 ms steps; gravity along +Y never fights a yaw.
        for i in 0..=1000_u32 {
            f.update_sample(&ImuSample {
                tick: i * 1000,
                gyro: Vec3::Y,
                accel: Vec3::Y * GRAVITY,
            });
        }
        let expected = Quat::from_rotation_y(1.0);
        assert!(f.orientation().angle_between(expected) < 1e-3);
        f.recentre();
        assert!(f.orientation().angle_between(Quat::IDENTITY) < 1e-4);
    }

    #[test]
    fn tilt_converges_to_gravity_and_drift_is_cancelled() {
        let mut f = ComplementaryFilter::new(24);
        // Device pitched 30° forward: gravity appears rotated in the device frame.
        let truth = Quat::from_rotation_x(0.5);
        let accel = truth.inverse() * Vec3::Y * GRAVITY;
        // A biased gyro (0.05 rad/s about X) would drift the pitch without correction.
        let mut tick = 0_u32;
        for _ in 0..5000 {
            tick = (tick + 1000) & 0xFF_FFFF; // wraps at 24 bits
            f.update_sample(&ImuSample {
                tick,
                gyro: Vec3::new(0.05, 0.0, 0.0),
                accel,
            });
        }
        let pitch_error = (f.orientation() * Vec3::Y).angle_between(truth * Vec3::Y);
        // Steady state: bias / gain = 0.05 / 2 = 0.025 rad.
        assert!(pitch_error < 0.035, "{pitch_error}");
    }

    #[test]
    fn garbage_input_is_ignored() {
        let mut f = ComplementaryFilter::new(32);
        f.update(Vec3::NAN, Vec3::Y, 0.01);
        f.update(Vec3::X, Vec3::Y * 1e9, 0.01);
        assert!(f.orientation().is_finite());
    }
}
