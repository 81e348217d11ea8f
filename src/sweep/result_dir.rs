//! The result directory of a sweep, in the vocabulary of [`crate::result_dir`] (shared
//! with calibrate and optimize): its file names, the sweep's manifest (written
//! atomically), its opening (a fresh directory, or a resume of the same spec and
//! shard), the lock held while a run writes (with the pid), the results file
//! (`results.jsonl`: case records) read one line at a time with the torn-last-line and
//! damaged-line rules, appended per batch with an fsync, rewritten without some cases,
//! and the summary stored in the manifest. The runner, the records' checks, the
//! shards' merge and the summary all use it.

use super::shard::Shard;
use super::spec::{Sweep, SweepSpec};
use super::summary::Summary;
use super::SweepError;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::HashSet;
use std::path::Path;

/// Name of the manifest file in a result directory.
pub const MANIFEST: &str = "manifest.json";
/// Name of the results file in a result directory.
pub const RESULTS: &str = "results.jsonl";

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
    /// Which backend the factory chose and why (`--backend auto`: the adapter, or why
    /// not the GPU); absent in directories written before it was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub backend_choice: Option<String>,
    /// Creation time (s since the Unix epoch).
    pub created_unix_s: u64,
    /// For a merged directory: the directories merged.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub merged_from: Vec<String>,
    /// The resolved spec (base config inline).
    pub spec: SweepSpec,
    /// Counts after the last run or merge: ok, failed, null outputs, warnings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub summary: Option<Summary>,
}

impl Manifest {
    /// Reads `dir/manifest.json`.
    pub fn read(dir: &Path) -> Result<Manifest, SweepError> {
        let path = dir.join(MANIFEST);
        let text = std::fs::read_to_string(&path).map_err(|e| SweepError::no_manifest(dir, e))?;
        serde_json::from_str(&text)
            .map_err(|e| SweepError::dir(dir, format!("{MANIFEST} is not a gearsweep manifest: {e}")))
    }

