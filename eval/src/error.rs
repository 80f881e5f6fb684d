//! The evaluations' error type.

use std::path::PathBuf;

/// Why an evaluation could not run or write its output.
#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    /// The simulation refused the setup (avatar, gift, spring).
    #[error("simulation: {0}")]
    Sim(#[from] pliant_sim::SimError),
    /// An option is out of range or unknown.
    #[error("invalid option: {0}")]
    InvalidOption(String),
    /// A scene could not be played (its event or step was refused).
    #[error(transparent)]
    Scene(#[from] pliant_scenes::SceneError),
    /// The avatar lacks a bone the evaluation measures.
    #[error("the avatar has no {0} bone")]
    MissingBone(pliant_avatar::HumanoidBone),
    /// Writing an output file failed.
    #[error("cannot write {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// Drawing a plot failed.
    #[error("cannot draw {path}: {message}")]
    Plot {
        /// The image file.
        path: PathBuf,
        /// The plotting backend's message.
        message: String,
    },
}
