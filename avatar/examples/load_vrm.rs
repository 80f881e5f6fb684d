//! Loads a VRM/glTF file (or the built-in avatar with no argument) and prints its summary:
//! `cargo run -p pliant-avatar --example load_vrm -- ../shared/models/debug_robot_vrm1.vrm`.

#![allow(clippy::print_stdout, reason = "an example prints its result")]

use pliant_avatar::Avatar;

fn main() {
    let loaded = match std::env::args().nth(1) {
        Some(path) => Avatar::load(std::path::Path::new(&path)),
        None => Avatar::builtin_default(),
    };
    match loaded {
        Ok(avatar) => print!("{}", avatar.summary()),
        Err(e) => {
            eprintln!("{e}");
            std::process::exit(2);
        }
    }
}
