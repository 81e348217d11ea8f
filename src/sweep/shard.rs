//! Shards: `--shard i/n` (0 ≤ i < n) runs the cases whose index ≡ i (mod n), a
//! deterministic slice balanced in count (sizes differ by at most one) and in cost
//! (neighbouring cases, e.g. adjacent speeds, go to different shards). Slurm job
//! arrays give it through `SLURM_ARRAY_TASK_ID`/`SLURM_ARRAY_TASK_COUNT`
//! (with `SLURM_ARRAY_TASK_MIN`/`SLURM_ARRAY_TASK_STEP`). [`merge`] joins shard
//! directories, checking one spec and that every case is there exactly once.

use super::runner::{read_results, Manifest, MANIFEST, RESULTS};
use super::SweepError;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

/// A slice of a sweep: shard `index` of `count` (0-based).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// 0 ≤ index < count.
    pub index: usize,
    /// Number of shards (≥ 1).
    pub count: usize,
}

impl Shard {
    /// Parses `i/n` with 0 ≤ i < n.
    pub fn parse(s: &str) -> Result<Shard, SweepError> {
        let bad = |rule: &str| SweepError::Shard {
            value: s.to_string(),
            rule: rule.to_string(),
        };
        let (i, n) = s.split_once('/').ok_or_else(|| bad("write it as i/n, e.g. 0/8"))?;
        let i: usize = i.trim().parse().map_err(|_| bad("i must be a whole number ≥ 0"))?;
        let n: usize = n.trim().parse().map_err(|_| bad("n must be a whole number ≥ 1"))?;
        Shard::new(i, n).map_err(|_| bad("need 0 ≤ i < n (shards are numbered from 0)"))
    }

    /// Shard `index` of `count`.
    pub fn new(index: usize, count: usize) -> Result<Shard, SweepError> {
        if count == 0 || index >= count {
            return Err(SweepError::Shard {
                value: format!("{index}/{count}"),
                rule: "need 0 ≤ i < n".into(),
            });
        }
        Ok(Shard { index, count })
    }

    /// The shard of a Slurm array task, from `var` (the environment, in the CLI):
    /// index = (`SLURM_ARRAY_TASK_ID` − `SLURM_ARRAY_TASK_MIN`) / `SLURM_ARRAY_TASK_STEP`,
    /// count = `SLURM_ARRAY_TASK_COUNT`. None outside an array job.
    pub fn from_slurm(var: impl Fn(&str) -> Option<String>) -> Result<Option<Shard>, SweepError> {
        let Some(id) = var("SLURM_ARRAY_TASK_ID") else {
            return Ok(None);
        };
        let num = |name: &str, v: &str| -> Result<usize, SweepError> {
            v.trim().parse().map_err(|_| SweepError::Shard {
                value: format!("{name}={v}"),
                rule: "not a whole number".into(),
            })
        };
        let id = num("SLURM_ARRAY_TASK_ID", &id)?;
        let count = match var("SLURM_ARRAY_TASK_COUNT") {
            Some(c) => num("SLURM_ARRAY_TASK_COUNT", &c)?,
            None => {
                return Err(SweepError::Shard {
                    value: format!("SLURM_ARRAY_TASK_ID={id}"),
                    rule: "SLURM_ARRAY_TASK_COUNT is not set: pass --shard i/n".into(),
                })
            }
        };
        let min = var("SLURM_ARRAY_TASK_MIN")
            .map(|v| num("SLURM_ARRAY_TASK_MIN", &v))
            .transpose()?
            .unwrap_or(0);
        let step = var("SLURM_ARRAY_TASK_STEP")
            .map(|v| num("SLURM_ARRAY_TASK_STEP", &v))
            .transpose()?
            .unwrap_or(1)
            .max(1);
        if id < min || (id - min) % step != 0 {
            return Err(SweepError::Shard {
                value: format!("SLURM_ARRAY_TASK_ID={id}"),
                rule: format!("not on the array min {min} + k × step {step}"),
            });
        }
        let index = (id - min) / step;
        Shard::new(index, count).map(Some).map_err(|_| SweepError::Shard {
            value: format!("SLURM_ARRAY_TASK_ID={id}, SLURM_ARRAY_TASK_COUNT={count}"),
            rule: format!(
                "task {index} of {count}: need index < count (use --array=0-{})",
                count.saturating_sub(1)
            ),
        })
    }

    /// Whether case `index` belongs to this shard.
    pub fn contains(&self, index: usize) -> bool {
        index % self.count == self.index
    }

    /// The case indices of this shard among `total`.
    pub fn indices(&self, total: usize) -> impl Iterator<Item = usize> {
        (self.index..total).step_by(self.count)
    }

