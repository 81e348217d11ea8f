//! Streaming reads of `results.jsonl`: one line at a time (memory independent of the
//! file's size), each record checked against the sweep it claims to belong to, with
//! the line number in every complaint. Resume, merge, export and plot read through here.

use super::cases::case_id;
use super::shard::Shard;
use super::spec::Sweep;
use super::SweepError;
use serde_json::Value;
use std::io::{BufRead, BufReader};
use std::path::Path;

/// One good line of a results file.
#[derive(Debug, Clone)]
pub struct Line {
    /// 1-based line number.
    pub lineno: usize,
    /// Byte offset of the line's start.
    pub offset: u64,
    /// Bytes of the line, newline included.
    pub len: usize,
    /// The record.
    pub value: Value,
}

/// How a scan ended.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Scan {
    /// Good lines.
    pub lines: usize,
    /// Bytes up to the end of the last good line.
    pub good_len: u64,
    /// Whether the file ends in a torn (incomplete or unparsable) last line.
    pub torn: bool,
}

/// Calls `f` for every good line of `path` in file order (a missing file has none).
/// A torn last line (cut mid-write: no newline, or unparsable at the very end) is
/// reported in [`Scan::torn`], not passed on; a bad line before the last is an error
/// naming its line number (the file was damaged by something other than a kill).
pub fn scan(path: &Path, mut f: impl FnMut(Line) -> Result<(), SweepError>) -> Result<Scan, SweepError> {
    let file = match std::fs::File::open(path) {
        Ok(file) => file,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Scan::default()),
        Err(e) => return Err(SweepError::io(path, e)),
    };
    let mut r = BufReader::with_capacity(1 << 16, file);
    let mut buf = Vec::new();
    let mut out = Scan::default();
    let mut lineno = 0usize;
    loop {
        buf.clear();
        let n = r.read_until(b'\n', &mut buf).map_err(|e| SweepError::io(path, e))?;
        if n == 0 {
            return Ok(out);
        }
        lineno += 1;
        if buf.last() != Some(&b'\n') {
            out.torn = true; // no newline: cut mid-write
            return Ok(out);
        }
        let offset = out.good_len;
        if buf.iter().all(u8::is_ascii_whitespace) {
            out.good_len += n as u64;
            continue;
        }
        match serde_json::from_slice::<Value>(&buf) {
            Ok(v) if v.get("case_id").is_some_and(Value::is_string) && v.get("index").is_some_and(Value::is_u64) => {
                out.good_len += n as u64;
                out.lines += 1;
                f(Line {
                    lineno,
                    offset,
                    len: n,
                    value: v,
                })?;
            }
            _ => {
                let last = r.fill_buf().map_err(|e| SweepError::io(path, e))?.is_empty();
                if last {
                    out.torn = true;
                    return Ok(out);
                }
                return Err(SweepError::dir(
                    path,
                    format!("line {lineno} is not a case record: the file is damaged (edited by hand?); fix or delete that line, then rerun"),
                ));
            }
        }
    }
}

/// Checks that the record on line `lineno` of `path` is a case of `sweep` (in `shard`):
/// its index within the spec and the shard, its case id, and its inputs equal to the
/// spec's for that index (a line from another spec has other inputs). Returns the index.
pub fn check_record(
    sweep: &Sweep,
    shard: Option<Shard>,
    path: &Path,
    lineno: usize,
    v: &Value,
) -> Result<usize, SweepError> {
    let bad = |what: String| SweepError::dir(path, format!("line {lineno}: {what}"));
    let index = v["index"].as_u64().unwrap_or(u64::MAX) as usize;
    let id = v["case_id"].as_str().unwrap_or("?");
    if index >= sweep.count {
        return Err(bad(format!(
            "case {id} has index {index}, beyond the spec's {} cases (a line from another sweep?)",
            sweep.count
        )));
    }
    if let Some(s) = shard.filter(|s| !s.contains(index)) {
        return Err(bad(format!(
            "case {id} (index {index}) is not in shard {}/{} (a line from another shard?)",
            s.index, s.count
        )));
    }
    let want_id = case_id(index, sweep.count);
    if id != want_id {
        return Err(bad(format!(
            "case id {id} does not match index {index} (this spec calls it {want_id})"
        )));
    }
    let case = sweep.case(index);
    let inputs = Value::Object(sweep.inputs_json(&case));
    if v["inputs"] != inputs {
        return Err(bad(format!(
            "case {id} has inputs {} but this spec's case {id} is {inputs} (a line from another spec?)",
            v["inputs"]
        )));
    }
    Ok(index)
}

/// Why a recorded case failed: the physics (`case`: not retried, the same inputs fail
/// again) or the machine (`infrastructure`: the backend failed, retried by `--resume`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outcome {
    /// `status` = "ok".
    Ok,
    /// Failed for a reason of the case (wall contact, no equilibrium, timeout, panic, …).
    CaseFailed,
    /// Failed because the machine did (device lost, backend error).
    InfrastructureFailed,
}

/// The key of a record that says why it failed: "case" or "infrastructure".
pub const FAILURE_KIND: &str = "failure_kind";

/// The outcome of a record. Records written before `failure_kind` existed count as
/// infrastructure failures when their reason is a backend error.
pub fn outcome(v: &Value) -> Outcome {
    if v["status"] == "ok" {
        return Outcome::Ok;
    }
    match v[FAILURE_KIND].as_str() {
        Some("infrastructure") => Outcome::InfrastructureFailed,
        Some(_) => Outcome::CaseFailed,
        None if v["failure_reason"]
            .as_str()
            .is_some_and(|r| r.contains("backend failed:")) =>
        {
            Outcome::InfrastructureFailed
        }
        None => Outcome::CaseFailed,
    }
}
