//! Criterion bench: one full 3-point body solve (head + hands → pose + velocities) on the
//! default avatar, cycling through the frames of the 5 m/s sweep and the wave.

use criterion::{Criterion, criterion_main};
use pliant_ik::motions::Motion;
use pliant_ik::{BodySolver, SolverConfig, ThreePointTargets};

fn three_point_solve(c: &mut Criterion) {
    let skeleton = pliant_avatar::mannequin::skeleton();
    let rate = 90.0;
    let frames: Vec<ThreePointTargets> = [Motion::Sweep5MetresPerSecond, Motion::Wave]
        .iter()
        .flat_map(|&motion| {
            let count = (motion.duration_s() * rate) as usize;
            let skeleton = &skeleton;
            (0..count).map(move |i| motion.targets(skeleton, i as f64 / rate))
        })
        .collect();
    let mut solver = BodySolver::new(&skeleton, SolverConfig::default());
    let mut frame = 0usize;
    let mut time = 0.0f64;
    c.bench_function("three_point_solve", |b| {
        b.iter(|| {
            frame = (frame + 1) % frames.len();
            time += 1.0 / rate;
            std::hint::black_box(solver.solve(time, &frames[frame]))
        })
    });
}

#[allow(
    missing_docs,
    reason = "criterion_group! generates an undocumented function"
)]
mod group {
    criterion::criterion_group!(benches, super::three_point_solve);
}
use group::benches;
criterion_main!(benches);