    /// Cases of this shard among `total`.
    pub fn size(&self, total: usize) -> usize {
        total.saturating_sub(self.index).div_ceil(self.count)
    }

    /// `i/n`, or `none`.
    pub fn describe(s: Option<Shard>) -> String {
        s.map_or("none".into(), |s| format!("{}/{}", s.index, s.count))
    }
}

/// What a merge did.
#[derive(Debug, Clone, PartialEq)]
pub struct MergeSummary {
    /// Cases in the merged directory.
    pub cases: usize,
    /// Failed cases among them.
    pub failed: usize,
}

/// Merges shard (or any partial) directories of one spec into `out`: every case of
/// the spec exactly once, lines in case order.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<MergeSummary, SweepError> {
    let merr = |p: String| SweepError::Merge { problem: p };
    if dirs.is_empty() {
        return Err(merr("give the directories to merge".into()));
    }
    let mut first: Option<(PathBuf, Manifest)> = None;
    let mut by_index: BTreeMap<usize, (usize, Value)> = BTreeMap::new();
    let mut backends: Vec<String> = Vec::new();
    for (d, dir) in dirs.iter().enumerate() {
        let m = Manifest::read(dir)?;
        let file = read_results(&dir.join(RESULTS))?;
        if file.torn {
            return Err(SweepError::dir(
                dir,
                format!(
                    "{RESULTS} ends in a torn line (the run was killed): finish it first with `gearsweep sweep {} --resume{}`",
                    dir.display(),
                    m.shard.map_or(String::new(), |s| format!(" --shard {}/{}", s.index, s.count))
                ),
            ));
        }
        if let Some((d0, m0)) = &first {
            if m.spec_hash != m0.spec_hash {
                return Err(merr(format!(
                    "{} holds spec `{}` (hash {}) but {} holds spec `{}` (hash {}): shards of different sweeps",
                    dir.display(),
                    m.spec.name,
                    m.spec_hash,
                    d0.display(),
                    m0.spec.name,
                    m0.spec_hash
                )));
            }
        } else {
            first = Some((dir.clone(), m.clone()));
        }
        if !backends.contains(&m.backend) {
            backends.push(m.backend.clone());
        }
        for l in file.lines {
            let i = l["index"].as_u64().unwrap_or(u64::MAX) as usize;
            if i >= m.cases {
                return Err(merr(format!(
                    "{}: case index {i} is beyond the spec's {} cases",
                    dir.display(),
                    m.cases
                )));
            }
            if let Some((d_prev, _)) = by_index.get(&i) {
                let id = l["case_id"].as_str().unwrap_or("?");
                return Err(merr(if *d_prev == d {
                    format!("case {id} appears twice in {}", dir.display())
                } else {
                    format!("case {id} is in both {} and {}", dirs[*d_prev].display(), dir.display())
                }));
            }
            by_index.insert(i, (d, l));
        }
    }
    let (_, m0) = first.expect("at least one directory");
    let missing: Vec<usize> = (0..m0.cases).filter(|i| !by_index.contains_key(i)).collect();
    if !missing.is_empty() {
        let list: Vec<String> = missing
            .iter()
            .take(8)
            .map(|&i| super::cases::case_id(i, m0.cases))
            .collect();
        return Err(merr(format!(
            "{} of {} cases are missing ({}{}): a shard is missing or unfinished",
            missing.len(),
            m0.cases,
            list.join(", "),
            if missing.len() > 8 { ", …" } else { "" }
        )));
    }
    if out.join(MANIFEST).exists() || out.join(RESULTS).exists() {
        return Err(SweepError::dir(
            out,
            "already holds a sweep: merge into a new directory",
        ));
    }
    std::fs::create_dir_all(out).map_err(|e| SweepError::io(out, e))?;
    let _lock = super::runner::DirLock::acquire(out)?;
    let mut buf = String::new();
    let mut failed = 0;
    for (_, l) in by_index.values() {
        if l["status"] != "ok" {
            failed += 1;
        }
        buf.push_str(&serde_json::to_string(l).expect("values serialise"));
        buf.push('\n');
    }
    let path = out.join(RESULTS);
    let mut f = std::fs::File::create(&path).map_err(|e| SweepError::io(&path, e))?;
    f.write_all(buf.as_bytes())
        .and_then(|_| f.sync_all())
        .map_err(|e| SweepError::io(&path, e))?;
    Manifest {
        shard: None,
        backend: backends.join(", "),
        merged_from: dirs.iter().map(|d| d.display().to_string()).collect(),
        summary: Some(super::summary::Summary::of_records(by_index.values().map(|(_, l)| l))),
        ..m0
    }
    .write(out)?;
    Ok(MergeSummary {
        cases: by_index.len(),
        failed,
    })
}
