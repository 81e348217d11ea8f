//! Synthetic result directories: valid records of a real spec (its cases' ids and
//! inputs, the outputs of one real case), written without running the cases, for
//! the scale and merge-kill tests.
#![allow(dead_code)]

use gearsweep::backend::CpuBackend;
use gearsweep::dynamics::{run_case, CaseResult, CaseSpec, RunOptions};
use gearsweep::sweep::runner::{record, Manifest, RESULTS};
use gearsweep::sweep::{Shard, Sweep};
use serde_json::Value;
use std::io::Write;
use std::path::Path;
use std::sync::OnceLock;

/// The outputs of case 0 of `sweep`, run once per test binary.
fn one_result(sweep: &Sweep) -> &'static CaseResult {
    static R: OnceLock<CaseResult> = OnceLock::new();
    R.get_or_init(|| {
        let config = sweep.config_of(&sweep.case(0)).unwrap();
        run_case(&CaseSpec { config }, &mut CpuBackend::new(), &RunOptions::default()).0
    })
}

/// Writes `dir` as shard `shard` (i, n) of `spec` (all cases without one), every
/// record valid for its case; returns the number of records.
pub fn write_shard(spec: &Value, dir: &Path, shard: Option<(usize, usize)>) -> usize {
    let sweep = Sweep::from_json_str(&spec.to_string(), Path::new(".")).unwrap();
    let shard = shard.map(|(i, n)| Shard::new(i, n).unwrap());
    std::fs::create_dir_all(dir).unwrap();
    Manifest {
        tool: "gearsweep".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        spec_hash: sweep.hash.clone(),
        cases: sweep.count,
        shard,
        backend: "cpu (synthetic)".into(),
        backend_choice: None,
        created_unix_s: 0,
        merged_from: Vec::new(),
        spec: sweep.spec.clone(),
        summary: None,
    }
    .write(dir)
    .unwrap();
    let r = one_result(&sweep);
    let mut w = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(dir.join(RESULTS)).unwrap());
    let mut n = 0;
    for i in (0..sweep.count).filter(|&i| shard.is_none_or(|s| s.contains(i))) {
        let line = record(&sweep, &sweep.case(i), Some(r), None, "cpu (synthetic)", 0.01);
        serde_json::to_writer(&mut w, &line).unwrap();
        w.write_all(b"\n").unwrap();
        n += 1;
    }
    w.flush().unwrap();
    n
}
