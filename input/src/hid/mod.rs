//! HID devices through hidapi: enumeration, pure report decoders (DualShock 4, DualSense,
//! PS VR, Rift), a complementary filter for IMU orientation, the pure per-device decode
//! state ([`HidTrack`]: triggers, buttons, head or pad orientation), a reading thread
//! that reports a device that disappears instead of failing, and rumble output reports
//! ([`rumble`]).
//!
//! hidapi's backend is chosen per OS in `Cargo.toml` (on Linux `linux-native-basic-udev`:
//! pure Rust, no system libudev). Opening `/dev/hidraw*` needs read and write permission
//! (a udev rule or root).

pub mod ds4;
pub mod dualsense;
pub mod enumerate;
pub mod filter;
pub mod gamepad;
pub mod psvr;
pub mod rift;
pub mod rumble;
pub mod source;
pub mod track;

pub use enumerate::{DeviceModel, HidDeviceInfo, classify, list_devices};
pub use filter::{ComplementaryFilter, ImuSample};
pub use gamepad::{PadButtons, PadReportKind, PadState};
pub use rumble::{
    Motors, PadRumble, ReportWriter, Rumble, RumblePad, open_rumble, rumble_pad, rumble_report,
};
pub use source::{HidSource, HidStatus, ReportReader};
pub use track::{HidTrack, NEUTRAL_HEAD_IN_WORLD, WORLD_FROM_DEVICE_AXES};

/// Why a report could not be decoded.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum HidDecodeError {
    /// Zero bytes.
    #[error("empty report")]
    Empty,
    /// Fewer bytes than the layout needs.
    #[error("report too short: {got} bytes, need {expected}")]
    Short {
        /// Bytes needed.
        expected: usize,
        /// Bytes present.
        got: usize,
    },
    /// A report ID this decoder does not know.
    #[error("unknown report ID 0x{0:02X}")]
    UnknownReport(u8),
    /// The Bluetooth CRC-32 does not match (corrupted in transit).
    #[error("checksum mismatch")]
    BadChecksum,
}

impl HidDecodeError {
    /// `Err(Short)` unless `report` has at least `expected` bytes.
    pub(crate) fn need(report: &[u8], expected: usize) -> Result<(), HidDecodeError> {
        if report.len() < expected {
            Err(HidDecodeError::Short {
                expected,
                got: report.len(),
            })
        } else {
            Ok(())
        }
    }
}

/// Why a report could not be read from or written to an open device.
#[derive(Debug, thiserror::Error)]
pub enum ReportIoError {
    /// hidapi failed: the device is gone or refused the report.
    #[error(transparent)]
    Api(#[from] hidapi::HidError),
    /// The device went away (a replayed device that ran out of reports).
    #[error("device disconnected")]
    Disconnected,
}

/// Errors of the hidapi layer (enumeration, opening).
#[derive(Debug, thiserror::Error)]
pub enum HidError {
    /// hidapi failed (no permission, device gone, backend error).
    #[error("hidapi: {0}")]
    Api(#[from] hidapi::HidError),
    /// The reading thread could not start.
    #[error("cannot start the HID thread: {0}")]
    Thread(#[from] std::io::Error),
}
