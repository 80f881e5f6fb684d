//! Oculus Rift tracker reports (layout after OpenHMD's
//! drv_oculus_rift). Byte 0 is the report ID.
//!
//! - DK2 / CV1: report `0x0B` (11), 64 bytes, up to 2 samples, timestamp in µs.
//! - DK1: report `0x01`, 62 bytes, up to 3 samples, timestamp in ms.
//!
//! Each sample is accel then gyro, each 8 bytes packing three signed 21-bit values,
//! scaled ×1e-4 to m/s² and rad/s. Not stated in the references, assumed: samples within one
//! report are 1 ms apart starting at the report's timestamp; little-endian fields.

use glam::Vec3;

use super::HidDecodeError;
use super::filter::ImuSample;

/// Oculus VR's USB vendor ID.
pub const OCULUS_VID: u16 = 0x2833;
/// Rift DK1 product ID.
pub const RIFT_DK1_PID: u16 = 0x0001;
/// Rift DK2 product ID.
pub const RIFT_DK2_PID: u16 = 0x0021;
/// Rift CV1 product ID (interface 0 is the headset).
pub const RIFT_CV1_PID: u16 = 0x0031;

const DK1_ID: u8 = 0x01;
const DK2_ID: u8 = 0x0B;
const DK1_LEN: usize = 62;
const DK2_LEN: usize = 64;
const SCALE: f32 = 1e-4;

/// One decoded Rift tracker report.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RiftReport {
    /// The samples present (≤ 2 for DK2/CV1, ≤ 3 for DK1), ticks in µs.
    pub samples: Vec<ImuSample>,
    /// Raw temperature field.
    pub temperature: i16,
    /// Magnetometer, raw counts.
    pub magnetometer: [i16; 3],
    /// Running sample count (DK2/CV1; DK1 reports the last command ID here).
    pub sample_count: u16,
}

/// Unpacks three signed 21-bit values from 8 bytes.
pub fn unpack_21bit(b: &[u8; 8]) -> [i32; 3] {
    let b = b.map(u32::from);
    let x = (b[0] << 24) | (b[1] << 16) | ((b[2] & 0xF8) << 8);
    let y = ((b[2] & 0x07) << 29) | (b[3] << 21) | (b[4] << 13) | ((b[5] & 0xC0) << 5);
    let z = ((b[5] & 0x3F) << 26) | (b[6] << 18) | (b[7] << 10);
    // The values sit in the top 21 bits; an arithmetic shift sign-extends them.
    [x, y, z].map(|v| (v as i32) >> 11)
}

fn vector(r: &[u8], at: usize) -> Vec3 {
    let mut bytes = [0_u8; 8];
    bytes.copy_from_slice(&r[at..at + 8]);
    let [x, y, z] = unpack_21bit(&bytes);
    Vec3::new(x as f32, y as f32, z as f32) * SCALE
}

fn i16_le(r: &[u8], at: usize) -> i16 {
    i16::from_le_bytes([r[at], r[at + 1]])
}

fn samples(r: &[u8], first: usize, count: usize, tick0_us: u32) -> Vec<ImuSample> {
    (0..count)
        .map(|i| {
            let at = first + 16 * i;
            ImuSample {
                tick: tick0_us.wrapping_add(1000 * i as u32),
                accel: vector(r, at),
                gyro: vector(r, at + 8),
            }
        })
        .collect()
}

/// Decodes one tracker report of a DK1, DK2 or CV1.
pub fn decode_rift(report: &[u8]) -> Result<RiftReport, HidDecodeError> {
    let id = *report.first().ok_or(HidDecodeError::Empty)?;
    match id {
        DK2_ID => {
            HidDecodeError::need(report, DK2_LEN)?;
            let count = usize::from(report[3]).min(2);
            let timestamp = u32::from_le_bytes([report[8], report[9], report[10], report[11]]);
            Ok(RiftReport {
                samples: samples(report, 12, count, timestamp),
                temperature: i16_le(report, 6),
                magnetometer: [i16_le(report, 44), i16_le(report, 46), i16_le(report, 48)],
                sample_count: u16::from_le_bytes([report[4], report[5]]),
            })
        }
        DK1_ID => {
            HidDecodeError::need(report, DK1_LEN)?;
            let count = usize::from(report[1]).min(3);
            let timestamp_ms = u16::from_le_bytes([report[2], report[3]]);
            Ok(RiftReport {
                samples: samples(report, 8, count, u32::from(timestamp_ms) * 1000),
                temperature: i16_le(report, 6),
                magnetometer: [i16_le(report, 56), i16_le(report, 58), i16_le(report, 60)],
                sample_count: u16::from_le_bytes([report[4], report[5]]),
            })
        }
        other => Err(HidDecodeError::UnknownReport(other)),
    }
}

