//! The paper's evaluations as runs anyone can repeat: tracking (Fig. 7–8), hits (§4.4) and
//! the §4.2 scenes, each writing CSV, plots and a JSON summary. Sits at the app's layer: it
//! drives `pliant-ik` and `pliant-sim` (and `pliant-render` for the scenes' contact
//! sheets) and must not be depended on by them. Charts are drawn with plotters.
//!
//! Each evaluation is one `run(&Options) -> Result<Report, EvalError>`; reports are
//! `serde::Serialize` (the `--json` output) and `Display` (a human table).
//!
//! # Quick start
//! ```no_run
//! use pliant_eval::{EvalAvatar, Methods, tracking};
//! let skeleton = pliant_avatar::mannequin::skeleton();
//! let mut options = tracking::TrackingOptions::new(EvalAvatar::new(&skeleton, None));
//! options.methods = Methods::All;
//! let report = tracking::run(&options).expect("tracking runs");
//! println!("{report}");
//! ```

#![cfg_attr(test, allow(clippy::unwrap_used))]

mod avatar_ref;
pub mod balance;
pub mod bench;
mod body;
mod csv;
mod error;
pub mod hit;
pub mod ik;
mod input;
pub mod matrix;
mod method;
mod plot;
pub mod probe;
pub mod report;
pub mod scenes;
pub mod tracking;
mod warmup;

pub use avatar_ref::EvalAvatar;
pub use error::EvalError;
pub use input::InputTiming;
pub use method::Methods;

/// Writes a report as pretty JSON to `path` (creating its folder).
pub fn write_json(path: &std::path::Path, report: &impl serde::Serialize) -> Result<(), EvalError> {
    let text = serde_json::to_string_pretty(report).map_err(|e| EvalError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e),
    })?;
    csv::write_text(path, &text)
}
