//! A HID device as a [`TrackingSource`]: a named thread reads reports, the pure
//! [`HidTrack`] decodes them into a frame, and a read error (device unplugged) is reported
//! as [`HidStatus::Disconnected`] while the last frame is held.
//!
//! Not done, because ik-input.md does not give the byte layouts: the Rift keep-alive feature
//! report and the PS VR power-on / VR-mode commands. Without them a headset may stop
//! streaming unless another program keeps it awake.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;

use glam::Vec3;
use pliant_avatar::RigidTransform;

use super::ds4::decode_ds4;
use super::dualsense::decode_dualsense;
use super::enumerate::{DeviceModel, HidDeviceInfo};
use super::filter::ComplementaryFilter;
use super::psvr::{PSVR_TICK_BITS, decode_psvr};
use super::rift::decode_rift;
use super::{HidDecodeError, HidError};
use crate::frame::{LOST_AFTER_S, Liveness, SourceClock, TrackingFrame, TrackingSource};

/// Where a headset IMU's head is placed (it has no position): the mannequin's head joint.
pub const NEUTRAL_HEAD_IN_WORLD: Vec3 = Vec3::new(0.0, 1.45, 0.0);

/// How long one read waits before checking for shutdown, ms.
const READ_TIMEOUT_MS: i32 = 50;

/// Something reports can be read from: a hidapi device, or a replay in tests.
pub trait ReportReader: Send + 'static {
    /// Reads one input report into `buf`, waiting up to `timeout_ms`. `Ok(0)` = nothing
    /// arrived; `Err` = the device is gone or failed.
    fn read_report(&mut self, buf: &mut [u8], timeout_ms: i32) -> Result<usize, String>;
}