#[cfg(test)]
pub(crate) mod fixtures {
    /// Packs three 21-bit values (the inverse of `unpack_21bit`).
    pub fn pack_21bit(v: [i32; 3]) -> [u8; 8] {
        let [x, y, z] = v.map(|v| (v as u32) & 0x1F_FFFF);
        let bits: u64 = (u64::from(x) << 43) | (u64::from(y) << 22) | (u64::from(z) << 1);
        bits.to_be_bytes()
    }

    /// A DK2 report with two samples: accel (0, 9.81, 0) m/s², gyro (0, −0.5, 0.25) rad/s.
    pub fn dk2(timestamp_us: u32) -> Vec<u8> {
        let mut r = vec![0_u8; 64];
        r[0] = 0x0B;
        r[3] = 2;
        r[4..6].copy_from_slice(&77_u16.to_le_bytes());
        r[6..8].copy_from_slice(&2500_i16.to_le_bytes());
        r[8..12].copy_from_slice(&timestamp_us.to_le_bytes());
        for at in [12, 28] {
            r[at..at + 8].copy_from_slice(&pack_21bit([0, 98_100, 0]));
            r[at + 8..at + 16].copy_from_slice(&pack_21bit([0, -5000, 2500]));
        }
        r[44..46].copy_from_slice(&(-300_i16).to_le_bytes());
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #[test]
        fn packing_round_trips(x in -(1 << 20)..(1 << 20), y in -(1 << 20)..(1 << 20), z in -(1 << 20)..(1 << 20)) {
            prop_assert_eq!(unpack_21bit(&fixtures::pack_21bit([x, y, z])), [x, y, z]);
        }
    }

    #[test]
    fn known_bytes_unpack_to_the_documented_formula() {
        // x takes the top 21 bits: 0x000008 in b2's top bits = 1; all-ones y = −1.
        let bytes = [0x00, 0x00, 0x0F, 0xFF, 0xFF, 0xC0, 0x00, 0x00];
        assert_eq!(unpack_21bit(&bytes), [1, -1, 0]);
    }

    #[test]
    fn dk2_report_decodes() {
        let r = decode_rift(&fixtures::dk2(5_000)).expect("decodes");
        assert_eq!(r.samples.len(), 2);
        assert_eq!(r.samples[1].tick, 6_000);
        assert!((r.samples[0].accel - Vec3::new(0.0, 9.81, 0.0)).length() < 1e-4);
        assert!((r.samples[0].gyro - Vec3::new(0.0, -0.5, 0.25)).length() < 1e-5);
        assert_eq!(
            (r.temperature, r.sample_count, r.magnetometer[0]),
            (2500, 77, -300)
        );
    }

    #[test]
    fn dk1_report_decodes_three_samples_with_ms_timestamps() {
        let mut r = vec![0_u8; 62];
        r[0] = 0x01;
        r[1] = 5; // more than fit: capped at 3
        r[2..4].copy_from_slice(&40_u16.to_le_bytes());
        r[40..48].copy_from_slice(&fixtures::pack_21bit([10_000, 0, 0]));
        let d = decode_rift(&r).expect("decodes");
        assert_eq!(d.samples.len(), 3);
        assert_eq!(d.samples[0].tick, 40_000);
        assert!((d.samples[2].accel.x - 1.0).abs() < 1e-6);
    }

    #[test]
    fn short_and_unknown_reports_are_errors() {
        assert_eq!(decode_rift(&[]), Err(HidDecodeError::Empty));
        let dk2 = fixtures::dk2(0);
        assert_eq!(
            decode_rift(&dk2[..50]),
            Err(HidDecodeError::Short {
                expected: 64,
                got: 50
            })
        );
        assert_eq!(
            decode_rift(&[0x0C; 64]),
            Err(HidDecodeError::UnknownReport(0x0C))
        );
        let mut garbage = dk2.clone();
        garbage[3] = 255; // absurd sample count: capped, no panic
        assert_eq!(decode_rift(&garbage).expect("decodes").samples.len(), 2);
    }
}
