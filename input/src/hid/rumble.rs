//! Rumble: output reports that set the two motors of a DualShock 4 or DualSense, and a
//! writer that sends them to a device.
//!
//! The layouts follow the Linux kernel's drivers, the public reference for these pads:
//! `drivers/hid/hid-sony.c` (`dualshock4_send_output_report`) and
//! `drivers/hid/hid-playstation.c` (`dualsense_output_report_common`).
//!
//! - DualShock 4 over USB: report `0x05`, 32 bytes; byte 1 = valid flags (`0x01` motors),
//!   byte 4 = right (weak, high-frequency) motor, byte 5 = left (strong) motor.
//! - DualShock 4 over Bluetooth: report `0x11`, 78 bytes; byte 1 = `0xC0` (HID report with
//!   CRC), byte 3 = valid flags, motors at bytes 6 and 7, CRC-32 of `0xA2` + bytes 0..74
//!   stored little-endian in bytes 74..78.
//! - DualSense over USB: report `0x02`, 63 bytes; the common part from byte 1: valid flag 0
//!   (`0x01` compatible vibration | `0x02` haptics select), valid flag 1, right motor,
//!   left motor.
//! - DualSense over Bluetooth: report `0x31`, 78 bytes; byte 1 = sequence number in the
//!   high nibble, byte 2 = tag `0x10`, the common part from byte 3, CRC-32 as for the DS4.
//!
//! Only the motor fields are marked valid, so the light bar and LEDs keep whatever the
//! system set.

use super::ReportIoError;
use super::gamepad::crc32;

/// The pad kinds with motors, and how they are connected.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RumblePad {
    /// DualShock 4 on a USB cable (or the wireless adapter, which speaks USB reports).
    Ds4Usb,
    /// DualShock 4 over Bluetooth.
    Ds4Bluetooth,
    /// DualSense on a USB cable.
    DualSenseUsb,
    /// DualSense over Bluetooth.
    DualSenseBluetooth,
}

/// Motor strengths, 0 (off) to 1 (full).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Motors {
    /// The left grip's (strong, low-frequency) motor.
    pub left: f32,
    /// The right grip's (weak, high-frequency) motor.
    pub right: f32,
}

impl Motors {
    /// Both motors off.
    pub const OFF: Motors = Motors {
        left: 0.0,
        right: 0.0,
    };

    fn bytes(self) -> (u8, u8) {
        let byte = |v: f32| {
            if v.is_finite() {
                (v.clamp(0.0, 1.0) * 255.0).round() as u8
            } else {
                0
            }
        };
        (byte(self.left), byte(self.right))
    }
}

/// The seed byte Sony's Bluetooth output CRC starts with (`PS_OUTPUT_CRC32_SEED`).
const BT_OUTPUT_CRC_SEED: u8 = 0xA2;
/// DualShock 4 USB output report length.
pub const DS4_USB_LEN: usize = 32;
/// DualSense USB output report length.
pub const DUALSENSE_USB_LEN: usize = 63;
/// Bluetooth output report length (both pads).
pub const BT_LEN: usize = 78;

fn put_bluetooth_crc(report: &mut [u8]) {
    let body = report.len() - 4;
    let crc = crc32(std::iter::once(BT_OUTPUT_CRC_SEED).chain(report[..body].iter().copied()));
    report[body..].copy_from_slice(&crc.to_le_bytes());
}

/// The output report that sets `motors` on `pad`. `sequence` numbers DualSense Bluetooth
/// reports (its low four bits are used; other pads ignore it).
pub fn rumble_report(pad: RumblePad, motors: Motors, sequence: u8) -> Vec<u8> {
    let (left, right) = motors.bytes();
    match pad {
        RumblePad::Ds4Usb => {
            let mut r = vec![0u8; DS4_USB_LEN];
            r[0] = 0x05;
            r[1] = 0x01;
            r[4] = right;
            r[5] = left;
            r
        }
        RumblePad::Ds4Bluetooth => {
            let mut r = vec![0u8; BT_LEN];
            r[0] = 0x11;
            r[1] = 0xC0;
            r[3] = 0x01;
            r[6] = right;
            r[7] = left;
            put_bluetooth_crc(&mut r);
            r
        }
        RumblePad::DualSenseUsb => {
            let mut r = vec![0u8; DUALSENSE_USB_LEN];
            r[0] = 0x02;
            r[1] = 0x03;
            r[3] = right;
            r[4] = left;
            r
        }
        RumblePad::DualSenseBluetooth => {
            let mut r = vec![0u8; BT_LEN];
            r[0] = 0x31;
            r[1] = (sequence & 0x0F) << 4;
            r[2] = 0x10;
            r[3] = 0x03;
            r[5] = right;
            r[6] = left;
            put_bluetooth_crc(&mut r);
            r
        }
    }
}

