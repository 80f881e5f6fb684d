//! Runs `tracking` and `hit` on the built-in avatar and writes everything to a folder:
//! `cargo run -p pliant-eval --example eval_report -- DIR [tracking|hit|matrix]` (environment:
//! `AVATAR`, `INPUT_HZ`, `LOOKAHEAD`, `PAPER`, `CRITICAL`, `NO_MOMENTUM`, `MAIN_PGS`, `TARGET`,
//! `PLIANT_ONLY`, `MODELS` — see the code).

use pliant_eval::{EvalAvatar, Methods, hit, tracking};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = std::path::PathBuf::from(args.next().unwrap_or_else(|| "eval-out".into()));
    let which = args.next().unwrap_or_else(|| "all".into());
    let avatar = match std::env::var_os("AVATAR") {
        Some(path) => pliant_avatar::Avatar::load(std::path::Path::new(&path))?,
        None => pliant_avatar::Avatar::builtin_default()?,
    };
    let vertices = avatar.rest_vertices_by_bone();
    let eval_avatar = EvalAvatar::new(&avatar.skeleton, Some(vertices.as_slice()));
    if which == "all" || which == "tracking" {
        let mut options = tracking::TrackingOptions::new(eval_avatar);
        options.methods = Methods::All;
        options.out_dir = Some(dir.clone());
        if std::env::var_os("LOOKAHEAD").is_some() {
            options.input = pliant_eval::InputTiming::Lookahead;
        }
        if let Some(rate) = std::env::var("INPUT_HZ").ok().and_then(|r| r.parse().ok()) {
            options.input_rate_hz = Some(rate);
        }
        if let Some(f) = std::env::var("VEL_FILTER")
            .ok()
            .and_then(|r| r.parse().ok())
        {
            options.solver.velocity_filter_time = f;
        }
        if let Some(r) = std::env::var("RATE_HZ").ok().and_then(|r| r.parse().ok()) {
            options.world.rate_hz = r;
        }
        if let Some(n) = std::env::var("MAIN_PGS").ok().and_then(|r| r.parse().ok()) {
            options.world.main_pgs_iterations = n;
        }
        if std::env::var_os("PAPER").is_some() {
            options.sim = pliant_sim::SimConfig::paper();
        }
        if std::env::var_os("CRITICAL").is_some() {
            options.sim.tracking_critical_damping = true;
        }
        if std::env::var_os("NO_MOMENTUM").is_some() {
            options.sim.momentum_bookkeeping = false;
        }
        let report = tracking::run(&options)?;
        eprintln!("{report}");
        pliant_eval::write_json(&dir.join("tracking.json"), &report)?;
    }
    if which == "all" || which == "hit" {
        let mut options = hit::HitOptions::new(eval_avatar);
        options.masses_kg = vec![10.0, 1.0];
        options.k_stiffs = vec![1.0, 9.0];
        if std::env::var_os("PLIANT_ONLY").is_some() {
            options.methods = pliant_eval::Methods::One(pliant_sim::Controller::Pliant);
        }
        options.out_dir = Some(dir.clone());
        if let Some(n) = std::env::var("MAIN_PGS").ok().and_then(|r| r.parse().ok()) {
            options.world.main_pgs_iterations = n;
        }
        if std::env::var_os("PAPER").is_some() {
            options.sim = pliant_sim::SimConfig::paper();
        }
        if let Some(t) = std::env::var("TARGET")
            .ok()
            .and_then(|t| hit::HitTarget::parse(&t))
        {
            options.target = t;
        }
        let report = hit::run(&options)?;
        eprintln!("{report}");
        pliant_eval::write_json(&dir.join("hit.json"), &report)?;
    }
    if which == "matrix" {
        let mut avatars = pliant_eval::matrix::mannequin_family()?;
        let mut skipped = Vec::new();
        if let Some(dir) = std::env::var_os("MODELS") {
            let (found, not) = pliant_eval::matrix::from_folder(std::path::Path::new(&dir))?;
            avatars.extend(found);
            skipped = not;
        }
        let mut options = pliant_eval::matrix::MatrixOptions::new(avatars);
        options.skipped = skipped;
        options.out_dir = Some(dir.clone());
        if std::env::var_os("PAPER").is_some() {
            options.sim = pliant_sim::SimConfig::paper();
        }
        if let Some(n) = std::env::var("MAIN_PGS").ok().and_then(|r| r.parse().ok()) {
            options.world.main_pgs_iterations = n;
        }
        let report = pliant_eval::matrix::run(&options)?;
        eprintln!("{report}");
    }
    Ok(())
}
