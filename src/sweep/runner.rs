//! Running a sweep into a result directory:
//!
//! - `DIR/manifest.json`: the resolved spec, its hash, the tool version, the backend
//!   (with its adapter), the case count and the shard;
//! - `DIR/results.jsonl`: one JSON line per finished case (case id, index, inputs,
//!   outputs of `gearsweep run`, status, failure reason, backend, wall time),
//!   appended per batch and flushed + fsynced before the next batch starts.
//!
//! A kill loses at most the batch in flight. `resume` skips the cases already in
//! `results.jsonl`, drops a torn last line (a write cut by the kill), refuses a
//! directory written by a spec with another hash and any line that is not one case of
//! this spec and shard (with its line number), and reruns the cases whose failure was
//! the machine's (`failure_kind: "infrastructure"`; with `retry_failed`, every failed
//! case). A backend failing mid-batch (a lost GPU) has the batch rerun on the CPU.

use super::cases::{number, Case};
use super::progress::Progress;
use super::records::{check_record, outcome, Outcome, FAILURE_KIND};
use super::result_dir::{append_batch, rewrite_without};
pub use super::result_dir::{read_results, DirLock, Manifest, ResultsFile, MANIFEST, RESULTS};
use super::shard::Shard;
use super::spec::Sweep;
use super::SweepError;
use crate::backend::Backend;
use crate::dynamics::{run_batch, CaseResult, CaseSpec, RunOptions};
use serde_json::Value;
use std::collections::{HashMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

pub use super::backend_choice::{make_backend, BackendChoice};

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct RunSummary {
    /// Cases in this directory's slice.
    pub cases: usize,
    /// Cases found done (resume).
    pub skipped: usize,
    /// Cases run now.
    pub ran: usize,
    /// Failed cases among those run now.
    pub failed_now: usize,
    /// Failed cases in the directory (before and now).
    pub failed_total: usize,
    /// Whether a torn last line was dropped.
    pub dropped_torn_line: bool,
    /// Failed cases of earlier runs rerun now (infrastructure failures; with
    /// `--retry-failed` every failure).
    pub retried: usize,
    /// Cases rerun on the CPU after the backend failed mid-batch.
    pub rerun_on_cpu: usize,
    /// Backend name.
    pub backend: String,
    /// Wall time of the run (s).
    pub wall_s: f64,
    /// Whether the run was stopped between batches before every case was run
    /// ([`SweepRunner::run_until`]); the finished batches are written.
    pub stopped: bool,
}

/// Runs a sweep (or a shard of it) into a result directory.
#[derive(Debug, Clone)]
pub struct SweepRunner<'a> {
    /// The checked sweep.
    pub sweep: &'a Sweep,
    /// Result directory.
    pub dir: PathBuf,
    /// Slice to run.
    pub shard: Option<Shard>,
    /// Continue a directory of the same spec.
    pub resume: bool,
    /// Cases per batch (one fsync each; in lockstep on the batch backends).
    pub batch_size: usize,
    /// Backend.
    pub backend: BackendChoice,
    /// Rerun the cases recorded as failed for a reason of the case too (infrastructure
    /// failures are always rerun by a resume).
    pub retry_failed: bool,
    /// Wall-time limit of one case (s); none: no limit.
    pub case_timeout_s: Option<f64>,
    /// Lockstep batches as two pipeline halves (`Some(2)`) or one (`Some(1)`);
    /// `None`: two where the backend splits ([`RunOptions::pipeline_halves`]).
    pub pipeline_halves: Option<usize>,
}

/// Cases per batch on the CPU backend, per thread. Its cases run alone, one per
/// thread at a time ([`run_batch`]), so the batch sets only the fsync and how long the
/// last case of a batch runs with the other cores idle: 8 per thread keeps that tail
/// to ≈ 1/16 of a batch and a kill's loss to one batch.
pub const CPU_BATCH_PER_THREAD: usize = 8;

/// Cases per GPU batch by default. The batch advances in lockstep, one submission per
/// Newton iteration holding all its cases' bearings (4 workgroups a case) and meshes;
/// 4 096 cases are ≈ 16 k bearing workgroups and ≈ 4 k mesh workgroups per
/// submission — enough to fill a GPU, within the 65 535 workgroups per dispatch
/// dimension that every adapter grants (the executor splits larger dispatches) — and
/// amortise the host's fixed cost per submission.
pub const GPU_BATCH: usize = 4096;

/// Host memory budget of one case in flight in a lockstep GPU batch (bytes): issue
/// 14's target of 1 MiB (measured ≈ 0.25 MiB, docs/PERFORMANCE.md).
pub const GPU_HOST_BYTES_PER_CASE: f64 = 1024.0 * 1024.0;

