//! Recorded HID reports played back as a device, for the tests of the HID source and of the
//! performer that reads it.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use pliant_input::hid::{ReportIoError, ReportReader};

/// Plays reports (one per read), then reports the device gone.
pub(crate) struct Replay {
    /// The reports, oldest first.
    pub reports: VecDeque<Vec<u8>>,
    /// The wait before each read.
    pub gap: Duration,
}

impl ReportReader for Replay {
    fn read_report(&mut self, buf: &mut [u8], _timeout_ms: i32) -> Result<usize, ReportIoError> {
        std::thread::sleep(self.gap);
        let report = self
            .reports
            .pop_front()
            .ok_or(ReportIoError::Disconnected)?;
        let n = report.len().min(buf.len());
        buf[..n].copy_from_slice(&report[..n]);
        Ok(n)
    }
}

/// A DualShock 4 USB report (64 bytes, layout in the input crate's ds4 module): L2/R2
/// analog, gyro in LSB (1/16 °/s) about the pad's axes, gravity along the pad's +Y.
pub(crate) fn ds4_usb(l2: u8, r2: u8, gyro_lsb: [i16; 3]) -> Vec<u8> {
    let mut r = vec![0_u8; 64];
    r[0] = 0x01;
    r[1..5].copy_from_slice(&[128; 4]);
    r[5] = 0x08; // hat centred, no face button
    r[8] = l2;
    r[9] = r2;
    for (axis, value) in gyro_lsb.iter().enumerate() {
        r[13 + 2 * axis..15 + 2 * axis].copy_from_slice(&value.to_le_bytes());
    }
    r[21..23].copy_from_slice(&8192_i16.to_le_bytes()); // accel y = 1 g
    r
}

/// Waits (up to 10 s, then fails the test) until `done`.
pub(crate) fn wait_until(what: &str, mut done: impl FnMut() -> bool) {
    let deadline = Instant::now() + Duration::from_secs(10);
    while !done() {
        assert!(Instant::now() < deadline, "timed out waiting for {what}");
        std::thread::sleep(Duration::from_millis(5));
    }
}
