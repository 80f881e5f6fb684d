//! A HID device as a slot's motion source. Every device we decode measures orientation only
//! (IMUs, no positions), so the performer stands in the IK's neutral stance and the device
//! turns part of it: a headset turns the head; a gamepad, held in both hands, turns both
//! hands together about their midpoint (as holding one object). Triggers (L2/R2) pass
//! through to k_stiff. The device is read on its own thread (the input crate's); here the
//! sim thread only copies its newest state.

use glam::Quat;
use pliant_avatar::{RigidTransform, Skeleton};
use pliant_ik::ThreePointTargets;
use pliant_ik::motions::neutral_targets;
use pliant_input::hid::{DeviceModel, HidDeviceInfo, HidError, HidSource, HidStatus, list_devices};
use pliant_input::{Liveness, SourceClock, TrackingFrame, TrackingSource};

/// Why a HID source could not open, as a sentence for the status line.
#[derive(Debug, thiserror::Error)]
pub(crate) enum HidOpenError {
    /// The devices could not be enumerated.
    #[error("cannot list HID devices: {0}")]
    List(HidError),
    /// No decodable device has the setting's path or IDs.
    #[error(
        "HID device {vendor_id:04x}:{product_id:04x} is not connected \
         (unplugged, or no permission to read /dev/hidraw*)"
    )]
    NotConnected {
        /// The USB vendor ID.
        vendor_id: u16,
        /// The USB product ID.
        product_id: u16,
    },
    /// The device is there but cannot be read.
    #[error("cannot open HID device {name}: {source}")]
    Open {
        /// The device's display name.
        name: String,
        /// The reader's reason.
        source: HidError,
    },
}

/// A HID device driving a standing pose.
pub(crate) struct HidMotion {
    device: HidSource,
    standing: ThreePointTargets,
}

impl HidMotion {
    /// Finds the device (by path, else by vendor and product: a replugged device gets a new
    /// path) and starts reading it; errors are readable sentences.
    pub(crate) fn open(
        path: &str,
        vendor_id: u16,
        product_id: u16,
        skeleton: &Skeleton,
        clock: SourceClock,
    ) -> Result<HidMotion, HidOpenError> {
        let devices = list_devices().map_err(HidOpenError::List)?;
        let info = find_device(&devices, path, vendor_id, product_id).ok_or(
            HidOpenError::NotConnected {
                vendor_id,
                product_id,
            },
        )?;
        let device = HidSource::open(info, clock).map_err(|source| HidOpenError::Open {
            name: info.display_name(),
            source,
        })?;
        Ok(Self::new(device, skeleton))
    }

    /// Drives `skeleton`'s standing pose from an opened device.
    pub(crate) fn new(device: HidSource, skeleton: &Skeleton) -> HidMotion {
        HidMotion {
            device,
            standing: neutral_targets(skeleton),
        }
    }

    /// `"HID DualShock 4 (gamepad)"`, with "unplugged" once the device is gone.
    pub(crate) fn describe(&self) -> String {
        let kind = if self.device.model().is_headset() {
            "headset"
        } else {
            "gamepad"
        };
        let base = format!("{} ({kind})", self.device.describe());
        match self.device.status() {
            HidStatus::Disconnected { reason } => format!("{base}, unplugged: {reason}"),
            _ => base,
        }
    }

    /// Receiving, lost (silent or unplugged; the pose is held) or never seen.
    pub(crate) fn liveness(&self, now_s: f64) -> Liveness {
        self.device.liveness(now_s)
    }

    /// Reports decoded so far (for the reports/s display).
    pub(crate) fn report_count(&self) -> u64 {
        self.device.counts().0
    }

    /// The newest device state as a full 3-point frame, or `None` before the first report.
    pub(crate) fn frame(&self) -> Option<TrackingFrame> {
        let (frame, orientation) = self.device.frame_and_orientation()?;
        Some(frame_around_standing(
            frame,
            orientation,
            self.device.model(),
            &self.standing,
        ))
    }
}

/// The enumerated device a setting names: the same path if it is still there, else the first
/// decodable device with the same IDs.
fn find_device<'a>(
    devices: &'a [HidDeviceInfo],
    path: &str,
    vendor_id: u16,
    product_id: u16,
) -> Option<&'a HidDeviceInfo> {
    let decodable = || devices.iter().filter(|d| d.model.is_some());
    decodable()
        .find(|d| d.path == path)
        .or_else(|| decodable().find(|d| d.vendor_id == vendor_id && d.product_id == product_id))
}

