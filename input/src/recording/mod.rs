//! Own recordings: tracking frames as versioned JSON lines ([`frames`]) and raw VMC
//! datagrams with receive times ([`packets`]).
//!
//! # Frame file (`.pliantrec`, format `pliant-tracking-frames`, version 1)
//! UTF-8 text, one JSON object per line. Line 1 is the header
//! `{"format":"pliant-tracking-frames","version":1,"source":"…"}`; every further line is one
//! [`crate::TrackingFrame`] as serde writes it. Floats are written in their shortest
//! round-trip form, so reading gives back the same bits (non-finite values cannot be
//! recorded and are refused when recording).
//!
//! # Packet log (`.vmclog`, format `pliant-vmc-packets`, version 1)
//! Line 1 is a JSON header `{"format":"pliant-vmc-packets","version":1,"port":39539}`
//! ended by `\n`; then binary records, each `t_ns: u64 LE` (nanoseconds since recording
//! start), `len: u32 LE`, then `len` bytes of the datagram exactly as received. A log replays
//! into [`crate::vmc::VmcState`], the receiver's own decode path.

pub mod frames;
pub mod packets;

/// Errors reading or writing recordings.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// File or stream error.
    #[error("recording I/O error: {0}")]
    Io(#[from] std::io::Error),
    /// The header line is missing or not ours.
    #[error("not a {expected} recording: {detail}")]
    BadHeader {
        /// The expected format name.
        expected: &'static str,
        /// What was wrong.
        detail: String,
    },
    /// A version this build cannot read.
    #[error("{format} version {found} is not supported (this build reads version {supported})")]
    UnsupportedVersion {
        /// Format name.
        format: &'static str,
        /// Version in the file.
        found: u32,
        /// Version supported.
        supported: u32,
    },
    /// A frame line is not valid JSON for a frame.
    #[error("line {line}: {detail}")]
    BadFrame {
        /// One-based line number.
        line: usize,
        /// Parser message.
        detail: String,
    },
    /// A frame holds NaN or infinity, which the format cannot carry exactly.
    #[error("frame at t = {timestamp} has non-finite numbers and cannot be recorded")]
    NonFinite {
        /// The frame's timestamp.
        timestamp: f64,
    },
    /// A packet record is cut short.
    #[error("packet log truncated in record {record}")]
    Truncated {
        /// Zero-based record index.
        record: usize,
    },
    /// A packet is larger than any datagram.
    #[error("packet record {record} claims {len} bytes, more than a datagram can hold")]
    Oversized {
        /// Zero-based record index.
        record: usize,
        /// Claimed length.
        len: u32,
    },
}
