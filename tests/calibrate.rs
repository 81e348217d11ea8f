//! `gearsweep calibrate`: recovery of known parameter values from synthetic targets,
//! identifiability warnings, and bad input naming key and value.

mod common;

use gearsweep::calibrate::evaluate::candidate_modes;
use gearsweep::config::{builtin, BuiltinRig};
use gearsweep::shaft::ModeKind;
use serde_json::{json, Value};
use std::path::Path;

/// Modal targets of the paper spur rig with a known motor-side coupling (torsional
/// stiffness 3e6 N·m/rad) and motor inertia (1.5 kg·m²): the lowest torsional mode and
/// the third mesh-energy mode (share ≥ 0.1) at E_p = 640 mm.
fn synthetic_targets() -> (f64, f64) {
    let mut c = builtin(BuiltinRig::PaperSpur);
    c.shafts.pinion.coupling.torsional_stiffness_n_m_per_rad = 3e6;
    c.shafts.pinion.coupling.machine_inertia_kg_m2 = 1.5;
    let m = candidate_modes(&c, 640.0, 1540.0, 1e8).unwrap();
    let tors = m.iter().find(|r| r.kind == ModeKind::Torsional).unwrap().frequency_hz;
    let mesh = m
        .iter()
        .filter(|r| r.mesh_energy_share >= 0.1)
        .nth(2)
        .unwrap()
        .frequency_hz;
    (tors, mesh)
}

fn spec(tors: f64, mesh: f64) -> Value {
    json!({
        "name": "synthetic",
        "description": "modal targets computed from the paper spur rig with known values",
        "base": {"builtin": "paper_spur"},
        "parameters": [
            {"path": "shafts.pinion.coupling.torsional_stiffness_n_m_per_rad", "min": 1e5, "max": 1e8, "scale": "log"},
            {"path": "shafts.pinion.coupling.machine_inertia_kg_m2", "min": 0.1, "max": 5.0, "scale": "log"},
            {"path": "lubricant.supply_temperature_c", "min": 30.0, "max": 60.0}
        ],
        "targets": [
            {"target": "modal_frequency_hz", "at": {"spacing_mm": 640}, "mode_kind": "torsional", "rank": 0,
             "value": tors, "tolerance": 0.005 * tors},
            {"target": "modal_frequency_hz", "at": {"spacing_mm": 640}, "min_mesh_energy_share": 0.1, "rank": 2,
             "value": mesh, "tolerance": 0.005 * mesh}
        ],
        "search": {"seed": 3, "modal": {"population": 16, "generations": 30}, "dynamic": {"population": 4, "generations": 0}}
    })
}

fn write(dir: &Path, v: &Value) -> std::path::PathBuf {
    std::fs::create_dir_all(dir).unwrap();
    let p = dir.join("spec.json");
    std::fs::write(&p, serde_json::to_string_pretty(v).unwrap()).unwrap();
    p
}

