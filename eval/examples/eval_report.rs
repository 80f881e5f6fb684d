//! Runs `tracking` and `hit` on the built-in avatar and writes everything to a folder:
//! `cargo run -p pliant-eval --example eval_report -- DIR [tracking|hit|matrix]` (environment:
//! `AVATAR`, `INPUT_HZ`, `LOOKAHEAD`, `PAPER`, `CRITICAL`, `NO_MOMENTUM`, `MAIN_PGS`, `TARGET`,
//! `PLIANT_ONLY`, `MODELS` — see the code). Balance probes: `balance` (the built-in avatar;
//! `MASSES`, `DIRS`, `KSTIFF`, `RATE_HZ`, `MAIN_PGS`, `FRICTION`, `FOOT_P`, `NO_FLOOR`,
//! `NO_FILES`), `balance-family` (every mannequin variant and `MODELS`, one line per push
//! with its verdict; `ONLY` one avatar, with files) and `barrage` (the matrix's gift
//! barrage alone; `ONLY` a part of the avatar's name).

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
    if which == "barrage" {
        let mut avatars = pliant_eval::matrix::mannequin_family()?;
        if let Some(dir) = std::env::var_os("MODELS") {
            let (found, _) = pliant_eval::matrix::from_folder(std::path::Path::new(&dir))?;
            avatars.extend(found);
        }
        if let Ok(only) = std::env::var("ONLY") {
            avatars.retain(|a| a.name.contains(only.as_str()));
        }
        let mut options = pliant_eval::matrix::MatrixOptions::new(avatars);
        options.input_rates_hz.clear();
        options.hit_masses_kg = vec![1.0];
        options.hit_k_stiffs = vec![1.0];
        let report = pliant_eval::matrix::run(&options)?;
        for c in &report.cases {
            eprintln!(
                "{} {} {} {} {:?}",
                c.pass, c.avatar, c.case, c.why, c.fields
            );
        }
        return Ok(());
    }
    if which == "balance-family" {
        let mut avatars = pliant_eval::matrix::mannequin_family()?;
        if let Some(dir) = std::env::var_os("MODELS") {
            for entry in std::fs::read_dir(dir)? {
                let path = entry?.path();
                if let Ok(avatar) = pliant_avatar::Avatar::load(&path) {
                    let name = path.display().to_string();
                    avatars.push(pliant_eval::matrix::MatrixAvatar { name, avatar });
                }
            }
        }
        let only = std::env::var("ONLY").ok();
        for a in &avatars {
            if only.as_ref().is_some_and(|o| a.name != *o) {
                continue;
            }
            let vertices = a.avatar.rest_vertices_by_bone();
            let eval_avatar = EvalAvatar::new(&a.avatar.skeleton, Some(vertices.as_slice()));
            let mut options = pliant_eval::balance::BalanceOptions::new(eval_avatar);
            options.masses_kg = vec![1.0, 20.0, 40.0];
            if std::env::var_os("PAPER").is_some() {
                options.sim = pliant_sim::SimConfig::paper();
            }
            if let Some(r) = std::env::var("RATE_HZ").ok().and_then(|r| r.parse().ok()) {
                options.world.rate_hz = r;
            }
            if let Some(k) = std::env::var("KSTIFF").ok().and_then(|r| r.parse().ok()) {
                options.k_stiff = k;
            }
            if let (Some(b), Some(x)) = (
                options.sim.balance.as_mut(),
                std::env::var("BRACE")
                    .ok()
                    .and_then(|r| r.parse::<f32>().ok()),
            ) {
                b.brace = x;
            }
            if only.is_some() {
                options.out_dir = Some(dir.clone());
            }
            if let Ok(d) = std::env::var("DIRS") {
                options.directions = d
                    .split(',')
                    .filter_map(pliant_eval::balance::PushDirection::parse)
                    .collect();
            }
            match pliant_eval::balance::run(&options) {
                Ok(report) => {
                    for r in &report.runs {
                        let bad = if r.mass_kg < 5.0 {
                            r.steps > 0 || r.max_root_disp_m > 0.01
                        } else {
                            r.steps == 0
                                || r.max_planted_foot_slip_m > 0.01
                                || r.min_head_height_ratio < 0.8
                                || r.back_within_2cm_s.is_none_or(|b| b > 2.0)
                                || r.max_floor_penetration_m > 0.005
                        };
                        eprintln!(
                            "{} {} {} {} steps {} slip {:.4} root {:.3} back {:?} head {:.3} floor {:.4} resets {}",
                            if bad { "FAIL" } else { "ok  " },
                            a.name,
                            r.direction.name(),
                            r.mass_kg,
                            r.steps,
                            r.max_planted_foot_slip_m,
                            r.max_root_disp_m,
                            r.back_within_2cm_s,
                            r.min_head_height_ratio,
                            r.max_floor_penetration_m,
                            r.resets
                        );
                    }
                }
                Err(e) => eprintln!("ERR  {}: {e}", a.name),
            }
        }
        return Ok(());
    }
    if which == "balance" {
        let mut options = pliant_eval::balance::BalanceOptions::new(eval_avatar);
        options.out_dir = std::env::var_os("NO_FILES").is_none().then(|| dir.clone());
        if let Ok(m) = std::env::var("MASSES") {
            options.masses_kg = m.split(',').filter_map(|v| v.parse().ok()).collect();
        }
        if let Ok(d) = std::env::var("DIRS") {
            options.directions = d
                .split(',')
                .filter_map(pliant_eval::balance::PushDirection::parse)
                .collect();
        }
        if std::env::var_os("PAPER").is_some() {
            options.sim = pliant_sim::SimConfig::paper();
        }
        if let Some(k) = std::env::var("KSTIFF").ok().and_then(|r| r.parse().ok()) {
            options.k_stiff = k;
        }
        if let Some(r) = std::env::var("RATE_HZ").ok().and_then(|r| r.parse().ok()) {
            options.world.rate_hz = r;
        }
        if let Some(n) = std::env::var("MAIN_PGS").ok().and_then(|r| r.parse().ok()) {
            options.world.main_pgs_iterations = n;
        }
        if let Some(f) = std::env::var("FRICTION").ok().and_then(|r| r.parse().ok()) {
            options.sim.body.friction = f;
        }
        if let (Some(b), Some(p)) = (
            options.sim.balance.as_mut(),
            std::env::var("FOOT_P")
                .ok()
                .and_then(|r| r.parse::<f32>().ok()),
        ) {
            b.foot_gains.linear_p = p;
            b.foot_gains.linear_d = p / 10.0;
        }
        if std::env::var_os("NO_FLOOR").is_some() {
            options.world.floor = false;
        }
        eprintln!("{}", pliant_eval::balance::run(&options)?);
        return Ok(());
    }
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
