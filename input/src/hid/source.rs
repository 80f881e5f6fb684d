//! A HID device as a [`TrackingSource`]: a named thread reads reports, the pure
//! [`HidTrack`] decodes them into a frame, and a read error (device unplugged) is reported
//! as [`HidStatus::Disconnected`] while the last frame is held.
//!
//! Not done, because the public references do not give the byte layouts: the Rift keep-alive feature
//! report and the PS VR power-on / VR-mode commands. Without them a headset may stop
//! streaming unless another program keeps it awake.

use std::ops::ControlFlow;
use std::sync::{Mutex, MutexGuard};

use glam::Quat;

use super::enumerate::{DeviceModel, HidDeviceInfo};
use super::track::HidTrack;
use super::{HidError, ReportIoError};
use crate::frame::{LOST_AFTER_S, Liveness, SourceClock, TrackingFrame, TrackingSource};
use crate::worker::{PollThread, lock_recovering};

/// How long one read waits before checking for shutdown, ms.
const READ_TIMEOUT_MS: i32 = 50;

/// Largest report read (every layout we decode is ≤ 78 bytes).
const MAX_REPORT: usize = 128;

/// Something reports can be read from: a hidapi device, or a replay in tests.
pub trait ReportReader: Send + 'static {
    /// Reads one input report into `buf`, waiting up to `timeout_ms`. `Ok(0)` = nothing
    /// arrived; `Err` = the device is gone or failed.
    fn read_report(&mut self, buf: &mut [u8], timeout_ms: i32) -> Result<usize, ReportIoError>;
}

impl ReportReader for hidapi::HidDevice {
    fn read_report(&mut self, buf: &mut [u8], timeout_ms: i32) -> Result<usize, ReportIoError> {
        Ok(self.read_timeout(buf, timeout_ms)?)
    }
}

/// The reading thread's state.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "state")]
pub enum HidStatus {
    /// Reading.
    Running,
    /// The device disappeared or failed; the last frame is held.
    Disconnected {
        /// The read error.
        reason: String,
    },
    /// Stopped on request.
    Stopped,
}

struct Shared {
    track: HidTrack,
    status: HidStatus,
}

/// A HID device read on its own thread. Dropping it stops the thread.
pub struct HidSource {
    thread: PollThread<Shared>,
    model: DeviceModel,
    name: String,
}

impl HidSource {
    /// Opens an enumerated device we have a decoder for and starts reading.
    pub fn open(info: &HidDeviceInfo, clock: SourceClock) -> Result<Self, HidError> {
        let model = info.model.ok_or_else(|| {
            HidError::Api(hidapi::HidError::HidApiError {
                message: format!(
                    "no decoder for {:04x}:{:04x}",
                    info.vendor_id, info.product_id
                ),
            })
        })?;
        let api = hidapi::HidApi::new()?;
        let path = std::ffi::CString::new(info.path.clone()).map_err(|_| {
            HidError::Api(hidapi::HidError::HidApiError {
                message: "device path contains a NUL byte".into(),
            })
        })?;
        let device = api.open_path(&path)?;
        Self::spawn(device, model, info.display_name(), clock)
    }

    /// Starts reading from any [`ReportReader`].
    pub fn spawn(
        mut reader: impl ReportReader,
        model: DeviceModel,
        name: String,
        clock: SourceClock,
    ) -> Result<Self, HidError> {
        let state = Shared {
            track: HidTrack::new(model),
            status: HidStatus::Running,
        };
        let mut buf = [0_u8; MAX_REPORT];
        let thread = PollThread::spawn(format!("hid-{model:?}"), state, move |shared| {
            read_one(&mut reader, &mut buf, shared, clock)
        })?;
        Ok(Self {
            thread,
            model,
            name,
        })
    }

    fn lock(&self) -> MutexGuard<'_, Shared> {
        self.thread.lock()
    }

    /// The device model.
    pub fn model(&self) -> DeviceModel {
        self.model
    }

    /// The device's name (its product string, or the model).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The reading thread's state.
    pub fn status(&self) -> HidStatus {
        self.lock().status.clone()
    }

    /// The latest frame.
    pub fn frame(&self) -> Option<TrackingFrame> {
        self.lock().track.frame().cloned()
    }

    /// The device's rotation in our world ([`HidTrack::orientation`]).
    pub fn orientation(&self) -> Option<Quat> {
        self.lock().track.orientation()
    }

    /// The latest frame and the device orientation, read together.
    pub fn frame_and_orientation(&self) -> Option<(TrackingFrame, Option<Quat>)> {
        let shared = self.lock();
        let frame = shared.track.frame()?.clone();
        Some((frame, shared.track.orientation()))
    }

    /// `(reports decoded, reports rejected)`.
    pub fn counts(&self) -> (u64, u64) {
        let shared = self.lock();
        (shared.track.reports, shared.track.decode_errors)
    }

    /// Zeroes a headset's yaw; makes a pad's current orientation the reference.
    pub fn recentre(&self) {
        self.lock().track.recentre();
    }

    /// Stops the thread and waits for it.
    pub fn stop(mut self) {
        self.thread.shutdown();
        let mut shared = self.lock();
        if shared.status == HidStatus::Running {
            shared.status = HidStatus::Stopped;
        }
    }
}

impl TrackingSource for HidSource {
    fn describe(&self) -> String {
        format!("HID {}", self.name)
    }

