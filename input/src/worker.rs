//! The one background-thread shape every live source uses (the VMC receiver, a HID device):
//! a named thread polls its input and writes into state shared behind a mutex, until it is
//! asked to stop or its input ends. Each poll waits a bounded time (a socket or read
//! timeout), so a stop request is seen within one poll.

use std::ops::ControlFlow;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;

/// Locks `shared`, recovering the guard when a panic poisoned it: a source's state cannot be
/// left half-written in a way that matters more than losing the source.
pub(crate) fn lock_recovering<S>(shared: &Mutex<S>) -> MutexGuard<'_, S> {
    shared
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// A polling thread and the state it writes. Dropping it stops and joins the thread.
pub(crate) struct PollThread<S> {
    shared: Arc<Mutex<S>>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
}

impl<S: Send + 'static> PollThread<S> {
    /// Starts thread `name` calling `poll(&shared)` until a stop is requested or `poll`
    /// returns `Break` (its input is gone).
    pub(crate) fn spawn(
        name: String,
        state: S,
        mut poll: impl FnMut(&Mutex<S>) -> ControlFlow<()> + Send + 'static,
    ) -> std::io::Result<Self> {
        let shared = Arc::new(Mutex::new(state));
        let stop = Arc::new(AtomicBool::new(false));
        let thread = std::thread::Builder::new().name(name).spawn({
            let shared = Arc::clone(&shared);
            let stop = Arc::clone(&stop);
            move || {
                while !stop.load(Ordering::Relaxed) {
                    if poll(&shared).is_break() {
                        break;
                    }
                }
            }
        })?;
        Ok(Self {
            shared,
            stop,
            thread: Some(thread),
        })
    }
}

impl<S> PollThread<S> {
    /// The shared state, locked.
    pub(crate) fn lock(&self) -> MutexGuard<'_, S> {
        lock_recovering(&self.shared)
    }

    /// Asks the thread to stop and waits for it (idempotent).
    pub(crate) fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl<S> Drop for PollThread<S> {
    fn drop(&mut self) {
        self.shutdown();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::Duration;

    #[test]
    fn polls_until_stopped_or_broken() {
        let mut counting = PollThread::spawn("count".into(), 0_u64, |shared| {
            *lock_recovering(shared) += 1;
            std::thread::sleep(Duration::from_millis(1));
            ControlFlow::Continue(())
        })
        .expect("spawn");
        while *counting.lock() < 3 {
            std::thread::sleep(Duration::from_millis(1));
        }
        counting.shutdown();
        let after = *counting.lock();
        std::thread::sleep(Duration::from_millis(10));
        assert_eq!(*counting.lock(), after, "no polls after shutdown");

        let broken = PollThread::spawn("once".into(), 0_u64, |shared| {
            *lock_recovering(shared) += 1;
            ControlFlow::Break(())
        })
        .expect("spawn");
        std::thread::sleep(Duration::from_millis(20));
        assert_eq!(*broken.lock(), 1, "Break ends the thread");
    }
}
