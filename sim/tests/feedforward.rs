//! Feedforward works (paper §3.3, the tracking torques fed into the weak main PDs): with no
//! contact, PLIANT tracks a fast arm motion far better than PD-WEAK and about as well as
//! PD-STRONG.

mod common;

use common::{fast_arm, rms_tracking_error};
use pliant_sim::Controller;

#[test]
fn pliant_tracks_a_fast_arm_like_pd_strong_and_far_better_than_pd_weak() {
    let weak = rms_tracking_error(Controller::PdWeak, 3.0, fast_arm);
    let strong = rms_tracking_error(Controller::PdStrong, 3.0, fast_arm);
    let pliant = rms_tracking_error(Controller::Pliant, 3.0, fast_arm);
    let oneway = rms_tracking_error(Controller::Oneway, 3.0, fast_arm);
    eprintln!(
        "rms joint error: weak {weak:.4} strong {strong:.4} pliant {pliant:.4} oneway {oneway:.5}"
    );
    assert!(oneway < 1e-3, "ONEWAY plays the input: {oneway}");
    assert!(pliant <= weak / 3.0, "PLIANT {pliant} vs PD-WEAK {weak}");
    assert!(
        pliant <= strong * 1.5,
        "PLIANT {pliant} vs PD-STRONG {strong}"
    );
}