    fn frame_at(&mut self, _now: f64) -> Option<TrackingFrame> {
        self.frame()
    }

    fn liveness(&self, now: f64) -> Liveness {
        let shared = self.lock();
        match shared.status {
            HidStatus::Running => {
                Liveness::from_last_seen(shared.track.last_at(), now, LOST_AFTER_S)
            }
            _ => match shared.track.last_at() {
                None => Liveness::NeverSeen,
                Some(t) => Liveness::Lost {
                    silent_for: now - t,
                },
            },
        }
    }
}

impl HidDeviceInfo {
    /// A name to show: the product string, else the model, else `vvvv:pppp`.
    pub fn display_name(&self) -> String {
        match (&self.product, self.model) {
            (Some(product), _) if !product.trim().is_empty() => product.trim().to_owned(),
            (_, Some(model)) => format!("{model:?}"),
            _ => format!("{:04x}:{:04x}", self.vendor_id, self.product_id),
        }
    }
}

/// Waits up to one read timeout for a report and decodes it; a read error ends the thread
/// with the device marked disconnected.
fn read_one(
    reader: &mut impl ReportReader,
    buf: &mut [u8],
    shared: &Mutex<Shared>,
    clock: SourceClock,
) -> ControlFlow<()> {
    match reader.read_report(buf, READ_TIMEOUT_MS) {
        Ok(0) => ControlFlow::Continue(()),
        Ok(n) => {
            let now = clock.now();
            let mut shared = lock_recovering(shared);
            if let Err(e) = shared.track.apply_report(&buf[..n.min(buf.len())], now) {
                tracing::trace!("HID report dropped: {e}");
            }
            ControlFlow::Continue(())
        }
        Err(e) => {
            tracing::warn!("HID device lost: {e}");
            let reason = e.to_string();
            lock_recovering(shared).status = HidStatus::Disconnected { reason };
            ControlFlow::Break(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::VecDeque;
    use std::time::{Duration, Instant};

    /// Plays fixture reports, then fails like an unplugged device.
    struct Unplugged(VecDeque<Vec<u8>>);

    impl ReportReader for Unplugged {
        fn read_report(
            &mut self,
            buf: &mut [u8],
            _timeout_ms: i32,
        ) -> Result<usize, ReportIoError> {
            match self.0.pop_front() {
                Some(r) => {
                    buf[..r.len()].copy_from_slice(&r);
                    Ok(r.len())
                }
                None => Err(ReportIoError::Disconnected),
            }
        }
    }

    /// Never sends anything (a pad that stays silent).
    struct Silent;

    impl ReportReader for Silent {
        fn read_report(
            &mut self,
            _buf: &mut [u8],
            timeout_ms: i32,
        ) -> Result<usize, ReportIoError> {
            std::thread::sleep(Duration::from_millis(timeout_ms.unsigned_abs().into()));
            Ok(0)
        }
    }

    fn wait_for(source: &HidSource, mut done: impl FnMut(&HidStatus) -> bool) {
        let deadline = Instant::now() + Duration::from_secs(5);
        while !done(&source.status()) {
            assert!(
                Instant::now() < deadline,
                "timed out: {:?}",
                source.status()
            );
            std::thread::sleep(Duration::from_millis(5));
        }
    }

    #[test]
    fn unplugged_pad_is_reported_and_its_last_frame_held() {
        let reports = VecDeque::from([
            crate::hid::ds4::fixtures::usb(),
            vec![0x01, 2, 3], // short: counted, not fatal
            crate::hid::ds4::fixtures::bluetooth(),
        ]);
        let clock = SourceClock::start();
        let mut source = HidSource::spawn(
            Unplugged(reports),
            DeviceModel::DualShock4,
            "pad".into(),
            clock,
        )
        .expect("spawn");
        wait_for(&source, |s| matches!(s, HidStatus::Disconnected { .. }));
        assert_eq!(source.counts(), (2, 1));
        let frame = source.frame_at(clock.now()).expect("held");
        assert_eq!(frame.right.trigger, Some(1.0));
        assert_eq!(frame.buttons.get("cross"), Some(&true));
        assert!(source.orientation().is_some(), "the USB report has the IMU");
        assert!(matches!(
            source.liveness(clock.now()),
            Liveness::Lost { .. }
        ));
    }

    #[test]
    fn a_silent_device_is_never_seen_and_stops_on_request() {
        let clock = SourceClock::start();
        let source =
            HidSource::spawn(Silent, DeviceModel::Psvr, "headset".into(), clock).expect("spawn");
        assert_eq!(source.liveness(clock.now()), Liveness::NeverSeen);
        assert_eq!(source.frame_and_orientation(), None);
        assert_eq!(source.status(), HidStatus::Running);
        let started = Instant::now();
        source.stop();
        assert!(started.elapsed() < Duration::from_secs(1), "stop is prompt");
    }

    #[test]
    fn display_names_fall_back_to_the_model_and_ids() {
        let mut info = HidDeviceInfo {
            path: "/dev/hidraw0".into(),
            vendor_id: 0x054C,
            product_id: 0x09CC,
            interface: 3,
            product: Some(" Wireless Controller ".into()),
            serial: None,
            model: Some(DeviceModel::DualShock4),
        };
        assert_eq!(info.display_name(), "Wireless Controller");
        info.product = None;
        assert_eq!(info.display_name(), "DualShock4");
        info.model = None;
        assert_eq!(info.display_name(), "054c:09cc");
    }
}
