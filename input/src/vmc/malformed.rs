//! The error for a datagram or message that breaks VMC's rules, and the bundle nesting cap.

/// Bundles nested deeper than this are refused (VirtualMotionCapture nests one level; the cap
/// keeps a hostile datagram from recursing deep into the OSC decoder).
pub const MAX_BUNDLE_DEPTH: usize = 8;

/// Why a datagram or message was rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MalformedError {
    /// The bytes are not an OSC packet.
    #[error("not an OSC packet: {0}")]
    NotOsc(String),
    /// Bundles are nested deeper than [`MAX_BUNDLE_DEPTH`].
    #[error("bundles nested deeper than {MAX_BUNDLE_DEPTH}")]
    TooDeep,
    /// A known VMC address came with too few arguments.
    #[error("{address}: expected at least {expected} arguments, got {got}")]
    TooFewArguments {
        /// The OSC address.
        address: String,
        /// The minimum.
        expected: usize,
        /// What arrived.
        got: usize,
    },
    /// A known VMC address came with an argument of the wrong type.
    #[error("{address}: argument {index} should be {expected}")]
    WrongType {
        /// The OSC address.
        address: String,
        /// Zero-based argument index.
        index: usize,
        /// The expected OSC type.
        expected: &'static str,
    },
}
