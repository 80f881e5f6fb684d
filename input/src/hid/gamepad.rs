//! The decoded state of a PlayStation-style gamepad, shared by the DualShock 4 and
//! DualSense decoders, and its mapping onto a [`TrackingFrame`].

use glam::Vec3;

use crate::frame::TrackingFrame;

/// Buttons of a PlayStation pad (DualShock 4 "Share" = DualSense "Create").
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[allow(missing_docs, reason = "the field names are the button names")]
pub struct PadButtons {
    pub square: bool,
    pub cross: bool,
    pub circle: bool,
    pub triangle: bool,
    pub l1: bool,
    pub r1: bool,
    pub l2: bool,
    pub r2: bool,
    pub share: bool,
    pub options: bool,
    pub l3: bool,
    pub r3: bool,
    pub ps: bool,
    pub touchpad: bool,
    /// DualSense only.
    pub mute: bool,
    pub dpad_up: bool,
    pub dpad_right: bool,
    pub dpad_down: bool,
    pub dpad_left: bool,
}

impl PadButtons {
    /// Decodes the three button bytes common to both pads: `face` (hat low nibble + □×○△),
    /// `shoulder` (L1 R1 L2 R2 Share Options L3 R3), `system` (PS, touchpad, mute).
    pub fn from_bytes(face: u8, shoulder: u8, system: u8) -> Self {
        // Hat: 0 = up, clockwise in eighths, 8 (or anything above 7) = centred.
        let hat = face & 0x0F;
        let (up, right, down, left) = match hat {
            0 => (true, false, false, false),
            1 => (true, true, false, false),
            2 => (false, true, false, false),
            3 => (false, true, true, false),
            4 => (false, false, true, false),
            5 => (false, false, true, true),
            6 => (false, false, false, true),
            7 => (true, false, false, true),
            _ => (false, false, false, false),
        };
        let bit = |byte: u8, mask: u8| byte & mask != 0;
        Self {
            square: bit(face, 0x10),
            cross: bit(face, 0x20),
            circle: bit(face, 0x40),
            triangle: bit(face, 0x80),
            l1: bit(shoulder, 0x01),
            r1: bit(shoulder, 0x02),
            l2: bit(shoulder, 0x04),
            r2: bit(shoulder, 0x08),
            share: bit(shoulder, 0x10),
            options: bit(shoulder, 0x20),
            l3: bit(shoulder, 0x40),
            r3: bit(shoulder, 0x80),
            ps: bit(system, 0x01),
            touchpad: bit(system, 0x02),
            mute: bit(system, 0x04),
            dpad_up: up,
            dpad_right: right,
            dpad_down: down,
            dpad_left: left,
        }
    }

    /// `(name, pressed)` for every button.
    pub fn named(&self) -> [(&'static str, bool); 19] {
        [
            ("square", self.square),
            ("cross", self.cross),
            ("circle", self.circle),
            ("triangle", self.triangle),
            ("l1", self.l1),
            ("r1", self.r1),
            ("l2", self.l2),
            ("r2", self.r2),
            ("share", self.share),
            ("options", self.options),
            ("l3", self.l3),
            ("r3", self.r3),
            ("ps", self.ps),
            ("touchpad", self.touchpad),
            ("mute", self.mute),
            ("dpad_up", self.dpad_up),
            ("dpad_right", self.dpad_right),
            ("dpad_down", self.dpad_down),
            ("dpad_left", self.dpad_left),
        ]
    }
}

/// Which report layout a state came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PadReportKind {
    /// USB full report (0x01, 64 bytes).
    Usb,
    /// Bluetooth full report (DS4 0x11 / DualSense 0x31, 78 bytes, CRC-checked).
    BluetoothFull,
    /// Bluetooth minimal report (0x01, 10 bytes: sticks, buttons, triggers; no IMU).
    BluetoothMinimal,
}

