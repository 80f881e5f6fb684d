//! Any datagram through the VMC decode layer and the receiver state: never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use pliant_input::vmc::{VmcState, decode_datagram};

fuzz_target!(|data: &[u8]| {
    let _ = decode_datagram(data);
    let mut state = VmcState::new();
    state.apply_datagram(data, 0.0);
    if let Some(frame) = state.frame() {
        // Accepted numbers are finite by construction.
        assert!(frame.is_finite());
    }
});
