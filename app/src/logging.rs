//! Logging: one `tracing` subscriber for the whole process. It honours `RUST_LOG` (default:
//! `info` for pliant's own crates, `warn` for dependencies), writes to stderr and, for the
//! app and the headless server, to `pliant.log` beside the settings file, capped in size
//! (at [`LOG_CAP_BYTES`] the file is renamed to `pliant.log.1`, replacing the previous one,
//! and a new one begins). Warnings and errors are also kept in memory ([`recent`]) for the
//! GUI's Log panel.

use std::collections::VecDeque;
use std::fs::File;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use crate::sync::MutexExt as _;
use tracing::field::{Field, Visit};
use tracing::{Event, Level, Subscriber};
use tracing_subscriber::layer::{Context, SubscriberExt as _};
use tracing_subscriber::util::SubscriberInitExt as _;
use tracing_subscriber::{EnvFilter, Layer};

/// The filter when `RUST_LOG` is unset: pliant's crates at `info`, the rest at `warn`.
pub const DEFAULT_FILTER: &str = "warn,pliant=info,pliant_app=info,pliant_avatar=info,\
pliant_ik=info,pliant_sim=info,pliant_input=info,pliant_render=info,pliant_eval=info";

/// The log file's size cap: past it the file is rotated once (`pliant.log.1`).
pub const LOG_CAP_BYTES: u64 = 4 * 1024 * 1024;

/// How many warnings and errors the Log panel keeps.
pub const KEPT_LINES: usize = 500;

/// One warning or error, for the Log panel.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LogLine {
    /// Seconds since the subscriber was installed.
    pub at_s: u64,
    /// `WARN` or `ERROR`.
    pub level: Level,
    /// The module that logged it.
    pub target: String,
    /// The message and fields.
    pub text: String,
}

static RECENT: OnceLock<Mutex<VecDeque<LogLine>>> = OnceLock::new();
static STARTED: OnceLock<std::time::Instant> = OnceLock::new();

fn recent_lines() -> &'static Mutex<VecDeque<LogLine>> {
    RECENT.get_or_init(|| Mutex::new(VecDeque::with_capacity(KEPT_LINES)))
}

/// The warnings and errors logged so far (at most [`KEPT_LINES`], oldest first).
pub fn recent() -> Vec<LogLine> {
    recent_lines().lock_unpoisoned().iter().cloned().collect()
}

/// Forgets the kept warnings and errors (the Log panel's "Clear").
pub fn clear_recent() {
    recent_lines().lock_unpoisoned().clear();
}

/// The log file beside a settings file: `pliant.log` in the same folder.
pub fn log_path_beside(settings: &Path) -> PathBuf {
    settings.with_file_name("pliant.log")
}

/// Installs the subscriber: stderr always, `file` when given (its folder is created). A
/// file that cannot be opened is reported on stderr and left out. Installing twice (tests)
/// keeps the first.
pub fn init(file: Option<&Path>) {
    let filter =
        EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new(DEFAULT_FILTER));
    // Colours only for a terminal: piped into a file or another program they are noise.
    let stderr = tracing_subscriber::fmt::layer()
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .with_target(true);
    let mut file_error = None;
    let file_layer = file.and_then(|path| match CappedFile::open(path, LOG_CAP_BYTES) {
        Ok(capped) => Some(
            tracing_subscriber::fmt::layer()
                .with_ansi(false)
                .with_writer(Mutex::new(capped)),
        ),
        Err(e) => {
            file_error = Some(format!("log file {}: {e}", path.display()));
            None
        }
    });
    STARTED.get_or_init(std::time::Instant::now);
    let installed = tracing_subscriber::registry()
        .with(filter)
        .with(stderr)
        .with(file_layer)
        .with(KeepWarnings)
        .try_init()
        .is_ok();
    if installed && let Some(e) = file_error {
        tracing::warn!("{e}; logging to stderr only");
    }
}

/// Keeps WARN and ERROR events for [`recent`].
struct KeepWarnings;

