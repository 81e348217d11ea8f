//! The sweep product: spec parsing and validation, expansion, the result directory
//! (kill and resume, torn lines), shards and merge, CSV, maps, robustness of the
//! parsers (proptest), and the cost of the sweep machinery.
//!
//! Cases are tiny (4 mesh periods of 16 steps, 3 shaft elements per span) so that
//! the binary runs take seconds.

use gearsweep::sweep::runner::{read_results, record, Manifest, RESULTS};
use gearsweep::sweep::spec::{spec_hash, HARD_CASE_LIMIT};
use gearsweep::sweep::{Shard, Sweep, SweepError};
use proptest::prelude::*;
use serde_json::{json, Value};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

const BIN: &str = env!("CARGO_BIN_EXE_gearsweep");

/// A fresh empty directory under cargo's `target/tmp`.
fn tmp(name: &str) -> PathBuf {
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("sweep-{}-{name}", N.fetch_add(1, Ordering::SeqCst)));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Settings that make a case cost a fraction of a second.
fn tiny_set() -> Value {
    json!({
        "simulation.mesh_periods": 4,
        "simulation.output_periods": 2,
        "simulation.steps_per_mesh_period": 16,
        "shafts.elements_per_span": 3
    })
}

fn spec_with(axes: Value, design: Value) -> Value {
    json!({"name": "t", "base": {"builtin": "paper_spur"}, "set": tiny_set(), "axes": axes, "design": design})
}

fn parse(v: &Value) -> Result<Sweep, SweepError> {
    Sweep::from_json_str(&v.to_string(), Path::new("."))
}

fn reject(v: &Value) -> (String, String) {
    match parse(v) {
        Ok(s) => panic!("accepted: {} cases", s.count),
        Err(e) => (e.key().to_string(), e.to_string()),
    }
}

// ---------------------------------------------------------------- spec

#[test]
fn every_axis_kind_expands() {
    let s = parse(&spec_with(
        json!([
            {"path": "shafts.bearing_spacing_mm", "values": [320, 640]},
            {"path": "operating.speed_rad_s", "range": {"from": 100, "to": 300, "step": 100}},
            {"path": "gears.pinion.tip_relief.amplitude_um", "linspace": {"from": 0, "to": 0.3, "count": 4}}
        ]),
        json!({"type": "grid"}),
    ))
    .unwrap();
    assert_eq!(s.count, 2 * 3 * 4);
    let c: Vec<_> = s.cases().collect();
    assert_eq!(c[0].values, vec![320.0, 100.0, 0.0]);
    assert_eq!(c[1].values, vec![320.0, 100.0, 0.1]); // last axis fastest, rounded
    assert_eq!(c[23].values, vec![640.0, 300.0, 0.3]);
    assert_eq!(c[5].id, "c0005");
    let cfg = s.config_of(&c[23]).unwrap();
    assert_eq!(cfg.shafts.bearing_spacing_mm, 640.0);
    assert_eq!(cfg.operating.speed_rad_s, 300.0);
    assert_eq!(cfg.gears.pinion.tip_relief.amplitude_um, 0.3);
    assert_eq!(cfg.simulation.mesh_periods, 4);
    // A range whose end is off the step stops below it; a one-value linspace.
    let s = parse(&spec_with(
        json!([{"path": "operating.speed_rad_s", "range": {"from": 100, "to": 350, "step": 100}},
               {"path": "operating.torque_n_m", "linspace": {"from": 800, "to": 900, "count": 1}}]),
        json!({"type": "grid"}),
    ))
    .unwrap();
    assert_eq!(s.count, 3);
    // No axes: the base alone.
    assert_eq!(parse(&spec_with(json!([]), json!({"type": "grid"}))).unwrap().count, 1);
}

#[test]
fn a_rexs_model_can_be_the_base() {
    // The shipped REXS model of the paper rig as a sweep base: the cases carry its
    // geometry (z1 = 26, E_p = 640 mm) with the swept value applied.
    let rexs = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper-spur.rexsj");
    let spec = json!({"name": "r", "base": {"path": rexs.to_str().unwrap()},
        "axes": [{"path": "operating.speed_rad_s", "values": [300, 550]}]});
    let s = parse(&spec).unwrap();
    let cfg = s.config_of(&s.cases().nth(1).unwrap()).unwrap();
    assert_eq!(cfg.gears.pinion.teeth, 26);
    assert_eq!(cfg.shafts.bearing_spacing_mm, 640.0);
    assert_eq!(cfg.operating.speed_rad_s, 550.0);
    // A broken model is refused under the spec key `base.path`.
    let dir = tmp("rexs-base");
    std::fs::write(dir.join("bad.rexsj"), "{ not json").unwrap();
    let spec = json!({"name": "r", "base": {"path": dir.join("bad.rexsj").to_str().unwrap()},
        "axes": [{"path": "operating.speed_rad_s", "values": [300]}]});
    let (key, msg) = reject(&spec);
    assert_eq!(key, "base.path", "{msg}");
}

#[test]
fn swept_spacing_is_refused_when_the_base_places_bearings_itself() {
    let mut base: Value = serde_json::from_str(gearsweep::config::BuiltinRig::PaperSpur.json()).unwrap();
    base["shafts"]["pinion"]["bearing_positions_mm"] = json!([200.0, 1100.0]);
    let spec = json!({"name": "e", "base": {"inline": base}, "set": tiny_set(),
        "axes": [{"path": "shafts.bearing_spacing_mm", "values": [320, 640]}]});
    let (key, msg) = reject(&spec);
    assert_eq!(key, "axes[0].path", "{msg}");
    assert!(msg.contains("shafts.pinion.bearing_positions_mm"), "{msg}");
    // The positions themselves can be swept by index.
    let spec = json!({"name": "e", "base": {"inline": base}, "set": tiny_set(),
        "axes": [{"path": "shafts.pinion.bearing_positions_mm.0", "values": [100, 300]}]});
    let s = parse(&spec).unwrap();
    let c = s.config_of(&s.cases().nth(1).unwrap()).unwrap();
    assert_eq!(c.shafts.pinion.bearing_positions_mm, Some([300.0, 1100.0]));
}

