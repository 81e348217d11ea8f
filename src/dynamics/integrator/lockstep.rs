//! The lockstep stepping of a batch: the cases' set-ups, then per Newton iteration
//! all unconverged cases' queries in one backend call, the updates and closings in
//! parallel, the recovery of the failed steps (the scheduling over it: `schedule.rs`).

use super::case::{CaseRun, RunOptions};
use super::peer::Peer;
use crate::backend::Backend;
use crate::batch::{BearingAnswer, BearingQuery, MeshAnswer, MeshQuery};
use crate::bearing::BearingError;
use crate::dynamics::model::CaseSpec;
use crate::dynamics::results::{failed_result, CaseResult, HistoryRow};
use crate::dynamics::stage_clock::{self, Stage};
use crate::dynamics::DynamicsError;
use rayon::prelude::*;
use std::time::Instant;

/// Every case of `specs` failed with `err` (the backend refused the batch's bearings).
pub(super) fn failed_all(specs: &[CaseSpec], err: &DynamicsError) -> Vec<(CaseResult, Vec<HistoryRow>)> {
    specs.iter().map(|s| (failed_result(s, err, 0.0), Vec::new())).collect()
}

/// The results of the cases of `specs` as the step loop left them (`st`, in the same
/// order): a run to its end gives its result and history, an unfinished one
/// [`DynamicsError::Incomplete`], a failed one its error; each with its clock.
pub(super) fn results(specs: &[CaseSpec], st: Stepped) -> Vec<(CaseResult, Vec<HistoryRow>)> {
    let Stepped { runs, errors, clocks } = st;
    specs
        .iter()
        .enumerate()
        .map(|(i, s)| match (&runs[i], &errors[i]) {
            (Some(c), _) if c.step < c.total_steps => {
                let e = DynamicsError::Incomplete {
                    steps: c.step,
                    total: c.total_steps,
                };
                (failed_result(s, &e, clocks[i]), Vec::new())
            }
            (Some(c), _) => (c.result(clocks[i]), c.acc.history.clone()),
            (None, Some(e)) => (failed_result(s, e, clocks[i]), Vec::new()),
            (None, None) => unreachable!("each case is a run or an error"),
        })
        .collect()
}

/// The cases of a lockstep batch as [`step_lockstep`] leaves them.
pub(super) struct Stepped {
    /// Each case's run at its end (`None` once it failed).
    pub(super) runs: Vec<Option<CaseRun>>,
    /// Each failed case's error.
    pub(super) errors: Vec<Option<DynamicsError>>,
    /// Each case's own clock (s), the time `--case-timeout-s` limits: its own set-up
    /// (static start, reduction), its share of every lockstep step it ran in (the
    /// step's wall time — the batch's backend calls, Newton updates and closings —
    /// over the cases running in it) and the whole of its own step-halving
    /// recoveries. Over a batch they add up to the batch's wall time (the set-ups run
    /// in parallel: up to the cores over); for a case alone it is its wall time. In a
    /// batch run as two concurrent halves a step's wall time is shared over the cases
    /// running in both ([`super::halves`]), so they still add up to the batch's.
    pub(super) clocks: Vec<f64>,
}

/// The cases and steps of a lockstep run (`run_lockstep` of `schedule.rs`); `Err` when the backend refused the batch's
/// bearings. A case whose clock passes `opts.case_timeout_s` (checked before each
/// step) fails with [`DynamicsError::CaseTimeout`], the others go on. A backend that
/// fails as a whole ([`Backend::failure`]) ends the batch: every unfinished case fails
/// with [`DynamicsError::BackendFailed`] at once, without step halving.
pub(super) fn step_lockstep(
    specs: &[CaseSpec],
    backend: &mut dyn Backend,
    opts: &RunOptions,
) -> Result<Stepped, DynamicsError> {
    let mut st = build_cases(specs, opts);
    let slot0 = assign_slots(&st.runs, backend)?;
    step_loop(&mut st, &slot0, backend, opts, None);
    Ok(st)
}