impl<S: Subscriber> Layer<S> for KeepWarnings {
    fn on_event(&self, event: &Event<'_>, _ctx: Context<'_, S>) {
        let level = *event.metadata().level();
        if level > Level::WARN {
            return;
        }
        let mut text = MessageText::default();
        event.record(&mut text);
        let line = LogLine {
            at_s: STARTED.get().map_or(0, |t| t.elapsed().as_secs()),
            level,
            target: event.metadata().target().to_owned(),
            text: text.text(),
        };
        let mut lines = recent_lines().lock_unpoisoned();
        if lines.len() >= KEPT_LINES {
            lines.pop_front();
        }
        lines.push_back(line);
    }
}

/// An event's message followed by its other fields as `name=value`.
#[derive(Default)]
struct MessageText {
    message: String,
    fields: String,
}

impl MessageText {
    fn text(self) -> String {
        match (self.message.is_empty(), self.fields.is_empty()) {
            (_, true) => self.message,
            (true, false) => self.fields,
            (false, false) => format!("{} {}", self.message, self.fields),
        }
    }
}

impl Visit for MessageText {
    fn record_debug(&mut self, field: &Field, value: &dyn std::fmt::Debug) {
        use std::fmt::Write as _;
        if field.name() == "message" {
            let _ = write!(self.message, "{value:?}");
        } else {
            if !self.fields.is_empty() {
                self.fields.push(' ');
            }
            let _ = write!(self.fields, "{}={value:?}", field.name());
        }
    }

    fn record_str(&mut self, field: &Field, value: &str) {
        if field.name() == "message" {
            self.message.push_str(value);
        } else {
            self.record_debug(field, &value);
        }
    }
}

/// A log file that rotates once when it reaches its cap, so it never grows past about
/// twice the cap on disk.
pub struct CappedFile {
    path: PathBuf,
    file: File,
    written: u64,
    cap: u64,
}

impl CappedFile {
    /// Opens (appends to) `path`, creating its folder.
    pub fn open(path: &Path, cap: u64) -> std::io::Result<CappedFile> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)?;
        }
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)?;
        let written = file.metadata()?.len();
        Ok(CappedFile {
            path: path.to_owned(),
            file,
            written,
            cap,
        })
    }

    fn rotate(&mut self) -> std::io::Result<()> {
        let mut old = self.path.as_os_str().to_owned();
        old.push(".1");
        std::fs::rename(&self.path, PathBuf::from(old))?;
        self.file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&self.path)?;
        self.written = 0;
        Ok(())
    }
}

impl Write for CappedFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        if self.written > 0 && self.written + buf.len() as u64 > self.cap {
            self.rotate()?;
        }
        let n = self.file.write(buf)?;
        self.written += n as u64;
        Ok(n)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.file.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_file_rotates_at_its_cap_and_stays_bounded() {
        let dir = std::env::temp_dir().join(format!("pliant-log-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let path = dir.join("pliant.log");
        let mut file = CappedFile::open(&path, 100).expect("opens");
        // The fmt layer writes each formatted event with one `write_all`.
        for i in 0..50 {
            file.write_all(format!("line {i:04} of the log\n").as_bytes())
                .expect("writes");
        }
        let current = std::fs::metadata(&path).expect("current").len();
        let previous = std::fs::metadata(dir.join("pliant.log.1"))
            .expect("rotated")
            .len();
        assert!(current <= 100 && previous <= 100, "{current} {previous}");
        let text = std::fs::read_to_string(&path).expect("reads");
        assert!(text.ends_with("line 0049 of the log\n"), "{text}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn warnings_and_errors_are_kept_for_the_log_panel_and_info_is_not() {
        let subscriber = tracing_subscriber::registry().with(KeepWarnings);
        tracing::subscriber::with_default(subscriber, || {
            tracing::info!("just so you know");
            tracing::warn!(port = 39539, "VMC source went silent");
            tracing::error!("the sim thread panicked");
        });
        let lines = recent();
        assert!(
            lines
                .iter()
                .any(|l| l.level == Level::WARN && l.text == "VMC source went silent port=39539"),
            "{lines:?}"
        );
        assert!(lines.iter().any(|l| l.level == Level::ERROR));
        assert!(!lines.iter().any(|l| l.text.contains("just so you know")));
    }

    #[test]
    fn the_log_file_sits_beside_the_settings() {
        assert_eq!(
            log_path_beside(Path::new("/a/b/settings.toml")),
            PathBuf::from("/a/b/pliant.log")
        );
    }
}
