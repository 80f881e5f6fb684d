//! Criterion micro-benches of one physics step: the dual sim (PLIANT: tracking + main) of the
//! default avatar during the scripted arm motion, and a single-sim PD-WEAK step for
//! comparison.
#![allow(missing_docs, reason = "criterion macros generate undocumented items")]

use criterion::{Criterion, criterion_group, criterion_main};
use pliant_avatar::mannequin;
use pliant_ik::motions::arm_swing;
use pliant_sim::{AvatarConfig, Controller, World, WorldConfig};

fn step_bench(c: &mut Criterion, name: &str, controller: Controller) {
    let skeleton = mannequin::skeleton();
    let mut world = World::new(WorldConfig::default());
    let config = AvatarConfig {
        controller,
        ..AvatarConfig::default()
    };
    let Ok(id) = world.add_avatar(&skeleton, None, config) else {
        return;
    };
    c.bench_function(name, |b| {
        b.iter(|| {
            let t = world.time();
            let (pose, velocity) = arm_swing(&skeleton, t);
            world.set_target(id, t, &pose, &velocity);
            world.step();
        })
    });
}

fn benches(c: &mut Criterion) {
    step_bench(c, "dual_step_pliant", Controller::Pliant);
    step_bench(c, "main_step_pd_weak", Controller::PdWeak);
}

criterion_group!(sim, benches);
criterion_main!(sim);