/// Where output reports go: a hidapi device, or a fake one in tests.
pub trait ReportWriter: Send {
    /// Writes one output report (its first byte is the report ID).
    fn write_report(&mut self, report: &[u8]) -> Result<(), ReportIoError>;
}

impl ReportWriter for hidapi::HidDevice {
    fn write_report(&mut self, report: &[u8]) -> Result<(), ReportIoError> {
        self.write(report)?;
        Ok(())
    }
}

/// The pad kind of a classified device on a bus, when it has motors we drive.
pub fn rumble_pad(model: super::DeviceModel, bluetooth: bool) -> Option<RumblePad> {
    match (model, bluetooth) {
        (super::DeviceModel::DualShock4, false) => Some(RumblePad::Ds4Usb),
        (super::DeviceModel::DualShock4, true) => Some(RumblePad::Ds4Bluetooth),
        (super::DeviceModel::DualSense, false) => Some(RumblePad::DualSenseUsb),
        (super::DeviceModel::DualSense, true) => Some(RumblePad::DualSenseBluetooth),
        _ => None,
    }
}

/// The motors of a real pad, opened by [`open_rumble`].
pub type PadRumble = Rumble<hidapi::HidDevice>;

/// Opens the pad at `path` for rumble: a second handle beside the reading thread's (hidraw
/// and Windows HID both allow it). `Ok(None)` when the device there has no motors we know
/// or is not present.
pub fn open_rumble(path: &str) -> Result<Option<PadRumble>, super::HidError> {
    let api = hidapi::HidApi::new()?;
    let Some(info) = api
        .device_list()
        .find(|d| d.path().to_string_lossy() == path)
    else {
        return Ok(None);
    };
    let model = super::classify(info.vendor_id(), info.product_id(), info.interface_number());
    let bluetooth = matches!(info.bus_type(), hidapi::BusType::Bluetooth);
    let Some(pad) = model.and_then(|m| rumble_pad(m, bluetooth)) else {
        return Ok(None);
    };
    let device = info.open_device(&api)?;
    Ok(Some(Rumble::new(pad, device)))
}

/// One pad's motors: sends a report when the strength changes, and at most every
/// [`Rumble::RESEND_S`] while it holds, so a dropped report cannot leave a motor running.
pub struct Rumble<W: ReportWriter> {
    pad: RumblePad,
    writer: W,
    sent: Option<(Motors, f64)>,
    sequence: u8,
}

impl<W: ReportWriter> Rumble<W> {
    /// Reports while the motors run are repeated this often, seconds.
    pub const RESEND_S: f64 = 0.25;

    /// Motors of `pad` written through `writer`.
    pub fn new(pad: RumblePad, writer: W) -> Self {
        Rumble {
            pad,
            writer,
            sent: None,
            sequence: 0,
        }
    }

    /// Sets the motors at time `now_s` (seconds, any clock); writes only what changed.
    pub fn set(&mut self, motors: Motors, now_s: f64) -> Result<(), ReportIoError> {
        let due = match self.sent {
            None => true,
            Some((last, at)) => {
                last.bytes() != motors.bytes()
                    || (motors.bytes() != (0, 0) && now_s - at >= Self::RESEND_S)
            }
        };
        if !due {
            return Ok(());
        }
        let report = rumble_report(self.pad, motors, self.sequence);
        self.sequence = self.sequence.wrapping_add(1) & 0x0F;
        self.sent = Some((motors, now_s));
        self.writer.write_report(&report)
    }

    /// The writer (tests read what was written).
    pub fn writer(&self) -> &W {
        &self.writer
    }
}

