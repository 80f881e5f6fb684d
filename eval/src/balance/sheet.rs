//! A push's contact sheet: the body as a stick figure at a few moments after the impact,
//! seen from the side the push crosses (the push runs left to right) and from above, drawn
//! with plotters so it needs no GPU. Planted feet are green, a swinging foot orange, the
//! cube grey.

use std::path::Path;

use glam::Vec3;
use plotters::prelude::*;

use super::PushDirection;
use super::record::BalanceTrace;
use crate::error::EvalError;
use crate::plot::{ensure_folder, plot_error, register_embedded_font};

/// Seconds after the impact of each column.
const MOMENTS_S: [f64; 7] = [0.0, 0.15, 0.3, 0.5, 0.8, 1.2, 2.0];
/// Pixels of one tile.
const TILE: (u32, u32) = (260, 330);

/// Draws `trace`'s contact sheet into `path`.
pub fn draw(path: &Path, trace: &BalanceTrace, title: &str) -> Result<(), EvalError> {
    register_embedded_font();
    ensure_folder(path)?;
    let columns = MOMENTS_S.len() as u32;
    let size = (TILE.0 * columns, 2 * TILE.1 + 40);
    let root = BitMapBackend::new(path, size).into_drawing_area();
    root.fill(&WHITE).map_err(|e| plot_error(path, e))?;
    let (head, body) = root.split_vertically(40);
    head.draw(&Text::new(
        title.to_string(),
        (10, 8),
        ("sans-serif", 22).into_font(),
    ))
    .map_err(|e| plot_error(path, e))?;
    let tiles = body.split_evenly((2, columns as usize));
    let t_impact = trace.summary.impact_s.unwrap_or(0.0);
    let direction = trace.summary.direction.flight();
    let across = Vec3::Y.cross(direction).normalize_or(Vec3::X);
    let origin = trace
        .samples
        .first()
        .and_then(|s| s.joints.first().map(|j| j.1))
        .unwrap_or(Vec3::ZERO);
    for (c, moment) in MOMENTS_S.iter().enumerate() {
        let at = t_impact + moment;
        let Some(sample) = trace
            .samples
            .iter()
            .find(|s| s.t >= at - 1e-9)
            .or(trace.samples.last())
        else {
            continue;
        };
        for (row, side_view) in [(0, true), (1, false)] {
            // Side view: along the push (x) and up (y); top view: along the push and across.
            let project = |p: Vec3| {
                let d = p - origin;
                let x = f64::from(d.dot(direction));
                let y = if side_view {
                    f64::from(p.y)
                } else {
                    f64::from(d.dot(across))
                };
                (x, y)
            };
            let area = &tiles[row * columns as usize + c];
            let y_range = if side_view { -0.05..1.9 } else { -0.8..0.8 };
            let label = if side_view {
                format!("+{moment:.2} s  side")
            } else {
                format!("+{moment:.2} s  top")
            };
            let mut chart = ChartBuilder::on(area)
                .caption(label, ("sans-serif", 15))
                .margin(6)
                .build_cartesian_2d(-0.8..1.2, y_range)
                .map_err(|e| plot_error(path, e))?;
            if side_view {
                chart
                    .draw_series(std::iter::once(PathElement::new(
                        vec![(-0.8, 0.0), (1.2, 0.0)],
                        RGBColor(150, 120, 90).stroke_width(2),
                    )))
                    .map_err(|e| plot_error(path, e))?;
            }
            let joint = |b| sample.joints.iter().find(|(j, _)| *j == b).map(|j| j.1);
            let lines = trace.bones.iter().filter_map(|&(b, parent)| {
                Some(vec![project(joint(parent?)?), project(joint(b)?)])
            });
            chart
                .draw_series(
                    lines.map(|l| PathElement::new(l, RGBColor(31, 119, 180).stroke_width(3))),
                )
                .map_err(|e| plot_error(path, e))?;
            for (i, foot) in sample.feet.iter().enumerate() {
                let color = if sample.planted[i] {
                    RGBColor(44, 160, 44)
                } else {
                    RGBColor(255, 127, 14)
                };
                chart
                    .draw_series(std::iter::once(Circle::new(
                        project(*foot),
                        5,
                        color.filled(),
                    )))
                    .map_err(|e| plot_error(path, e))?;
            }
            if let Some(cube) = sample.cube {
                let (x, y) = project(cube);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x - 0.1, y - 0.1), (x + 0.1, y + 0.1)],
                        RGBColor(120, 120, 120).filled(),
                    )))
                    .map_err(|e| plot_error(path, e))?;
            }
        }
    }
    root.present().map_err(|e| plot_error(path, e))?;
    Ok(())
}

/// The file stem of a case (`chest_20kg`).
pub fn stem(direction: PushDirection, mass_kg: f32) -> String {
    format!("{}_{}kg", direction.name(), mass_kg).replace('.', "p")
}
