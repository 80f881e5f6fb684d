//! Any bytes through every HID report decoder: never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pliant_input::hid::{ds4, dualsense, psvr, rift};

fuzz_target!(|data: &[u8]| {
    let _ = ds4::decode_ds4(data);
    let _ = dualsense::decode_dualsense(data);
    let _ = psvr::decode_psvr(data);
    let _ = rift::decode_rift(data);
});
