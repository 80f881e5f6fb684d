//! Runs the whole-scene sim benchmark (what `pliant bench sim --json` prints) and prints JSON.
#![allow(
    clippy::print_stdout,
    reason = "a command-line example prints its result"
)]

fn main() {
    let report = pliant_sim::bench::run(&pliant_sim::bench::BenchOptions::default());
    match serde_json::to_string_pretty(&report) {
        Ok(json) => println!("{json}"),
        Err(e) => eprintln!("cannot serialise the report: {e}"),
    }
}
