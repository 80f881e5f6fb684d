//! Writes the mannequin's variant family (heights, a big head, the A-pose, rotated rest
//! frames, only the required bones, combinations) as `.vrm` files to open in a viewer:
//! `cargo run -p pliant-avatar --example mannequin_family -- OUT_DIR` (default
//! `mannequin_family`).

#![allow(clippy::print_stdout, reason = "an example prints what it wrote")]

use pliant_avatar::mannequin;

fn main() {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "mannequin_family".to_owned());
    match mannequin::write_family(std::path::Path::new(&dir)) {
        Ok(paths) => {
            for path in paths {
                println!("{}", path.display());
            }
        }
        Err(e) => {
            eprintln!("cannot write the family to {dir}: {e}");
            std::process::exit(2);
        }
    }
}
