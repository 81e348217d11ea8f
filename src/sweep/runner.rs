//! Running a sweep into a result directory:
//!
//! - `DIR/manifest.json`: the resolved spec, its hash, the tool version, the backend
//!   (with its adapter), the case count and the shard;
//! - `DIR/results.jsonl`: one JSON line per finished case (case id, index, inputs,
//!   outputs of `gearsweep run`, status, failure reason, backend, wall time),
//!   appended per batch and flushed + fsynced before the next batch starts.
//!
//! A kill loses at most the batch in flight. `resume` skips the cases already in
//! `results.jsonl`, drops a torn last line (a write cut by the kill) and refuses a
//! directory written by a spec with another hash.

use super::cases::{number, Case};
use super::progress::Progress;
use super::shard::Shard;
use super::spec::{Sweep, SweepSpec};
use super::SweepError;
use crate::backend::{Backend, CpuBackend};
use crate::dynamics::{run_batch, CaseResult, CaseSpec, RunOptions};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::HashSet;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Name of the manifest file in a result directory.
pub const MANIFEST: &str = "manifest.json";
/// Name of the results file in a result directory.
pub const RESULTS: &str = "results.jsonl";

/// Which backend evaluates the nonlinear forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackendChoice {
    /// The multi-core f64 CPU backend.
    Cpu,
    /// The GPU backend (fails when the build or the machine has none).
    Gpu,
    /// The GPU backend when there is one, else the CPU.
    Auto,
}

impl std::str::FromStr for BackendChoice {
    type Err = SweepError;
    fn from_str(s: &str) -> Result<Self, SweepError> {
        match s {
            "cpu" => Ok(BackendChoice::Cpu),
            "gpu" => Ok(BackendChoice::Gpu),
            "auto" => Ok(BackendChoice::Auto),
            other => Err(SweepError::Backend {
                name: other.to_string(),
                reason: "choose cpu, gpu or auto".into(),
            }),
        }
    }
}

/// Builds the backend for `choice`: the one place that maps a choice to an
/// implementation (the GPU backend plugs in here).
pub fn make_backend(choice: BackendChoice) -> Result<Box<dyn Backend>, SweepError> {
    use crate::gpu::AdapterChoice;
    let gpu = |choice: &AdapterChoice| -> Result<Box<dyn Backend>, SweepError> {
        crate::backend::GpuBackend::new(choice)
            .map(|b| Box::new(b) as Box<dyn Backend>)
            .map_err(|e| SweepError::Backend {
                name: "gpu".into(),
                reason: e.to_string(),
            })
    };
    match choice {
        BackendChoice::Cpu => Ok(Box::new(CpuBackend::new())),
        // `--backend gpu`: any adapter (GEARSWEEP_ADAPTER picks one by name), software included.
        BackendChoice::Gpu => gpu(&AdapterChoice::any()),
        // `auto`: a hardware adapter when there is one (or the named one), else the CPU.
        BackendChoice::Auto => {
            let any = AdapterChoice::any();
            if any.resolved_name().is_some() || crate::gpu::hardware_available() {
                gpu(&AdapterChoice {
                    allow_software: any.resolved_name().is_some(),
                    ..any
                })
            } else {
                Ok(Box::new(CpuBackend::new()))
            }
        }
    }
}

/// The manifest of a result directory.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// "gearsweep".
    pub tool: String,
    /// Version of the tool that created the directory.
    pub version: String,
    /// Hash of the resolved spec ([`super::spec::spec_hash`]).
    pub spec_hash: String,
    /// Cases in the whole spec.
    pub cases: usize,
    /// The slice this directory runs (none: all cases).
    pub shard: Option<Shard>,
    /// Backend name and adapter.
    pub backend: String,
    /// Creation time (s since the Unix epoch).
    pub created_unix_s: u64,
    /// For a merged directory: the directories merged.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub merged_from: Vec<String>,
    /// The resolved spec (base config inline).
    pub spec: SweepSpec,
    /// Counts after the last run or merge: ok, failed, null outputs, warnings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub summary: Option<super::summary::Summary>,
}

