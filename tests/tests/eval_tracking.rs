//! `pliant eval tracking` in-process on the default avatar: the paper's 5 m/s sweep under
//! all four controllers, on the live (causal) input path at 60, 90 and 120 Hz and with the
//! paper's lookahead, must meet the project's targets; the CSV and PNG files must exist and
//! parse.

use pliant_eval::{EvalAvatar, InputTiming, Methods, tracking};
use pliant_sim::Controller;

/// Tells apart the output folders of tests running at once in this process.
static RUN: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Runs all four methods on the default (causal, 90 Hz) input, checks the CSV and PNG
/// files, and returns the report.
fn run_tracking() -> tracking::TrackingReport {
    run_tracking_with(InputTiming::Causal, tracking::DEFAULT_INPUT_HZ, true)
}

/// Runs all four methods with `input` at `input_hz`; checks the files when `files`.
fn run_tracking_with(input: InputTiming, input_hz: f64, files: bool) -> tracking::TrackingReport {
    run_tracking_at(input, input_hz, None, files)
}

/// The sweep with physics at `rate_hz` (`None`: the simulation's default, 120 Hz).
fn run_tracking_at(
    input: InputTiming,
    input_hz: f64,
    rate_hz: Option<f32>,
    files: bool,
) -> tracking::TrackingReport {
    let avatar = pliant_avatar::Avatar::builtin_default().expect("built-in avatar");
    let vertices = avatar.rest_vertices_by_bone();
    let dir = std::env::temp_dir().join(format!(
        "pliant-eval-tracking-{}-{}",
        std::process::id(),
        RUN.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    ));
    let mut options = tracking::TrackingOptions::new(EvalAvatar::new(
        &avatar.skeleton,
        Some(vertices.as_slice()),
    ));
    options.methods = Methods::All;
    options.input = input;
    options.input_rate_hz = Some(input_hz);
    if let Some(rate) = rate_hz {
        options.world.rate_hz = rate;
    }
    options.out_dir = files.then(|| dir.clone());
    let report = tracking::run(&options).expect("tracking runs");
    eprintln!("{report}");
    if !files {
        return report;
    }
    let json = serde_json::to_value(&report).expect("report serializes");
    assert_eq!(json["input"], "causal");
    assert_eq!(json["input_hz"], tracking::DEFAULT_INPUT_HZ);

    // Files: one CSV per method with numeric columns, and a decodable PNG.
    for method in Controller::ALL {
        let path = dir.join(format!("tracking_{}.csv", method.name()));
        let text = std::fs::read_to_string(&path).expect("csv exists");
        let mut lines = text.lines();
        let header: Vec<&str> = lines.next().expect("header").split(',').collect();
        assert_eq!(header[0], "time_s");
        assert!(header.contains(&"hand_err_m") && header.contains(&"elbow_sim_yaw_deg"));
        let mut rows = 0;
        for line in lines {
            let values: Vec<f64> = line
                .split(',')
                .map(|v| v.parse::<f64>().expect("numeric cell"))
                .collect();
            assert_eq!(values.len(), header.len());
            rows += 1;
        }
        assert!(rows > 200, "{rows} rows");
    }
    let png = image::open(dir.join("tracking.png")).expect("png decodes");
    assert!(png.width() >= 800 && png.height() >= 600);

    std::fs::remove_dir_all(dir).expect("clean up");
    report
}

#[test]
fn the_sweep_writes_its_files_and_ranks_the_methods_like_the_paper() {
    let report = run_tracking();
    let peak = |c| report.method(c).expect("method ran").peak_err_m;
    // The paper's ordering PLIANT < PD-STRONG < PD-WEAK.
    assert!(peak(Controller::Pliant) < peak(Controller::PdStrong));
    assert!(peak(Controller::PdStrong) < peak(Controller::PdWeak));
}