/// Share of the host's available memory a GPU batch's cases may take.
pub const GPU_HOST_MEMORY_SHARE: f64 = 0.25;

/// The host's available memory (bytes), `MemAvailable` of /proc/meminfo (Linux).
fn host_memory_available() -> Option<f64> {
    let s = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kib: f64 = s
        .lines()
        .find(|l| l.starts_with("MemAvailable:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some(kib * 1024.0)
}

/// Default cases per batch: the spec's, else by backend. CPU (and `auto` without a
/// hardware GPU): [`CPU_BATCH_PER_THREAD`] × the threads. GPU: [`GPU_BATCH`], bounded
/// so that the batch's cases take at most [`GPU_HOST_MEMORY_SHARE`] of the host's
/// available memory at [`GPU_HOST_BYTES_PER_CASE`] each, and at least 2 × the threads.
pub fn default_batch_size(sweep: &Sweep, backend: BackendChoice) -> usize {
    if let Some(b) = sweep.spec.batch_size {
        return b;
    }
    let threads = rayon::current_num_threads().max(1);
    let gpu = match backend {
        BackendChoice::Cpu => false,
        BackendChoice::Gpu => true,
        BackendChoice::Auto => crate::backend::hardware_available(),
    };
    if !gpu {
        return CPU_BATCH_PER_THREAD * threads;
    }
    let by_memory = host_memory_available().map_or(GPU_BATCH, |b| {
        (GPU_HOST_MEMORY_SHARE * b / GPU_HOST_BYTES_PER_CASE) as usize
    });
    GPU_BATCH.min(by_memory).max(2 * threads)
}

/// The cases of `shard` (all without one), in expansion order.
pub fn shard_cases(sweep: &Sweep, shard: Option<Shard>) -> Vec<Case> {
    match shard {
        Some(s) => s.indices(sweep.count).map(|i| sweep.case(i)).collect(),
        None => sweep.cases().collect(),
    }
}

impl SweepRunner<'_> {
    /// Checks the directory (new, or a resume of the same spec and shard), then runs the
    /// missing cases batch by batch, appending and fsyncing their lines.
    pub fn run(&self, progress: &mut Progress) -> Result<RunSummary, SweepError> {
        self.run_until(progress, &AtomicBool::new(false))
    }

    /// [`SweepRunner::run`] that stops before the next batch once `stop` is set (Ctrl-C
    /// in the Python package): the batches already run are written and fsynced, so a
    /// resume continues from there.
    pub fn run_until(&self, progress: &mut Progress, stop: &AtomicBool) -> Result<RunSummary, SweepError> {
        let t0 = Instant::now();
        let dir = &self.dir;
        let faults = super::faults::Faults::from_env();
        let (mut backend, why) = match (self.backend, faults.lossy_backend()) {
            (BackendChoice::Gpu | BackendChoice::Auto, Some(b)) => {
                (b, format!("test backend of {}", super::faults::ENV))
            }
            _ => super::backend_choice::make_backend_for_rig(self.backend, &self.sweep.backend_config())?,
        };
        if self.backend == BackendChoice::Auto {
            eprintln!("backend {why}");
        }
        let mut backend_name = backend.name();
        std::fs::create_dir_all(dir).map_err(|e| SweepError::io(dir, e))?;
        let _lock = DirLock::acquire(dir, "a sweep")?;
        let results_path = dir.join(RESULTS);
        let mut resumed = Resumed::default();
        if super::result_dir::open(dir, self.sweep, self.shard, self.resume, &backend_name, &why)
            .map_err(|e| no_space(e, dir, 0))?
        {
            resumed = self.resume_results(&results_path)?;
        }
        let all = shard_cases(self.sweep, self.shard);
        let total = all.len();
        let todo: Vec<Case> = all.into_iter().filter(|c| !resumed.done.contains(&c.index)).collect();
        let skipped = total - todo.len();
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&results_path)
            .map_err(|e| SweepError::io(&results_path, e))?;
        progress.start(todo.len(), skipped);
        let (mut ran, mut failed, mut rerun_on_cpu) = (0, 0, 0);
        let mut stopped = false;
        for chunk in todo.chunks(self.batch_size.max(1)) {
            if stop.load(Ordering::SeqCst) {
                stopped = true;
                break;
            }
            let (lines, on_cpu) = self.run_chunk(chunk, &mut backend, &mut backend_name, &faults);
            rerun_on_cpu += on_cpu;
            let mut buf = String::new();
            for l in &lines {
                if l["status"] != "ok" {
                    failed += 1;
                }
                buf.push_str(&serde_json::to_string(l).expect("values serialise"));
                buf.push('\n');
            }
            append_batch(&mut file, &results_path, buf.as_bytes()).map_err(|e| no_space(e, dir, skipped + ran))?;
            ran += chunk.len();
            progress.update(ran, failed);
        }
        progress.finish(ran, failed);
        Ok(RunSummary {
            cases: total,
            skipped,
            ran,
            failed_now: failed,
            failed_total: failed + resumed.failed_kept,
            dropped_torn_line: resumed.dropped_torn_line,
            retried: resumed.retry,
            rerun_on_cpu,
            backend: backend_name,
            wall_s: t0.elapsed().as_secs_f64(),
            stopped,
        })
    }

    /// Reads the results of a resumed directory, every line checked against the spec
    /// and the shard (a damaged line, a case of another spec, a duplicate: refused with
    /// the line number); drops a torn last line; takes the failed cases to rerun
    /// (infrastructure failures, and with `retry_failed` all) out of the file, so that
    /// every case stays on one line.
    fn resume_results(&self, path: &Path) -> Result<Resumed, SweepError> {
        let mut out = Resumed::default();
        let mut line_of: HashMap<usize, usize> = HashMap::new();
        let mut retry: HashSet<usize> = HashSet::new();
        let scan = super::records::scan(path, |l| {
            let i = check_record(self.sweep, self.shard, path, l.lineno, &l.value)?;
            if let Some(first) = line_of.insert(i, l.lineno) {
                return Err(SweepError::dir(
                    path,
                    format!(
                        "line {}: case {} is already on line {first}: a duplicate (edited by hand, or two files joined?); delete one of the two lines, then rerun",
                        l.lineno,
                        l.value["case_id"].as_str().unwrap_or("?")
                    ),
                ));
            }
            match outcome(&l.value) {
                Outcome::Ok => {
                    out.done.insert(i);
                }
                Outcome::InfrastructureFailed => {
                    retry.insert(i);
                }
                Outcome::CaseFailed if self.retry_failed => {
                    retry.insert(i);
                }
                Outcome::CaseFailed => {
                    out.done.insert(i);
                    out.failed_kept += 1;
                }
            }
            Ok(())
        })?;
        out.retry = retry.len();
        if !retry.is_empty() {
            rewrite_without(path, &retry)?;
            out.dropped_torn_line = scan.torn;
        } else if scan.torn {
            super::result_dir::cut_torn(path, scan.good_len)?;
            out.dropped_torn_line = true;
        }
        Ok(out)
    }

    /// Runs one batch; a case whose config is invalid, that fails or that panics gets
    /// a failed record and the others go on. When the backend fails mid-batch (the
    /// machine, not the case: a lost device), the batch's cases are rerun at once on
    /// the CPU backend, which the rest of the run keeps. Returns the records and the
    /// number of cases rerun on the CPU.
    fn run_chunk(
        &self,
        chunk: &[Case],
        backend: &mut Box<dyn Backend>,
        backend_name: &mut String,
        faults: &super::faults::Faults,
    ) -> (Vec<Value>, usize) {
        let opts = RunOptions {
            case_timeout_s: self.case_timeout_s,
            pipeline_halves: self.pipeline_halves,
            ..RunOptions::default()
        };
        let mut lines: Vec<Option<Value>> = vec![None; chunk.len()];
        let mut specs = Vec::new();
        // Positions in the chunk of the cases that have a config (and run), in order.
        let mut runnable = Vec::new();
        for (k, case) in chunk.iter().enumerate() {
            match self.sweep.config_of(case) {
                Ok(config) => {
                    specs.push(CaseSpec { config });
                    runnable.push(k);
                }
                Err(e) => {
                    lines[k] = Some(record(
                        self.sweep,
                        case,
                        None,
                        Some(format!("config: {e}")),
                        backend_name,
                        0.0,
                    ))
                }
            }
        }
        let ids: Vec<&str> = runnable.iter().map(|&k| chunk[k].id.as_str()).collect();
        let BatchRun {
            results,
            lost,
            lost_reason: infra_reason,
        } = batch_with_cpu_fallback(&specs, &ids, backend, backend_name, &opts, faults, "this sweep");
        let rerun_on_cpu = if lost.is_empty() || backend_name.starts_with("gpu") {
            0
        } else {
            lost.len()
        };
        for (j, (k, (r, ran_on))) in runnable.into_iter().zip(results).enumerate() {
            let case = &chunk[k];
            let mut line = match &r {
                Ok(r) => {
                    let reason = r
                        .status
                        .strip_prefix("failed: ")
                        .map(str::to_string)
                        .or_else(|| (r.status != "ok").then(|| r.status.clone()));
                    record(self.sweep, case, Some(r), reason, &ran_on, r.wall_time_s)
                }
                Err(msg) => record(self.sweep, case, None, Some(msg.clone()), &ran_on, 0.0),
            };
            if matches!(&r, Ok(r) if r.infrastructure_failure) {
                line[FAILURE_KIND] = "infrastructure".into();
            }
            if lost.contains(&j) {
                line["rerun_after_backend_failure"] = infra_reason.clone().into();
            }
            lines[k] = Some(line);
        }
        (
            lines.into_iter().map(|l| l.expect("every case recorded")).collect(),
            rerun_on_cpu,
        )
    }
}