impl Manifest {
    /// Reads `dir/manifest.json`.
    pub fn read(dir: &Path) -> Result<Manifest, SweepError> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path).map_err(|e| SweepError::io(&path, e))?;
        serde_json::from_str(&text)
            .map_err(|e| SweepError::dir(dir, format!("{MANIFEST} is not a gearsweep manifest: {e}")))
    }

    /// Writes `dir/manifest.json` atomically (temporary file, fsync, rename).
    pub fn write(&self, dir: &Path) -> Result<(), SweepError> {
        let path = dir.join(MANIFEST);
        let tmp = dir.join(".manifest.json.tmp");
        let text = serde_json::to_string_pretty(self).expect("manifests serialise");
        let mut f = std::fs::File::create(&tmp).map_err(|e| SweepError::io(&tmp, e))?;
        f.write_all(text.as_bytes())
            .and_then(|_| f.write_all(b"\n"))
            .and_then(|_| f.sync_all())
            .map_err(|e| SweepError::io(&tmp, e))?;
        std::fs::rename(&tmp, &path).map_err(|e| SweepError::io(&path, e))
    }

    /// The sweep of this manifest (its spec re-checked; the hash must match).
    pub fn sweep(&self, dir: &Path) -> Result<Sweep, SweepError> {
        let sweep = Sweep::from_spec(self.spec.clone(), dir)?;
        if sweep.hash != self.spec_hash {
            return Err(SweepError::dir(
                dir,
                format!(
                    "{MANIFEST}: the spec hashes to {} but the manifest says {} (edited by hand?)",
                    sweep.hash, self.spec_hash
                ),
            ));
        }
        Ok(sweep)
    }
}

/// The lines of a `results.jsonl`.
#[derive(Debug, Clone, Default)]
pub struct ResultsFile {
    /// Parsed lines (JSON objects), in file order.
    pub lines: Vec<Value>,
    /// Bytes of the file up to the end of the last good line.
    pub good_len: u64,
    /// Whether the file ended in a torn (incomplete or unparsable) last line.
    pub torn: bool,
}

/// Reads `path` (missing: empty). A torn last line is reported, not returned; a bad
/// line before the last is an error (the file was damaged by something else).
pub fn read_results(path: &Path) -> Result<ResultsFile, SweepError> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(ResultsFile::default()),
        Err(e) => return Err(SweepError::io(path, e)),
    };
    let mut out = ResultsFile::default();
    let mut start = 0usize;
    let mut lineno = 0usize;
    while start < bytes.len() {
        lineno += 1;
        let end = bytes[start..].iter().position(|&b| b == b'\n').map(|p| start + p);
        let Some(end) = end else {
            out.torn = true; // no newline: cut mid-write
            break;
        };
        let text = &bytes[start..end];
        if text.iter().all(u8::is_ascii_whitespace) {
            start = end + 1;
            out.good_len = start as u64;
            continue;
        }
        match serde_json::from_slice::<Value>(text) {
            Ok(v) if v.get("case_id").is_some_and(Value::is_string) && v.get("index").is_some_and(Value::is_u64) => {
                out.lines.push(v);
                start = end + 1;
                out.good_len = start as u64;
            }
            _ if end + 1 == bytes.len() => {
                out.torn = true;
                break;
            }
            _ => {
                return Err(SweepError::Directory {
                    dir: path.display().to_string(),
                    problem: format!("line {lineno} is not a case record: the file is damaged"),
                })
            }
        }
    }
    Ok(out)
}

/// An exclusive advisory lock on `DIR/.lock` (flock on Unix) for the whole run, so that
/// two processes never append to one `results.jsonl` (a requeued job while the old one
/// still runs, a double start). The kernel releases it when the process dies, SIGKILL
/// included, so a killed run never leaves a stale lock.
#[derive(Debug)]
pub struct DirLock {
    _file: std::fs::File,
}