#[test]
fn recovers_known_values_and_flags_an_unidentifiable_parameter() {
    // The two rig values are recovered within 5% (the tolerance), starting from
    // a Latin hypercube over the bounds; the supply temperature does not enter the
    // linearised modes at all (fixed bearing stiffness), so it must be reported as not
    // identifiable.
    let (tors, mesh) = synthetic_targets();
    let tmp = tempdir("recover");
    let p = write(&tmp, &spec(tors, mesh));
    let out = tmp.join("out");
    let (code, _, err) = common::gearsweep(&[
        "calibrate",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 0, "{err}");
    let rep: Value = serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    let params = rep["parameters"].as_array().unwrap();
    let kt = params[0]["value"].as_f64().unwrap();
    let j = params[1]["value"].as_f64().unwrap();
    assert!((kt / 3e6 - 1.0).abs() < 0.05, "torsional stiffness {kt}");
    assert!((j / 1.5 - 1.0).abs() < 0.05, "motor inertia {j}");
    assert_eq!(params[0]["identifiability"]["identifiable"], true);
    assert_eq!(params[1]["identifiability"]["identifiable"], true);
    assert_eq!(params[2]["identifiability"]["identifiable"], false, "{}", params[2]);
    let md = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(md.contains("not identifiable"), "{md}");
    // Outputs present; the calibrated config loads and carries the values.
    for f in [
        "candidates.jsonl",
        "calibrated.json",
        "convergence.png",
        "manifest.json",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    let cfg = gearsweep::config::load(out.join("calibrated.json")).unwrap();
    assert!((cfg.shafts.pinion.coupling.torsional_stiffness_n_m_per_rad / kt - 1.0).abs() < 1e-9);
    assert!(cfg.calibration.is_some());
    // A second run in the same folder is refused without --resume; with it, every
    // candidate comes from the log and the answer is the same.
    let (code, _, err) = common::gearsweep(&[
        "calibrate",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--resume"), "{err}");
    let lines_before = std::fs::read_to_string(out.join("candidates.jsonl"))
        .unwrap()
        .lines()
        .count();
    let (code, _, err) = common::gearsweep(&[
        "calibrate",
        p.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--resume",
    ]);
    assert_eq!(code, 0, "{err}");
    let lines_after = std::fs::read_to_string(out.join("candidates.jsonl"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(lines_before, lines_after, "a resume reruns nothing");
    let rep2: Value = serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(rep2["parameters"][0]["value"], rep["parameters"][0]["value"]);
}

fn tempdir(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("gearsweep-calibrate-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Runs calibrate on a spec that must be refused; returns stderr.
fn refused(name: &str, v: &Value) -> String {
    let tmp = tempdir(name);
    let p = write(&tmp, v);
    let (code, _, err) = common::gearsweep(&[
        "calibrate",
        p.to_str().unwrap(),
        "--out",
        tmp.join("out").to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 2, "{name}: {err}");
    err
}

#[test]
fn bad_input_names_key_and_value() {
    let base = spec(35.0, 2800.0);
    let with = |f: &dyn Fn(&mut Value)| {
        let mut v = base.clone();
        f(&mut v);
        v
    };
    let e = refused(
        "path",
        &with(&|v| v["parameters"][0]["path"] = json!("shafts.pinion.coupling.torsion")),
    );
    assert!(
        e.contains("parameters[0].path") && e.contains("shafts.pinion.coupling.torsion"),
        "{e}"
    );
    let e = refused(
        "reversed",
        &with(&|v| {
            v["parameters"][1]["min"] = json!(5.0);
            v["parameters"][1]["max"] = json!(0.1);
        }),
    );
    assert!(e.contains("parameters[1].min") && e.contains('5'), "{e}");
    // Outside the config's validation: a negative inertia.
    let e = refused(
        "invalid",
        &with(&|v| {
            v["parameters"][1]["scale"] = json!("linear");
            v["parameters"][1]["min"] = json!(-1.0);
        }),
    );
    assert!(e.contains("parameters[1].min") && e.contains("-1"), "{e}");
    // A dynamic target whose window no speed of its operating point reaches.
    let e = refused(
        "window",
        &with(&|v| {
            v["targets"][0] = json!({"target": "top_critical_speed_rad_s", "at": {"spacing_mm": 640, "speeds_rad_s": [150, 300, 25]},
                                 "window_rad_s": [500, 700], "value": 550, "tolerance": 50});
        }),
    );
    assert!(e.contains("targets[0].window_rad_s") && e.contains("500"), "{e}");
    // A dynamic target without speeds.
    let e = refused(
        "speeds",
        &with(&|v| {
            v["targets"][0] =
                json!({"target": "max_dynamic_coefficient", "at": {"spacing_mm": 640}, "value": 1.6, "tolerance": 0.3});
        }),
    );
    assert!(e.contains("targets[0].at.speeds_rad_s"), "{e}");
    // A curve CSV without the named column.
    let tmp = tempdir("csvdir");
    std::fs::write(tmp.join("m.csv"), "speed_rad_s,PA9\n100,1.0\n200,1.2\n").unwrap();
    let mut v = with(&|v| {
        v["targets"][0] = json!({"target": "curve", "at": {"spacing_mm": 640, "speeds_rad_s": [100, 200, 50]},
                                 "csv": "m.csv", "column": "PA1", "tolerance": 0.05});
    });
    v["name"] = json!("csv");
    let p = write(&tmp, &v);
    let (code, _, e) = common::gearsweep(&[
        "calibrate",
        p.to_str().unwrap(),
        "--out",
        tmp.join("out").to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(code, 2, "{e}");
    assert!(
        e.contains("targets[0].csv") && e.contains("PA9") && e.contains("PA1"),
        "{e}"
    );
    // An unknown target name.
    let e = refused("kind", &with(&|v| v["targets"][0]["target"] = json!("peak_speed")));
    assert!(e.contains("targets[0].target") || e.contains("targets.0.target"), "{e}");
}

#[test]
fn shipped_calibration_specs_parse_and_their_keys_are_in_the_schema() {
    // `gearsweep schema --calibration-spec` is generated from the parser's types; every
    // top-level key of the shipped specs is one of its properties, and the specs pass
    // every check (parameters, bounds against the config's validation, targets).
    let (code, out, err) = common::gearsweep(&["schema", "--calibration-spec"]);
    assert_eq!(code, 0, "{err}");
    let schema: Value = serde_json::from_str(&out).unwrap();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/calibration");
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        let spec: Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
        for k in spec.as_object().unwrap().keys() {
            assert!(schema["properties"].get(k).is_some(), "{}: {k}", p.display());
        }
        gearsweep::calibrate::Calibration::load(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
    }
}
