//! DualSense / DualSense Edge input reports (layout after Linux `hid-playstation`). Byte 0
//! of every buffer is the report ID.
//!
//! - USB `0x01`, 64 bytes: common struct at byte 1 (L2 = buf\[5\], R2 = buf\[6\]).
//! - Bluetooth full `0x31`, 78 bytes: common struct at byte 2 (L2 = buf\[6\]), CRC-32 at the end.
//! - Bluetooth simple `0x01`, 10 bytes: sticks, 3 button bytes, L2 = buf\[8\], R2 = buf\[9\].
//!
//! Assumed, as the public references do not spell it out: the simple report's three button
//! bytes use the DualShock 4 arrangement (hat + face, shoulders, PS/touchpad), as SDL treats
//! it.

use super::HidDecodeError;
use super::gamepad::{
    ACCEL_MS2_PER_LSB, GYRO_RAD_PER_LSB, PadButtons, PadReportKind, PadState, SonyLayout,
    decode_sony_report, stick, trigger, vec3_i16,
};

/// DualSense product IDs: DualSense, DualSense Edge (vendor [`super::ds4::SONY_VID`]).
pub const DUALSENSE_PIDS: [u16; 2] = [0x0CE6, 0x0DF2];

/// Decodes one DualSense input report (Bluetooth full report `0x31`, common struct at
/// byte 2).
pub fn decode_dualsense(report: &[u8]) -> Result<PadState, HidDecodeError> {
    decode_sony_report(
        report,
        &SonyLayout {
            bluetooth_full_id: 0x31,
            bluetooth_full_base: 2,
            decode_full,
        },
    )
}

/// The common struct at `base`: LX LY RX RY L2 R2 seq buttons[4] reserved[4] gyro accel ts.
fn decode_full(r: &[u8], base: usize, kind: PadReportKind) -> PadState {
    PadState {
        kind,
        left_stick: [stick(r[base]), stick(r[base + 1])],
        right_stick: [stick(r[base + 2]), stick(r[base + 3])],
        l2: trigger(r[base + 4]),
        r2: trigger(r[base + 5]),
        buttons: PadButtons::from_bytes(r[base + 7], r[base + 8], r[base + 9] & 0x07),
        gyro: vec3_i16(r, base + 15, GYRO_RAD_PER_LSB),
        accel: vec3_i16(r, base + 21, ACCEL_MS2_PER_LSB),
        sensor_timestamp: Some(u32::from_le_bytes([
            r[base + 27],
            r[base + 28],
            r[base + 29],
            r[base + 30],
        ])),
    }
}

#[cfg(test)]
pub(crate) mod fixtures {
    use crate::hid::gamepad::crc32;

    /// Common struct: L2 = 0.2, R2 = 0.6, triangle + R1 + mute, gyro y = −320 LSB (−20 °/s).
    fn common() -> [u8; 63] {
        let mut c = [0_u8; 63];
        c[0..4].copy_from_slice(&[0, 255, 128, 128]);
        c[4] = 51;
        c[5] = 153;
        c[6] = 7; // seq
        c[7] = 0x08 | 0x80; // hat centred, triangle
        c[8] = 0x02; // R1
        c[9] = 0x04; // mute
        c[17..19].copy_from_slice(&(-320_i16).to_le_bytes());
        c[25..27].copy_from_slice(&(-8192_i16).to_le_bytes()); // accel z = −1 g
        c[27..31].copy_from_slice(&0xDEAD_BEEF_u32.to_le_bytes());
        c
    }

    /// USB report 0x01.
    pub fn usb() -> Vec<u8> {
        let mut r = vec![0x01];
        r.extend_from_slice(&common());
        r
    }

    /// Bluetooth report 0x31 with a valid CRC.
    pub fn bluetooth() -> Vec<u8> {
        let mut r = vec![0_u8; 78];
        r[0] = 0x31;
        r[1] = 0x10;
        r[2..2 + 63].copy_from_slice(&common()[..63]);
        let crc = crc32(std::iter::once(0xA1).chain(r[..74].iter().copied()));
        r[74..78].copy_from_slice(&crc.to_le_bytes());
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check(s: &PadState) {
        assert!((s.l2 - 0.2).abs() < 1e-6 && (s.r2 - 0.6).abs() < 1e-6);
        assert!(s.buttons.triangle && s.buttons.r1 && s.buttons.mute && !s.buttons.cross);
        assert_eq!(s.left_stick[0], -1.0);
        assert!((s.gyro.expect("gyro").y + 20.0_f32.to_radians()).abs() < 1e-5);
        assert!((s.accel.expect("accel").z + 9.80665).abs() < 1e-4);
        assert_eq!(s.sensor_timestamp, Some(0xDEAD_BEEF));
    }

    #[test]
    fn usb_and_bluetooth_decode_alike() {
        let usb = fixtures::usb();
        // The raw indices the public layout gives: USB L2 = buf[5], R2 = buf[6].
        assert_eq!((usb[5], usb[6]), (51, 153));
        check(&decode_dualsense(&usb).expect("usb"));
        let bt = fixtures::bluetooth();
        assert_eq!((bt[6], bt[7]), (51, 153), "BT L2 = buf[6], R2 = buf[7]");
        let s = decode_dualsense(&bt).expect("bt");
        assert_eq!(s.kind, PadReportKind::BluetoothFull);
        check(&s);
    }

    #[test]
    fn simple_bluetooth_report() {
        let s = decode_dualsense(&[0x01, 128, 128, 128, 128, 0x08, 0x00, 0x01, 255, 0])
            .expect("simple");
        assert_eq!((s.l2, s.r2), (1.0, 0.0));
        assert!(s.buttons.ps);
    }

    #[test]
    fn short_corrupted_and_unknown_reports_are_errors() {
        assert_eq!(decode_dualsense(&[]), Err(HidDecodeError::Empty));
        assert!(matches!(
            decode_dualsense(&[0x01; 9]),
            Err(HidDecodeError::Short { .. })
        ));
        let mut bt = fixtures::bluetooth();
        assert!(matches!(
            decode_dualsense(&bt[..77]),
            Err(HidDecodeError::Short {
                expected: 78,
                got: 77
            })
        ));
        bt[76] ^= 1; // CRC byte damaged
        assert_eq!(decode_dualsense(&bt), Err(HidDecodeError::BadChecksum));
        assert_eq!(
            decode_dualsense(&[0x11; 78]),
            Err(HidDecodeError::UnknownReport(0x11))
        );
    }
}
