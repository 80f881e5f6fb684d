//! Listing HID devices and recognising the ones we decode.

use super::HidError;
use super::ds4::{DS4_PIDS, SONY_VID};
use super::dualsense::DUALSENSE_PIDS;
use super::psvr::{PSVR_PID, PSVR_SENSOR_INTERFACE};
use super::rift::{OCULUS_VID, RIFT_CV1_PID, RIFT_DK1_PID, RIFT_DK2_PID};

/// A device model we have a decoder for.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DeviceModel {
    /// Sony DualShock 4 (v1, v2, wireless adapter).
    DualShock4,
    /// Sony DualSense or DualSense Edge.
    DualSense,
    /// PS VR processor unit, sensor interface.
    Psvr,
    /// Oculus Rift DK1.
    RiftDk1,
    /// Oculus Rift DK2.
    RiftDk2,
    /// Oculus Rift CV1 headset interface.
    RiftCv1,
}

impl DeviceModel {
    /// Whether the model is a head-mounted IMU (rather than a gamepad).
    pub fn is_headset(self) -> bool {
        !matches!(self, DeviceModel::DualShock4 | DeviceModel::DualSense)
    }
}

/// Recognises a device by vendor, product and interface (`-1` when unknown).
pub fn classify(vendor_id: u16, product_id: u16, interface: i32) -> Option<DeviceModel> {
    match (vendor_id, product_id) {
        (SONY_VID, pid) if DS4_PIDS.contains(&pid) => Some(DeviceModel::DualShock4),
        (SONY_VID, pid) if DUALSENSE_PIDS.contains(&pid) => Some(DeviceModel::DualSense),
        // Only the sensor interface carries IMU reports; -1 = the backend did not say.
        (SONY_VID, PSVR_PID) if interface == PSVR_SENSOR_INTERFACE || interface == -1 => {
            Some(DeviceModel::Psvr)
        }
        (OCULUS_VID, RIFT_DK1_PID) => Some(DeviceModel::RiftDk1),
        (OCULUS_VID, RIFT_DK2_PID) => Some(DeviceModel::RiftDk2),
        (OCULUS_VID, RIFT_CV1_PID) if interface <= 0 => Some(DeviceModel::RiftCv1),
        _ => None,
    }
}

/// One HID device as enumerated.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct HidDeviceInfo {
    /// Platform path to open it with.
    pub path: String,
    /// USB vendor ID.
    pub vendor_id: u16,
    /// USB product ID.
    pub product_id: u16,
    /// Interface number (−1 if unknown).
    pub interface: i32,
    /// Product string, if readable.
    pub product: Option<String>,
    /// Serial number, if readable.
    pub serial: Option<String>,
    /// The model, when we have a decoder for it.
    pub model: Option<DeviceModel>,
}

/// Enumerates every HID device the process can see (an empty list on a machine without
/// any, not an error).
pub fn list_devices() -> Result<Vec<HidDeviceInfo>, HidError> {
    let api = hidapi::HidApi::new()?;
    Ok(api
        .device_list()
        .map(|d| HidDeviceInfo {
            path: d.path().to_string_lossy().into_owned(),
            vendor_id: d.vendor_id(),
            product_id: d.product_id(),
            interface: d.interface_number(),
            product: d.product_string().map(str::to_owned),
            serial: d.serial_number().map(str::to_owned),
            model: classify(d.vendor_id(), d.product_id(), d.interface_number()),
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_devices_are_classified() {
        assert_eq!(classify(0x054C, 0x09CC, 3), Some(DeviceModel::DualShock4));
        assert_eq!(classify(0x054C, 0x0CE6, 3), Some(DeviceModel::DualSense));
        assert_eq!(classify(0x054C, 0x09AF, 4), Some(DeviceModel::Psvr));
        assert_eq!(classify(0x054C, 0x09AF, 5), None, "control interface");
        assert_eq!(classify(0x2833, 0x0031, 0), Some(DeviceModel::RiftCv1));
        assert_eq!(classify(0x2833, 0x0031, 1), None, "Touch radio interface");
        assert_eq!(classify(0x046D, 0xC52B, 0), None);
        assert!(DeviceModel::Psvr.is_headset() && !DeviceModel::DualSense.is_headset());
    }

    #[test]
    fn enumeration_works_without_devices_or_fails_cleanly() {
        // CI containers usually have no HID devices and maybe no /sys/class/hidraw: either
        // a list or a typed error, never a panic.
        match list_devices() {
            Ok(devices) => assert!(devices.iter().all(|d| !d.path.is_empty())),
            Err(e) => assert!(!e.to_string().is_empty()),
        }
    }
}