/// The time steps of the built cases `st` (first bearing slots `slot0`, declared to
/// `backend`) in lockstep, as [`step_lockstep`] describes. `peer`: the other half of a
/// batch run as two halves ([`super::halves`]), which shares each step's wall time on
/// the clocks and the backend's failure (either half's ends both).
pub(super) fn step_loop(
    st: &mut Stepped,
    slot0: &[usize],
    backend: &mut dyn Backend,
    opts: &RunOptions,
    peer: Option<&Peer<'_>>,
) {
    let total = st.runs.iter().flatten().map(|c| c.total_steps).max().unwrap_or(0);
    let max_newton = st.runs.iter().flatten().map(|c| c.max_newton).max().unwrap_or(0);
    let mut lists = Lists::with_capacity(st.runs.len());
    // The cases' updates and closings fork to rayon's pool only when it has more
    // threads than the batch's lockstep loops (one, or two halves, each its own thread):
    // otherwise the fork-joins cost more than they share.
    let loops = if peer.is_some() { 2 } else { 1 };
    lists.parallel = st.runs.len() > 1 && rayon::current_num_threads() > loops;
    let parallel = lists.parallel;
    let mut running: Vec<usize> = Vec::with_capacity(st.runs.len());
    let fail = |st: &mut Stepped, name: &str, message: &str| {
        give_up(st, name, message);
        if let Some(p) = peer {
            p.fail(name, message);
        }
    };
    for _ in 0..total {
        if let Some((name, message)) = peer.and_then(Peer::failed) {
            give_up(st, &name, &message);
            return;
        }
        if let Some(limit_s) = opts.case_timeout_s {
            time_out(st, limit_s);
        }
        let t_step = Instant::now();
        running.clear();
        running.extend((0..st.runs.len()).filter(|&i| st.runs[i].as_ref().is_some_and(|c| c.running())));
        if running.is_empty() {
            break;
        }
        if let Some(p) = peer {
            p.running(running.len());
        }
        for_each_case(&mut st.runs, parallel, CaseRun::running, |c| c.prepare(0));
        lists.declare_step(&st.runs, backend);
        for _ in 0..max_newton {
            if !lists.iterate(&mut st.runs, slot0, backend) {
                break;
            }
            if let Some(message) = backend.failure() {
                fail(st, &backend.name(), &message);
                return;
            }
        }
        // gpuhost: the recovery below re-slices cases in place: forget the step's slices.
        backend.mesh_step(&[]);
        // Close the converged steps first, then retry the others with halved steps
        // (a recovered step is closed by `recover_together`, never by `finish(0, …)`: the
        // full-step Φ does not apply to the last half step's S⁻¹b).
        for_each_case(
            &mut st.runs,
            parallel,
            |c| c.running() && c.converged,
            |c| c.finish(0, true),
        );
        let sharing = running.len() + peer.map_or(0, Peer::others_running);
        let share = t_step.elapsed().as_secs_f64() / sharing as f64;
        for &i in &running {
            st.clocks[i] += share;
        }
        if let Some((name, message)) = recover_steps(st, slot0, backend) {
            fail(st, &name, &message);
            return;
        }
    }
}

/// The set-ups of [`step_lockstep`] (static starts in parallel): each case's run, or
/// its error when it failed to build, and its clock started with its own set-up time.
pub(super) fn build_cases(specs: &[CaseSpec], opts: &RunOptions) -> Stepped {
    let built: Vec<(Result<CaseRun, DynamicsError>, f64)> = specs
        .par_iter()
        .map(|s| {
            let t = Instant::now();
            let r = CaseRun::new(s, opts);
            (r, t.elapsed().as_secs_f64())
        })
        .collect();
    let mut st = Stepped {
        runs: Vec::with_capacity(specs.len()),
        errors: Vec::with_capacity(specs.len()),
        clocks: Vec::with_capacity(specs.len()),
    };
    for (r, setup_s) in built {
        st.clocks.push(setup_s);
        match r {
            Ok(c) => {
                st.runs.push(Some(c));
                st.errors.push(None);
            }
            Err(e) => {
                st.runs.push(None);
                st.errors.push(Some(e));
            }
        }
    }
    st
}

