//! The pure decode state of one HID device: reports in, a [`TrackingFrame`] and a device
//! orientation out. No thread, no hidapi: tests feed it fixture bytes.
//!
//! # Device axes
//! Both kinds are read in the frame OpenHMD and SDL use for a device in front of (or on) the
//! performer: +X to the performer's right, +Y up, +Z back toward the performer. Our avatar
//! faces +Z with its left hand at +X, so that frame is ours turned half a turn about +Y
//! ([`WORLD_FROM_DEVICE_AXES`]); a rotation the device measures is conjugated by it. The
//! decoders' public references give the byte layouts, not the axes: this frame is assumed.

use glam::{Quat, Vec3};
use pliant_avatar::RigidTransform;

use super::HidDecodeError;
use super::ds4::decode_ds4;
use super::dualsense::decode_dualsense;
use super::enumerate::DeviceModel;
use super::filter::ComplementaryFilter;
use super::gamepad::PadState;
use super::psvr::{PSVR_TICK_BITS, decode_psvr};
use super::rift::decode_rift;
use crate::frame::TrackingFrame;

/// Where a headset IMU's head is placed (it has no position): the mannequin's head joint.
pub const NEUTRAL_HEAD_IN_WORLD: Vec3 = Vec3::new(0.0, 1.45, 0.0);

/// Our world axes from the device axes (see the module notes): half a turn about +Y.
pub const WORLD_FROM_DEVICE_AXES: Quat = Quat::from_xyzw(0.0, 1.0, 0.0, 0.0);