/// One decoded gamepad report.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PadState {
    /// The report layout.
    pub kind: PadReportKind,
    /// Left stick, each axis −1..1 (+X right, +Y down as the pad reports).
    pub left_stick: [f32; 2],
    /// Right stick.
    pub right_stick: [f32; 2],
    /// L2 analog, 0..1.
    pub l2: f32,
    /// R2 analog, 0..1.
    pub r2: f32,
    /// Buttons.
    pub buttons: PadButtons,
    /// Angular velocity in the pad's frame, rad/s (uncalibrated nominal scale), when the
    /// report carries the IMU.
    pub gyro: Option<Vec3>,
    /// Acceleration in the pad's frame, m/s² (nominal scale), when present.
    pub accel: Option<Vec3>,
    /// The pad's sensor timestamp in its own units, when present.
    pub sensor_timestamp: Option<u32>,
}

/// Nominal (uncalibrated) gyro scale of both pads: 1/16 °/s per LSB (SDL's default).
pub const GYRO_RAD_PER_LSB: f32 = std::f32::consts::PI / 180.0 / 16.0;
/// Nominal accelerometer scale: 1/8192 g per LSB.
pub const ACCEL_MS2_PER_LSB: f32 = 9.80665 / 8192.0;

/// A stick byte (0..255, 128 centre) as −1..1.
pub(crate) fn stick(byte: u8) -> f32 {
    ((f32::from(byte) - 128.0) / 127.0).clamp(-1.0, 1.0)
}

/// A trigger byte as 0..1.
pub(crate) fn trigger(byte: u8) -> f32 {
    f32::from(byte) / 255.0
}

/// Three little-endian i16 at `at`, scaled.
pub(crate) fn vec3_i16(bytes: &[u8], at: usize, scale: f32) -> Option<Vec3> {
    let v = |i: usize| -> Option<f32> {
        let lo = *bytes.get(at + 2 * i)?;
        let hi = *bytes.get(at + 2 * i + 1)?;
        Some(f32::from(i16::from_le_bytes([lo, hi])) * scale)
    };
    Some(Vec3::new(v(0)?, v(1)?, v(2)?))
}

/// The Bluetooth report checksum: CRC-32 (reflected, polynomial 0xEDB88320) over a seed
/// byte (0xA1 for input reports) followed by the report without its last 4 bytes, stored
/// little-endian in those 4 bytes.
pub fn bluetooth_crc_ok(report: &[u8]) -> bool {
    let Some(body_len) = report.len().checked_sub(4) else {
        return false;
    };
    let stored = u32::from_le_bytes([
        report[body_len],
        report[body_len + 1],
        report[body_len + 2],
        report[body_len + 3],
    ]);
    crc32(std::iter::once(0xA1).chain(report[..body_len].iter().copied())) == stored
}

/// The first `len` bytes of a Bluetooth report, once its length and checksum are checked:
/// the step DualShock 4 (0x11) and DualSense (0x31) full reports share.
pub(crate) fn checked_bluetooth_report(
    report: &[u8],
    len: usize,
) -> Result<&[u8], super::HidDecodeError> {
    super::HidDecodeError::need(report, len)?;
    let report = &report[..len];
    if bluetooth_crc_ok(report) {
        Ok(report)
    } else {
        Err(super::HidDecodeError::BadChecksum)
    }
}

/// Length of a USB input report (ID `0x01`).
const USB_LEN: usize = 64;
/// Length of a Bluetooth full input report, CRC-32 included.
const BT_FULL_LEN: usize = 78;
/// Length of the Bluetooth minimal (simple) report (ID `0x01`, no motion data).
const BT_MINIMAL_LEN: usize = 10;