#[test]
fn absent_optional_integer_keys_can_be_swept() {
    // `shafts.elements_per_shaft` is absent from the built-in rig and an integer:
    // a whole value must go in as an integer, a fractional one is refused by name.
    let s = parse(&spec_with(
        json!([{"path": "shafts.elements_per_shaft", "values": [5, 40]}]),
        json!({"type": "grid"}),
    ))
    .unwrap();
    let c: Vec<_> = s.cases().collect();
    assert_eq!(s.config_of(&c[0]).unwrap().shafts.elements_per_shaft, Some(5));
    assert_eq!(s.config_of(&c[1]).unwrap().shafts.elements_per_shaft, Some(40));
    let (key, msg) = reject(&spec_with(
        json!([{"path": "shafts.elements_per_shaft", "values": [5.5]}]),
        json!({"type": "grid"}),
    ));
    assert!(key.contains("axes[0]"), "{key}: {msg}");
    assert!(msg.contains("elements_per_shaft"), "{msg}");
}

#[test]
fn latin_hypercube_is_stratified_and_seeded() {
    let spec = |seed: u64| {
        spec_with(
            json!([{"path": "lubricant.supply_temperature_c", "uniform": {"from": 35, "to": 60}},
                   {"path": "bearings.pinion.radial_clearance_um", "range": {"from": 60, "to": 90, "step": 1}},
                   {"path": "simulation.modal_damping_ratio", "values": [0.02, 0.04]}]),
            json!({"type": "latin_hypercube", "samples": 50, "seed": seed}),
        )
    };
    let a = parse(&spec(7)).unwrap();
    let b = parse(&spec(7)).unwrap();
    let c = parse(&spec(8)).unwrap();
    let va: Vec<_> = a.cases().map(|c| c.values).collect();
    assert_eq!(va, b.cases().map(|c| c.values).collect::<Vec<_>>());
    assert_ne!(va, c.cases().map(|c| c.values).collect::<Vec<_>>());
    assert_ne!(a.hash, c.hash);
    // One sample per stratum of every continuous axis.
    for (ax, (lo, hi)) in [(0usize, (35.0, 60.0)), (1, (60.0, 90.0))] {
        let mut strata: Vec<usize> = va
            .iter()
            .map(|v| (((v[ax] - lo) / (hi - lo) * 50.0).floor() as usize).min(49))
            .collect();
        strata.sort();
        assert_eq!(strata, (0..50).collect::<Vec<_>>(), "axis {ax}");
    }
    assert!(va.iter().all(|v| v[2] == 0.02 || v[2] == 0.04));
    // Shipped example spec.
    let lhs = Sweep::load(Path::new("configs/sweeps/lhs-robustness.json")).unwrap();
    assert_eq!(lhs.count, 256);
    for c in lhs.cases().take(20) {
        lhs.config_of(&c).unwrap();
    }
}

#[test]
fn explicit_case_list() {
    let s = parse(&json!({
        "name": "list", "base": {"builtin": "paper_helical"}, "set": tiny_set(),
        "design": {"type": "cases", "cases": [
            {"operating.speed_rad_s": 300},
            {"operating.speed_rad_s": 400, "shafts.bearing_spacing_mm": 320}
        ]}
    }))
    .unwrap();
    assert_eq!(s.count, 2);
    assert_eq!(s.paths, vec!["operating.speed_rad_s", "shafts.bearing_spacing_mm"]);
    assert_eq!(s.case(0).values, vec![300.0, 640.0]); // missing key keeps the base value
    assert_eq!(s.config_of(&s.case(1)).unwrap().gears.helix_angle_deg, 12.5);
    let (k, _) = reject(&json!({"name": "l", "base": {"builtin": "paper_spur"},
        "design": {"type": "cases", "cases": [{"operating.speed_rad_s": 300}, {"operating.speed_rad_s": -1}]}}));
    assert_eq!(k, "design.cases[1]");
    let (k, _) =
        reject(&json!({"name": "l", "base": {"builtin": "paper_spur"}, "design": {"type": "cases", "cases": []}}));
    assert_eq!(k, "design.cases");
    let (k, _) = reject(&json!({"name": "l", "base": {"builtin": "paper_spur"},
        "axes": [{"path": "operating.speed_rad_s", "values": [1]}],
        "design": {"type": "cases", "cases": [{"operating.speed_rad_s": 300}]}}));
    assert_eq!(k, "axes");
}

#[test]
fn bad_paths_are_named() {
    let ax = |path: &str| spec_with(json!([{"path": path, "values": [1]}]), json!({"type": "grid"}));
    for (path, needle) in [
        ("operating.speed", "unknown field"), // inserted, refused by the config parser
        ("operating.speed_rad_s.x", "is a number, not an object"), // through a number
        ("gears.pinion", "is an object, not a number"), // not a leaf
        ("name", "is a string, not a number"), // wrong type
        ("gears.gauges.9.position_mm", "no index"), // list index out of range
        ("nope.speed", "has no key `nope`"),  // missing intermediate
        ("operating..speed_rad_s", "empty segment"),
        ("gears.pinion.pitch_errors.per_tooth_um", "expected a sequence"), // absent optional list: a config error
    ] {
        let (key, msg) = reject(&ax(path));
        assert!(key.starts_with("axes[0]"), "{path}: key {key} ({msg})");
        assert!(msg.contains(path), "{path}: {msg}");
        assert!(msg.contains(needle), "{path}: {msg}");
    }
    // A value that breaks a config rule names the axis value and the config key.
    let (key, msg) = reject(&spec_with(
        json!([{"path": "shafts.bearing_spacing_mm", "values": [320, 900]}]),
        json!({"type": "grid"}),
    ));
    assert_eq!(key, "axes[0].values[1]");
    assert!(
        msg.contains("shafts.bearing_spacing_mm") && msg.contains("900"),
        "{msg}"
    );
    // Integer keys need whole numbers.
    let (key, msg) = reject(&spec_with(
        json!([{"path": "gears.mesh.slices", "values": [16.5]}]),
        json!({"type": "grid"}),
    ));
    assert_eq!(key, "axes[0].values[0]");
    assert!(msg.contains("integer"), "{msg}");
    // `set` paths too.
    let mut v = spec_with(json!([]), json!({"type": "grid"}));
    v["set"]["operating.speed_rad_sx"] = json!(3);
    let (key, _) = reject(&v);
    assert_eq!(key, "set");
}

