//! A tiny numeric CSV writer (every column is a number; the header names them).

use std::fmt::Write as _;
use std::path::Path;

use crate::error::EvalError;

/// Writes `header` and `rows` (each as long as the header) to `path`, creating its folder.
pub fn write_numeric(path: &Path, header: &[String], rows: &[Vec<f64>]) -> Result<(), EvalError> {
    let mut text = header.join(",");
    text.push('\n');
    for row in rows {
        for (i, v) in row.iter().enumerate() {
            if i > 0 {
                text.push(',');
            }
            // Non-finite values would not parse back as numbers; write them as empty.
            if v.is_finite() {
                let _ = write!(text, "{v:.6}");
            }
        }
        text.push('\n');
    }
    write_text(path, &text)
}

/// Writes `text` to `path`, creating its folder.
pub fn write_text(path: &Path, text: &str) -> Result<(), EvalError> {
    let io = |source| EvalError::Io {
        path: path.to_path_buf(),
        source,
    };
    if let Some(folder) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(folder).map_err(io)?;
    }
    std::fs::write(path, text).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_header_and_numeric_rows() {
        let dir = std::env::temp_dir().join(format!("pliant-eval-csv-{}", std::process::id()));
        let path = dir.join("a.csv");
        write_numeric(
            &path,
            &["t".to_string(), "d".to_string()],
            &[vec![0.0, 1.5], vec![0.5, f64::NAN]],
        )
        .unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(text, "t,d\n0.000000,1.500000\n0.500000,\n");
        std::fs::remove_dir_all(dir).unwrap();
    }
}