impl<W: ReportWriter> Drop for Rumble<W> {
    fn drop(&mut self) {
        // Never leave a motor running when the performer's input goes away.
        if self.sent.is_some_and(|(m, _)| m.bytes() != (0, 0)) {
            let _ = self
                .writer
                .write_report(&rumble_report(self.pad, Motors::OFF, self.sequence));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[derive(Default)]
    struct FakeDevice(Vec<Vec<u8>>);

    impl ReportWriter for &mut FakeDevice {
        fn write_report(&mut self, report: &[u8]) -> Result<(), ReportIoError> {
            self.0.push(report.to_vec());
            Ok(())
        }
    }

    fn crc_ok(report: &[u8]) -> bool {
        let body = report.len() - 4;
        let stored = u32::from_le_bytes([
            report[body],
            report[body + 1],
            report[body + 2],
            report[body + 3],
        ]);
        crc32(std::iter::once(0xA2).chain(report[..body].iter().copied())) == stored
    }

    #[test]
    fn ds4_usb_report_carries_the_motors_at_the_kernel_offsets() {
        let r = rumble_report(
            RumblePad::Ds4Usb,
            Motors {
                left: 1.0,
                right: 0.5,
            },
            0,
        );
        let mut expected = vec![0u8; 32];
        expected[0] = 0x05;
        expected[1] = 0x01;
        expected[4] = 128;
        expected[5] = 255;
        assert_eq!(r, expected);
    }

    #[test]
    fn bluetooth_reports_have_a_valid_crc_and_the_motors() {
        let motors = Motors {
            left: 0.2,
            right: 0.0,
        };
        let ds4 = rumble_report(RumblePad::Ds4Bluetooth, motors, 0);
        assert_eq!(ds4.len(), 78);
        assert_eq!(&ds4[..8], &[0x11, 0xC0, 0, 0x01, 0, 0, 0, 51]);
        assert!(crc_ok(&ds4));
        let ds = rumble_report(RumblePad::DualSenseBluetooth, motors, 0x13);
        assert_eq!(ds.len(), 78);
        assert_eq!(&ds[..7], &[0x31, 0x30, 0x10, 0x03, 0, 0, 51]);
        assert!(crc_ok(&ds));
        let mut broken = ds.clone();
        broken[6] ^= 1;
        assert!(!crc_ok(&broken));
    }

    #[test]
    fn dualsense_usb_report_selects_compatible_vibration() {
        let r = rumble_report(
            RumblePad::DualSenseUsb,
            Motors {
                left: 0.0,
                right: 1.0,
            },
            0,
        );
        assert_eq!(r.len(), 63);
        assert_eq!(&r[..5], &[0x02, 0x03, 0x00, 0xFF, 0x00]);
        assert!(r[5..].iter().all(|b| *b == 0));
    }

    #[test]
    fn the_fake_device_sees_changes_resends_and_a_final_stop() {
        let mut device = FakeDevice::default();
        {
            let mut rumble = Rumble::new(RumblePad::Ds4Usb, &mut device);
            let hit = Motors {
                left: 0.8,
                right: 0.0,
            };
            rumble.set(hit, 0.0).expect("writes");
            rumble.set(hit, 0.1).expect("unchanged: nothing written");
            rumble.set(hit, 0.3).expect("resent while running");
            rumble.set(Motors::OFF, 0.4).expect("stops");
            rumble.set(Motors::OFF, 5.0).expect("off holds: nothing");
            rumble.set(hit, 6.0).expect("writes");
        }
        let written = &device.0;
        assert_eq!(written.len(), 5, "{written:?}");
        assert_eq!(written[0][5], 204);
        assert_eq!(written[1][5], 204);
        assert_eq!(written[2][5], 0);
        assert_eq!(written[3][5], 204);
        // Dropped while running: a last report stops the motors.
        assert_eq!((written[4][4], written[4][5]), (0, 0));
        assert!(written.iter().all(|r| r.len() == 32 && r[0] == 0x05));
    }

    #[test]
    fn nonsense_strengths_are_clamped() {
        let r = rumble_report(
            RumblePad::Ds4Usb,
            Motors {
                left: f32::NAN,
                right: 7.0,
            },
            0,
        );
        assert_eq!((r[4], r[5]), (255, 0));
    }
}
