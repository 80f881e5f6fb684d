//! Requests to switch the stream camera to a saved slot, from outside the GUI thread (the
//! gift API's `POST /api/camera/{slot}`): a one-place mailbox the control window empties
//! every frame. Only the newest request counts; without a GUI (`serve --headless`) there
//! is no stream camera and requests are refused. One process runs one desktop app, so the
//! mailbox is process-wide.

use std::sync::atomic::{AtomicUsize, Ordering};

use crate::settings::CAMERA_SLOTS;

/// 0 = none; otherwise the slot number (1-based).
static REQUESTED: AtomicUsize = AtomicUsize::new(0);
/// How many control windows take requests (tests may run several).
static LISTENERS: AtomicUsize = AtomicUsize::new(0);

/// Why a request was refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum CameraRequestError {
    /// Slots are numbered 1..=CAMERA_SLOTS.
    #[error("camera slots are numbered 1 to {CAMERA_SLOTS}, not {0}")]
    NoSuchSlot(usize),
    /// No stream window runs in this process.
    #[error("no stream camera here: the desktop app is not running")]
    NoCamera,
}

/// Asks for saved slot `slot` (1-based).
pub fn request(slot: usize) -> Result<(), CameraRequestError> {
    if !(1..=CAMERA_SLOTS).contains(&slot) {
        return Err(CameraRequestError::NoSuchSlot(slot));
    }
    if LISTENERS.load(Ordering::Acquire) == 0 {
        return Err(CameraRequestError::NoCamera);
    }
    REQUESTED.store(slot, Ordering::Release);
    Ok(())
}

/// A control window starts (`true`) or stops (`false`) taking requests.
pub fn set_listening(listening: bool) {
    if listening {
        LISTENERS.fetch_add(1, Ordering::AcqRel);
    } else if LISTENERS.fetch_update(Ordering::AcqRel, Ordering::Acquire, |n| n.checked_sub(1))
        == Ok(1)
    {
        REQUESTED.store(0, Ordering::Release);
    }
}

/// The newest request since the last call, as a 0-based slot index.
pub fn take() -> Option<usize> {
    match REQUESTED.swap(0, Ordering::AcqRel) {
        0 => None,
        n => Some(n - 1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_reach_the_listener_once_and_bad_slots_are_refused() {
        set_listening(false);
        assert_eq!(request(1), Err(CameraRequestError::NoCamera));
        set_listening(true);
        assert_eq!(request(0), Err(CameraRequestError::NoSuchSlot(0)));
        assert_eq!(
            request(CAMERA_SLOTS + 1),
            Err(CameraRequestError::NoSuchSlot(5))
        );
        request(2).expect("accepted");
        request(3).expect("accepted");
        assert_eq!(take(), Some(2), "the newest wins");
        assert_eq!(take(), None);
        set_listening(false);
    }
}
