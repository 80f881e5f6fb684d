//! `pliant eval matrix` in-process: every evaluation on the mannequin family (sizes, a big
//! head, an A-pose rest, rotated rest bones, only the required bones) and every humanoid
//! sample model: no failures — tracking on the live path at 60 and 90 Hz, the head back
//! within 2 cm 1.5 s after every hit, no resets, nothing non-finite.

use pliant_eval::matrix;

/// The matrix avatars: the mannequin family and every humanoid sample model.
fn matrix_avatars() -> Vec<matrix::MatrixAvatar> {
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
    avatars
}

fn run_matrix(pgs: usize) -> matrix::MatrixReport {
    let mut options = matrix::MatrixOptions::new(matrix_avatars());
    options.world.main_pgs_iterations = pgs;
    let report = matrix::run(&options).expect("matrix runs");
    eprintln!("PGS {pgs}:\n{report}");
    report
}

fn failures(report: &matrix::MatrixReport) -> Vec<String> {
    report
        .cases
        .iter()
        .filter(|c| !c.pass)
        .map(|c| format!("{} {}: {}", c.avatar, c.case, c.why))
        .collect()
}

/// Whether the head comes back after a heavy gift must not hinge on the contact solver:
/// the 10 kg hits (every target, k_stiff 1 and 9) pass on every avatar with half and twice
/// the main world's PGS budget too (a gift wedged between head and shoulder once stayed
/// clamped at one budget and slid off at another).
#[test]
fn heavy_hits_pass_on_every_avatar_at_half_and_twice_the_contact_solver_budget() {
    let avatars = matrix_avatars();
    for pgs in [8, 32] {
        let mut options = matrix::MatrixOptions::new(Vec::new());
        options.avatars = avatars
            .iter()
            .map(|a| matrix::MatrixAvatar {
                name: a.name.clone(),
                avatar: a.avatar.clone(),
            })
            .collect();
        options.input_rates_hz.clear();
        options.hit_masses_kg = vec![10.0];
        options.barrage_gifts = 0;
        options.world.main_pgs_iterations = pgs;
        let report = matrix::run(&options).expect("matrix runs");
        eprintln!("PGS {pgs}:\n{report}");
        assert!(report.cases.iter().all(|c| c.case.starts_with("hit-")));
        assert_eq!(report.cases.len(), avatars.len() * 5 * 2);
        assert_eq!(report.failures, 0, "PGS {pgs}: {:#?}", failures(&report));
    }
}

#[test]
fn every_avatar_of_the_matrix_passes_every_case() {
    let report = run_matrix(16);
    assert_eq!(report.failures, 0, "{:#?}", failures(&report));
    assert!(report.cases.iter().any(|c| c.case.starts_with("barrage")));
    assert!(report.cases.iter().any(|c| c.case == "tracking-60hz"));
}