/// Gaps between pad IMU reports longer than this are not integrated (s).
const MAX_PAD_STEP_S: f64 = 0.1;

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
    /// A pad's last IMU report time (it has no usable tick: the arrival time steps it).
    pad_imu_at: Option<f64>,
    /// A pad's filter orientation that counts as "no rotation" (set at the first IMU
    /// report and by the PS button).
    pad_reference: Option<Quat>,
    pad_ps_held: bool,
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
            pad_imu_at: None,
            pad_reference: None,
            pad_ps_held: false,
        }
    }

    /// The device model.
    pub fn model(&self) -> DeviceModel {
        self.model
    }

    /// Decodes one report received at `now` into the frame. Gamepads set both hands'
    /// analog triggers (L2 left, R2 right) and buttons, and turn their IMU into
    /// [`HidTrack::orientation`]; headsets set the head orientation (complementary filter)
    /// at [`NEUTRAL_HEAD_IN_WORLD`].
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
                self.apply_pad(&pad, now);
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
        let head = in_world_axes(self.filter.orientation());
        let frame = self.frame.get_or_insert_with(TrackingFrame::default);
        frame.head = Some(RigidTransform::new(NEUTRAL_HEAD_IN_WORLD, head));
        frame.timestamp = now;
        Ok(())
    }

    fn apply_pad(&mut self, pad: &PadState, now: f64) {
        if let (Some(gyro), Some(accel)) = (pad.gyro, pad.accel) {
            let dt = self.pad_imu_at.map_or(0.0, |at| now - at);
            // A first report or a gap only levels the filter; it integrates real steps.
            let step = if (0.0..=MAX_PAD_STEP_S).contains(&dt) {
                dt
            } else {
                0.0
            };
            self.filter.update(gyro, accel, step as f32);
            self.pad_imu_at = Some(now);
            if self.pad_reference.is_none() {
                self.pad_reference = Some(self.filter.orientation());
            }
        }
        // The PS button (on press) makes the pad's current orientation "straight ahead".
        if pad.buttons.ps && !self.pad_ps_held {
            self.recentre();
        }
        self.pad_ps_held = pad.buttons.ps;
        let frame = self.frame.get_or_insert_with(TrackingFrame::default);
        pad.apply_to(frame);
        frame.timestamp = now;
    }

    /// The device's rotation in our world: for a headset, `world_from_head` (level, looking
    /// ahead at the start); for a pad, how it has turned since it was first read (or since
    /// the PS button), as a world-frame rotation. `None` before any IMU data (a pad report
    /// without IMU, e.g. the Bluetooth minimal report).
    pub fn orientation(&self) -> Option<Quat> {
        let device = if self.model.is_headset() {
            self.last_at?;
            self.filter.orientation()
        } else {
            self.pad_reference?.inverse() * self.filter.orientation()
        };
        Some(in_world_axes(device))
    }

    /// Zeroes a headset's yaw; makes a pad's current orientation the reference.
    pub fn recentre(&mut self) {
        if self.model.is_headset() {
            self.filter.recentre();
        } else if self.pad_reference.is_some() {
            self.pad_reference = Some(self.filter.orientation());
        }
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

/// A rotation measured about device axes `a` is the same turn about our axes `C·a`:
/// conjugation by [`WORLD_FROM_DEVICE_AXES`].
fn in_world_axes(device: Quat) -> Quat {
    (WORLD_FROM_DEVICE_AXES * device * WORLD_FROM_DEVICE_AXES.inverse()).normalize()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The yaw of a rotation: where it turns the avatar's forward (+Z), about +Y.
    fn yaw(q: Quat) -> f32 {
        let forward = q * Vec3::Z;
        forward.x.atan2(forward.z)
    }

    #[test]
    fn headset_reports_drive_the_head_orientation() {
        let mut track = HidTrack::new(DeviceModel::RiftDk2);
        assert_eq!(track.orientation(), None, "nothing read yet");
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
        // The fixture turns at −0.5 rad/s about Y (gravity along Y): 0.4 s ≈ −0.2 rad yaw
        // (a turn about the vertical is the same in device and world axes).
        assert!(
            (yaw(head.rotation) + 0.2).abs() < 0.02,
            "{}",
            yaw(head.rotation)
        );
        let mut psvr = HidTrack::new(DeviceModel::Psvr);
        psvr.apply_report(&crate::hid::psvr::fixtures::level_turning(0, 0), 0.0)
            .expect("psvr");
        // The very first report's frame already carries the filter's estimate (its second
        // sample integrated 0.5 ms of the 1.05 rad/s turn).
        let first = psvr.frame().and_then(|f| f.head).expect("head");
        assert_eq!(Some(first.rotation), psvr.orientation());
        assert!(first.rotation != Quat::IDENTITY);
        assert!(psvr.apply_report(&[1, 2, 3], 0.0).is_err());
        assert_eq!(psvr.decode_errors, 1);
    }

    #[test]
    fn device_pitch_becomes_the_matching_world_pitch() {
        // A turn of +θ about the device's +X (the performer's right, our −X) is a turn of
        // −θ about our +X.
        let device_turn = Quat::from_rotation_x(0.3);
        let world = WORLD_FROM_DEVICE_AXES * device_turn * WORLD_FROM_DEVICE_AXES.inverse();
        assert!(world.angle_between(Quat::from_rotation_x(-0.3)) < 1e-6);
    }

    /// A DS4 USB report with an IMU reading: gyro (LSB) about the pad's axes, gravity on +Y.
    fn ds4_usb(gyro_lsb: [i16; 3], ps: bool) -> Vec<u8> {
        let mut r = crate::hid::ds4::fixtures::usb();
        r[7] = u8::from(ps);
        for (axis, value) in gyro_lsb.iter().enumerate() {
            r[13 + 2 * axis..15 + 2 * axis].copy_from_slice(&value.to_le_bytes());
        }
        r[19..25].copy_from_slice(&[0, 0, 0x00, 0x20, 0, 0]); // accel y = 8192 = 1 g
        r
    }

    #[test]
    fn a_turning_pad_rotates_from_its_first_report_and_the_ps_button_recentres() {
        let mut track = HidTrack::new(DeviceModel::DualShock4);
        // 0.5 rad/s yaw = 0.5 / (π/180/16) LSB ≈ 458.4 LSB; 1 s of 250 Hz reports.
        let lsb = (0.5 / crate::hid::gamepad::GYRO_RAD_PER_LSB).round() as i16;
        for i in 0..=250 {
            track
                .apply_report(&ds4_usb([0, lsb, 0], false), f64::from(i) * 0.004)
                .expect("decodes");
        }
        let turned = track.orientation().expect("pad IMU");
        assert!((yaw(turned) - 0.5).abs() < 0.01, "{}", yaw(turned));
        let frame = track.frame().expect("frame");
        assert_eq!(
            frame.right.trigger,
            Some(1.0),
            "R2 still drives the trigger"
        );
        // PS pressed: this orientation becomes the reference.
        track
            .apply_report(&ds4_usb([0, 0, 0], true), 1.004)
            .expect("decodes");
        assert!(
            track
                .orientation()
                .expect("pad")
                .angle_between(Quat::IDENTITY)
                < 1e-3
        );
    }

    #[test]
    fn a_pad_without_imu_reports_has_no_orientation() {
        let mut track = HidTrack::new(DeviceModel::DualShock4);
        let minimal = [0x01, 128, 128, 128, 128, 0x08, 0, 0, 51, 204];
        track.apply_report(&minimal, 0.0).expect("minimal");
        assert_eq!(track.orientation(), None);
        assert!(track.frame().is_some_and(|f| f.left.trigger.is_some()));
    }
}
