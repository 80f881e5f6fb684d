//! Keeping a settings file that does not parse: its new name beside the old one, and what
//! the app tells the user.

use std::path::{Path, PathBuf};

use super::schema::Settings;

/// What [`Settings::load_keeping_bad`] found.
#[derive(Debug)]
pub struct LoadOutcome {
    /// The settings to run with (the defaults after a problem).
    pub settings: Settings,
    /// What went wrong, for a banner.
    pub problem: Option<SettingsProblem>,
    /// Whether saving to the path may overwrite what is there (false when an unreadable
    /// file still sits at the path).
    pub may_save: bool,
}

/// Why the defaults are in use.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum SettingsProblem {
    /// The file did not parse; it now lives at `kept`.
    KeptBad {
        /// Where the old file was moved.
        kept: PathBuf,
        /// The parser's message.
        reason: String,
    },
    /// The file could not be read or set aside; it was left untouched.
    Unreadable(String),
}

impl std::fmt::Display for SettingsProblem {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            SettingsProblem::KeptBad { kept, reason } => write!(
                f,
                "the settings file did not parse ({}); it was kept as {} and the defaults are in use",
                reason.trim(),
                kept.display()
            ),
            SettingsProblem::Unreadable(text) => {
                write!(f, "{text}; the defaults are in use and nothing is saved")
            }
        }
    }
}

/// `<path>.bad-<YYYYMMDDTHHMMSSZ>` beside `path`, with `-2`, `-3` … added when a file of
/// that name already exists (two bad starts in one second must not overwrite each other).
pub(super) fn bad_copy_path(path: &Path, now: std::time::SystemTime) -> PathBuf {
    let secs = now
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let mut name = path.file_name().unwrap_or_default().to_owned();
    name.push(format!(".bad-{}", utc_stamp(secs)));
    let first = path.with_file_name(&name);
    let mut candidate = first.clone();
    let mut n = 2;
    while candidate.exists() {
        let mut numbered = name.clone();
        numbered.push(format!("-{n}"));
        candidate = path.with_file_name(numbered);
        n += 1;
    }
    candidate
}

/// Unix seconds as `YYYYMMDDTHHMMSSZ` (proleptic Gregorian, UTC), by the days-from-civil
/// inverse in Howard Hinnant's "chrono-Compatible Low-Level Date Algorithms".
fn utc_stamp(unix_secs: u64) -> String {
    let days = (unix_secs / 86_400) as i64;
    let rem = unix_secs % 86_400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}T{:02}{:02}{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::test_dir::temp_dir;

    #[test]
    fn a_file_that_does_not_parse_is_kept_byte_for_byte_and_not_overwritten() {
        let dir = temp_dir("keepbad");
        std::fs::create_dir_all(&dir).expect("dir");
        let path = dir.join("settings.toml");
        let garbage = b"[stream\nwidth = \xff 12\n";
        std::fs::write(&path, garbage).expect("writes");
        let outcome = Settings::load_keeping_bad(&path);
        assert_eq!(outcome.settings, Settings::default());
        assert!(outcome.may_save);
        let Some(SettingsProblem::KeptBad { kept, .. }) = &outcome.problem else {
            panic!("expected a kept file, got {:?}", outcome.problem);
        };
        assert!(
            kept.file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with("settings.toml.bad-")),
            "{}",
            kept.display()
        );
        assert_eq!(std::fs::read(kept).expect("kept file"), garbage);
        assert!(!path.exists(), "the bad file moved away");
        // Saving the defaults now writes a new file and leaves the kept one alone.
        outcome.settings.save(&path).expect("saves");
        assert_eq!(std::fs::read(kept).expect("kept file"), garbage);
        // A second bad start in the same second gets its own name.
        std::fs::write(&path, garbage).expect("writes");
        let again = Settings::load_keeping_bad(&path);
        let Some(SettingsProblem::KeptBad { kept: second, .. }) = &again.problem else {
            panic!("expected a kept file");
        };
        assert_ne!(second, kept);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn utc_stamps_match_known_dates() {
        assert_eq!(utc_stamp(0), "19700101T000000Z");
        // 2000-02-29 12:34:56 UTC, a leap day.
        assert_eq!(utc_stamp(951_827_696), "20000229T123456Z");
        assert_eq!(utc_stamp(1_798_761_599), "20261231T235959Z");
    }
}
