//! Helpers of the tests that run sweeps with the binary and read result directories
//! (tests/faults.rs, tests/cluster.rs).
#![allow(dead_code)]

use gearsweep::sweep::runner::RESULTS;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::atomic::{AtomicUsize, Ordering};

/// The binary under test.
pub const BIN: &str = env!("CARGO_BIN_EXE_gearsweep");

/// A fresh empty directory under cargo's `target/tmp`.
pub fn tmp(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!(
        "{}-{}-{name}",
        env!("CARGO_CRATE_NAME"),
        N.fetch_add(1, Ordering::SeqCst)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A spec over the paper spur rig whose cases cost a fraction of a second each.
pub fn tiny_spec(axes: Value, design: Value) -> Value {
    json!({"name": "t", "base": {"builtin": "paper_spur"},
           "set": {"simulation.mesh_periods": 4, "simulation.output_periods": 2,
                   "simulation.steps_per_mesh_period": 16, "shafts.elements_per_span": 3},
           "axes": axes, "design": design})
}

/// 2 spacings × `n` speeds.
pub fn tiny_grid(n: usize) -> Value {
    tiny_spec(
        json!([{"path": "shafts.bearing_spacing_mm", "values": [320, 640]},
               {"path": "operating.speed_rad_s", "linspace": {"from": 250, "to": 650, "count": n}}]),
        json!({"type": "grid"}),
    )
}

/// Writes `v` to `dir/name`.
pub fn write_spec(dir: &Path, name: &str, v: &Value) -> PathBuf {
    let f = dir.join(name);
    std::fs::write(&f, serde_json::to_string_pretty(v).unwrap()).unwrap();
    f
}

/// `gearsweep sweep SPEC --out OUT --backend cpu EXTRA…` (the Slurm variables removed).
pub fn sweep_cmd(spec: &Path, out: &Path, extra: &[&str]) -> Command {
    let mut c = Command::new(BIN);
    c.arg("sweep")
        .arg(spec)
        .arg("--out")
        .arg(out)
        .args(["--progress-interval-s", "0"])
        .args(extra)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .env_remove("GEARSWEEP_INJECT_FAULTS");
    if !extra.contains(&"--backend") {
        c.args(["--backend", "cpu"]);
    }
    c
}

/// Runs [`sweep_cmd`] to the end.
pub fn sweep(spec: &Path, out: &Path, extra: &[&str]) -> Output {
    sweep_cmd(spec, out, extra).output().unwrap()
}

/// `gearsweep merge DIRS… --out OUT`.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Output {
    Command::new(BIN)
        .arg("merge")
        .args(dirs)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

/// Stderr as text.
pub fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// case id → (index, inputs, status, failure reason, outputs without wall times):
/// what must not depend on how a run was cut, batched, sharded or retried. Panics on
/// a torn or unparsable line and on a duplicate case.
pub fn case_set(dir: &Path) -> BTreeMap<String, Value> {
    let text = std::fs::read_to_string(dir.join(RESULTS)).unwrap();
    assert!(
        text.is_empty() || text.ends_with('\n'),
        "torn last line in {}",
        dir.display()
    );
    let mut m = BTreeMap::new();
    for (n, l) in text.lines().enumerate() {
        let mut v: Value = serde_json::from_str(l).unwrap_or_else(|e| panic!("{}: line {}: {e}", dir.display(), n + 1));
        if let Some(o) = v["outputs"].as_object_mut() {
            o.remove("wall_time_s");
        }
        let id = v["case_id"].as_str().unwrap().to_string();
        let kept = json!([v["index"], v["inputs"], v["status"], v["failure_reason"], v["outputs"]]);
        assert!(
            m.insert(id.clone(), kept).is_none(),
            "duplicate case {id} in {}",
            dir.display()
        );
    }
    m
}

/// The records of `dir/results.jsonl`.
pub fn records(dir: &Path) -> Vec<Value> {
    std::fs::read_to_string(dir.join(RESULTS))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// SplitMix64: the seeded random moments of the kill tests.
pub fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