/// The first backend slot of each case, with the batch's journal bearings declared to
/// `backend`; `Err` when the backend refused them.
pub(super) fn assign_slots(runs: &[Option<CaseRun>], backend: &mut dyn Backend) -> Result<Vec<usize>, DynamicsError> {
    // Bearing slots in case order: the journal bearings of each case from its
    // `slot0[i]` on (4 i on rigs of four journal bearings); a case that failed to build,
    // a linear support and linear bearings have none.
    let mut slot0 = Vec::with_capacity(runs.len());
    let mut bearings: Vec<crate::bearing::Bearing> = Vec::with_capacity(4 * runs.len());
    for r in runs {
        slot0.push(bearings.len());
        if let Some(c) = r {
            let fields = c.model.journal_slots().take(c.fields());
            bearings.extend(fields.map(|b| c.model.bearings[b].clone()));
        }
    }
    if !bearings.is_empty() {
        backend.set_bearings(&bearings).map_err(DynamicsError::Bearing)?;
    }
    Ok(slot0)
}

/// The per-iteration lists of [`step_lockstep`], reused across iterations and steps
/// (no allocation per step).
struct Lists {
    /// The Newton updates of the listed cases in parallel (rayon), else in line.
    parallel: bool,
    idx: Vec<usize>,
    slots: Vec<usize>,
    queries: Vec<BearingQuery>,
    answers: Vec<Result<BearingAnswer, BearingError>>,
    mesh_a: Vec<MeshAnswer>,
    // The lists that borrow the cases (mesh queries, the listed cases, their answers):
    // their allocations, empty between uses ([`recycle`]).
    mesh_store: Vec<MeshQuery<'static>>,
    listed_store: Vec<&'static mut CaseRun>,
    chunks_store: Vec<&'static mut [Result<BearingAnswer, BearingError>]>,
}

impl Lists {
    /// Empty lists with room for a batch of `n` cases.
    fn with_capacity(n: usize) -> Self {
        Lists {
            parallel: n > 1,
            idx: Vec::with_capacity(n),
            slots: Vec::with_capacity(4 * n),
            queries: Vec::with_capacity(4 * n),
            answers: Vec::with_capacity(4 * n),
            mesh_a: Vec::with_capacity(n),
            mesh_store: Vec::with_capacity(n),
            listed_store: Vec::with_capacity(n),
            chunks_store: Vec::with_capacity(n),
        }
    }

    /// Declares the step's mesh slices of the running cases to `backend`.
    fn declare_step(&mut self, runs: &[Option<CaseRun>], backend: &mut dyn Backend) {
        // gpuhost: the step's mesh slices, declared once (a batch backend uploads
        // them once per step; the Newton iterations below send states and gaps).
        let _clock = stage_clock::time(Stage::Pack);
        let mut step_q: Vec<MeshQuery<'_>> = recycle(std::mem::take(&mut self.mesh_store));
        step_q.extend(runs.iter().flatten().filter(|c| c.running()).map(|c| MeshQuery {
            slices: &c.slices,
            x: c.mesh_x(),
        }));
        backend.mesh_step(&step_q);
        self.mesh_store = recycle(step_q);
    }

