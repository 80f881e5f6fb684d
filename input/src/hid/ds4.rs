//! DualShock 4 input reports (layout after Linux `hid-sony` / `hid-playstation` and SDL's PS4
//! driver). Byte 0 of every buffer is the report ID.
//!
//! - USB `0x01`, 64 bytes: common struct at byte 1 (L2 = buf\[8\], R2 = buf\[9\], gyro at 13).
//! - Bluetooth full `0x11`, 78 bytes: common struct at byte 3 (L2 = buf\[10\]), CRC-32 at the end.
//! - Bluetooth minimal `0x01`, 10 bytes: sticks, 3 button bytes, L2 = buf\[8\], R2 = buf\[9\].
//!
//! Not stated by the public layouts, so assumed and marked: the DS4 Bluetooth CRC uses the
//! same seed (0xA1) and placement as the DualSense's (the references state it for the
//! DualSense only).

use super::HidDecodeError;
use super::gamepad::{
    ACCEL_MS2_PER_LSB, GYRO_RAD_PER_LSB, PadButtons, PadReportKind, PadState, SonyLayout,
    decode_sony_report, stick, trigger, vec3_i16,
};

/// Sony's USB vendor ID.
pub const SONY_VID: u16 = 0x054C;
/// DualShock 4 product IDs: v1, v2, wireless adapter.
pub const DS4_PIDS: [u16; 3] = [0x05C4, 0x09CC, 0x0BA0];

/// Decodes one DualShock 4 input report (Bluetooth full report `0x11`, common struct at
/// byte 3).
pub fn decode_ds4(report: &[u8]) -> Result<PadState, HidDecodeError> {
    decode_sony_report(
        report,
        &SonyLayout {
            bluetooth_full_id: 0x11,
            bluetooth_full_base: 3,
            decode_full,
        },
    )
}

/// The common struct at `base` (lengths checked by the caller).
fn decode_full(r: &[u8], base: usize, kind: PadReportKind) -> PadState {
    PadState {
        kind,
        left_stick: [stick(r[base]), stick(r[base + 1])],
        right_stick: [stick(r[base + 2]), stick(r[base + 3])],
        buttons: PadButtons::from_bytes(r[base + 4], r[base + 5], r[base + 6] & 0x03),
        l2: trigger(r[base + 7]),
        r2: trigger(r[base + 8]),
        sensor_timestamp: Some(u32::from(u16::from_le_bytes([r[base + 9], r[base + 10]]))),
        gyro: vec3_i16(r, base + 12, GYRO_RAD_PER_LSB),
        accel: vec3_i16(r, base + 18, ACCEL_MS2_PER_LSB),
    }
}

#[cfg(test)]
pub(crate) mod fixtures {
    use crate::hid::gamepad::crc32;

    /// A USB report: L2 half pulled, R2 full, cross + L1 held, gyro x = +160 LSB (10 °/s).
    pub fn usb() -> Vec<u8> {
        let mut r = vec![0_u8; 64];
        r[0] = 0x01;
        r[1..5].copy_from_slice(&[128, 128, 255, 0]);
        r[5] = 0x08 | 0x20; // hat centred, cross
        r[6] = 0x01 | 0x04 | 0x08; // L1, L2 and R2 digital
        r[7] = 0x01; // PS
        r[8] = 128;
        r[9] = 255;
        r[10..12].copy_from_slice(&1234_u16.to_le_bytes());
        r[13..15].copy_from_slice(&160_i16.to_le_bytes());
        r[23..25].copy_from_slice(&8192_i16.to_le_bytes()); // accel z = 1 g (accel xyz at 19..25)
        r
    }

    /// The same state as a Bluetooth 0x11 report with a valid CRC.
    pub fn bluetooth() -> Vec<u8> {
        let usb = usb();
        let mut r = vec![0_u8; 78];
        r[0] = 0x11;
        r[1] = 0xC0;
        r[3..3 + 63].copy_from_slice(&usb[1..64]);
        let crc = crc32(std::iter::once(0xA1).chain(r[..74].iter().copied()));
        r[74..78].copy_from_slice(&crc.to_le_bytes());
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_state(s: &PadState) {
        assert!((s.l2 - 128.0 / 255.0).abs() < 1e-6);
        assert_eq!(s.r2, 1.0);
        assert!(s.buttons.cross && s.buttons.l1 && s.buttons.l2 && s.buttons.ps);
        assert!(!s.buttons.circle && !s.buttons.dpad_up);
        assert_eq!(s.right_stick, [1.0, -1.0]);
        let gyro = s.gyro.expect("gyro");
        assert!((gyro.x - 10.0_f32.to_radians()).abs() < 1e-5, "{gyro}");
        assert!((s.accel.expect("accel").z - 9.80665).abs() < 1e-4);
        assert_eq!(s.sensor_timestamp, Some(1234));
    }

    #[test]
    fn usb_and_bluetooth_reports_decode_alike() {
        let usb = decode_ds4(&fixtures::usb()).expect("usb");
        assert_eq!(usb.kind, PadReportKind::Usb);
        check_state(&usb);
        let bt = decode_ds4(&fixtures::bluetooth()).expect("bt");
        assert_eq!(bt.kind, PadReportKind::BluetoothFull);
        check_state(&bt);
    }

    #[test]
    fn minimal_bluetooth_report_has_triggers_but_no_imu() {
        let r = [0x01, 128, 128, 128, 128, 0x08 | 0x40, 0x02, 0x00, 51, 204];
        let s = decode_ds4(&r).expect("minimal");
        assert_eq!(s.kind, PadReportKind::BluetoothMinimal);
        assert!((s.l2 - 0.2).abs() < 1e-6 && (s.r2 - 0.8).abs() < 1e-6);
        assert!(s.buttons.circle && s.buttons.r1);
        assert_eq!(s.gyro, None);
    }

    #[test]
    fn short_corrupted_and_unknown_reports_are_errors() {
        assert_eq!(decode_ds4(&[]), Err(HidDecodeError::Empty));
        assert!(matches!(
            decode_ds4(&[0x01, 1, 2]),
            Err(HidDecodeError::Short {
                expected: 10,
                got: 3
            })
        ));
        let bt = fixtures::bluetooth();
        assert!(matches!(
            decode_ds4(&bt[..40]),
            Err(HidDecodeError::Short { expected: 78, .. })
        ));
        let mut flipped = bt.clone();
        flipped[10] ^= 0x40; // L2 changed in transit
        assert_eq!(decode_ds4(&flipped), Err(HidDecodeError::BadChecksum));
        assert_eq!(
            decode_ds4(&[0x05; 32]),
            Err(HidDecodeError::UnknownReport(0x05))
        );
    }
}