/// Where the DualShock 4 and DualSense input reports differ: the Bluetooth full report's
/// ID, the byte its common struct starts at, and how the common struct is read.
pub(crate) struct SonyLayout {
    /// Report ID of the Bluetooth full report.
    pub bluetooth_full_id: u8,
    /// Byte of the common struct in the Bluetooth full report.
    pub bluetooth_full_base: usize,
    /// Reads the common struct at a byte (lengths already checked).
    pub decode_full: fn(&[u8], usize, PadReportKind) -> PadState,
}

/// Decodes a Sony pad's input report by its ID, as Linux `hid-playstation` tells them
/// apart: USB `0x01` (64 bytes, common struct at byte 1), Bluetooth minimal `0x01`
/// (10 bytes: sticks, three button bytes in the DualShock 4 arrangement, triggers) and the
/// Bluetooth full report (78 bytes, CRC-32 checked).
pub(crate) fn decode_sony_report(
    report: &[u8],
    layout: &SonyLayout,
) -> Result<PadState, super::HidDecodeError> {
    let id = *report.first().ok_or(super::HidDecodeError::Empty)?;
    match id {
        0x01 if report.len() >= USB_LEN => Ok((layout.decode_full)(report, 1, PadReportKind::Usb)),
        0x01 => {
            super::HidDecodeError::need(report, BT_MINIMAL_LEN)?;
            Ok(decode_bluetooth_minimal(report))
        }
        id if id == layout.bluetooth_full_id => {
            let report = checked_bluetooth_report(report, BT_FULL_LEN)?;
            Ok((layout.decode_full)(
                report,
                layout.bluetooth_full_base,
                PadReportKind::BluetoothFull,
            ))
        }
        other => Err(super::HidDecodeError::UnknownReport(other)),
    }
}

/// The Bluetooth minimal report (length checked by the caller).
fn decode_bluetooth_minimal(r: &[u8]) -> PadState {
    PadState {
        kind: PadReportKind::BluetoothMinimal,
        left_stick: [stick(r[1]), stick(r[2])],
        right_stick: [stick(r[3]), stick(r[4])],
        buttons: PadButtons::from_bytes(r[5], r[6], r[7] & 0x03),
        l2: trigger(r[8]),
        r2: trigger(r[9]),
        gyro: None,
        accel: None,
        sensor_timestamp: None,
    }
}

/// Standard reflected CRC-32 (as in zlib), bitwise: reports are short.
pub fn crc32(bytes: impl IntoIterator<Item = u8>) -> u32 {
    let mut crc = 0xFFFF_FFFF_u32;
    for byte in bytes {
        crc ^= u32::from(byte);
        for _ in 0..8 {
            let mask = (crc & 1).wrapping_neg();
            crc = (crc >> 1) ^ (0xEDB8_8320 & mask);
        }
    }
    !crc
}

impl PadState {
    /// Writes the pad into a frame: L2 → left trigger, R2 → right trigger (L1/R1 held →
    /// grip 1), buttons under their names.
    pub fn apply_to(&self, frame: &mut TrackingFrame) {
        frame.left.trigger = Some(self.l2);
        frame.right.trigger = Some(self.r2);
        frame.left.grip = Some(if self.buttons.l1 { 1.0 } else { 0.0 });
        frame.right.grip = Some(if self.buttons.r1 { 1.0 } else { 0.0 });
        for (name, pressed) in self.buttons.named() {
            frame.buttons.insert(name.to_owned(), pressed);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_matches_the_standard_check_value() {
        // The CRC-32 check value of "123456789".
        assert_eq!(crc32(*b"123456789"), 0xCBF4_3926);
    }

    #[test]
    fn hat_and_buttons_decode() {
        let b = PadButtons::from_bytes(0x08 | 0x20, 0x01 | 0x80, 0x02);
        assert!(b.cross && b.l1 && b.r3 && b.touchpad);
        assert!(!b.dpad_up && !b.square && !b.ps);
        let b = PadButtons::from_bytes(0x03, 0, 0);
        assert!(b.dpad_right && b.dpad_down && !b.dpad_up);
    }
}
