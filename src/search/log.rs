//! `candidates.jsonl`: every evaluated candidate, one JSON line each, appended and
//! fsynced per generation (a log of [`crate::result_dir::jsonl`]: a torn last line is
//! cut, a damaged middle line refused with its line number). A resumed search replays the same seeded optimizer and takes
//! the evaluations of candidates already in the log instead of running them again, so
//! an interrupted search resumes where it stopped and ends with the same answer.

use super::Evaluation;
use super::SearchError;
use crate::result_dir::DirError;
use serde_json::Value;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// One logged candidate.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LoggedCandidate {
    /// Search stage (`modal`, `dynamic`, `jacobian`, …).
    pub stage: String,
    /// Generation within the stage.
    pub generation: usize,
    /// Index within the generation.
    pub index: usize,
    /// Unit-cube coordinates.
    pub unit: Vec<f64>,
    /// The evaluation told to the optimizer.
    pub evaluation: Evaluation,
    /// Whatever the caller records with it (values, per-target misfits, status).
    pub details: Value,
}

/// The candidate log of one search directory.
#[derive(Debug)]
pub struct CandidateLog {
    path: PathBuf,
    file: std::fs::File,
    known: HashMap<(String, usize, usize), LoggedCandidate>,
    /// Lines dropped on opening (a torn last line of a killed run).
    pub dropped_torn_line: bool,
}

impl CandidateLog {
    /// Opens (`resume`) or creates the log at `path`. Without `resume` an existing
    /// non-empty log is refused, so that results are never overwritten. With it, the
    /// log is read with the rules of [`crate::result_dir::jsonl`]: a torn last line (a
    /// killed run's) is cut off; a damaged line before the last is refused with its
    /// line number, the file left as it is.
    pub fn open(path: &Path, resume: bool) -> Result<CandidateLog, SearchError> {
        let mut known = HashMap::new();
        let mut dropped = false;
        if path.exists() && std::fs::metadata(path).is_ok_and(|m| m.len() > 0) {
            if !resume {
                return Err(DirError::dir(
                    path.parent().unwrap_or(Path::new(".")),
                    "already holds candidates.jsonl: pass --resume to continue, or choose another --out",
                )
                .into());
            }
            let parse = |b: &[u8]| serde_json::from_slice::<LoggedCandidate>(b).ok();
            let scan = crate::result_dir::scan(path, "a candidate record", parse, |l| -> Result<(), SearchError> {
                let c = l.value;
                known.insert((c.stage.clone(), c.generation, c.index), c);
                Ok(())
            })?;
            if scan.torn {
                crate::result_dir::cut_to(path, scan.good_len)?;
                dropped = true;
            }
        }
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(|e| DirError::io(path, e))?;
        Ok(CandidateLog {
            path: path.to_path_buf(),
            file,
            known,
            dropped_torn_line: dropped,
        })
    }

    /// Candidates in the log (one per stage, generation and index).
    pub fn len(&self) -> usize {
        self.known.len()
    }

    /// Whether the log holds no candidate.
    pub fn is_empty(&self) -> bool {
        self.known.is_empty()
    }

    /// The logged candidate at (stage, generation, index) if its coordinates are `unit`
    /// (a log of another search does not match).
    pub fn lookup(&self, stage: &str, generation: usize, index: usize, unit: &[f64]) -> Option<&LoggedCandidate> {
        self.known
            .get(&(stage.to_string(), generation, index))
            .filter(|c| c.unit.as_slice() == unit)
    }

    /// Appends candidates and fsyncs.
    pub fn append(&mut self, items: &[LoggedCandidate]) -> Result<(), SearchError> {
        let mut buf = String::new();
        for c in items {
            buf.push_str(&serde_json::to_string(c).expect("candidates serialise"));
            buf.push('\n');
            self.known.insert((c.stage.clone(), c.generation, c.index), c.clone());
        }
        Ok(crate::result_dir::append_synced(
            &mut self.file,
            &self.path,
            buf.as_bytes(),
        )?)
    }
}
