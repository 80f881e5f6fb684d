//! Runs the whole-scene sim benchmark (what `pliant bench sim --json` prints) and prints JSON.
//!
//! `cargo run --release -p pliant-eval --example bench_sim`
#![allow(
    clippy::print_stdout,
    reason = "a command-line example prints its result"
)]

fn main() {
    let report = pliant_eval::bench::run(&pliant_eval::bench::BenchOptions::default());
    match serde_json::to_string_pretty(&report) {
        Ok(json) => println!("{json}"),
        Err(e) => eprintln!("cannot serialise the report: {e}"),
    }
}
