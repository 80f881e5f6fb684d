//! Runs the IK evaluation (what `pliant eval ik --json` reports) and prints it as JSON.
//!
//! `cargo run --release -p pliant-eval --example eval_ik`
#![allow(clippy::print_stdout, reason = "an example that prints its report")]

fn main() -> Result<(), serde_json::Error> {
    let report = pliant_eval::ik::run();
    println!("{}", serde_json::to_string_pretty(&report)?);
    Ok(())
}