#[test]
fn empty_and_impossible_ranges_are_named() {
    let one = |axis: Value| reject(&spec_with(json!([axis]), json!({"type": "grid"})));
    let p = "operating.speed_rad_s";
    let cases = [
        (json!({"path": p, "values": []}), "axes[0].values"),
        (
            json!({"path": p, "range": {"from": 300, "to": 200, "step": 10}}),
            "axes[0].range.to",
        ),
        (
            json!({"path": p, "range": {"from": 100, "to": 200, "step": 0}}),
            "axes[0].range.step",
        ),
        (
            json!({"path": p, "range": {"from": 100, "to": 200, "step": -5}}),
            "axes[0].range.step",
        ),
        (
            json!({"path": p, "range": {"from": 1, "to": 2, "step": 1e-12}}),
            "axes[0].range.step",
        ),
        (
            json!({"path": p, "linspace": {"from": 1, "to": 2, "count": 0}}),
            "axes[0].linspace.count",
        ),
        (json!({"path": p, "uniform": {"from": 1, "to": 2}}), "axes[0].uniform"),
        (json!({"path": p}), "axes[0]"),
        (
            json!({"path": p, "values": [1], "range": {"from": 1, "to": 2, "step": 1}}),
            "axes[0]",
        ),
        (json!({"path": "", "values": [1]}), "axes[0].path"),
        (json!({"path": p, "values": [100], "step": 3}), "axes[0].step"),
    ];
    for (axis, want) in cases {
        let (key, msg) = one(axis.clone());
        assert_eq!(key, want, "{axis}: {msg}");
    }
    // Duplicate axis; sweeping a key fixed in `set`.
    let (k, _) = reject(&spec_with(
        json!([{"path": p, "values": [100]}, {"path": p, "values": [200]}]),
        json!({"type": "grid"}),
    ));
    assert_eq!(k, "axes[1].path");
    let (k, _) = reject(&spec_with(
        json!([{"path": "simulation.mesh_periods", "values": [4]}]),
        json!({"type": "grid"}),
    ));
    assert_eq!(k, "axes[0].path");
    // Wrong types, unknown keys, infinities (JSON has no NaN).
    let mut v = spec_with(json!([{"path": p, "values": ["fast"]}]), json!({"type": "grid"}));
    assert_eq!(reject(&v).0, "axes[0].values[0]");
    v["axes"] = json!([{"path": p, "values": [100]}]);
    v["colour"] = json!("red");
    assert_eq!(reject(&v).0, "colour");
    let text = spec_with(json!([{"path": p, "values": [100]}]), json!({"type": "grid"}))
        .to_string()
        .replace("[100.0]", "[1e999]")
        .replace("[100]", "[1e999]");
    let e = Sweep::from_json_str(&text, Path::new(".")).unwrap_err();
    assert_eq!(e.key(), "axes[0].values[0]", "{e}");
    let (k, _) = reject(&spec_with(
        json!([]),
        json!({"type": "latin_hypercube", "samples": 0, "seed": 1}),
    ));
    assert_eq!(k, "axes");
    let (k, _) = reject(&spec_with(
        json!([{"path": p, "uniform": {"from": 100, "to": 100}}]),
        json!({"type": "latin_hypercube", "samples": 3, "seed": 1}),
    ));
    assert_eq!(k, "axes[0].uniform.to");
    let (k, _) = reject(&spec_with(json!([]), json!({"type": "sobol"})));
    assert_eq!(k, "design.type");
    let mut v = spec_with(json!([]), json!({"type": "grid"}));
    v["base"] = json!({"builtin": "paper_worm"});
    assert_eq!(reject(&v).0, "base.builtin");
    v["base"] = json!({"path": "no/such/config.json"});
    assert_eq!(reject(&v).0, "base");
    v["base"] = json!({"inline": {"name": "x"}});
    let (k, m) = reject(&v);
    assert_eq!(k, "base");
    assert!(m.contains("gears"), "{m}");
}

#[test]
fn huge_grids_need_yes() {
    let v = |n: usize| json!({"path": "operating.torque_n_m", "linspace": {"from": 500, "to": 1500, "count": n}});
    let s = parse(&spec_with(
        json!([v(100), {"path": "operating.speed_rad_s", "linspace": {"from": 100, "to": 700, "count": 200}}]),
        json!({"type": "grid"}),
    ))
    .unwrap();
    assert_eq!(s.count, 20_000);
    assert!(matches!(
        s.confirm(s.count, 10_000, false),
        Err(SweepError::TooManyCases {
            count: 20_000,
            limit: 10_000
        })
    ));
    s.confirm(s.count, 10_000, true).unwrap();
    s.confirm(s.count, 50_000, false).unwrap();
    // Beyond the hard limit even with --yes: refused at parse time, naming the axis.
    let (k, m) = reject(&spec_with(
        json!([v(3000), {"path": "operating.speed_rad_s", "linspace": {"from": 100, "to": 700, "count": 3000}}]),
        json!({"type": "grid"}),
    ));
    assert_eq!(k, "axes[1]", "{m}");
    assert!(m.contains(&HARD_CASE_LIMIT.to_string()));
    // The CLI refuses without --yes, with exit code 2, and runs nothing.
    let d = tmp("huge");
    let speeds = json!({"path": "operating.speed_rad_s", "linspace": {"from": 100, "to": 700, "count": 20}});
    for (axes, needle) in [
        (json!([v(20), v(20)]), "axes[1].path"),
        (json!([v(20), speeds]), "--yes"),
    ] {
        let f = write_spec(&d, &spec_with(axes, json!({"type": "grid"})));
        let o = sweep(&f, &d.join("out"), &["--confirm-above", "10"]);
        assert_eq!(o.status.code(), Some(2));
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{err}");
        assert!(!d.join("out").exists());
    }
}