/// What a resume found in `results.jsonl`.
#[derive(Debug, Default)]
struct Resumed {
    /// Cases finished (ok, or failed for a reason of the case and not retried).
    done: HashSet<usize>,
    /// Failed cases kept (not retried).
    failed_kept: usize,
    /// Failed cases taken out to rerun.
    retry: usize,
    /// Whether a torn last line was dropped.
    dropped_torn_line: bool,
}

/// A full disk said plainly: how many cases are safe and how to go on.
fn no_space(e: SweepError, dir: &Path, on_disk: usize) -> SweepError {
    match &e {
        SweepError::Io { source, .. } if source.raw_os_error() == Some(libc::ENOSPC) => SweepError::dir(
            dir,
            format!(
                "no space left on the device: stopped; the {on_disk} cases finished before are kept in {RESULTS} (the batch being written was cut back); free some space, then rerun with --resume"
            ),
        ),
        _ => e,
    }
}

/// What [`batch_with_cpu_fallback`] ran.
#[derive(Debug)]
pub struct BatchRun {
    /// One result per case, with the name of the backend that ran it.
    pub results: Vec<(Result<CaseResult, String>, String)>,
    /// Cases the first backend lost (an infrastructure failure), rerun on the CPU.
    pub lost: Vec<usize>,
    /// Why the first backend failed (none: nothing was lost).
    pub lost_reason: Option<String>,
}

