//! Where a step's time goes: the wall time the integrator spends in each stage of its
//! steps, summed over every thread and case of the process, for `gearsweep bench`.
//!
//! Off by default; then a stage costs one relaxed atomic load and no clock read, and
//! no result depends on it either way. On, each stage reads the monotonic clock twice
//! (≈ 20–50 ns per read on Linux' vDSO, ≈ 0.5 µs per case-step over the ≈ 9 stage
//! passes of a two-iteration step), which the bench states beside the figures.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::Instant;

/// A stage of the integrator's step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// The Newmark prediction (S⁻¹b, its m × 2m product), the predictor's solve and the
    /// step's mesh slices.
    Predict,
    /// Packing the queries of a backend call (bearing states, mesh states and slices).
    Pack,
    /// The backend call itself (Reynolds fields and mesh contact; on a replay backend
    /// only the copying of its answers).
    Backend,
    /// One Newton iteration's assembly, update and convergence test from the answers.
    Newton,
    /// The closing Newmark update of X, V, A from the converged step.
    Close,
    /// The recording of a step's outputs inside the output window.
    Record,
}

impl Stage {
    /// Every stage, in step order.
    pub const ALL: [Stage; 6] = [
        Stage::Predict,
        Stage::Pack,
        Stage::Backend,
        Stage::Newton,
        Stage::Close,
        Stage::Record,
    ];

    /// The stage's name in `gearsweep bench --json` (`predict`, `pack`, …).
    pub fn name(self) -> &'static str {
        match self {
            Stage::Predict => "predict",
            Stage::Pack => "pack",
            Stage::Backend => "backend",
            Stage::Newton => "newton",
            Stage::Close => "close",
            Stage::Record => "record",
        }
    }
}

static ENABLED: AtomicBool = AtomicBool::new(false);
static NANOS: [AtomicU64; 6] = [const { AtomicU64::new(0) }; 6];

/// Times a stage from now until the guard is dropped (nothing when the clock is off).
pub struct StageGuard(Option<(Stage, Instant)>);

/// Starts timing `stage` (see [`StageGuard`]).
#[inline]
pub fn time(stage: Stage) -> StageGuard {
    if ENABLED.load(Ordering::Relaxed) {
        StageGuard(Some((stage, Instant::now())))
    } else {
        StageGuard(None)
    }
}

impl Drop for StageGuard {
    fn drop(&mut self) {
        if let Some((stage, t0)) = self.0 {
            NANOS[stage as usize].fetch_add(t0.elapsed().as_nanos() as u64, Ordering::Relaxed);
        }
    }
}

/// Zeroes the sums and switches the clock on (`true`) or off.
pub fn start(on: bool) {
    for n in &NANOS {
        n.store(0, Ordering::Relaxed);
    }
    ENABLED.store(on, Ordering::Relaxed);
}

/// Switches the clock off and returns each stage's summed time (s), in [`Stage::ALL`] order.
pub fn stop() -> [(Stage, f64); 6] {
    ENABLED.store(false, Ordering::Relaxed);
    Stage::ALL.map(|s| (s, NANOS[s as usize].load(Ordering::Relaxed) as f64 * 1e-9))
}