/// The ≥ 2,000-case design map runs as a shard (tiny cases: 2 mesh periods).
#[test]
fn big_spec_runs_as_a_shard() {
    let d = tmp("big");
    let spec = Path::new("configs/sweeps/spacing-x-tip-relief.json");
    let out = d.join("shard");
    let o = sweep(spec, &out, &["--mesh-periods", "2", "--shard", "123/500", "--dry-run"]);
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("cases: 5 of 2511 (shard 123/500)"), "{s}");
    let o = sweep(spec, &out, &["--mesh-periods", "2", "--shard", "123/500", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let cases = case_set(&out);
    let ids: Vec<&str> = cases.keys().map(String::as_str).collect();
    assert_eq!(ids, ["c0123", "c0623", "c1123", "c1623", "c2123"]);
    assert_eq!(Manifest::read(&out).unwrap().cases, 2511);
}

#[test]
fn shipped_specs_parse() {
    for (f, n) in [
        ("configs/sweeps/paper-fig4.json", 132),
        ("configs/sweeps/paper-helical.json", 132),
        ("configs/sweeps/spacing-x-tip-relief.json", 2511),
        ("configs/sweeps/lhs-robustness.json", 256),
    ] {
        let s = Sweep::load(Path::new(f)).unwrap();
        assert_eq!(s.count, n, "{f}");
        for i in [0, n / 2, n - 1] {
            s.config_of(&s.case(i)).unwrap();
        }
    }
}

#[test]
fn hash_survives_the_manifest_and_ignores_batch_size() {
    let v = spec_with(
        json!([{"path": "operating.speed_rad_s", "values": [300]}]),
        json!({"type": "grid"}),
    );
    let s = parse(&v).unwrap();
    let back = Sweep::from_spec(
        serde_json::from_str(&serde_json::to_string(&s.spec).unwrap()).unwrap(),
        Path::new("/"),
    )
    .unwrap();
    assert_eq!(back.hash, s.hash);
    let mut v2 = v.clone();
    v2["batch_size"] = json!(7);
    assert_eq!(parse(&v2).unwrap().hash, s.hash);
    v2["axes"][0]["values"] = json!([301]);
    assert_ne!(parse(&v2).unwrap().hash, s.hash);
    assert_eq!(spec_hash(&s.spec), s.hash);
}

// ---------------------------------------------------------------- shards

#[test]
fn shards_are_balanced_and_read_from_slurm() {
    for (total, n) in [(10, 3), (7, 7), (2, 5), (2511, 16)] {
        let mut seen = vec![0; total];
        let mut sizes = Vec::new();
        for i in 0..n {
            let s = Shard::new(i, n).unwrap();
            let idx: Vec<usize> = s.indices(total).collect();
            assert_eq!(idx.len(), s.size(total));
            sizes.push(idx.len());
            for j in idx {
                assert!(s.contains(j));
                seen[j] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1));
        assert!(sizes.iter().max().unwrap() - sizes.iter().min().unwrap() <= 1);
    }
    assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
    for bad in ["3/3", "1", "a/3", "0/0", "-1/3"] {
        assert!(Shard::parse(bad).is_err(), "{bad}");
    }
    let env = |pairs: &'static [(&'static str, &'static str)]| {
        move |k: &str| pairs.iter().find(|(a, _)| *a == k).map(|(_, v)| v.to_string())
    };
    assert_eq!(Shard::from_slurm(env(&[])).unwrap(), None);
    assert_eq!(
        Shard::from_slurm(env(&[
            ("SLURM_ARRAY_TASK_ID", "4"),
            ("SLURM_ARRAY_TASK_COUNT", "5"),
            ("SLURM_ARRAY_TASK_MIN", "0")
        ]))
        .unwrap(),
        Some(Shard { index: 4, count: 5 })
    );
    assert_eq!(
        Shard::from_slurm(env(&[
            ("SLURM_ARRAY_TASK_ID", "5"),
            ("SLURM_ARRAY_TASK_COUNT", "5"),
            ("SLURM_ARRAY_TASK_MIN", "1")
        ]))
        .unwrap(),
        Some(Shard { index: 4, count: 5 })
    );
    assert!(Shard::from_slurm(env(&[("SLURM_ARRAY_TASK_ID", "5"), ("SLURM_ARRAY_TASK_COUNT", "5")])).is_err());
    assert!(Shard::from_slurm(env(&[("SLURM_ARRAY_TASK_ID", "1")])).is_err());
}

// ---------------------------------------------------------------- binary runs

fn write_spec(dir: &Path, v: &Value) -> PathBuf {
    let f = dir.join("spec.json");
    std::fs::write(&f, serde_json::to_string_pretty(v).unwrap()).unwrap();
    f
}

fn sweep(spec: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    Command::new(BIN)
        .arg("sweep")
        .arg(spec)
        .arg("--out")
        .arg(out)
        .args(["--backend", "cpu", "--progress-interval-s", "0"])
        .args(extra)
        .env_remove("SLURM_ARRAY_TASK_ID")
        .output()
        .unwrap()
}

/// case id → (inputs, status, outputs without wall times): what must not depend on
/// how the run was cut, batched or sharded.
fn case_set(dir: &Path) -> BTreeMap<String, Value> {
    let text = std::fs::read_to_string(dir.join(RESULTS)).unwrap();
    assert!(text.is_empty() || text.ends_with('\n'), "torn last line");
    let mut m = BTreeMap::new();
    for l in text.lines() {
        let mut v: Value = serde_json::from_str(l).unwrap_or_else(|e| panic!("bad line {l}: {e}"));
        if let Some(o) = v["outputs"].as_object_mut() {
            o.remove("wall_time_s");
        }
        let id = v["case_id"].as_str().unwrap().to_string();
        let kept = json!([v["index"], v["inputs"], v["status"], v["failure_reason"], v["outputs"]]);
        assert!(m.insert(id.clone(), kept).is_none(), "duplicate case {id}");
    }
    m
}

fn grid_spec(n_speeds: usize) -> Value {
    spec_with(
        json!([{"path": "shafts.bearing_spacing_mm", "values": [320, 640]},
               {"path": "operating.speed_rad_s", "linspace": {"from": 250, "to": 650, "count": n_speeds}}]),
        json!({"type": "grid"}),
    )
}

