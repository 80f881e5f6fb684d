//! Any text through the BVH parser, forward kinematics and retargeting: never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pliant_avatar::mannequin;
use pliant_input::bvh::{Bvh, RetargetOptions, retarget};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(bvh) = Bvh::parse(text) else {
        return;
    };
    let _ = bvh.world_points(Some(0), 1.0);
    let _ = bvh.height(None, 0.01);
    let _ = retarget(&bvh, &mannequin::skeleton(), RetargetOptions::default());
});