/// Live (causal) input at 60, 90 and 120 Hz: PLIANT adds at most 1 cm to ONEWAY's peak error
/// (the input's own latency, which every method shares) and 5 mm to its mean error while
/// moving, overshoots at most 1 cm and settles within 0.15 s; PD-WEAK's peak is at least
/// three times PLIANT's.
#[test]
fn on_the_live_input_path_pliant_adds_almost_nothing_to_the_inputs_own_latency() {
    for hz in [60.0, 90.0, 120.0] {
        let report = run_tracking_with(InputTiming::Causal, hz, false);
        assert_live_targets(&report, &format!("{hz} Hz"));
    }
}

/// The same targets do not hinge on the physics rate: a held 60 Hz sample turns a joint by
/// a whole input interval's angle in one physics step, so a faster physics rate makes the
/// steps of the goal steeper (the elbow at 150 rad/s for one step at 240 Hz).
#[test]
fn the_live_targets_hold_at_60_and_240_hz_physics() {
    for rate in [60.0, 240.0] {
        let report = run_tracking_at(InputTiming::Causal, 60.0, Some(rate), false);
        assert_live_targets(&report, &format!("60 Hz input, {rate} Hz physics"));
    }
}

/// PLIANT's live-input targets against ONEWAY and PD-WEAK in one report.
fn assert_live_targets(report: &tracking::TrackingReport, hz: &str) {
    let oneway = report.method(Controller::Oneway).expect("method ran");
    let limits = SweepLimits {
        peak: oneway.peak_err_m + 0.010,
        moving: oneway.moving_err_m + 0.005,
        overshoot: 0.010,
        settle: 0.15,
    };
    assert_pliant_within(report, hz, &limits);
}

/// The largest PLIANT errors a sweep may show (m, m, m, s).
struct SweepLimits {
    peak: f64,
    moving: f64,
    overshoot: f64,
    settle: f64,
}

/// PLIANT within `limits`, and PD-WEAK's peak at least three times PLIANT's.
fn assert_pliant_within(report: &tracking::TrackingReport, label: &str, limits: &SweepLimits) {
    let pliant = report.method(Controller::Pliant).expect("method ran");
    let weak = report.method(Controller::PdWeak).expect("method ran");
    let checks = [
        ("peak", pliant.peak_err_m, limits.peak),
        ("moving", pliant.moving_err_m, limits.moving),
        ("overshoot", pliant.overshoot_m, limits.overshoot),
        (
            "settle",
            pliant.settle_s.unwrap_or(f64::INFINITY),
            limits.settle,
        ),
    ];
    for (what, value, limit) in checks {
        assert!(value <= limit, "{label}: PLIANT {what} {value} > {limit}");
    }
    assert!(
        weak.peak_err_m >= 3.0 * pliant.peak_err_m,
        "{label}: PD-WEAK peak {} vs PLIANT {}",
        weak.peak_err_m,
        pliant.peak_err_m
    );
}

/// The paper's setting (the sample for a step's end known before the step, an upper bound
/// no live source reaches): PLIANT within 3 cm at the peak, 1 cm while moving, settled
/// within 0.1 s; ONEWAY exact.
#[test]
fn with_the_papers_lookahead_the_sweep_meets_the_project_tracking_targets() {
    let report = run_tracking_with(InputTiming::Lookahead, 120.0, false);
    let limits = SweepLimits {
        peak: 0.03,
        moving: 0.01,
        overshoot: 0.01,
        settle: 0.10,
    };
    assert_pliant_within(&report, "lookahead", &limits);
    let get = |c| report.method(c).expect("method ran");
    let pliant = get(Controller::Pliant);
    let strong = get(Controller::PdStrong);
    let oneway = get(Controller::Oneway);
    assert!(
        pliant.peak_err_m <= 1.5 * strong.peak_err_m,
        "PLIANT peak {} vs PD-STRONG {}",
        pliant.peak_err_m,
        strong.peak_err_m
    );
    assert!(
        oneway.peak_err_m < 1e-3,
        "ONEWAY peak {}",
        oneway.peak_err_m
    );
}