#[test]
fn kill_and_resume_gives_the_uninterrupted_cases() {
    let d = tmp("resume");
    let spec = write_spec(&d, &grid_spec(7)); // 14 cases
    let full = d.join("full");
    let o = sweep(&spec, &full, &["--batch-size", "3"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let want = case_set(&full);
    assert_eq!(want.len(), 14);
    let m = Manifest::read(&full).unwrap();
    assert_eq!(m.cases, 14);
    assert_eq!(m.version, env!("CARGO_PKG_VERSION"));
    assert!(m.backend.starts_with("cpu"));

    // Kill (SIGKILL) as soon as the first batch is on disk.
    let cut = d.join("cut");
    let mut child = Command::new(BIN)
        .arg("sweep")
        .arg(&spec)
        .arg("--out")
        .arg(&cut)
        .args(["--backend", "cpu", "--quiet", "--batch-size", "2"])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t = Instant::now();
    loop {
        let n = std::fs::read_to_string(cut.join(RESULTS)).map_or(0, |s| s.lines().count());
        if n >= 2 || t.elapsed() > Duration::from_secs(120) {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
    let partial = read_results(&cut.join(RESULTS)).unwrap();
    assert!(partial.lines.len() < 14, "killed too late to test anything");
    // A second kill mid-write leaves a torn line: simulate it on top.
    let mut f = std::fs::OpenOptions::new()
        .append(true)
        .open(cut.join(RESULTS))
        .unwrap();
    f.write_all(b"{\"case_id\":\"c0013\",\"index\":13,\"inputs\":{\"operating.spe")
        .unwrap();
    drop(f);
    // Without --resume the directory is refused.
    let o = sweep(&spec, &cut, &[]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--resume"));
    let o = sweep(&spec, &cut, &["--resume", "--batch-size", "4"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(err.contains("torn"), "{err}");
    assert!(err.contains(&format!("{} already done", partial.lines.len())), "{err}");
    assert_eq!(case_set(&cut), want);
    // A resume with nothing left to do changes nothing.
    let o = sweep(&spec, &cut, &["--resume"]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(case_set(&cut), want);
    // Two processes never run in one directory: a second one is refused at once. The
    // first runs cases of 4000 mesh periods (seconds each; it is killed below), so it
    // still holds its lock when the second starts, however fast the machine.
    let long_dir = d.join("long-spec");
    std::fs::create_dir_all(&long_dir).unwrap();
    let mut long = grid_spec(7);
    long["set"]["simulation.mesh_periods"] = json!(4000);
    let long_spec = write_spec(&long_dir, &long);
    let mut first = Command::new(BIN)
        .arg("sweep")
        .arg(&long_spec)
        .arg("--out")
        .arg(d.join("locked"))
        .args(["--backend", "cpu", "--quiet"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while !d.join("locked").join(".lock").exists() && t.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(200));
    let o = sweep(&long_spec, &d.join("locked"), &["--resume"]);
    first.kill().unwrap();
    first.wait().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("another gearsweep process"));
    // A resume with another spec is refused.
    let other = write_spec(&d, &grid_spec(6));
    let o = sweep(&other, &cut, &["--resume"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("another spec"));
    assert_eq!(case_set(&cut), want);
}

#[test]
fn three_shards_merge_to_the_unsharded_run() {
    let d = tmp("shards");
    let spec = write_spec(&d, &grid_spec(5)); // 10 cases
    let full = d.join("full");
    assert_eq!(sweep(&spec, &full, &[]).status.code(), Some(0));
    let want = case_set(&full);
    let shards: Vec<PathBuf> = (0..3).map(|i| d.join(format!("s{i}"))).collect();
    let children: Vec<_> = shards
        .iter()
        .enumerate()
        .map(|(i, s)| {
            Command::new(BIN)
                .arg("sweep")
                .arg(&spec)
                .arg("--out")
                .arg(s)
                .args(["--backend", "cpu", "--quiet"])
                // Shard 1 comes from the Slurm variables, the others from --shard.
                .args(if i == 1 {
                    vec![]
                } else {
                    vec!["--shard".to_string(), format!("{i}/3")]
                })
                .env("SLURM_ARRAY_TASK_ID", (i + 1).to_string())
                .env("SLURM_ARRAY_TASK_MIN", "1")
                .env("SLURM_ARRAY_TASK_COUNT", "3")
                .spawn()
                .unwrap()
        })
        .collect();
    for mut c in children {
        assert!(c.wait().unwrap().success());
    }
    for (i, s) in shards.iter().enumerate() {
        assert_eq!(Manifest::read(s).unwrap().shard, Some(Shard { index: i, count: 3 }));
        assert_eq!(case_set(s).len(), [4, 3, 3][i]);
    }
    let merged = d.join("merged");
    let o = Command::new(BIN)
        .arg("merge")
        .args(&shards)
        .arg("--out")
        .arg(&merged)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(case_set(&merged), want);
    let lines: Vec<u64> = read_results(&merged.join(RESULTS))
        .unwrap()
        .lines
        .iter()
        .map(|l| l["index"].as_u64().unwrap())
        .collect();
    assert_eq!(lines, (0..10).collect::<Vec<_>>());
    assert_eq!(
        Manifest::read(&merged).unwrap().spec_hash,
        Manifest::read(&full).unwrap().spec_hash
    );

    let merge = |dirs: &[&Path], out: &str| {
        Command::new(BIN)
            .arg("merge")
            .args(dirs)
            .arg("--out")
            .arg(d.join(out))
            .output()
            .unwrap()
    };
    // Missing shard.
    let o = merge(&[&shards[0], &shards[2]], "m1");
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("3 of 10 cases are missing") && e.contains("c0001"), "{e}");
    // Duplicate cases.
    let o = merge(&[&shards[0], &shards[1], &shards[2], &shards[1]], "m2");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is in both"));
    let o = merge(&[&full, &shards[0]], "m3");
    assert!(String::from_utf8_lossy(&o.stderr).contains("is in both"));
    // Another spec.
    let other_spec = write_spec(&d, &grid_spec(4));
    let other = d.join("other");
    assert_eq!(
        sweep(&other_spec, &other, &["--shard", "0/3", "--quiet"]).status.code(),
        Some(0)
    );
    let o = merge(&[&shards[0], &other], "m4");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different sweeps"));
    // Into an existing sweep directory.
    let o = merge(&[&shards[0], &shards[1], &shards[2]], "full");
    assert_eq!(o.status.code(), Some(2));
    for m in ["m1", "m2", "m3", "m4"] {
        assert!(!d.join(m).join(RESULTS).exists());
    }
    // A resumed shard with another shard index is refused.
    let o = sweep(&spec, &shards[0], &["--resume", "--shard", "1/3"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn failed_cases_are_recorded_and_the_sweep_goes_on() {
    let d = tmp("fail");
    // output_periods 3 > mesh_periods 2 is an invalid combination (each value alone is fine).
    let mut v = spec_with(
        json!([{"path": "simulation.mesh_periods", "values": [2, 4]},
               {"path": "simulation.output_periods", "values": [1, 3]}]),
        json!({"type": "grid"}),
    );
    v["set"] = json!({"simulation.steps_per_mesh_period": 16, "shafts.elements_per_span": 3});
    let spec = write_spec(&d, &v);
    let out = d.join("out");
    let o = sweep(&spec, &out, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let cases = case_set(&out);
    assert_eq!(cases.len(), 4);
    let failed: Vec<_> = cases.iter().filter(|(_, v)| v[2] != "ok").collect();
    assert_eq!(failed.len(), 1);
    let (id, v) = failed[0];
    assert_eq!(id, "c0001");
    let reason = v[3].as_str().unwrap();
    assert!(reason.contains("simulation.output_periods"), "{reason}");
    // CSV export: one row per case, inputs and outputs as columns.
    let o = Command::new(BIN)
        .args(["export"])
        .arg(&out)
        .arg("--csv")
        .output()
        .unwrap();
    assert!(o.status.success());
    let csv = std::fs::read_to_string(out.join("results.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().collect();
    assert_eq!(rows.len(), 5);
    let head: Vec<&str> = rows[0].split(',').collect();
    for col in [
        "case_id",
        "simulation.mesh_periods",
        "status",
        "failure_reason",
        "dynamic_coefficient_max",
        "bearings.3.temperature_c",
    ] {
        assert!(head.contains(&col), "{col} not in {}", rows[0]);
    }
    assert!(rows
        .iter()
        .all(|r| r.split(',').count() >= head.len() || r.contains('"')));
}

/// A case that fails inside the dynamics (here: a 4 µm pinion-bearing clearance drives
/// the thermal model out of range) is recorded with its reason; the others run.
#[test]
fn dynamics_failures_are_isolated() {
    let d = tmp("dynfail");
    let spec = write_spec(
        &d,
        &spec_with(
            json!([{"path": "bearings.pinion.radial_clearance_um", "values": [75, 4]},
                   {"path": "operating.speed_rad_s", "values": [300]}]),
            json!({"type": "grid"}),
        ),
    );
    let out = d.join("out");
    let o = sweep(&spec, &out, &["--quiet"]);
    assert_eq!(o.status.code(), Some(1), "{}", String::from_utf8_lossy(&o.stderr));
    let cases = case_set(&out);
    assert_eq!(cases["c0000"][2], "ok");
    assert_eq!(cases["c0001"][2], "failed");
    let reason = cases["c0001"][3].as_str().unwrap();
    assert!(!reason.is_empty() && !reason.starts_with("config:"), "{reason}");
    assert!(cases["c0001"][4].is_object(), "the partial outputs are kept");
}

// ---------------------------------------------------------------- maps

fn png_stats(path: &Path) -> ((u32, u32), usize) {
    let img = image::open(path).unwrap().to_rgb8();
    let mut colours = std::collections::HashSet::new();
    for p in img.pixels() {
        colours.insert(p.0);
    }
    (img.dimensions(), colours.len())
}

#[test]
fn maps_are_drawn_and_not_blank() {
    let d = tmp("maps");
    let spec = write_spec(
        &d,
        &spec_with(
            json!([{"path": "shafts.bearing_spacing_mm", "values": [320, 480, 640]},
                   {"path": "gears.pinion.tip_relief.amplitude_um", "values": [0, 20, 40]},
                   {"path": "operating.speed_rad_s", "values": [400, 600]}]),
            json!({"type": "grid"}),
        ),
    );
    let out = d.join("out");
    assert_eq!(sweep(&spec, &out, &["--quiet"]).status.code(), Some(0));
    let o = Command::new(BIN)
        .arg("plot")
        .arg(&out)
        .args([
            "--x",
            "bearing_spacing_mm",
            "--y",
            "amplitude_um",
            "--output",
            "dte_rms_um",
            "--reduce",
            "max",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stem = out.join("maps/dte_rms_um__bearing_spacing_mm__amplitude_um__max");
    let ((w, h), colours) = png_stats(&stem.with_extension("png"));
    assert_eq!((w, h), (1100, 800));
    assert!(colours > 50, "{colours} colours");
    let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
    assert!(svg.matches("<rect").count() >= 9 + 100, "cells and colour bar");
    assert!(svg.contains("bearing_spacing_mm"));
    // The heat map's cells differ (the design matters).
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("18 cases on 3×3 cells"), "{s}");
    // Line plot over one axis, default output, library call.
    let req = gearsweep::sweep::maps::MapRequest {
        x: "operating.speed_rad_s".into(),
        y: None,
        output: "mesh_force_factor".into(),
        reduce: "mean".parse().unwrap(),
    };
    let stem = d.join("line");
    let m = gearsweep::sweep::maps::plot(&out, &req, &stem).unwrap();
    assert_eq!(m.cells, (2, 1));
    let ((w, h), colours) = png_stats(&stem.with_extension("png"));
    // 650 px of plot and two caption lines under it (2 × 20 + 8 px).
    assert_eq!((w, h), (1000, 698));
    assert!(colours > 10);
    // Bad requests name the flag.
    for (args, key) in [
        (vec!["--x", "spacing"], "--x"),
        (vec!["--x", "bearing_spacing_mm", "--y", "bearing_spacing_mm"], "--y"),
        (vec!["--x", "bearing_spacing_mm", "--output", "dte_rms"], "--output"),
        (vec!["--x", "bearing_spacing_mm", "--reduce", "median"], "--reduce"),
    ] {
        let o = Command::new(BIN).arg("plot").arg(&out).args(&args).output().unwrap();
        assert_eq!(o.status.code(), Some(2));
        assert!(String::from_utf8_lossy(&o.stderr).contains(key), "{args:?}");
    }
}

#[test]
fn dry_run_counts_estimates_and_runs_nothing() {
    let d = tmp("dry");
    let spec = write_spec(&d, &grid_spec(3));
    let out = d.join("out");
    let o = sweep(&spec, &out, &["--dry-run", "--shard", "1/2"]);
    assert_eq!(o.status.code(), Some(0), "{}", String::from_utf8_lossy(&o.stderr));
    let s = String::from_utf8_lossy(&o.stdout);
    assert!(s.contains("cases: 3 of 6 (shard 1/2)"), "{s}");
    assert!(s.contains("estimate:") && s.contains("memory:"), "{s}");
    assert!(!out.exists());
}

// ---------------------------------------------------------------- robustness

/// A random JSON value, with the nasty numbers, nested up to `depth`.
fn arb_json(depth: u32) -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
        prop_oneof![Just(-1e308), Just(1e308), Just(-0.0), Just(5e-324), any::<f64>()]
            .prop_map(gearsweep::sweep::cases::number),
        "[a-z_.0-9]{0,12}".prop_map(Value::from),
    ];
    leaf.prop_recursive(depth, 64, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(Value::Array),
            prop::collection::btree_map("[a-z_]{1,10}", inner, 0..6)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

/// Every path of `v` (object keys and list indices), as segments.
fn paths(v: &Value, prefix: &[String], out: &mut Vec<Vec<String>>) {
    let mut push = |k: String, x: &Value| {
        let mut p = prefix.to_vec();
        p.push(k);
        out.push(p.clone());
        paths(x, &p, out);
    };
    match v {
        Value::Object(m) => m.iter().for_each(|(k, x)| push(k.clone(), x)),
        Value::Array(a) => a.iter().enumerate().for_each(|(i, x)| push(i.to_string(), x)),
        _ => {}
    }
}

/// The container holding the last segment of `path`.
fn parent<'a>(v: &'a mut Value, path: &[String]) -> &'a mut Value {
    let mut cur = v;
    for s in &path[..path.len() - 1] {
        cur = match cur {
            Value::Object(m) => m.get_mut(s).unwrap(),
            Value::Array(a) => &mut a[s.parse::<usize>().unwrap()],
            _ => unreachable!(),
        };
    }
    cur
}

/// Replaces (0), removes (1) the value at `path`, or adds an extra key beside it (2).
fn mutate(v: &mut Value, path: &[String], new: Value, mode: u8) {
    let last = path[path.len() - 1].clone();
    match (parent(v, path), mode) {
        (Value::Object(m), 0) => {
            m.insert(last, new);
        }
        (Value::Object(m), 1) => {
            m.remove(&last);
        }
        (Value::Object(m), _) => {
            m.insert(format!("{last}_extra"), new);
        }
        (Value::Array(a), 1) => {
            a.remove(last.parse::<usize>().unwrap());
        }
        (Value::Array(a), _) => a[last.parse::<usize>().unwrap()] = new,
        _ => unreachable!(),
    }
}

fn base_spec() -> Value {
    spec_with(
        json!([{"path": "shafts.bearing_spacing_mm", "values": [320, 640]},
               {"path": "operating.speed_rad_s", "range": {"from": 100, "to": 300, "step": 100}},
               {"path": "lubricant.supply_temperature_c", "linspace": {"from": 40, "to": 50, "count": 2}}]),
        json!({"type": "grid"}),
    )
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 192, ..ProptestConfig::default() })]

    /// Mutated configs: a leaf replaced by a random value, or removed, or an extra key.
    #[test]
    fn mutated_configs_never_panic_and_name_their_key(pick in any::<prop::sample::Index>(), new in arb_json(3), mode in 0u8..3) {
        let mut cfg: Value = serde_json::from_str(gearsweep::config::BuiltinRig::PaperSpur.json()).unwrap();
        let mut ps = Vec::new();
        paths(&cfg, &[], &mut ps);
        let p: &Vec<String> = pick.get(&ps[..]);
        mutate(&mut cfg, p, new, mode);
        if let Err(e) = gearsweep::config::from_json_str(&cfg.to_string()) {
            prop_assert!(!e.key().is_empty(), "{e}");
        }
    }

    /// Mutated specs (anywhere, including the inline base): no panic; errors name a key.
    #[test]
    fn mutated_specs_never_panic_and_name_their_key(pick in any::<prop::sample::Index>(), new in arb_json(4), mode in 0u8..3, inline in any::<bool>()) {
        let mut spec = base_spec();
        if inline {
            spec["base"] = json!({"inline": serde_json::from_str::<Value>(gearsweep::config::BuiltinRig::PaperSpur.json()).unwrap()});
        }
        let mut ps = Vec::new();
        paths(&spec, &[], &mut ps);
        let p: &Vec<String> = pick.get(&ps[..]);
        mutate(&mut spec, p, new, mode);
        match Sweep::from_json_str(&spec.to_string(), Path::new(".")) {
            Ok(s) => {
                prop_assert!(s.count >= 1);
                for i in [0, s.count - 1] { let _ = s.config_of(&s.case(i)); }
            }
            Err(e) => prop_assert!(!e.key().is_empty(), "{e}"),
        }
    }

    /// Random axes (any path text, any numbers): no panic; every rejection names its key.
    #[test]
    fn random_axes_never_panic(path in "[a-z_.0-9]{0,40}", xs in prop::collection::vec(prop_oneof![any::<f64>(), -1e6..1e6f64], 0..5), step in any::<f64>(), count in 0usize..2000) {
        let axes = json!([
            {"path": path.clone(), "values": xs.iter().map(|&x| gearsweep::sweep::cases::number(x)).collect::<Vec<_>>()},
        ]);
        if let Err(e) = parse(&spec_with(axes, json!({"type": "grid"}))) { prop_assert!(!e.key().is_empty(), "{e}"); }
        let axes = json!([{"path": path, "range": {"from": xs.first().copied().unwrap_or(0.0), "to": xs.last().copied().unwrap_or(1.0), "step": gearsweep::sweep::cases::number(step)}},
                          {"path": "operating.torque_n_m", "linspace": {"from": 100, "to": 2000, "count": count}}]);
        if let Err(e) = parse(&spec_with(axes, json!({"type": "grid"}))) { prop_assert!(!e.key().is_empty(), "{e}"); }
    }

    /// Arbitrary text: no panic.
    #[test]
    fn arbitrary_text_never_panics(text in ".{0,200}") {
        if let Err(e) = Sweep::from_json_str(&text, Path::new(".")) { prop_assert!(!e.key().is_empty(), "{e}"); }
        let _ = gearsweep::config::from_json_str(&text);
    }
}

#[test]
fn deep_nesting_is_refused_not_crashed() {
    let deep = format!("{}{}", "[".repeat(10_000), "]".repeat(10_000));
    let text = format!("{{\"name\":\"x\",\"base\":{{\"builtin\":\"paper_spur\"}},\"set\":{deep}}}");
    let e = Sweep::from_json_str(&text, Path::new(".")).unwrap_err();
    assert!(!e.key().is_empty());
    assert!(gearsweep::config::from_json_str(&deep).is_err());
}

// ---------------------------------------------------------------- machinery cost

/// Spec expansion, config application and streaming for 10,000 cases, against the
/// ≈ 1.7 s one full case costs on one core: the machinery must stay under 1%.
#[test]
fn machinery_overhead_is_under_one_percent() {
    let s = parse(&json!({
        "name": "overhead", "base": {"builtin": "paper_spur"},
        "axes": [{"path": "shafts.bearing_spacing_mm", "linspace": {"from": 320, "to": 640, "count": 25}},
                 {"path": "gears.pinion.tip_relief.amplitude_um", "linspace": {"from": 0, "to": 40, "count": 20}},
                 {"path": "operating.speed_rad_s", "range": {"from": 100, "to": 680, "step": 30}}]
    }))
    .unwrap();
    assert_eq!(s.count, 10_000);
    let d = tmp("overhead");
    // A representative record: a real case result (tiny run) reused for every line.
    let tiny = parse(&spec_with(json!([]), json!({"type": "grid"}))).unwrap();
    let mut b = gearsweep::sweep::make_backend(gearsweep::sweep::BackendChoice::Cpu).unwrap();
    let r = gearsweep::dynamics::run_batch(
        &[gearsweep::dynamics::CaseSpec {
            config: tiny.base_config(),
        }],
        b.as_mut(),
        &Default::default(),
    )
    .remove(0)
    .0;
    let t = Instant::now();
    let mut f = std::fs::File::create(d.join(RESULTS)).unwrap();
    let mut buf = String::new();
    for c in s.cases() {
        let cfg = s.config_of(&c).unwrap();
        assert!(cfg.shafts.bearing_spacing_mm >= 320.0);
        buf.push_str(&serde_json::to_string(&record(&s, &c, Some(&r), None, "cpu", 1.7)).unwrap());
        buf.push('\n');
        if (c.index + 1) % 4 == 0 {
            f.write_all(buf.as_bytes()).unwrap();
            f.sync_data().unwrap();
            buf.clear();
        }
    }
    let per_case = t.elapsed().as_secs_f64() / s.count as f64;
    eprintln!(
        "sweep machinery: {:.3} ms per case (expansion + config + record + fsync per 4 cases) = {:.3}% of 1.7 s",
        per_case * 1e3,
        per_case / 1.7 * 100.0
    );
    assert!(per_case < 0.017, "{per_case} s per case");
    assert_eq!(read_results(&d.join(RESULTS)).unwrap().lines.len(), 10_000);
}

/// `gearsweep export DIR --parquet` read back with arrow-rs holds the values of the CSV
/// export (the same `results_table` the CSV is written from): per-gauge and per-bearing
/// columns, vectors as lists, failed cases with null outputs and their reason.
#[test]
fn parquet_export_reads_back_equal_to_the_csv() {
    use arrow_array::cast::AsArray;
    use arrow_array::types::{Float64Type, Int64Type, UInt64Type};
    use arrow_array::Array;
    use gearsweep::sweep::export::{results_table, Cell};
    let d = tmp("parquet");
    let mut v = spec_with(
        json!([{"path": "simulation.mesh_periods", "values": [2, 4]},
               {"path": "simulation.output_periods", "values": [1, 3]}]),
        json!({"type": "grid"}),
    );
    v["set"] = json!({"simulation.steps_per_mesh_period": 16, "shafts.elements_per_span": 3});
    let spec = write_spec(&d, &v);
    let out = d.join("out");
    assert_eq!(sweep(&spec, &out, &["--quiet"]).status.code(), Some(1));
    let file = d.join("r.parquet");
    let o = Command::new(BIN)
        .args(["export"])
        .arg(&out)
        .args(["--parquet", "--out"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let reader =
        parquet::arrow::arrow_reader::ParquetRecordBatchReaderBuilder::try_new(std::fs::File::open(&file).unwrap())
            .unwrap()
            .build()
            .unwrap();
    let batches: Vec<_> = reader.map(|b| b.unwrap()).collect();
    let batch = arrow_select_concat(&batches);
    let table = results_table(&out).unwrap();
    assert_eq!(batch.num_rows(), table.rows.len());
    let gauges = ["PA1", "PA2", "PA3", "PA4"];
    let mut checked = 0;
    for (j, col) in table.columns.iter().enumerate() {
        // The Parquet column (and list position) of a CSV column.
        let parts: Vec<&str> = col.split('.').collect();
        let (name, item) = match parts.as_slice() {
            [k @ ("dynamic_coefficient" | "static_root_stress_ratio"), i] => {
                (format!("{k}.{}", gauges[i.parse::<usize>().unwrap()]), None)
            }
            ["bearings", i, "journal_position_um", x] => (
                format!("bearings.B{}.journal_position_um", i.parse::<usize>().unwrap() + 1),
                Some(x.parse::<usize>().unwrap()),
            ),
            ["bearings", i, k] => (format!("bearings.B{}.{k}", i.parse::<usize>().unwrap() + 1), None),
            ["dte_mesh_harmonics_um", x] => ("dte_mesh_harmonics_um".to_string(), Some(x.parse().unwrap())),
            _ => (col.clone(), None),
        };
        let a = batch
            .column_by_name(&name)
            .unwrap_or_else(|| panic!("{name} (CSV {col}) not in the Parquet file"));
        for (i, row) in table.rows.iter().enumerate() {
            let got: Cell = if a.is_null(i) {
                Cell::Empty
            } else if let Some(l) = a.as_list_opt::<i32>() {
                let x = l.value(i);
                let x = x.as_primitive::<Float64Type>();
                match item {
                    Some(k) if !x.is_null(k) => Cell::Number(x.value(k)),
                    _ => Cell::Empty,
                }
            } else if let Some(x) = a.as_primitive_opt::<Float64Type>() {
                Cell::Number(x.value(i))
            } else if let Some(x) = a.as_primitive_opt::<Int64Type>() {
                Cell::Number(x.value(i) as f64)
            } else if let Some(x) = a.as_primitive_opt::<UInt64Type>() {
                Cell::Integer(x.value(i))
            } else {
                Cell::Text(a.as_string::<i32>().value(i).to_string())
            };
            let want = match &row[j] {
                Cell::Text(s) if s.is_empty() => Cell::Empty,
                Cell::Integer(n) if col != "index" => Cell::Number(*n as f64),
                c => c.clone(),
            };
            assert_eq!(got, want, "row {i}, CSV {col} = Parquet {name}");
            checked += 1;
        }
    }
    assert!(checked > 200, "{checked}");
    // Failed case: status, reason, null outputs; the per-gauge names and the list columns.
    let status = batch.column_by_name("status").unwrap().as_string::<i32>();
    assert_eq!(status.value(1), "failed");
    let reason = batch.column_by_name("failure_reason").unwrap().as_string::<i32>();
    assert!(reason.value(1).contains("simulation.output_periods"));
    assert!(reason.is_null(0));
    assert!(batch.column_by_name("dynamic_coefficient.PA1").unwrap().is_null(1));
    let h = batch.column_by_name("dte_mesh_harmonics_um").unwrap().as_list::<i32>();
    assert_eq!(h.value(0).len(), 3);
}

/// The batches of a Parquet read as one (the test files hold one row group).
fn arrow_select_concat(batches: &[arrow_array::RecordBatch]) -> arrow_array::RecordBatch {
    assert_eq!(batches.len(), 1, "one row group");
    batches[0].clone()
}