impl ReportReader for hidapi::HidDevice {
    fn read_report(&mut self, buf: &mut [u8], timeout_ms: i32) -> Result<usize, String> {
        self.read_timeout(buf, timeout_ms)
            .map_err(|e| e.to_string())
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

/// Pure decode state of one device: reports in, frame out.
#[derive(Clone, Debug)]
pub struct HidTrack {
    model: DeviceModel,
    filter: ComplementaryFilter,
    frame: Option<TrackingFrame>,
    /// Reports decoded.
    pub reports: u64,
    /// Reports rejected by the decoder.
    pub decode_errors: u64,
    last_at: Option<f64>,
}

impl HidTrack {
    /// Fresh state for a model.
    pub fn new(model: DeviceModel) -> Self {
        let tick_bits = if model == DeviceModel::Psvr {
            PSVR_TICK_BITS
        } else {
            32
        };
        Self {
            model,
            filter: ComplementaryFilter::new(tick_bits),
            frame: None,
            reports: 0,
            decode_errors: 0,
            last_at: None,
        }
    }

    /// Decodes one report received at `now` into the frame. Gamepads set both hands'
    /// analog triggers (L2 left, R2 right) and buttons; headsets set the head orientation
    /// (complementary filter) at [`NEUTRAL_HEAD_IN_WORLD`].
    pub fn apply_report(&mut self, report: &[u8], now: f64) -> Result<(), HidDecodeError> {
        let result = self.decode_into_frame(report, now);
        match result {
            Ok(()) => {
                self.reports += 1;
                self.last_at = Some(now);
            }
            Err(_) => self.decode_errors += 1,
        }
        result
    }

    fn decode_into_frame(&mut self, report: &[u8], now: f64) -> Result<(), HidDecodeError> {
        let samples = match self.model {
            DeviceModel::DualShock4 | DeviceModel::DualSense => {
                let pad = if self.model == DeviceModel::DualShock4 {
                    decode_ds4(report)?
                } else {
                    decode_dualsense(report)?
                };
                let frame = self.frame.get_or_insert_with(TrackingFrame::default);
                pad.apply_to(frame);
                frame.timestamp = now;
                return Ok(());
            }
            DeviceModel::Psvr => decode_psvr(report)?.samples.to_vec(),
            DeviceModel::RiftDk1 | DeviceModel::RiftDk2 | DeviceModel::RiftCv1 => {
                decode_rift(report)?.samples
            }
        };
        for sample in &samples {
            self.filter.update_sample(sample);
        }
        let frame = self.frame.get_or_insert_with(TrackingFrame::default);
        frame.head = Some(RigidTransform::new(
            NEUTRAL_HEAD_IN_WORLD,
            self.filter.orientation(),
        ));
        frame.timestamp = now;
        Ok(())
    }

    /// Zeroes the headset's yaw.
    pub fn recentre(&mut self) {
        self.filter.recentre();
    }

    /// The latest frame.
    pub fn frame(&self) -> Option<&TrackingFrame> {
        self.frame.as_ref()
    }

    /// When the last good report arrived.
    pub fn last_at(&self) -> Option<f64> {
        self.last_at
    }
}

struct Shared {
    track: HidTrack,
    status: HidStatus,
}

/// A HID device read on its own thread. Dropping it stops the thread.
pub struct HidSource {
    shared: Arc<Mutex<Shared>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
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
        let name = info.product.clone().unwrap_or_else(|| format!("{model:?}"));
        Self::spawn(device, model, name, clock)
    }

    /// Starts reading from any [`ReportReader`].
    pub fn spawn(
        reader: impl ReportReader,
        model: DeviceModel,
        name: String,
        clock: SourceClock,
    ) -> Result<Self, HidError> {
        let shared = Arc::new(Mutex::new(Shared {
            track: HidTrack::new(model),
            status: HidStatus::Running,
        }));
        let stop = Arc::new(AtomicBool::new(false));
        let thread = std::thread::Builder::new()
            .name(format!("hid-{model:?}"))
            .spawn({
                let shared = Arc::clone(&shared);
                let stop = Arc::clone(&stop);
                move || read_loop(reader, &shared, &stop, clock)
            })?;
        Ok(Self {
            shared,
            stop,
            thread: Some(thread),
            name,
        })
    }

    fn lock(&self) -> MutexGuard<'_, Shared> {
        self.shared.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The reading thread's state.
    pub fn status(&self) -> HidStatus {
        self.lock().status.clone()
    }

    /// The latest frame.
    pub fn frame(&self) -> Option<TrackingFrame> {
        self.lock().track.frame().cloned()
    }

    /// `(reports decoded, reports rejected)`.
    pub fn counts(&self) -> (u64, u64) {
        let shared = self.lock();
        (shared.track.reports, shared.track.decode_errors)
    }

    /// Zeroes a headset's yaw.
    pub fn recentre(&self) {
        self.lock().track.recentre();
    }

    /// Stops the thread and waits for it.
    pub fn stop(mut self) {
        self.shutdown();
    }

    fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl Drop for HidSource {
    fn drop(&mut self) {
        self.shutdown();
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

fn read_loop(
    mut reader: impl ReportReader,
    shared: &Mutex<Shared>,
    stop: &AtomicBool,
    clock: SourceClock,
) {
    let mut buf = [0_u8; 128];
    while !stop.load(Ordering::Relaxed) {
        match reader.read_report(&mut buf, READ_TIMEOUT_MS) {
            Ok(0) => {}
            Ok(n) => {
                let now = clock.now();
                let mut shared = shared.lock().unwrap_or_else(|p| p.into_inner());
                if let Err(e) = shared.track.apply_report(&buf[..n.min(buf.len())], now) {
                    tracing::trace!("HID report dropped: {e}");
                }
            }
            Err(reason) => {
                tracing::warn!("HID device lost: {reason}");
                shared.lock().unwrap_or_else(|p| p.into_inner()).status =
                    HidStatus::Disconnected { reason };
                return;
            }
        }
    }
    shared.lock().unwrap_or_else(|p| p.into_inner()).status = HidStatus::Stopped;
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::collections::VecDeque;
    use std::time::{Duration, Instant};

    /// Plays fixture reports, then fails like an unplugged device.
    struct Unplugged(VecDeque<Vec<u8>>);

    impl ReportReader for Unplugged {
        fn read_report(&mut self, buf: &mut [u8], _timeout_ms: i32) -> Result<usize, String> {
            match self.0.pop_front() {
                Some(r) => {
                    buf[..r.len()].copy_from_slice(&r);
                    Ok(r.len())
                }
                None => Err("device disconnected".into()),
            }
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
        assert!(matches!(
            source.liveness(clock.now()),
            Liveness::Lost { .. }
        ));
    }

    #[test]
    fn headset_reports_drive_the_head_orientation() {
        let mut track = HidTrack::new(DeviceModel::RiftDk2);
        for i in 0..200_u32 {
            track
                .apply_report(
                    &crate::hid::rift::fixtures::dk2(i * 2000),
                    f64::from(i) * 0.002,
                )
                .expect("decodes");
        }
        let head = track.frame().and_then(|f| f.head).expect("head");
        assert_eq!(head.translation, NEUTRAL_HEAD_IN_WORLD);
        // The fixture turns at −0.5 rad/s about Y (gravity along Y): 0.4 s ≈ −0.2 rad yaw.
        let yaw = (head.rotation * Vec3::Z)
            .x
            .atan2((head.rotation * Vec3::Z).z);
        assert!((yaw + 0.2).abs() < 0.02, "{yaw}");
        let mut psvr = HidTrack::new(DeviceModel::Psvr);
        psvr.apply_report(&crate::hid::psvr::fixtures::level_turning(0, 0), 0.0)
            .expect("psvr");
        assert!(psvr.frame().and_then(|f| f.head).is_some());
        assert!(psvr.apply_report(&[1, 2, 3], 0.0).is_err());
        assert_eq!(psvr.decode_errors, 1);
    }
}
