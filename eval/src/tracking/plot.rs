//! `tracking.png`: d(t) of every method (Fig. 7) above the three joint angles, reference
//! dashed against each method (Fig. 8).

use std::path::Path;

use super::record::{MethodRun, TrackedJoint};
use crate::error::EvalError;
use crate::plot::{Chart, Series, color, draw_charts};

/// Draws the tracking figure.
pub fn draw(path: &Path, runs: &[MethodRun]) -> Result<(), EvalError> {
    let method_color = |run: &MethodRun| {
        let i = pliant_sim::Controller::ALL
            .iter()
            .position(|c| *c == run.method)
            .unwrap_or(0);
        color(i)
    };
    let mut charts = vec![Chart {
        title: "Right hand position error d(t) (5 m/s sweep)".to_string(),
        x_label: "time [s]".to_string(),
        y_label: "d [m]".to_string(),
        series: runs
            .iter()
            .map(|run| Series {
                label: run.method.name().to_string(),
                color: method_color(run),
                dashed: false,
                points: run.hands.iter().map(|h| (h.t, h.error())).collect(),
            })
            .collect(),
    }];
    for (i, joint) in TrackedJoint::ALL.iter().enumerate() {
        let title = match joint {
            TrackedJoint::RightShoulder => "Right shoulder, vertical-axis angle",
            TrackedJoint::RightElbow => "Right elbow, vertical-axis angle",
            TrackedJoint::Chest => "Chest, vertical-axis angle",
        };
        let mut series = Vec::new();
        if let Some(first) = runs.first() {
            series.push(Series {
                label: "reference (IK)".to_string(),
                color: plotters::style::RGBColor(0, 0, 0),
                dashed: true,
                points: first
                    .hands
                    .iter()
                    .zip(&first.joints)
                    .map(|(h, j)| (h.t, j[i].ref_yaw_deg))
                    .collect(),
            });
        }
        for run in runs {
            series.push(Series {
                label: run.method.name().to_string(),
                color: method_color(run),
                dashed: false,
                points: run
                    .hands
                    .iter()
                    .zip(&run.joints)
                    .map(|(h, j)| (h.t, j[i].sim_yaw_deg))
                    .collect(),
            });
        }
        charts.push(Chart {
            title: title.to_string(),
            x_label: "time [s]".to_string(),
            y_label: "angle [deg]".to_string(),
            series,
        });
    }
    // d(t) on top spanning the width is drawn as the first of a 2 × 2 grid.
    draw_charts(path, (1600, 1200), 2, 2, &charts)
}
