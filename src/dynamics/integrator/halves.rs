//! A lockstep batch run as two halves that ping-pong (issue 26): on a backend that
//! gives a second instance on the same device ([`Backend::split`]: the GPU's, the
//! kernels' CPU twins, the simulated device), the batch's cases are set up together,
//! then split in two halves, each stepped in lockstep on a thread of its own with a
//! backend of its own. While one half waits for the device's answers to its Newton
//! iteration, the other half's host work (prediction, packing, Newton update, closing)
//! runs, so the host's share hides behind the device's (and the device's behind the
//! host's) instead of adding to it.
//!
//! Nothing a case computes depends on its batch-mates (its queries are answered from
//! its own bearing slots' warm fields; its Newton iterations, closings and step
//! halvings are its own), so each case's result is the one of the whole batch in one
//! lockstep, bit for bit; only its wall time differs. The halves share:
//! - each step's wall time on the clocks: a half's step is shared over the cases
//!   running in both halves (as last reported by the other), so the clocks of a batch
//!   still add up to about its wall time and `--case-timeout-s` keeps its meaning;
//! - the backend's failure ([`Backend::failure`]): a half whose backend fails gives up
//!   its cases and tells the other, which gives up its own before its next step, with
//!   the same backend name and message (both halves are on one device);
//! - a panic: a half that panics stops the other (its cases given up), and the panic
//!   is resumed on the caller's thread once both have stopped.

use super::case::RunOptions;
use super::lockstep::{assign_slots, build_cases, failed_all, results, step_loop, Stepped};
use super::peer::{Pair, Peer};
use crate::backend::Backend;
use crate::dynamics::model::CaseSpec;
use crate::dynamics::results::{CaseResult, HistoryRow};

/// Runs the cases `specs` (≥ 2) as two lockstep halves on `backend` and `other` (its
/// [`Backend::split`]), the second half on a scoped thread of its own; the results in
/// the order of `specs`, each case's numbers those of [`super::run_batch`] in one
/// lockstep. The set-ups run together first and the whole batch's bearings are
/// declared to `backend` once, so a batch whose bearings the backend refuses fails as a
/// whole, as in one lockstep.
pub(super) fn run_halves(
    specs: &[CaseSpec],
    backend: &mut dyn Backend,
    other: &mut dyn Backend,
    opts: &RunOptions,
) -> Vec<(CaseResult, Vec<HistoryRow>)> {
    let mut first = build_cases(specs, opts);
    if let Err(err) = assign_slots(&first.runs, backend) {
        return failed_all(specs, &err);
    }
    let mid = specs.len().div_ceil(2);
    let mut second = Stepped {
        runs: first.runs.split_off(mid),
        errors: first.errors.split_off(mid),
        clocks: first.clocks.split_off(mid),
    };
    let pair = Pair::default();
    let (done_first, done_second) = std::thread::scope(|s| {
        let pair = &pair;
        let second = &mut second;
        let handle = s.spawn(move || run_half(second, other, opts, Peer::new(pair, 1)));
        let done_first = run_half(&mut first, backend, opts, Peer::new(pair, 0));
        (done_first, handle.join())
    });
    let done_second = done_second.unwrap_or_else(|panic| std::panic::resume_unwind(panic));
    let mut out = match done_first {
        Ok(()) => results(&specs[..mid], first),
        Err(e) => failed_all(&specs[..mid], &e),
    };
    out.extend(match done_second {
        Ok(()) => results(&specs[mid..], second),
        Err(e) => failed_all(&specs[mid..], &e),
    });
    out
}

/// One half: its bearings declared to `backend` (its own slots, from 0), then its
/// steps ([`step_loop`] with `peer`); `Err` when the backend refused its bearings.
fn run_half(
    st: &mut Stepped,
    backend: &mut dyn Backend,
    opts: &RunOptions,
    peer: Peer<'_>,
) -> Result<(), crate::dynamics::DynamicsError> {
    let slot0 = assign_slots(&st.runs, backend)?;
    step_loop(st, &slot0, backend, opts, Some(&peer));
    Ok(())
}
