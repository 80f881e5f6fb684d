//! Line charts drawn with plotters into PNG files: the font is registered from embedded
//! bytes (no system font libraries), each chart gets axes with units, a grid and a legend.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use plotters::style::{FontStyle, register_font};

use crate::error::EvalError;

/// One line of a chart.
pub struct Series {
    /// Legend text.
    pub label: String,
    /// Line colour.
    pub color: RGBColor,
    /// Draw dashed (references) instead of solid.
    pub dashed: bool,
    /// (x, y) points in order of x.
    pub points: Vec<(f64, f64)>,
}

/// One chart panel.
pub struct Chart {
    /// Caption above the panel.
    pub title: String,
    /// x axis label with unit.
    pub x_label: String,
    /// y axis label with unit.
    pub y_label: String,
    /// The lines.
    pub series: Vec<Series>,
}

/// Colours of the four methods in the paper's order, then extras.
pub const PALETTE: [RGBColor; 16] = [
    RGBColor(120, 120, 120),
    RGBColor(214, 39, 40),
    RGBColor(31, 119, 180),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
    RGBColor(0, 0, 0),
    RGBColor(255, 152, 150),
    RGBColor(174, 199, 232),
    RGBColor(152, 223, 138),
    RGBColor(255, 187, 120),
    RGBColor(197, 176, 213),
    RGBColor(188, 189, 34),
    RGBColor(227, 119, 194),
];

/// The colour of the `i`-th series.
pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

static FONT: Once = Once::new();

/// Registers the embedded sans-serif font with plotters (once per process).
pub fn register_embedded_font() {
    FONT.call_once(|| {
        // The bytes are a valid TrueType font shipped with the crate; a failure would
        // only drop the text from the charts, so it is not an error worth surfacing.
        let _ = register_font(
            "sans-serif",
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        );
    });
}

pub(crate) fn plot_error(path: &Path, message: impl std::fmt::Display) -> EvalError {
    EvalError::Plot {
        path: path.to_path_buf(),
        message: message.to_string(),
    }
}

/// Creates `path`'s folder if needed.
pub fn ensure_folder(path: &Path) -> Result<(), EvalError> {
    if let Some(folder) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(folder).map_err(|source| EvalError::Io {
            path: path.to_path_buf(),
            source,
        })?;
    }
    Ok(())
}

/// Draws `charts` in a grid of `rows` × `cols` panels into a PNG of `size` pixels.
pub fn draw_charts(
    path: &Path,
    size: (u32, u32),
    rows: usize,
    cols: usize,
    charts: &[Chart],
) -> Result<(), EvalError> {
    register_embedded_font();
    ensure_folder(path)?;
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
    let areas = root.split_evenly((rows.max(1), cols.max(1)));
    for (chart, area) in charts.iter().zip(areas.iter()) {
        draw_chart(area, chart).map_err(|e| plot_error(path, e))?;
    }
    root.present().map_err(|e| plot_error(path, e))?;
    Ok(())
}

/// The x and y ranges covering every finite point, padded by 5 %.
fn ranges(chart: &Chart) -> (std::ops::Range<f64>, std::ops::Range<f64>) {
    let mut x = (f64::INFINITY, f64::NEG_INFINITY);
    let mut y = (f64::INFINITY, f64::NEG_INFINITY);
    for (px, py) in chart.series.iter().flat_map(|s| s.points.iter()) {
        if px.is_finite() && py.is_finite() {
            x = (x.0.min(*px), x.1.max(*px));
            y = (y.0.min(*py), y.1.max(*py));
        }
    }
    let pad = |(lo, hi): (f64, f64)| {
        if !(lo.is_finite() && hi.is_finite()) {
            return 0.0..1.0;
        }
        let span = (hi - lo).max(1e-6);
        (lo - 0.05 * span)..(hi + 0.05 * span)
    };
    let x = if x.0.is_finite() {
        x.0..x.1.max(x.0 + 1e-6)
    } else {
        0.0..1.0
    };
    (x, pad(y))
}

fn draw_chart<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    chart: &Chart,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (x_range, y_range) = ranges(chart);
    let mut ctx = ChartBuilder::on(area)
        .caption(&chart.title, ("sans-serif", 22))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(70)
        .build_cartesian_2d(x_range, y_range)?;
    ctx.configure_mesh()
        .x_desc(chart.x_label.as_str())
        .y_desc(chart.y_label.as_str())
        .label_style(("sans-serif", 15))
        .axis_desc_style(("sans-serif", 17))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()?;
    for series in &chart.series {
        let color = series.color;
        let points = series
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        let style = color.stroke_width(2);
        let anno = if series.dashed {
            ctx.draw_series(DashedLineSeries::new(points, 6, 4, style))?
        } else {
            ctx.draw_series(LineSeries::new(points, style))?
        };
        anno.label(series.label.as_str()).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + 24, y)], color.stroke_width(2))
        });
    }
    ctx.configure_series_labels()
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .label_font(("sans-serif", 15))
        .position(SeriesLabelPosition::UpperRight)
        .draw()?;
    Ok(())
}
