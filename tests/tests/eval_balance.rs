//! `pliant eval balance` in-process (beyond the paper, §5): cubes of 1, 20 and 40 kg at
//! 4 m/s into the chest, the back and each side of a standing avatar. Light pushes are the
//! paper's (no step, the root within 1 cm); heavy ones make the avatar step without its
//! standing feet sliding, keep it up, keep it out of the floor and bring it back within
//! 2 s — on the built-in avatar, on a family of generated mannequins (sizes, proportions,
//! rest poses, missing bones) and at every physics rate from 120 to 240 Hz. With `--paper`
//! there is no balance layer: the same heavy push takes no step.

use pliant_eval::balance::{self, BalanceOptions, BalanceRun, PushDirection};
use pliant_eval::{EvalAvatar, matrix};
use pliant_sim::SimConfig;

/// Every failed Done-when of a run, in words.
fn misses(run: &BalanceRun) -> Vec<String> {
    let mut out = Vec::new();
    let case = format!("{} {} kg", run.direction.name(), run.mass_kg);
    if run.resets > 0 || !run.finite {
        out.push(format!(
            "{case}: {} resets, finite {}",
            run.resets, run.finite
        ));
    }
    if run.impact_s.is_none() {
        out.push(format!("{case}: the cube missed"));
    }
    if run.mass_kg < 5.0 {
        if run.steps != 0 {
            out.push(format!("{case}: {} steps under a light push", run.steps));
        }
        if run.max_root_disp_m > 0.01 {
            out.push(format!("{case}: root moved {:.4} m", run.max_root_disp_m));
        }
        return out;
    }
    // From 20 kg on a push must make the avatar step; a 10 kg one may or may not.
    if run.steps == 0 && run.mass_kg >= 20.0 {
        out.push(format!("{case}: no step"));
    }
    if run.max_planted_foot_slip_m > 0.01 {
        out.push(format!(
            "{case}: a standing foot slid {:.4} m",
            run.max_planted_foot_slip_m
        ));
    }
    if run.min_head_height_ratio < 0.8 {
        out.push(format!(
            "{case}: head down to {:.3}",
            run.min_head_height_ratio
        ));
    }
    match run.back_within_2cm_s {
        Some(t) if t <= 2.0 => {}
        other => out.push(format!("{case}: back within 2 cm after {other:?} s")),
    }
    if run.max_floor_penetration_m > 0.005 {
        out.push(format!(
            "{case}: {:.4} m into the floor",
            run.max_floor_penetration_m
        ));
    }
    out
}

/// Every missed Done-when of 1, 20 and 40 kg pushes from every direction on `avatars`.
fn misses_on(avatars: &[matrix::MatrixAvatar]) -> Vec<String> {
    let mut failed = Vec::new();
    for avatar in avatars {
        let vertices = avatar.avatar.rest_vertices_by_bone();
        let options = options_for(EvalAvatar::new(
            &avatar.avatar.skeleton,
            Some(vertices.as_slice()),
        ));
        let report = balance::run(&options).expect("balance runs");
        eprintln!("{}:\n{report}", avatar.name);
        for run in &report.runs {
            let name = &avatar.name;
            failed.extend(misses(run).into_iter().map(|m| format!("{name}: {m}")));
        }
    }
    failed
}

fn options_for(avatar: EvalAvatar<'_>) -> BalanceOptions<'_> {
    let mut options = BalanceOptions::new(avatar);
    options.masses_kg = vec![1.0, 20.0, 40.0];
    options
}

#[test]
fn the_built_in_avatar_steps_under_heavy_pushes_and_not_under_light_ones() {
    let avatar = pliant_avatar::Avatar::builtin_default().expect("built-in avatar");
    let vertices = avatar.rest_vertices_by_bone();
    let dir = std::env::temp_dir().join(format!("pliant-eval-balance-{}", std::process::id()));
    let mut options = options_for(EvalAvatar::new(&avatar.skeleton, Some(vertices.as_slice())));
    options.masses_kg = vec![1.0, 10.0, 20.0, 40.0];
    options.out_dir = Some(dir.clone());
    let report = balance::run(&options).expect("balance runs");
    eprintln!("{report}");
    assert!(report.balance);
    assert_eq!(report.runs.len(), 16);
    let failed: Vec<String> = report.runs.iter().flat_map(misses).collect();
    assert!(failed.is_empty(), "{failed:#?}");
    // A CSV and a contact sheet per push.
    for direction in PushDirection::ALL {
        let stem = format!("balance_{}_40kg", direction.name());
        let csv = std::fs::read_to_string(dir.join(format!("{stem}.csv"))).expect("csv");
        assert!(csv.starts_with("time_s,root_disp_m,"));
        assert!(csv.lines().count() > 400);
        let png = image::open(dir.join(format!("{stem}.png"))).expect("png");
        assert!(png.width() > 1000);
    }
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn the_paper_root_takes_no_step() {
    let avatar = pliant_avatar::Avatar::builtin_default().expect("built-in avatar");
    let vertices = avatar.rest_vertices_by_bone();
    let mut options = options_for(EvalAvatar::new(&avatar.skeleton, Some(vertices.as_slice())));
    options.masses_kg = vec![40.0];
    options.directions = vec![PushDirection::Back];
    options.sim = SimConfig::paper();
    let report = balance::run(&options).expect("balance runs");
    eprintln!("{report}");
    assert!(!report.balance);
    let run = &report.runs[0];
    assert_eq!(run.steps, 0);
    // The nailed pelvis: the root barely moves and the trunk folds instead.
    assert!(run.max_root_disp_m < 0.05, "{}", run.max_root_disp_m);
}

#[test]
fn every_mannequin_variant_keeps_its_balance() {
    let family = matrix::mannequin_family().expect("mannequins");
    assert!(family.len() >= 8);
    let failed = misses_on(&family);
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
fn the_balance_holds_at_every_physics_rate_from_120_to_240_hz() {
    let avatar = pliant_avatar::Avatar::builtin_default().expect("built-in avatar");
    let vertices = avatar.rest_vertices_by_bone();
    let mut failed = Vec::new();
    for rate in [120.0, 180.0, 240.0] {
        let mut options = options_for(EvalAvatar::new(&avatar.skeleton, Some(vertices.as_slice())));
        options.world.rate_hz = rate;
        let report = balance::run(&options).expect("balance runs");
        for run in &report.runs {
            failed.extend(misses(run).into_iter().map(|m| format!("{rate} Hz: {m}")));
        }
    }
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
fn every_sample_model_keeps_its_balance() {
    let models = pliant_testkit::shared_dir()
        .map(|d| d.join("models"))
        .filter(|d| d.is_dir());
    if !pliant_testkit::require(models.is_some(), "eval_balance", "../shared/models") {
        return;
    }
    let Some(models) = models else { return };
    let (found, skipped) = matrix::from_folder(&models).expect("models folder");
    eprintln!("skipped: {skipped:?}");
    assert!(!found.is_empty(), "the sample folder has humanoids");
    let failed = misses_on(&found);
    assert!(failed.is_empty(), "{failed:#?}");
}
