//! `pliant eval hit` in-process on the default avatar (paper §4.4): 10 kg and 1 kg cubes at
//! 4.1 m/s into the avatar under every controller, relaxed and braced, on every target, with
//! the paper's simulation (`--paper`) and with pliant's: the paper's results, the head back
//! within 2 cm 1.5 s after the hit, PLIANT = PD-WEAK under a still input, and the files.

use pliant_eval::{EvalAvatar, Methods, hit};
use pliant_sim::{Controller, SimConfig};

/// Tells apart the output folders of tests running at once in this process.
static RUN: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Runs every method with 10 kg and 1 kg cubes, relaxed and braced, checks the CSV and PNG
/// files, and returns the report.
fn run_hit() -> hit::HitReport {
    run_hit_on(hit::HitTarget::HeadBack, SimConfig::default(), true)
}

/// Runs every method with 10 kg and 1 kg cubes, relaxed and braced, on `target` with `sim`;
/// checks the CSV and PNG files when `files`.
fn run_hit_on(target: hit::HitTarget, sim: SimConfig, files: bool) -> hit::HitReport {
    let avatar = pliant_avatar::Avatar::builtin_default().expect("built-in avatar");
    let vertices = avatar.rest_vertices_by_bone();
    let dir = std::env::temp_dir().join(format!(
        "pliant-eval-hit-{}-{}",
        std::process::id(),
        RUN.fetch_add(1, std::sync::atomic::Ordering::Relaxed)
    ));
    let mut options =
        hit::HitOptions::new(EvalAvatar::new(&avatar.skeleton, Some(vertices.as_slice())));
    options.methods = Methods::All;
    options.masses_kg = vec![10.0, 1.0];
    options.k_stiffs = vec![1.0, 9.0];
    options.target = target;
    options.sim = sim;
    options.out_dir = files.then(|| dir.clone());
    let report = hit::run(&options).expect("hit runs");
    eprintln!("{report}");
    if !files {
        return report;
    }

    let text = std::fs::read_to_string(dir.join("hit.csv")).expect("csv exists");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(header[0], "time_s");
    assert_eq!(header.len(), 1 + 2 * report.runs.len());
    let mut rows = 0;
    for line in lines {
        // Cube velocities are empty once the cube has despawned; the rest must be numbers.
        for (i, cell) in line.split(',').enumerate() {
            if cell.is_empty() {
                assert!(header[i].starts_with("cube_v"), "empty {}", header[i]);
            } else {
                cell.parse::<f64>().expect("numeric cell");
            }
        }
        rows += 1;
    }
    assert!(rows > 200, "{rows} rows");
    let png = image::open(dir.join("hit.png")).expect("png decodes");
    assert!(png.width() >= 800 && png.height() >= 600);
    std::fs::remove_dir_all(dir).expect("clean up");
    report
}

/// The paper's results for one report: PLIANT 10 kg ≥ 2× PD-STRONG and ≥ 3× 1 kg, ONEWAY
/// not moved, k_stiff 9 at most half of k_stiff 1.
fn assert_paper_results(report: &hit::HitReport, label: &str) {
    let get = |c, m, k| report.run(c, m, k).expect("run exists");
    let pliant10 = get(Controller::Pliant, 10.0, 1.0);
    let pliant1 = get(Controller::Pliant, 1.0, 1.0);
    let braced10 = get(Controller::Pliant, 10.0, 9.0);
    let strong10 = get(Controller::PdStrong, 10.0, 1.0);
    let oneway10 = get(Controller::Oneway, 10.0, 1.0);
    assert!(
        pliant10.head_peak_disp_m >= 2.0 * strong10.head_peak_disp_m,
        "{label}: PLIANT 10 kg {} vs PD-STRONG {}",
        pliant10.head_peak_disp_m,
        strong10.head_peak_disp_m
    );
    assert!(
        pliant10.head_peak_disp_m >= 3.0 * pliant1.head_peak_disp_m,
        "{label}: PLIANT 10 kg {} vs 1 kg {}",
        pliant10.head_peak_disp_m,
        pliant1.head_peak_disp_m
    );
    assert!(
        oneway10.head_peak_disp_m < 1e-4,
        "{label}: ONEWAY {}",
        oneway10.head_peak_disp_m
    );
    assert!(
        braced10.head_peak_disp_m <= 0.5 * pliant10.head_peak_disp_m,
        "{label}: k_stiff 9 {} vs 1 {}",
        braced10.head_peak_disp_m,
        pliant10.head_peak_disp_m
    );
}

#[test]
fn on_every_target_the_papers_results_hold_with_and_without_the_paper_switch() {
    for target in hit::HitTarget::ALL {
        for (sim, mode) in [
            (SimConfig::paper(), "--paper"),
            (SimConfig::default(), "pliant"),
        ] {
            let report = run_hit_on(target, sim, false);
            let label = format!("{} {mode}", target.name());
            assert_paper_results(&report, &label);
            if mode == "--paper" {
                // Under a still input the tracking sim sits on the goal: PLIANT is PD-WEAK.
                for (mass, k) in [(10.0, 1.0), (10.0, 9.0), (1.0, 1.0), (1.0, 9.0)] {
                    let a = report.run(Controller::Pliant, mass, k).expect("run");
                    let b = report.run(Controller::PdWeak, mass, k).expect("run");
                    assert!(
                        (a.head_peak_disp_m - b.head_peak_disp_m).abs() <= 1e-4,
                        "{label} {mass} kg k{k}: PLIANT {} vs PD-WEAK {}",
                        a.head_peak_disp_m,
                        b.head_peak_disp_m
                    );
                }
            } else {
                // The load reflex: never left bent, whatever lands where.
                for (mass, k) in [(10.0, 1.0), (10.0, 9.0), (1.0, 1.0), (1.0, 9.0)] {
                    let run = report.run(Controller::Pliant, mass, k).expect("run");
                    assert!(
                        run.disp_after_1_5s_m.is_some_and(|d| d <= 0.02) && run.resets == 0,
                        "{label} {mass} kg k{k}: head {:?} m from the pose 1.5 s after, {} resets",
                        run.disp_after_1_5s_m,
                        run.resets
                    );
                }
            }
        }
    }
}

#[test]
fn head_hits_scale_with_mass_and_controller_and_write_their_files() {
    let report = run_hit();
    let pliant10 = report
        .run(Controller::Pliant, 10.0, 1.0)
        .expect("run exists");
    assert!(
        pliant10.impact_bone == Some(pliant_avatar::HumanoidBone::Head),
        "the cube hits the head: {:?}",
        pliant10.impact_bone
    );
    assert_paper_results(&report, "head-back");
}

#[test]
fn the_head_recovers_within_1_5_s() {
    let report = run_hit();
    let pliant10 = report
        .run(Controller::Pliant, 10.0, 1.0)
        .expect("run exists");
    assert!(
        pliant10.disp_after_1_5s_m.is_some_and(|d| d < 0.02),
        "PLIANT 10 kg back within 2 cm 1.5 s after the impact: {:?}",
        pliant10.disp_after_1_5s_m
    );
}