    /// One lockstep Newton iteration of the unconverged cases: their queries in one
    /// backend call, then their Newton updates. False when no case was left to iterate.
    fn iterate(&mut self, runs: &mut [Option<CaseRun>], slot0: &[usize], backend: &mut dyn Backend) -> bool {
        let Lists {
            parallel,
            idx,
            slots,
            queries,
            answers,
            mesh_a,
            mesh_store,
            listed_store,
            chunks_store,
        } = self;
        idx.clear();
        idx.extend((0..runs.len()).filter(|&i| {
            runs[i]
                .as_ref()
                .is_some_and(|c| c.running() && !c.converged && c.iterations < c.max_newton)
        }));
        if idx.is_empty() {
            return false;
        }
        let pack = stage_clock::time(Stage::Pack);
        slots.clear();
        queries.clear();
        for &i in idx.iter() {
            let c = runs[i].as_ref().expect("listed");
            let q0 = queries.len();
            queries.extend(c.bearing_queries(0));
            slots.extend(slot0[i]..slot0[i] + queries.len() - q0);
        }
        answers.clear();
        answers.resize_with(queries.len(), || Ok(BearingAnswer::default()));
        let mut mesh_q: Vec<MeshQuery<'_>> = recycle(std::mem::take(mesh_store));
        mesh_q.extend(idx.iter().map(|&i| {
            let c = runs[i].as_ref().expect("listed");
            MeshQuery {
                slices: &c.slices,
                x: c.mesh_x(),
            }
        }));
        mesh_a.clear();
        mesh_a.resize(idx.len(), MeshAnswer::default());
        drop(pack);
        // One call for both kernels (bearings, then mesh): one submission on a batch backend.
        let call = stage_clock::time(Stage::Backend);
        backend.evaluate(slots, queries, answers, &mesh_q, mesh_a);
        drop(call);
        *mesh_store = recycle(mesh_q);
        // Newton updates in parallel over the listed cases (answers in the same order).
        let mut listed: Vec<&mut CaseRun> = recycle(std::mem::take(listed_store));
        {
            let mut k = 0;
            for (i, r) in runs.iter_mut().enumerate() {
                if k < idx.len() && idx[k] == i {
                    listed.push(r.as_mut().expect("listed"));
                    k += 1;
                }
            }
        }
        // Each case's answers: as many as it has journal bearings.
        let mut chunks: Vec<&mut [Result<BearingAnswer, BearingError>]> = recycle(std::mem::take(chunks_store));
        let mut rest = answers.as_mut_slice();
        for c in &listed {
            let (head, tail) = rest.split_at_mut(c.fields());
            chunks.push(head);
            rest = tail;
        }
        let update = |((c, ans), m): ((&mut &mut CaseRun, &mut &mut [_]), &MeshAnswer)| {
            c.newton(0, ans, m);
            c.note_pressures(ans);
        };
        if *parallel && listed.len() > 1 {
            listed
                .par_iter_mut()
                .zip(chunks.par_iter_mut())
                .zip(mesh_a.par_iter())
                .for_each(update);
        } else {
            listed
                .iter_mut()
                .zip(chunks.iter_mut())
                .zip(mesh_a.iter())
                .for_each(update);
        }
        *listed_store = recycle(listed);
        *chunks_store = recycle(chunks);
        true
    }
}

/// After a step's lockstep iterations and the closing of its converged steps:
/// retries the others with halved steps, together (one backend call per Newton
/// iteration for all of them, each case's numbers those of its recovery alone), the
/// recovery's wall time shared on their clocks; a case whose recovery fails leaves the
/// batch with its error. `Some((backend, message))` when the backend failed as a whole
/// in a recovery: every unfinished case has then failed with
/// [`DynamicsError::BackendFailed`] ([`give_up`]).
fn recover_steps(st: &mut Stepped, slot0: &[usize], backend: &mut dyn Backend) -> Option<(String, String)> {
    let pending: Vec<usize> = (0..st.runs.len())
        .filter(|&i| st.runs[i].as_ref().is_some_and(|c| c.step_pending()))
        .collect();
    if pending.is_empty() {
        return None;
    }
    let t = Instant::now();
    let (slots, spent): (Vec<usize>, Vec<usize>) = pending
        .iter()
        .map(|&i| (slot0[i], st.runs[i].as_ref().expect("pending").iterations))
        .unzip();
    let outcomes = {
        let mut cases: Vec<&mut CaseRun> = st
            .runs
            .iter_mut()
            .enumerate()
            .filter(|(i, _)| pending.binary_search(i).is_ok())
            .map(|(_, r)| r.as_mut().expect("pending"))
            .collect();
        super::recovery::recover_together(&mut cases, &slots, &spent, backend)
    };
    // The recovery's wall time, shared by the cases it recovered together.
    let share = t.elapsed().as_secs_f64() / pending.len() as f64;
    for (&i, outcome) in pending.iter().zip(outcomes) {
        st.clocks[i] += share;
        match outcome {
            Ok(()) => {}
            Err(DynamicsError::BackendFailed { backend, message }) => {
                give_up(st, &backend, &message);
                return Some((backend, message));
            }
            Err(e) => {
                st.errors[i] = Some(e);
                st.runs[i] = None;
            }
        }
    }
    None
}

