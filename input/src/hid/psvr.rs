//! PlayStation VR sensor reports (interface 4, 64 bytes, no report ID; layout after
//! OpenHMD's drv_psvr).
//!
//! Each report carries two IMU samples about 500 µs apart. Axes are remapped as OpenHMD
//! does (accel x = s\[1\], y = s\[0\], z = −s\[2\]; gyro the same) and scaled to m/s² and rad/s.
//! Not stated in the references, assumed: multi-byte fields are little-endian (as the other Sony
//! devices), and the tick counter is a 1 MHz count that wraps at 24 bits.

use glam::Vec3;

use super::HidDecodeError;
use super::filter::ImuSample;

/// PS VR processor unit product ID (vendor Sony 0x054C).
pub const PSVR_PID: u16 = 0x09AF;
/// The HID interface carrying sensor reports.
pub const PSVR_SENSOR_INTERFACE: i32 = 4;
/// Tick counter width (1 MHz, 24-bit rollover).
pub const PSVR_TICK_BITS: u32 = 24;

const REPORT_LEN: usize = 64;
const ACCEL_SCALE: f32 = 9.81 / 16384.0;
const GYRO_SCALE: f32 = 0.00105;

/// One decoded PS VR sensor report.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PsvrReport {
    /// Headset buttons (0x02 volume up, 0x04 volume down, 0x08 mute).
    pub buttons: u8,
    /// Volume.
    pub volume: u16,
    /// Headset state byte.
    pub state: u8,
    /// The two IMU samples (tick in µs, remapped and scaled).
    pub samples: [ImuSample; 2],
    /// Proximity sensor (~150 off … 1023 worn).
    pub proximity: u16,
    /// Report sequence number.
    pub sequence: u8,
}

impl PsvrReport {
    /// Whether the headset is being worn (proximity above the midpoint).
    pub fn is_worn(&self) -> bool {
        self.proximity > 600
    }
}

fn u16_le(r: &[u8], at: usize) -> u16 {
    u16::from_le_bytes([r[at], r[at + 1]])
}

fn i16_le(r: &[u8], at: usize) -> f32 {
    f32::from(i16::from_le_bytes([r[at], r[at + 1]]))
}

fn sample(r: &[u8], tick_at: usize) -> ImuSample {
    let raw = |at: usize| [i16_le(r, at), i16_le(r, at + 2), i16_le(r, at + 4)];
    let remap = |s: [f32; 3], scale: f32| Vec3::new(s[1], s[0], -s[2]) * scale;
    ImuSample {
        tick: u32::from_le_bytes([r[tick_at], r[tick_at + 1], r[tick_at + 2], r[tick_at + 3]]),
        gyro: remap(raw(tick_at + 4), GYRO_SCALE),
        accel: remap(raw(tick_at + 10), ACCEL_SCALE),
    }
}

/// Decodes one sensor report.
pub fn decode_psvr(report: &[u8]) -> Result<PsvrReport, HidDecodeError> {
    if report.is_empty() {
        return Err(HidDecodeError::Empty);
    }
    HidDecodeError::need(report, REPORT_LEN)?;
    Ok(PsvrReport {
        buttons: report[0],
        volume: u16_le(report, 2),
        state: report[5],
        samples: [sample(report, 16), sample(report, 32)],
        proximity: u16_le(report, 55),
        sequence: report[63],
    })
}

#[cfg(test)]
pub(crate) mod fixtures {
    /// Resting level: device reads +1 g on its sensor y axis (raw s\[0\] = 16384 after the
    /// remap y = s\[0\]), turning at raw gyro s\[1\] = 1000 (→ x = 1.05 rad/s); worn.
    pub fn level_turning(tick: u32, sequence: u8) -> Vec<u8> {
        let mut r = vec![0_u8; 64];
        r[0] = 0x08;
        for (slot, t) in [(16, tick), (32, tick.wrapping_add(500))] {
            r[slot..slot + 4].copy_from_slice(&t.to_le_bytes());
            r[slot + 6..slot + 8].copy_from_slice(&1000_i16.to_le_bytes()); // gyro s[1]
            r[slot + 10..slot + 12].copy_from_slice(&16384_i16.to_le_bytes()); // accel s[0]
        }
        r[55..57].copy_from_slice(&1000_u16.to_le_bytes());
        r[63] = sequence;
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_decodes_with_remap_and_scale() {
        let r = decode_psvr(&fixtures::level_turning(100, 9)).expect("decodes");
        assert_eq!(r.buttons, 0x08);
        assert_eq!(r.sequence, 9);
        assert!(r.is_worn());
        assert_eq!(r.samples[0].tick, 100);
        assert_eq!(r.samples[1].tick, 600);
        let s = r.samples[1];
        assert!(
            (s.gyro - Vec3::new(1.05, 0.0, 0.0)).length() < 1e-5,
            "{}",
            s.gyro
        );
        assert!(
            (s.accel - Vec3::new(0.0, 9.81, 0.0)).length() < 1e-4,
            "{}",
            s.accel
        );
    }

    #[test]
    fn short_reports_are_errors() {
        assert_eq!(decode_psvr(&[]), Err(HidDecodeError::Empty));
        let full = fixtures::level_turning(0, 0);
        assert_eq!(
            decode_psvr(&full[..63]),
            Err(HidDecodeError::Short {
                expected: 64,
                got: 63
            })
        );
    }
}
