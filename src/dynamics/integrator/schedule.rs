//! The scheduling of a batch ([`run_batch`]): each case alone on its own thread on
//! the CPU backend, two lockstep halves that ping-pong on a backend that splits
//! ([`super::halves`]), else one lockstep ([`super::lockstep`]).

use super::case::RunOptions;
use super::lockstep::{failed_all, results, step_lockstep};
use crate::backend::Backend;
use crate::dynamics::model::CaseSpec;
use crate::dynamics::results::{CaseResult, HistoryRow};
use rayon::prelude::*;

/// Runs a batch of cases on `backend`. Every case gets a result; a failed case's
/// status says why, and its history is empty.
///
/// On a backend that answers one case as well alone as in a batch
/// ([`Backend::for_one_case`]: the CPU backend), the cases do not advance in
/// lockstep: each runs whole (set-up, steps, halvings) on one thread with a backend
/// of its own, the threads taking cases as they free up (rayon's work stealing), so no
/// core waits at a Newton iteration or a step for the batch's slowest case, and only
/// about one case per thread is in flight. Each case's `wall_time_s` is then its own.
/// On the other backends (the GPU's, its twin) the batch runs in lockstep, all
/// unconverged cases' queries in one call per Newton iteration; `wall_time_s` is then
/// the case's own clock: its own set-up, its share of each lockstep step it ran in
/// (the step's wall time over the cases running in it) and its own step-halving
/// recoveries; `--case-timeout-s` limits that clock, so a slow case times out alone.
/// Where such a backend gives a second instance on its device ([`Backend::split`]) and
/// `opts.pipeline_halves` is not `Some(1)`, a batch of two or more runs as two
/// lockstep halves on two threads that ping-pong, one half's host work overlapping the
/// other's wait for the device (results bit-identical: `integrator/halves.rs`).
/// A backend that fails as a whole ([`Backend::failure`]: a lost device) ends the
/// batch at once, every unfinished case failing with
/// [`crate::dynamics::DynamicsError::BackendFailed`] (the machine's failure, rerun by the caller on
/// another backend), none sent through step halving on the failed backend.
///
/// A batch of more cases than the backend's buffers hold ([`Backend::max_cases`]: a
/// device's binding limit on the 2-D film's warm fields) runs as consecutive batches
/// that each fit, each case's numbers those it gets in any batch.
///
/// A batch of one case on such a backend runs on the caller's thread with a backend of
/// its own too: the shared CPU backend spreads a call's four bearings over rayon's
/// pool, and handing four 2 µs fields to the pool and waiting for them twice per
/// Newton iteration cost more than the fields (≈ 4 context switches per step; measured
/// on the paper case at 550 rad/s, 2-core sandbox: 41 → 24 µs per case-step, results
/// bit-identical).
pub fn run_batch(
    specs: &[CaseSpec],
    backend: &mut dyn Backend,
    opts: &RunOptions,
) -> Vec<(CaseResult, Vec<HistoryRow>)> {
    // A batch beyond the backend's buffers ([`Backend::max_cases`]) runs as several.
    if let Some(cap) = specs.iter().filter_map(|s| backend.max_cases(&s.config)).min() {
        if specs.len() > cap {
            return specs.chunks(cap).flat_map(|c| run_batch(c, backend, opts)).collect();
        }
    }
    if specs.len() == 1 {
        if let Some(mut own) = backend.for_one_case() {
            return run_lockstep(specs, own.as_mut(), opts);
        }
    }
    if specs.len() > 1 {
        let own: Option<Vec<Box<dyn Backend>>> = specs.iter().map(|_| backend.for_one_case()).collect();
        if let Some(mut own) = own {
            return specs
                .par_iter()
                .zip(own.par_iter_mut())
                .with_max_len(1)
                .map(|(s, b)| run_lockstep(std::slice::from_ref(s), b.as_mut(), opts).remove(0))
                .collect();
        }
        if opts.pipeline_halves != Some(1) {
            if let Some(mut other) = backend.split() {
                return super::halves::run_halves(specs, backend, other.as_mut(), opts);
            }
        }
    }
    run_lockstep(specs, backend, opts)
}

/// [`run_batch`] in lockstep: the cases' set-ups in parallel, then at every Newton
/// iteration all unconverged cases' bearings and meshes in one backend call, the
/// Newton updates and the step closings in parallel over the cases. Each case's
/// `wall_time_s` is its own clock (`Stepped::clocks` of `lockstep.rs`).
fn run_lockstep(
    specs: &[CaseSpec],
    backend: &mut dyn Backend,
    opts: &RunOptions,
) -> Vec<(CaseResult, Vec<HistoryRow>)> {
    match step_lockstep(specs, backend, opts) {
        Ok(stepped) => results(specs, stepped),
        Err(err) => failed_all(specs, &err),
    }
}

/// Runs one case on `backend`.
pub fn run_case(spec: &CaseSpec, backend: &mut dyn Backend, opts: &RunOptions) -> (CaseResult, Vec<HistoryRow>) {
    run_batch(std::slice::from_ref(spec), backend, opts).remove(0)
}
