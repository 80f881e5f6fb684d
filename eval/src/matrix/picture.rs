//! The matrix's files: the table as CSV and JSON, and a bar chart of the worst margin of
//! each kind of case (which avatar is closest to failing it).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::MatrixCase;
use crate::csv;
use crate::error::EvalError;
use crate::plot::{ensure_folder, register_embedded_font};

/// Writes `matrix.csv`, `matrix.json` and `matrix.png` into `dir`.
pub fn write_all(dir: &Path, cases: &[MatrixCase]) -> Result<Vec<PathBuf>, EvalError> {
    let csv_path = dir.join("matrix.csv");
    let mut text = String::from("avatar,case,pass,worst_ratio,why\n");
    for c in cases {
        text.push_str(&format!(
            "{},{},{},{:.6},\"{}\"\n",
            c.avatar.replace(',', " "),
            c.case,
            c.pass,
            c.worst_ratio,
            c.why.replace('"', "'")
        ));
    }
    csv::write_text(&csv_path, &text)?;
    let json_path = dir.join("matrix.json");
    crate::write_json(&json_path, &cases)?;
    let png_path = dir.join("matrix.png");
    draw_worst(&png_path, cases)?;
    Ok(vec![csv_path, json_path, png_path])
}

/// The kind of a case: its name without the parts that vary (`hit-back-10kg-k1` → itself,
/// `barrage-500` → `barrage`).
fn kind(case: &str) -> String {
    if case.starts_with("barrage") {
        "barrage".into()
    } else {
        case.to_string()
    }
}

fn draw_worst(path: &Path, cases: &[MatrixCase]) -> Result<(), EvalError> {
    let mut worst: BTreeMap<String, (f64, String)> = BTreeMap::new();
    for c in cases {
        let ratio = if c.worst_ratio.is_finite() {
            c.worst_ratio
        } else {
            2.0
        };
        let entry = worst
            .entry(kind(&c.case))
            .or_insert((f64::NEG_INFINITY, String::new()));
        if ratio > entry.0 {
            *entry = (ratio, c.avatar.clone());
        }
    }
    let bars: Vec<(String, f64, String)> = worst.into_iter().map(|(k, (r, a))| (k, r, a)).collect();
    let plot_error = |e: &dyn std::fmt::Display| EvalError::Plot {
        path: path.to_path_buf(),
        message: e.to_string(),
    };
    register_embedded_font();
    ensure_folder(path)?;
    let height = 80 + 22 * bars.len() as u32;
    let root = BitMapBackend::new(path, (1200, height)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_error(&e))?;
    let top = bars.iter().map(|b| b.1).fold(1.2_f64, f64::max).min(2.0);
    let mut chart = ChartBuilder::on(&root)
        .caption(
            "Worst case of each kind: measured / limit (≤ 1 passes)",
            ("sans-serif", 20),
        )
        .margin(10)
        .x_label_area_size(30)
        .y_label_area_size(220)
        .build_cartesian_2d(0.0..top, 0..bars.len())
        .map_err(|e| plot_error(&e))?;
    chart
        .configure_mesh()
        .y_labels(bars.len())
        .y_label_formatter(&|i| bars.get(*i).map_or(String::new(), |b| b.0.clone()))
        .x_desc("measured / limit")
        .draw()
        .map_err(|e| plot_error(&e))?;
    chart
        .draw_series(bars.iter().enumerate().map(|(i, (_, ratio, _))| {
            let colour = if *ratio <= 1.0 {
                RGBColor(44, 160, 44)
            } else {
                RGBColor(214, 39, 40)
            };
            Rectangle::new([(0.0, i), (ratio.min(top), i + 1)], colour.filled())
        }))
        .map_err(|e| plot_error(&e))?;
    chart
        .draw_series(bars.iter().enumerate().map(|(i, (_, ratio, avatar))| {
            Text::new(
                format!("{avatar} ({ratio:.2})"),
                (0.01, i),
                ("sans-serif", 13),
            )
        }))
        .map_err(|e| plot_error(&e))?;
    chart
        .draw_series(std::iter::once(PathElement::new(
            vec![(1.0, 0), (1.0, bars.len())],
            BLACK,
        )))
        .map_err(|e| plot_error(&e))?;
    root.present().map_err(|e| plot_error(&e))?;
    Ok(())
}
