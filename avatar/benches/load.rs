//! Loading Cool_Loops (1 MB VRM 0.x with textures) into a ready `Avatar`. Target ≤ 150 ms in
//! a release build.

#![allow(
    missing_docs,
    reason = "criterion's macros generate undocumented functions"
)]

use criterion::{Criterion, criterion_group, criterion_main};
use pliant_avatar::Avatar;
use pliant_testkit::shared_file;

fn load_cool_loops(c: &mut Criterion) {
    let Some(path) = shared_file(
        "bench load_cool_loops",
        "models/Cool_Loops_100AvatarsR2_vrm0.vrm",
    ) else {
        return;
    };
    let bytes = std::fs::read(&path).expect("readable sample");
    c.bench_function("load Cool_Loops_100AvatarsR2_vrm0.vrm", |b| {
        b.iter(|| Avatar::from_slice(std::hint::black_box(&bytes)).expect("loads"));
    });
}

criterion_group!(benches, load_cool_loops);
criterion_main!(benches);
