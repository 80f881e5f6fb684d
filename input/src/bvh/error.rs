//! Errors of the BVH parser: each names its line and says what was expected.

/// Why a BVH file could not be parsed; `line` is 1-based.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("BVH line {line}: {kind}")]
pub struct BvhError {
    /// Where the problem is.
    pub line: usize,
    /// What it is.
    pub kind: BvhErrorKind,
}

/// The kinds of [`BvhError`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BvhErrorKind {
    /// The file ended early.
    #[error("the file ends where {expected} was expected")]
    UnexpectedEnd {
        /// What was expected.
        expected: String,
    },
    /// Another token was found.
    #[error("expected {expected}, found {found:?}")]
    Expected {
        /// What was expected.
        expected: String,
        /// What was there.
        found: String,
    },
    /// A number could not be read.
    #[error("{token:?} is not a number")]
    BadNumber {
        /// The token.
        token: String,
    },
    /// A CHANNELS line lists a different number of channels than it declares.
    #[error("CHANNELS declares {declared} channels but lists {listed} (then {found:?})")]
    ChannelCount {
        /// The declared count.
        declared: usize,
        /// Channel names found.
        listed: usize,
        /// The token that is not a channel.
        found: String,
    },
    /// A CHANNELS count outside 0..=6 or a repeated channel.
    #[error("invalid CHANNELS: {0}")]
    BadChannels(String),
    /// A frame line has the wrong number of values.
    #[error("frame {frame} has {got} values, the hierarchy needs {expected}")]
    FrameLength {
        /// Zero-based frame index.
        frame: usize,
        /// Values needed.
        expected: usize,
        /// Values found.
        got: usize,
    },
    /// Fewer frame lines than `Frames:` declares (a truncated file).
    #[error("Frames: declares {declared} frames but only {found} are present (truncated?)")]
    MissingFrames {
        /// Declared.
        declared: usize,
        /// Present.
        found: usize,
    },
    /// More frame lines than declared.
    #[error("more frame lines than the {declared} that Frames: declares")]
    ExtraFrames {
        /// Declared.
        declared: usize,
    },
    /// No ROOT, or a size limit was exceeded.
    #[error("{0}")]
    Structure(String),
}
