//! How commands print: JSON or text on stdout, one-line errors with an exit status.

use std::fmt;
use std::io::Write;

use super::EXIT_UNUSABLE;

/// A command's failure: a one-line message and the exit status it maps to.
#[derive(Debug)]
pub struct CliError {
    message: String,
    code: u8,
}

impl CliError {
    /// The input (file, device, adapter) is not usable: exit status 2.
    pub fn unusable(error: impl fmt::Display) -> Self {
        Self {
            message: one_line(&error.to_string()),
            code: EXIT_UNUSABLE,
        }
    }

    /// Any other failure: exit status 1.
    pub fn usage(error: impl fmt::Display) -> Self {
        Self {
            message: one_line(&error.to_string()),
            code: 1,
        }
    }

    /// The process exit status.
    pub fn exit_code(&self) -> u8 {
        self.code
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<anyhow::Error> for CliError {
    fn from(e: anyhow::Error) -> Self {
        Self::usage(format!("{e:#}"))
    }
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Writes a report as pretty JSON or as its text form.
pub fn print_report<T: serde::Serialize + fmt::Display>(
    report: &T,
    json: bool,
) -> Result<(), CliError> {
    let text = if json {
        serde_json::to_string_pretty(report).map_err(CliError::usage)?
    } else {
        report.to_string()
    };
    let mut out = std::io::stdout().lock();
    writeln!(out, "{text}").map_err(CliError::usage)
}

/// Writes a report that has no text form of its own: pretty JSON, or one `key: value` line
/// per field (nested values stay JSON).
pub fn print_fields<T: serde::Serialize>(report: &T, json: bool) -> Result<(), CliError> {
    let value = serde_json::to_value(report).map_err(CliError::usage)?;
    let text = match (&value, json) {
        (serde_json::Value::Object(fields), false) => fields
            .iter()
            .map(|(k, v)| format!("{k}: {v}"))
            .collect::<Vec<_>>()
            .join("\n"),
        _ => serde_json::to_string_pretty(&value).map_err(CliError::usage)?,
    };
    let mut out = std::io::stdout().lock();
    writeln!(out, "{text}").map_err(CliError::usage)
}