    /// Writes `dir/manifest.json` atomically (temporary file, fsync, rename).
    pub fn write(&self, dir: &Path) -> Result<(), SweepError> {
        let text = serde_json::to_string_pretty(self).expect("manifests serialise") + "\n";
        Ok(crate::result_dir::write_atomic(dir, MANIFEST, text.as_bytes())?)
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

/// Opens the result directory `dir` for a run of `sweep` (its `shard`): a directory
/// without a manifest gets a fresh one (backend `backend`, chosen for the reason
/// `backend_choice`; refused if it has results
/// but no manifest); one with a manifest is accepted with `resume`, the same spec hash
/// (else the differing keys are named) and the same shard. Returns whether the
/// directory held a sweep already (a resume).
pub fn open(
    dir: &Path,
    sweep: &Sweep,
    shard: Option<Shard>,
    resume: bool,
    backend: &str,
    backend_choice: &str,
) -> Result<bool, SweepError> {
    let results = dir.join(RESULTS);
    if !dir.join(MANIFEST).exists() {
        if results.exists() && std::fs::metadata(&results).is_ok_and(|m| m.len() > 0) {
            return Err(SweepError::dir(
                dir,
                format!("has a {RESULTS} but no {MANIFEST}: not a gearsweep sweep directory; choose another --out"),
            ));
        }
        Manifest {
            tool: "gearsweep".into(),
            version: env!("CARGO_PKG_VERSION").into(),
            spec_hash: sweep.hash.clone(),
            cases: sweep.count,
            shard,
            backend: backend.to_string(),
            backend_choice: Some(backend_choice.to_string()),
            created_unix_s: std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_secs()),
            merged_from: Vec::new(),
            spec: sweep.spec.clone(),
            summary: None,
        }
        .write(dir)?;
        return Ok(false);
    }
    let m = Manifest::read(dir)?;
    let found = crate::result_dir::Found {
        name: &m.spec.name,
        hash: &m.spec_hash,
    };
    crate::result_dir::check_resume(dir, "a sweep", resume, found, &sweep.hash, || {
        super::spec::resume_hint(&m.spec, &sweep.spec)
    })?;
    if m.shard != shard {
        return Err(SweepError::dir(
            dir,
            format!(
                "holds shard {} but this run is shard {}: {}",
                Shard::describe(m.shard),
                Shard::describe(shard),
                match m.shard {
                    Some(s) => format!("resume it with `--shard {}/{}`", s.index, s.count),
                    None => "it holds the whole sweep: resume it without --shard (and no SLURM_ARRAY_TASK_ID)".into(),
                }
            ),
        ));
    }
    Ok(true)
}

/// The lines of a `results.jsonl`.
#[derive(Debug, Clone, Default)]
pub struct ResultsFile {
    /// Parsed lines (JSON objects), in file order.
    pub lines: Vec<Value>,
    /// Line number (1-based) of each of `lines`.
    pub linenos: Vec<usize>,
    /// Bytes of the file up to the end of the last good line.
    pub good_len: u64,
    /// Whether the file ended in a torn (incomplete or unparsable) last line.
    pub torn: bool,
}

/// Reads `path` whole (missing: empty); see [`super::records::scan`], which streams.
/// A torn last line is reported, not returned; a bad line before the last is an
/// error naming its line number.
pub fn read_results(path: &Path) -> Result<ResultsFile, SweepError> {
    let mut out = ResultsFile::default();
    let s = scan(path, |l| {
        out.lines.push(l.value);
        out.linenos.push(l.lineno);
        Ok(())
    })?;
    out.good_len = s.good_len;
    out.torn = s.torn;
    Ok(out)
}

/// The lock of a sweep's result directory ([`crate::result_dir::DirLock`]).
pub use crate::result_dir::DirLock;

/// One good line of a results file.
pub type Line = crate::result_dir::Line<Value>;
pub use crate::result_dir::Scan;

/// A line of `results.jsonl` that is a case record: a JSON object with a string
/// `case_id` and a whole-number `index`.
fn case_record(bytes: &[u8]) -> Option<Value> {
    serde_json::from_slice::<Value>(bytes)
        .ok()
        .filter(|v| v.get("case_id").is_some_and(Value::is_string) && v.get("index").is_some_and(Value::is_u64))
}

/// What a damaged line of `results.jsonl` is not.
const CASE_RECORD: &str = "a case record";

/// Calls `f` for every good line of `path` in file order (a missing file has none),
/// with the rules of [`crate::result_dir::jsonl`]: a torn last line (cut mid-write: no
/// newline, or unparsable at the very end) is reported in [`Scan::torn`], not passed
/// on; a bad line before the last is an error naming its line number.
pub fn scan(path: &Path, f: impl FnMut(Line) -> Result<(), SweepError>) -> Result<Scan, SweepError> {
    crate::result_dir::scan(path, CASE_RECORD, case_record, f)
}

/// Rewrites `path` without the records of the cases in `drop` (and without a torn
/// last line): a temporary file, fsynced, renamed over the original, so a kill
/// leaves either the old file or the new one.
pub(crate) fn rewrite_without(path: &Path, drop: &HashSet<usize>) -> Result<(), SweepError> {
    Ok(crate::result_dir::rewrite_keeping(
        path,
        CASE_RECORD,
        case_record,
        |v| !drop.contains(&(v["index"].as_u64().unwrap_or(u64::MAX) as usize)),
    )?)
}

/// Appends one batch's lines and makes them durable (flush, fsync); a failed write is
/// cut back ([`crate::result_dir::append_synced`]).
pub(crate) fn append_batch(file: &mut std::fs::File, path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    Ok(crate::result_dir::append_synced(file, path, bytes)?)
}

/// Cuts a torn last line off `path` (its first `good_len` bytes kept).
pub(crate) fn cut_torn(path: &Path, good_len: u64) -> Result<(), SweepError> {
    Ok(crate::result_dir::cut_to(path, good_len)?)
}

/// Summarises `dir/results.jsonl` and stores it in `dir/manifest.json` (`summary`).
pub fn write_summary(dir: &Path) -> Result<Summary, SweepError> {
    let file = read_results(&dir.join(RESULTS))?;
    let summary = Summary::of_records(&file.lines);
    let mut m = Manifest::read(dir)?;
    m.summary = Some(summary.clone());
    m.write(dir)?;
    Ok(summary)
}