impl DirLock {
    /// Takes the lock of `dir`, or fails at once when another process holds it.
    pub fn acquire(dir: &Path) -> Result<DirLock, SweepError> {
        let path = dir.join(".lock");
        let file = std::fs::OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&path)
            .map_err(|e| SweepError::io(&path, e))?;
        #[cfg(unix)]
        {
            use std::os::unix::io::AsRawFd;
            // SAFETY: flock on a file descriptor we own; no memory is involved.
            let rc = unsafe { libc::flock(file.as_raw_fd(), libc::LOCK_EX | libc::LOCK_NB) };
            if rc != 0 {
                let err = std::io::Error::last_os_error();
                if err.raw_os_error() == Some(libc::EWOULDBLOCK) {
                    return Err(SweepError::dir(
                        dir,
                        "another gearsweep process is running a sweep in this directory (it holds .lock)",
                    ));
                }
                return Err(SweepError::io(&path, err));
            }
        }
        Ok(DirLock { _file: file })
    }
}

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
    /// Cases per lockstep batch (one fsync each).
    pub batch_size: usize,
    /// Backend.
    pub backend: BackendChoice,
}

/// Default cases per batch: the spec's, else 2 × the cores.
pub fn default_batch_size(sweep: &Sweep) -> usize {
    sweep
        .spec
        .batch_size
        .unwrap_or_else(|| 2 * std::thread::available_parallelism().map_or(1, |n| n.get()))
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
        let mut backend = make_backend(self.backend)?;
        let backend_name = backend.name();
        std::fs::create_dir_all(dir).map_err(|e| SweepError::io(dir, e))?;
        let _lock = DirLock::acquire(dir)?;
        let results_path = dir.join(RESULTS);
        let manifest_path = dir.join(MANIFEST);
        let mut dropped = false;
        let mut done: HashSet<usize> = HashSet::new();
        let mut failed_before = 0;
        if manifest_path.exists() {
            let m = Manifest::read(dir)?;
            if !self.resume {
                return Err(SweepError::dir(
                    dir,
                    format!(
                        "already holds a sweep (spec `{}`, hash {}): pass --resume to continue it, or choose another --out",
                        m.spec.name, m.spec_hash
                    ),
                ));
            }
            if m.spec_hash != self.sweep.hash {
                return Err(SweepError::dir(
                    dir,
                    format!(
                        "was written by another spec (hash {}, `{}`); this spec hashes to {}: refusing to mix their results. {}",
                        m.spec_hash,
                        m.spec.name,
                        self.sweep.hash,
                        super::spec::resume_hint(&m.spec, &self.sweep.spec)
                    ),
                ));
            }
            if m.shard != self.shard {
                return Err(SweepError::dir(
                    dir,
                    format!(
                        "holds shard {} but this run is shard {}: {}",
                        Shard::describe(m.shard),
                        Shard::describe(self.shard),
                        match m.shard {
                            Some(s) => format!("resume it with `--shard {}/{}`", s.index, s.count),
                            None => "it holds the whole sweep: resume it without --shard (and no SLURM_ARRAY_TASK_ID)"
                                .into(),
                        }
                    ),
                ));
            }
            let file = read_results(&results_path)?;
            if file.torn {
                let f = std::fs::OpenOptions::new()
                    .write(true)
                    .open(&results_path)
                    .map_err(|e| SweepError::io(&results_path, e))?;
                f.set_len(file.good_len)
                    .and_then(|_| f.sync_all())
                    .map_err(|e| SweepError::io(&results_path, e))?;
                dropped = true;
            }
            for l in &file.lines {
                let i = l["index"].as_u64().unwrap_or(u64::MAX) as usize;
                if done.insert(i) && l["status"] != "ok" {
                    failed_before += 1;
                }
            }
        } else {
            if results_path.exists() && std::fs::metadata(&results_path).is_ok_and(|m| m.len() > 0) {
                return Err(SweepError::dir(
                    dir,
                    format!("has a {RESULTS} but no {MANIFEST}: not a gearsweep sweep directory; choose another --out"),
                ));
            }
            Manifest {
                tool: "gearsweep".into(),
                version: env!("CARGO_PKG_VERSION").into(),
                spec_hash: self.sweep.hash.clone(),
                cases: self.sweep.count,
                shard: self.shard,
                backend: backend_name.clone(),
                created_unix_s: std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map_or(0, |d| d.as_secs()),
                merged_from: Vec::new(),
                spec: self.sweep.spec.clone(),
                summary: None,
            }
            .write(dir)?;
        }
        let all = shard_cases(self.sweep, self.shard);
        let total = all.len();
        let todo: Vec<Case> = all.into_iter().filter(|c| !done.contains(&c.index)).collect();
        let skipped = total - todo.len();
        let mut file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(&results_path)
            .map_err(|e| SweepError::io(&results_path, e))?;
        progress.start(todo.len(), skipped);
        let (mut ran, mut failed) = (0, 0);
        let mut stopped = false;
        for chunk in todo.chunks(self.batch_size.max(1)) {
            if stop.load(Ordering::SeqCst) {
                stopped = true;
                break;
            }
            let lines = self.run_chunk(chunk, &mut backend, &backend_name);
            let mut buf = String::new();
            for l in &lines {
                if l["status"] != "ok" {
                    failed += 1;
                }
                buf.push_str(&serde_json::to_string(l).expect("values serialise"));
                buf.push('\n');
            }
            file.write_all(buf.as_bytes())
                .and_then(|_| file.flush())
                .and_then(|_| file.sync_data())
                .map_err(|e| SweepError::io(&results_path, e))?;
            ran += chunk.len();
            progress.update(ran, failed);
        }
        progress.finish(ran, failed);
        Ok(RunSummary {
            cases: total,
            skipped,
            ran,
            failed_now: failed,
            failed_total: failed + failed_before,
            dropped_torn_line: dropped,
            backend: backend_name,
            wall_s: t0.elapsed().as_secs_f64(),
            stopped,
        })
    }

    /// Runs one batch; a case whose config is invalid, that fails or that panics gets
    /// a failed record and the others go on.
    fn run_chunk(&self, chunk: &[Case], backend: &mut Box<dyn Backend>, backend_name: &str) -> Vec<Value> {
        let mut lines: Vec<Option<Value>> = vec![None; chunk.len()];
        let mut specs = Vec::new();
        let mut slots = Vec::new();
        for (k, case) in chunk.iter().enumerate() {
            match self.sweep.config_of(case) {
                Ok(config) => {
                    specs.push(CaseSpec { config });
                    slots.push(k);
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
        if !specs.is_empty() {
            let results = guarded_batch(&specs, backend);
            for (k, r) in slots.into_iter().zip(results) {
                let case = &chunk[k];
                lines[k] = Some(match r {
                    Ok(r) => {
                        let reason = r
                            .status
                            .strip_prefix("failed: ")
                            .map(str::to_string)
                            .or_else(|| (r.status != "ok").then(|| r.status.clone()));
                        let wall = r.wall_time_s;
                        record(self.sweep, case, Some(&r), reason, backend_name, wall)
                    }
                    Err(msg) => record(self.sweep, case, None, Some(msg), backend_name, 0.0),
                });
            }
        }
        lines.into_iter().map(|l| l.expect("every case recorded")).collect()
    }
}

/// `run_batch` with panics caught: after a panic the batch is rerun case by case on a
/// fresh backend so that only the panicking case fails.
pub fn guarded_batch(specs: &[CaseSpec], backend: &mut Box<dyn Backend>) -> Vec<Result<CaseResult, String>> {
    use std::panic::{catch_unwind, AssertUnwindSafe};
    let opts = RunOptions::default();
    if let Ok(r) = catch_unwind(AssertUnwindSafe(|| run_batch(specs, backend.as_mut(), &opts))) {
        return r.into_iter().map(|(r, _)| Ok(r)).collect();
    }
    specs
        .iter()
        .map(|s| {
            let Ok(mut b) = make_backend(BackendChoice::Cpu) else {
                return Err("panic, and no backend to rerun the case".to_string());
            };
            match catch_unwind(AssertUnwindSafe(|| {
                run_batch(std::slice::from_ref(s), b.as_mut(), &opts)
            })) {
                Ok(mut r) => Ok(r.remove(0).0),
                Err(p) => {
                    let msg = p
                        .downcast_ref::<String>()
                        .cloned()
                        .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                        .unwrap_or_else(|| "unknown".into());
                    Err(format!("panic: {msg}"))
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
    warnings.extend(result.iter().flat_map(|r| r.warnings.iter().cloned()));
    serde_json::json!({
        "case_id": case.id,
        "index": case.index,
        "inputs": Value::Object(sweep.inputs_json(case)),
        "status": if failure.is_none() { "ok" } else { "failed" },
        "failure_reason": failure,
        "backend": backend,
        "wall_time_s": number(wall_time_s),
        "outputs": result.map_or(Value::Null, outputs_json),
        "warnings": warnings,
    })
}
