//! `pliant eval hit` in-process on the default avatar (issue 8, paper §4.4): 10 kg and
//! 1 kg cubes at 4.1 m/s into the back of the head under every controller, relaxed and
//! braced; the expected results, and the CSV and PNG files.

use pliant_eval::{EvalAvatar, Methods, hit};
use pliant_sim::Controller;

/// Tells apart the output folders of tests running at once in this process.
static RUN: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

/// Runs every method with 10 kg and 1 kg cubes, relaxed and braced, checks the CSV and PNG
/// files, and returns the report.
fn run_hit() -> hit::HitReport {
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
    options.out_dir = Some(dir.clone());
    let report = hit::run(&options).expect("hit runs");
    eprintln!("{report}");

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

#[test]
fn head_hits_scale_with_mass_and_controller_and_write_their_files() {
    let report = run_hit();
    let get = |c, m, k| report.run(c, m, k).expect("run exists");
    let pliant10 = get(Controller::Pliant, 10.0, 1.0);
    let pliant1 = get(Controller::Pliant, 1.0, 1.0);
    let strong10 = get(Controller::PdStrong, 10.0, 1.0);
    let oneway10 = get(Controller::Oneway, 10.0, 1.0);
    assert!(
        pliant10.impact_bone == Some(pliant_avatar::HumanoidBone::Head),
        "the cube hits the head: {:?}",
        pliant10.impact_bone
    );
    assert!(
        pliant10.head_peak_disp_m >= 2.0 * strong10.head_peak_disp_m,
        "PLIANT 10 kg {} vs PD-STRONG {}",
        pliant10.head_peak_disp_m,
        strong10.head_peak_disp_m
    );
    assert!(
        pliant10.head_peak_disp_m >= 3.0 * pliant1.head_peak_disp_m,
        "PLIANT 10 kg {} vs 1 kg {}",
        pliant10.head_peak_disp_m,
        pliant1.head_peak_disp_m
    );
    assert!(
        oneway10.head_peak_disp_m < 1e-4,
        "ONEWAY {}",
        oneway10.head_peak_disp_m
    );
}

#[test]
fn the_head_recovers_within_1_5_s_and_k_stiff_9_halves_the_hit() {
    let report = run_hit();
    let get = |c, m, k| report.run(c, m, k).expect("run exists");
    let pliant10 = get(Controller::Pliant, 10.0, 1.0);
    let braced10 = get(Controller::Pliant, 10.0, 9.0);
    assert!(
        pliant10.disp_after_1_5s_m.is_some_and(|d| d < 0.02),
        "PLIANT 10 kg back within 2 cm 1.5 s after the impact: {:?}",
        pliant10.disp_after_1_5s_m
    );
    assert!(
        braced10.head_peak_disp_m <= 0.5 * pliant10.head_peak_disp_m,
        "k_stiff 9 {} vs 1 {}",
        braced10.head_peak_disp_m,
        pliant10.head_peak_disp_m
    );
}
