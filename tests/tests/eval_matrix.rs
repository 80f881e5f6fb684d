//! `pliant eval matrix` in-process: every evaluation on the mannequin family (sizes, a big
//! head, an A-pose rest, rotated rest bones, only the required bones) and every humanoid
//! sample model: no failures — tracking on the live path at 60 and 90 Hz, the head back
//! within 2 cm 1.5 s after every hit, no resets, nothing non-finite.

use pliant_eval::matrix;

fn run_matrix(pgs: usize) -> matrix::MatrixReport {
    let mut avatars = matrix::mannequin_family().expect("mannequin family");
    let models = pliant_testkit::shared_dir()
        .map(|d| d.join("models"))
        .filter(|d| d.is_dir());
    // Without the sample models the mannequins still run.
    if pliant_testkit::require(models.is_some(), "eval_matrix", "../shared/models")
        && let Some(models) = models
    {
        let (found, skipped) = matrix::from_folder(&models).expect("models folder");
        assert!(!found.is_empty(), "the sample folder has humanoids");
        eprintln!("skipped: {skipped:?}");
        avatars.extend(found);
    }
    let mut options = matrix::MatrixOptions::new(avatars);
    options.world.main_pgs_iterations = pgs;
    let report = matrix::run(&options).expect("matrix runs");
    eprintln!("PGS {pgs}:\n{report}");
    report
}

#[test]
fn every_avatar_of_the_matrix_passes_every_case() {
    let report = run_matrix(16);
    let failed: Vec<String> = report
        .cases
        .iter()
        .filter(|c| !c.pass)
        .map(|c| format!("{} {}: {}", c.avatar, c.case, c.why))
        .collect();
    assert_eq!(report.failures, 0, "{failed:#?}");
    assert!(report.cases.iter().any(|c| c.case.starts_with("barrage")));
    assert!(report.cases.iter().any(|c| c.case == "tracking-60hz"));
}