/// Completes a device frame into head and hand targets: the standing pose, turned by what the
/// device measured. Triggers, buttons and the timestamp are kept.
pub(crate) fn frame_around_standing(
    mut frame: TrackingFrame,
    orientation: Option<Quat>,
    model: DeviceModel,
    standing: &ThreePointTargets,
) -> TrackingFrame {
    let mut head = standing.head;
    let mut left = standing.left_hand;
    let mut right = standing.right_hand;
    // No IMU data yet (or a report kind without it): the standing pose as it is.
    let turn = orientation.filter(|q| q.is_finite());
    if let Some(turn) = turn
        && model.is_headset()
    {
        head.rotation = (turn * head.rotation).normalize();
    } else if let Some(turn) = turn {
        // Both hands hold the pad: they turn with it about the point between them.
        let centre = (left.translation + right.translation) * 0.5;
        let carry = |hand: RigidTransform| {
            RigidTransform::new(
                centre + turn * (hand.translation - centre),
                (turn * hand.rotation).normalize(),
            )
        };
        left = carry(left);
        right = carry(right);
    }
    frame.head = Some(head);
    frame.left_hand = Some(left);
    frame.right_hand = Some(right);
    frame
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;
    use std::time::{Duration, Instant};

    use crate::runtime::source::replay::{Replay, ds4_usb, wait_until};

    /// A PS VR sensor report (64 bytes, two samples): raw gyro s\[0\] and accel s\[0\]
    /// (both → +Y after the decoder's remap), gravity on the accel.
    fn psvr(tick: u32, gyro_raw_0: i16) -> Vec<u8> {
        let mut r = vec![0_u8; 64];
        for (slot, t) in [(16, tick), (32, tick.wrapping_add(500))] {
            r[slot..slot + 4].copy_from_slice(&t.to_le_bytes());
            r[slot + 4..slot + 6].copy_from_slice(&gyro_raw_0.to_le_bytes());
            r[slot + 10..slot + 12].copy_from_slice(&16384_i16.to_le_bytes());
        }
        r[55..57].copy_from_slice(&1000_u16.to_le_bytes());
        r
    }

    fn yaw(q: Quat) -> f32 {
        let forward = q * Vec3::Z;
        forward.x.atan2(forward.z)
    }

    #[test]
    fn a_rolled_pad_lifts_one_hand_and_its_triggers_pass_through() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let standing = neutral_targets(&skeleton);
        let mut frame = TrackingFrame::default();
        frame.right.trigger = Some(0.5);
        frame.timestamp = 2.0;
        // The pad rolled 0.4 rad about the performer's forward axis (our +Z).
        let roll = Quat::from_rotation_z(0.4);
        let out = frame_around_standing(frame, Some(roll), DeviceModel::DualSense, &standing);
        let (left, right) = (out.left_hand.expect("left"), out.right_hand.expect("right"));
        // A turn about +Z raises the +X (left) hand and lowers the right one, equally.
        let lift = left.translation.y - standing.left_hand.translation.y;
        let drop = standing.right_hand.translation.y - right.translation.y;
        assert!(lift > 0.05 && (lift - drop).abs() < 1e-4, "{lift} {drop}");
        let apart = |a: RigidTransform, b: RigidTransform| (a.translation - b.translation).length();
        assert!((apart(left, right) - apart(standing.left_hand, standing.right_hand)).abs() < 1e-5);
        assert!(
            left.rotation
                .angle_between(roll * standing.left_hand.rotation)
                < 1e-3
        );
        assert_eq!(out.head, Some(standing.head), "a pad leaves the head alone");
        assert_eq!((out.right.trigger, out.timestamp), (Some(0.5), 2.0));
        // No IMU yet: the plain standing pose.
        let still = frame_around_standing(
            TrackingFrame::default(),
            None,
            DeviceModel::DualShock4,
            &standing,
        );
        assert_eq!(still.left_hand, Some(standing.left_hand));
    }

    #[test]
    fn replayed_pad_reports_become_frames_and_an_unplug_is_lost() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let clock = SourceClock::start();
        // 0.5 rad/s yaw for about 0.4 s of 4 ms reports, L2 0.2, R2 0.8.
        let lsb = (0.5_f32.to_degrees() * 16.0).round() as i16;
        let reports = (0..100).map(|_| ds4_usb(51, 204, [0, lsb, 0])).collect();
        let replay = Replay {
            reports,
            gap: Duration::from_millis(4),
        };
        let started = Instant::now();
        let device =
            HidSource::spawn(replay, DeviceModel::DualShock4, "pad".into(), clock).expect("spawn");
        let motion = HidMotion::new(device, &skeleton);
        wait_until("the unplug", || {
            matches!(motion.liveness(clock.now() + 1.0), Liveness::Lost { .. })
                && motion.describe().contains("unplugged")
        });
        let replay_s = started.elapsed().as_secs_f32();
        assert_eq!(motion.report_count(), 100);
        let frame = motion.frame().expect("the last frame is held");
        assert!((frame.left.trigger.expect("L2") - 0.2).abs() < 1e-6);
        assert!((frame.right.trigger.expect("R2") - 0.8).abs() < 1e-6);
        let k = pliant_input::StiffnessMapping::default().k_stiff(&frame);
        assert!((k - 7.4).abs() < 1e-4, "k_stiff = 1 + 8·0.8, got {k}");
        // The hands turned with the pad: 0.5 rad/s over the reports' arrival span, which is
        // at least 99 gaps of 4 ms and at most the whole replay.
        let standing = neutral_targets(&skeleton);
        let left = frame.left_hand.expect("left");
        let turned_yaw = yaw(left.rotation * standing.left_hand.rotation.inverse());
        assert!(
            turned_yaw > 0.5 * 0.396 - 0.01 && turned_yaw < 0.5 * replay_s + 0.01,
            "{turned_yaw} after {replay_s} s"
        );
        assert_eq!(frame.head, Some(standing.head));
        assert!(frame.is_finite());
    }

    #[test]
    fn a_headset_turns_the_head_of_the_standing_pose() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let clock = SourceClock::start();
        // Raw gyro s[0] = −476 → −0.5 rad/s about the device's +Y (0.00105 rad/s per LSB);
        // 200 reports, 1 ms of device ticks apart (the filter steps by ticks, not arrival).
        let reports = (0..200_u32).map(|i| psvr(i * 1000, -476)).collect();
        let replay = Replay {
            reports,
            gap: Duration::from_millis(1),
        };
        let device =
            HidSource::spawn(replay, DeviceModel::Psvr, "PS VR".into(), clock).expect("spawn");
        let motion = HidMotion::new(device, &skeleton);
        wait_until("the headset to finish", || motion.report_count() == 200);
        let frame = motion.frame().expect("frame");
        let standing = neutral_targets(&skeleton);
        let head = frame.head.expect("head");
        assert_eq!(head.translation, standing.head.translation);
        // 200 reports × 1 ms of device ticks at −0.5 rad/s about Y ≈ −0.1 rad.
        assert!(
            (yaw(head.rotation) + 0.1).abs() < 0.01,
            "{}",
            yaw(head.rotation)
        );
        assert_eq!(frame.left_hand, Some(standing.left_hand));
        assert!(motion.describe().contains("headset"));
    }

    #[test]
    fn a_hid_source_setting_survives_the_settings_file() {
        let mut settings = crate::settings::Settings::default();
        settings.avatar.source = crate::settings::SourceSetting::Hid {
            path: "/dev/hidraw3".into(),
            vendor_id: 0x054C,
            product_id: 0x0CE6,
        };
        let text = toml::to_string(&settings).expect("serializes");
        assert!(text.contains("kind = \"hid\""), "{text}");
        let back: crate::settings::Settings = toml::from_str(&text).expect("parses");
        assert_eq!(back.avatar.source, settings.avatar.source);
    }

    #[test]
    fn a_device_that_is_not_there_is_a_sentence() {
        let skeleton = pliant_avatar::mannequin::skeleton();
        let err = HidMotion::open(
            "/no/such/hidraw",
            0x054C,
            0xFFFF,
            &skeleton,
            SourceClock::start(),
        )
        .err()
        .expect("no such device")
        .to_string();
        assert!(
            err.contains("not connected") || err.contains("cannot list HID devices"),
            "{err}"
        );
        let devices = vec![HidDeviceInfo {
            path: "/dev/hidraw7".into(),
            vendor_id: 0x054C,
            product_id: 0x09CC,
            interface: 3,
            product: None,
            serial: None,
            model: Some(DeviceModel::DualShock4),
        }];
        let found = find_device(&devices, "/dev/hidraw2", 0x054C, 0x09CC).expect("by IDs");
        assert_eq!(
            found.path, "/dev/hidraw7",
            "a replugged pad is found by its IDs"
        );
        assert!(find_device(&devices, "/dev/hidraw2", 0x054C, 0x0CE6).is_none());
    }
}
