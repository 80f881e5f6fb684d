//! The committed `eval/docs/tracking.json` and `hit.json` are what `pliant eval report --out
//! eval/docs` writes today: the tracking sweep (every method) and the relaxed 10 kg hit
//! (every method) are rerun with the report's own settings and compared, number by number,
//! with the committed files. A number may differ by at most [`ABS_TOL`] + [`REL_TOL`] × its
//! size (the runs are deterministic, so this only absorbs printing round-off); anything
//! larger means the committed artefacts are stale: rerun `pliant eval report --out
//! eval/docs`.

use std::path::PathBuf;

use pliant_eval::{EvalAvatar, report};
use serde_json::Value;

/// Absolute tolerance of a compared number.
const ABS_TOL: f64 = 1e-6;
/// Relative tolerance of a compared number.
const REL_TOL: f64 = 1e-4;

fn committed(name: &str) -> Value {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("docs")
        .join(name);
    let text =
        std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("parse {}: {e}", path.display()))
}

/// Every difference between `fresh` and `old` beyond the tolerance, as `path: fresh vs old`;
/// `files` (where a run wrote its files) is not compared.
fn differences(path: &str, fresh: &Value, old: &Value, out: &mut Vec<String>) {
    match (fresh, old) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (
                a.as_f64().unwrap_or(f64::NAN),
                b.as_f64().unwrap_or(f64::NAN),
            );
            let close = (a - b).abs() <= ABS_TOL + REL_TOL * a.abs().max(b.abs());
            // NaN is never close.
            if !close {
                out.push(format!("{path}: {a} vs {b}"));
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                differences(&format!("{path}[{i}]"), x, y, out);
            }
        }
        (Value::Object(a), Value::Object(b)) => {
            for (key, x) in a.iter().filter(|(k, _)| k.as_str() != "files") {
                match b.get(key) {
                    Some(y) => differences(&format!("{path}.{key}"), x, y, out),
                    None => out.push(format!("{path}.{key}: missing in the committed file")),
                }
            }
            for key in b.keys().filter(|k| !a.contains_key(*k)) {
                out.push(format!("{path}.{key}: no longer reported"));
            }
        }
        _ if fresh == old => {}
        _ => out.push(format!("{path}: {fresh} vs {old}")),
    }
}

fn assert_same(name: &str, fresh: &Value, old: &Value) {
    let mut out = Vec::new();
    differences("", fresh, old, &mut out);
    assert!(
        out.is_empty(),
        "eval/docs/{name} disagrees with a fresh run (rerun `pliant eval report --out \
         eval/docs`):\n{}",
        out.join("\n")
    );
}

#[test]
fn committed_tracking_and_hit_json_match_a_fresh_run() {
    let avatar = pliant_avatar::Avatar::builtin_default().expect("built-in avatar");
    let vertices = avatar.rest_vertices_by_bone();
    let eval_avatar = EvalAvatar::new(&avatar.skeleton, Some(vertices.as_slice()));

    let tracking = pliant_eval::tracking::run(&report::tracking_options(eval_avatar, None))
        .expect("tracking runs");
    let fresh = serde_json::to_value(&tracking).expect("json");
    assert_same(
        report::TRACKING_JSON,
        &fresh,
        &committed(report::TRACKING_JSON),
    );

    // The relaxed 10 kg runs only (a quarter of the report's), against the same runs of the
    // committed file.
    let mut options = report::hit_options(eval_avatar, None);
    options.masses_kg = vec![10.0];
    options.k_stiffs = vec![1.0];
    let hit = pliant_eval::hit::run(&options).expect("hit runs");
    let mut fresh = serde_json::to_value(&hit).expect("json");
    let mut old = committed(report::HIT_JSON);
    let chosen = |run: &Value| run["mass_kg"] == 10.0 && run["k_stiff"] == 1.0;
    if let Some(Value::Array(runs)) = old.get_mut("runs") {
        runs.retain(chosen);
    }
    if let Some(Value::Array(runs)) = fresh.get_mut("runs") {
        assert_eq!(runs.len(), 4, "one run per method");
        runs.retain(chosen);
    }
    assert_same(report::HIT_JSON, &fresh, &old);
}

#[test]
fn committed_balance_json_matches_a_fresh_run() {
    let avatar = pliant_avatar::Avatar::builtin_default().expect("built-in avatar");
    let vertices = avatar.rest_vertices_by_bone();
    let eval_avatar = EvalAvatar::new(&avatar.skeleton, Some(vertices.as_slice()));
    let balance = pliant_eval::balance::run(&report::balance_options(eval_avatar, None))
        .expect("balance runs");
    let fresh = serde_json::to_value(&balance).expect("json");
    assert_same(
        report::BALANCE_JSON,
        &fresh,
        &committed(report::BALANCE_JSON),
    );
}
