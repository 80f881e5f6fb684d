//! Hot paths of the input crate: decoding one VMC performer frame into the receiver state,
//! encoding one frame for sending, one DualSense report, and parsing + retargeting BVH.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use pliant_avatar::{RigidTransform, mannequin};
use pliant_input::bvh::{Bvh, RetargetOptions, retarget};
use pliant_input::hid::dualsense::decode_dualsense;
use pliant_input::vmc::{VmcState, encode_frame};

fn vmc(c: &mut Criterion) {
    let skeleton = mannequin::skeleton();
    let pose = skeleton.rest_pose();
    let datagrams =
        encode_frame(&skeleton, &pose, RigidTransform::IDENTITY, 1.0, 1400).expect("encodes");
    c.bench_function("vmc_decode_frame_22_bones", |b| {
        let mut state = VmcState::new();
        b.iter(|| {
            for d in &datagrams {
                black_box(state.apply_datagram(black_box(d), 0.0));
            }
        });
    });
    c.bench_function("vmc_encode_frame_22_bones", |b| {
        b.iter(|| {
            black_box(encode_frame(
                &skeleton,
                black_box(&pose),
                RigidTransform::IDENTITY,
                1.0,
                1400,
            ))
        });
    });
}

fn hid(c: &mut Criterion) {
    let mut report = vec![0_u8; 64];
    report[0] = 0x01;
    report[5] = 200;
    c.bench_function("dualsense_usb_decode", |b| {
        b.iter(|| black_box(decode_dualsense(black_box(&report))))
    });
}

fn bvh(c: &mut Criterion) {
    // Uses the shared CMU walk when present; benches never fail for a missing file.
    let path =
        pliant_testkit::workspace_root().join("../shared/mocap/cmu_131_01_start_walk_stop.bvh");
    let Ok(text) = std::fs::read_to_string(path) else {
        return;
    };
    c.bench_function("bvh_parse_cmu_994_frames", |b| {
        b.iter(|| black_box(Bvh::parse(black_box(&text))))
    });
    let Ok(parsed) = Bvh::parse(&text) else {
        return;
    };
    let skeleton = mannequin::skeleton();
    c.bench_function("bvh_retarget_cmu_994_frames", |b| {
        b.iter(|| black_box(retarget(&parsed, &skeleton, RetargetOptions::default())));
    });
}

/// The group lives in a private module: `criterion_group!` makes an undocumented `pub fn`.
mod harness {
    use super::*;
    criterion_group!(benches, vmc, hid, bvh);
}
criterion_main!(harness::benches);