/// Fails every unfinished case of the batch (running, or with a failed step not yet
/// recovered) with [`DynamicsError::BackendFailed`]: the backend `name` failed as a
/// whole (`message`), so no case can go on on it.
fn give_up(st: &mut Stepped, name: &str, message: &str) {
    for (r, e) in st.runs.iter_mut().zip(st.errors.iter_mut()) {
        if r.as_ref().is_some_and(|c| c.step < c.total_steps) {
            *e = Some(DynamicsError::BackendFailed {
                backend: name.to_string(),
                message: message.to_string(),
            });
            *r = None;
        }
    }
}

/// `f` on each case of the batch for which `pick` holds: in parallel (`parallel`: a
/// batch), else in line (a batch of one: the CPU backend runs each case alone on a
/// thread of its own, so a fork-join per step would only add its overhead; a half of a
/// batch on a pool no larger than the halves).
fn for_each_case(
    runs: &mut [Option<CaseRun>],
    parallel: bool,
    pick: impl Fn(&CaseRun) -> bool + Sync + Send,
    f: impl Fn(&mut CaseRun) + Sync + Send,
) {
    if parallel && runs.len() > 1 {
        runs.par_iter_mut().flatten().filter(|c| pick(c)).for_each(f);
    } else {
        runs.iter_mut().flatten().filter(|c| pick(c)).for_each(f);
    }
}

/// An empty vector of `U` on the allocation of `v` (cleared): std's in-place collect
/// keeps the allocation where `T` and `U` have one layout, as one list type of two
/// lifetimes does, so the step loop's lists of borrowed queries and cases are rebuilt
/// at every Newton iteration without allocating.
fn recycle<T, U>(mut v: Vec<T>) -> Vec<U> {
    v.clear();
    v.into_iter().map(|_| unreachable!("cleared")).collect()
}

/// One case as it stands in flight at the end of its steps, kept instead of its
/// result, with the backend of its own that answered it where the backend gives one
/// ([`Backend::for_one_case`]): what one case in flight holds in memory (the reduced
/// system, the steppers, the mesh and the bearings, the slices, the accumulators; the
/// full model's matrices and the reduction basis are freed after the set-up). Built
/// by [`hold_case`] for the dry run's memory estimate.
pub struct HeldCase {
    run: Option<CaseRun>,
    _backend: Option<Box<dyn Backend>>,
}

impl HeldCase {
    /// Bytes held now by the per-step output accumulator (the DTE of each step of the
    /// output window, f64), which grows with the window; see [`output_window_bytes`].
    pub fn output_window_bytes(&self) -> usize {
        self.run
            .as_ref()
            .map_or(0, |r| r.acc.dte.capacity() * std::mem::size_of::<f64>())
    }

    /// Whether the case ran to its end (a failed case holds nothing).
    pub fn completed(&self) -> bool {
        self.run.as_ref().is_some_and(|r| r.step == r.total_steps)
    }
}

/// Bytes the per-step output accumulator of one case holds at the end of an output
/// window of `window_steps` steps (f64 per step, a vector grown by doubling).
pub fn output_window_bytes(window_steps: usize) -> usize {
    window_steps.max(1).next_power_of_two() * std::mem::size_of::<f64>()
}

/// Runs `spec` as [`super::run_batch`] runs a case of a batch (alone on a backend of its own
/// where `backend` gives one, else on `backend`), without a history, and holds it at
/// the end of its steps instead of returning its result.
pub fn hold_case(spec: &CaseSpec, backend: &mut dyn Backend) -> HeldCase {
    let mut own = backend.for_one_case();
    let b: &mut dyn Backend = match own.as_mut() {
        Some(b) => b.as_mut(),
        None => backend,
    };
    let run = step_lockstep(std::slice::from_ref(spec), b, &RunOptions::default())
        .ok()
        .and_then(|mut st| st.runs.pop().flatten());
    HeldCase { run, _backend: own }
}

/// Fails every running case whose clock ([`Stepped::clocks`]) passed `limit_s` with
/// [`DynamicsError::CaseTimeout`]; the others go on.
fn time_out(st: &mut Stepped, limit_s: f64) {
    for ((r, e), clock) in st.runs.iter_mut().zip(st.errors.iter_mut()).zip(&st.clocks) {
        if let Some(c) = r.as_ref().filter(|c| c.running() && *clock > limit_s) {
            *e = Some(DynamicsError::CaseTimeout {
                limit_s,
                step: c.step,
                steps: c.total_steps,
            });
            *r = None;
        }
    }
}