/// [`guarded_batch`] with the lost-backend fallback every tool shares (sweep,
/// calibrate, optimize): when the backend fails mid-batch (the machine, not the case:
/// a lost device), the cases it lost are rerun at once on a fresh CPU backend, which
/// replaces `backend` (and `backend_name`) for the rest of the `run` ("this sweep"),
/// so that an infrastructure failure never becomes a case's or a candidate's result.
pub fn batch_with_cpu_fallback(
    specs: &[CaseSpec],
    ids: &[&str],
    backend: &mut Box<dyn Backend>,
    backend_name: &mut String,
    opts: &RunOptions,
    faults: &super::faults::Faults,
    run: &str,
) -> BatchRun {
    let mut results = guarded_batch(specs, ids, backend, backend_name, opts, faults);
    let lost: Vec<usize> = (0..results.len())
        .filter(|&j| matches!(&results[j].0, Ok(r) if r.infrastructure_failure))
        .collect();
    let Some(&first) = lost.first() else {
        return BatchRun {
            results,
            lost,
            lost_reason: None,
        };
    };
    let reason = match &results[first].0 {
        Ok(r) => r.status.strip_prefix("failed: ").unwrap_or(&r.status).to_string(),
        Err(m) => m.clone(),
    };
    let reason = match make_backend(BackendChoice::Cpu) {
        Ok(cpu) => {
            // The reason without its own "backend X failed: " (the line names X once).
            let why = reason
                .strip_prefix(&format!("backend {backend_name} failed: "))
                .unwrap_or(&reason);
            eprintln!(
                "  backend {backend_name} failed mid-batch ({why}): rerunning the batch's {} cases on the CPU, which runs the rest of {run}",
                lost.len()
            );
            *backend = cpu;
            *backend_name = backend.name();
            let again: Vec<CaseSpec> = lost.iter().map(|&j| specs[j].clone()).collect();
            let again_ids: Vec<&str> = lost.iter().map(|&j| ids[j]).collect();
            let rerun = guarded_batch(&again, &again_ids, backend, backend_name, opts, faults);
            for (&j, r) in lost.iter().zip(rerun) {
                results[j] = r;
            }
            reason
        }
        Err(e) => format!("{reason}; no CPU backend to rerun on: {e}"),
    };
    BatchRun {
        results,
        lost,
        lost_reason: Some(reason),
    }
}

