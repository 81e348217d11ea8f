//! What the two halves of a batch run on two threads share ([`super::halves`]): the
//! cases running in each (for the clocks) and the first backend failure.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

/// What the two halves of a batch share.
#[derive(Debug, Default)]
pub(super) struct Pair {
    /// Cases running in each half at its current step (0 once it has ended).
    running: [AtomicUsize; 2],
    /// The first failure of either half's backend: (backend name, message).
    failed: Mutex<Option<(String, String)>>,
}

/// One half's view of the [`Pair`]: half `me` (0 or 1).
#[derive(Debug)]
pub(super) struct Peer<'a> {
    pair: &'a Pair,
    me: usize,
}

impl<'a> Peer<'a> {
    /// Half `me` (0 or 1) of `pair`.
    pub(super) fn new(pair: &'a Pair, me: usize) -> Self {
        Peer { pair, me }
    }

    /// Reports this half's running cases at its current step.
    pub(super) fn running(&self, n: usize) {
        self.pair.running[self.me].store(n, Ordering::Relaxed);
    }

    /// The other half's running cases as it last reported them.
    pub(super) fn others_running(&self) -> usize {
        self.pair.running[1 - self.me].load(Ordering::Relaxed)
    }

    /// Records that this half's backend `name` failed as a whole (`message`); the
    /// first failure of either half is kept.
    pub(super) fn fail(&self, name: &str, message: &str) {
        let mut f = self.pair.failed.lock().unwrap_or_else(|p| p.into_inner());
        f.get_or_insert_with(|| (name.to_string(), message.to_string()));
    }

    /// The failure either half recorded, if any.
    pub(super) fn failed(&self) -> Option<(String, String)> {
        self.pair.failed.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
}

impl Drop for Peer<'_> {
    /// A half that ends runs no case; one that ends by a panic stops the other.
    fn drop(&mut self) {
        self.running(0);
        if std::thread::panicking() {
            self.fail("the batch", "the other half of the batch panicked");
        }
    }
}