/// `run_batch` with panics caught: after a panic the batch is rerun case by case on a
/// fresh CPU backend so that only the panicking case fails. Each result comes with the
/// name of the backend that actually ran it (the CPU's after a panic).
pub fn guarded_batch(
    specs: &[CaseSpec],
    ids: &[&str],
    backend: &mut Box<dyn Backend>,
    backend_name: &str,
    opts: &RunOptions,
    faults: &super::faults::Faults,
) -> Vec<(Result<CaseResult, String>, String)> {
    use std::panic::{catch_unwind, AssertUnwindSafe};
    if specs.is_empty() {
        return Vec::new();
    }
    if let Ok(r) = catch_unwind(AssertUnwindSafe(|| {
        faults.before_batch(ids.iter().copied());
        run_batch(specs, backend.as_mut(), opts)
    })) {
        return r.into_iter().map(|(r, _)| (Ok(r), backend_name.to_string())).collect();
    }
    specs
        .iter()
        .zip(ids)
        .map(|(s, id)| {
            let Ok(mut b) = make_backend(BackendChoice::Cpu) else {
                return (
                    Err("panic, and no backend to rerun the case".to_string()),
                    backend_name.to_string(),
                );
            };
            let name = b.name();
            match catch_unwind(AssertUnwindSafe(|| {
                faults.before_batch(std::iter::once(*id));
                run_batch(std::slice::from_ref(s), b.as_mut(), opts)
            })) {
                Ok(mut r) => (Ok(r.remove(0).0), name),
                Err(p) => {
                    let msg = p
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_else(|| "unknown".into());
                    (Err(format!("panic: {msg}")), name)
                }
            }
        })
        .collect()
}

/// Largest finite value of an iterator (NaN when none).
fn finite_max(it: impl Iterator<Item = f64>) -> f64 {
    it.filter(|x| x.is_finite()).fold(f64::NAN, f64::max)
}

/// Smallest finite value of an iterator (NaN when none).
fn finite_min(it: impl Iterator<Item = f64>) -> f64 {
    it.filter(|x| x.is_finite()).fold(f64::NAN, f64::min)
}

/// The outputs of a case as recorded: `gearsweep run --json` plus the summaries the maps
/// use (`dynamic_coefficient_max`, `dynamic_min_film_thickness_um_min`,
/// `orbit_radius_um_max`, `bearing_temperature_c_max`).
pub fn outputs_json(r: &CaseResult) -> Value {
    let mut v = serde_json::to_value(r).expect("results serialise");
    if let Value::Object(m) = &mut v {
        m.insert(
            "dynamic_coefficient_max".into(),
            number(finite_max(r.dynamic_coefficient.iter().copied())),
        );
        m.insert(
            "dynamic_min_film_thickness_um_min".into(),
            number(finite_min(r.bearings.iter().map(|b| b.dynamic_min_film_thickness_um))),
        );
        m.insert(
            "orbit_radius_um_max".into(),
            number(finite_max(r.bearings.iter().map(|b| b.orbit_radius_um))),
        );
        m.insert(
            "bearing_temperature_c_max".into(),
            number(finite_max(r.bearings.iter().map(|b| b.temperature_c))),
        );
    }
    v
}

/// One line of `results.jsonl`.
pub fn record(
    sweep: &Sweep,
    case: &Case,
    result: Option<&CaseResult>,
    failure: Option<String>,
    backend: &str,
    wall_time_s: f64,
) -> Value {
    // Plausibility warnings of the case's config, then the run's own.
    let mut warnings = sweep.config_of(case).map_or(Vec::new(), |c| c.plausibility_warnings());
    // The advance null-coefficient warning is a forecast: dropped where every gauge meshed.
    if result.is_some_and(|r| r.dynamic_coefficient.iter().all(|x| x.is_finite())) {
        warnings.retain(|w| !crate::config::plausibility::is_null_coefficient_forecast(w));
    }
    warnings.extend(result.iter().flat_map(|r| r.warnings.iter().cloned()));
    serde_json::json!({
        "case_id": case.id,
        "index": case.index,
        "inputs": Value::Object(sweep.inputs_json(case)),
        "status": if failure.is_none() { "ok" } else { "failed" },
        "failure_kind": if failure.is_none() { Value::Null } else { "case".into() },
        "failure_reason": failure,
        "backend": backend,
        "wall_time_s": number(wall_time_s),
        "outputs": result.map_or(Value::Null, outputs_json),
        "warnings": warnings,
    })
}
