//! Result folders of `gearsweep calibrate` (and the optimisation's candidate records):
//! nothing lost, nothing redone (issue 27, items 1–4). A failed candidate reads back
//! from candidates.jsonl as failed; a resume of a finished folder runs nothing and its
//! counts agree; a damaged middle line of the log is refused with its line number; a
//! spec whose dynamic targets can never be read is refused before anything runs.

mod common;

use gearsweep::calibrate::evaluate::TargetOutcome;
use gearsweep::calibrate::Candidate;
use gearsweep::optimize::ConstraintOutcome;
use gearsweep::search::{CandidateLog, Evaluation, LoggedCandidate};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

fn tempdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("gearsweep-calres-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A dynamic calibration of the paper spur rig that runs in seconds: one parameter,
/// one dynamic target at three speeds, 3 candidates and the 3 of the Jacobian stage.
/// `output_periods` sets the output window (26 pinion teeth: 28 periods let every
/// gauged tooth mesh).
fn dynamic_spec(output_periods: usize) -> Value {
    json!({
        "name": "short-dynamic",
        "base": {"builtin": "paper_spur"},
        "set": {"simulation.mesh_periods": 36, "simulation.output_periods": output_periods,
                "shafts.elements_per_span": 3},
        "parameters": [
            {"path": "shafts.pinion.coupling.torsional_stiffness_n_m_per_rad", "min": 1e5, "max": 1e8, "scale": "log"}
        ],
        "targets": [
            {"target": "max_dynamic_coefficient", "at": {"spacing_mm": 640, "speeds_rad_s": [300, 500, 100]},
             "value": 1.2, "tolerance": 0.05}
        ],
        "search": {"seed": 5, "modal": {"population": 4, "generations": 0}, "dynamic": {"population": 3, "generations": 0}}
    })
}

fn write(dir: &Path, v: &Value) -> PathBuf {
    let p = dir.join("spec.json");
    std::fs::write(&p, serde_json::to_string_pretty(v).unwrap()).unwrap();
    p
}

fn calibrate(spec: &Path, out: &Path, extra: &[&str]) -> (i32, String) {
    let mut args = vec![
        "calibrate",
        spec.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--backend",
        "cpu",
    ];
    args.extend_from_slice(extra);
    let (code, _, err) = common::gearsweep(&args);
    (code, err)
}

fn json_file(p: &Path) -> Value {
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// A dynamic target's outcome whose quantity could not be read (NaN), built from its
/// JSON form so that the test reads the same before and after fields are added.
fn target_outcome_nan() -> TargetOutcome {
    let mut t: TargetOutcome = serde_json::from_value(json!({
        "target": "max_dynamic_coefficient", "simulated": [1.0], "residuals": [10.0], "modal": false
    }))
    .unwrap();
    t.simulated[0] = f64::NAN;
    t
}

#[test]
fn a_failed_candidate_reads_back_from_its_json_as_failed() {
    // Item 1: before the one NaN/∞ convention, `misfit: null` (∞) and `simulated: [null]`
    // (NaN) did not deserialise, so the candidate ran again on every resume.
    let failed = Candidate {
        unit: vec![0.5],
        values: vec![1e6],
        misfit: f64::INFINITY,
        targets: vec![target_outcome_nan()],
        failure: Some("invalid design".into()),
        runs: Vec::new(),
    };
    let v = serde_json::to_value(&failed).unwrap();
    assert!(
        v["misfit"].is_null() && v["targets"][0]["simulated"][0].is_null(),
        "{v}"
    );
    let back: Candidate = serde_json::from_value(v).expect("a failed candidate reads back");
    assert_eq!(back.misfit, f64::INFINITY);
    assert!(back.targets[0].simulated[0].is_nan());
    // The optimisation's constraint: an unreadable value is an infinite violation.
    let c = ConstraintOutcome {
        name: "dc_max".into(),
        value: None,
        violation: f64::INFINITY,
        reason: Some("dc_max: not available".into()),
    };
    let back: ConstraintOutcome = serde_json::from_value(serde_json::to_value(&c).unwrap()).expect("reads back");
    assert_eq!(back.violation, f64::INFINITY);
    let e: Evaluation = serde_json::from_value(serde_json::to_value(Evaluation::failed()).unwrap()).unwrap();
    assert_eq!(e, Evaluation::failed());
}

fn logged(i: usize) -> LoggedCandidate {
    LoggedCandidate {
        stage: "modal".into(),
        generation: 0,
        index: i,
        unit: vec![i as f64 / 10.0],
        evaluation: Evaluation::single(i as f64),
        details: json!({"i": i}),
    }
}

#[test]
fn a_damaged_middle_line_of_the_candidates_log_is_refused_and_a_torn_last_line_is_cut() {
    // Item 3: before, any unparsable line was taken for a torn last line and the file
    // was cut there, deleting every later candidate.
    let d = tempdir("damaged");
    let path = d.join("candidates.jsonl");
    let mut log = CandidateLog::open(&path, false).unwrap();
    log.append(&[logged(0), logged(1), logged(2)]).unwrap();
    drop(log);
    let good = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = good.lines().collect();
    let damaged = format!("{}\n{}\n{}\n", lines[0], &lines[1][..lines[1].len() / 2], lines[2]);
    std::fs::write(&path, &damaged).unwrap();
    let e = CandidateLog::open(&path, true).unwrap_err().to_string();
    assert!(e.contains("line 2") && e.contains("damaged"), "{e}");
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        damaged,
        "a refused log is left as it is"
    );
    // A torn last line (a write cut by a kill) is cut off, the lines before it kept.
    let torn = format!("{}\n{}\n{}", lines[0], lines[1], &lines[2][..10]);
    std::fs::write(&path, &torn).unwrap();
    let log = CandidateLog::open(&path, true).unwrap();
    assert!(log.dropped_torn_line);
    assert!(log.lookup("modal", 0, 1, &[0.1]).is_some());
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        format!("{}\n{}\n", lines[0], lines[1])
    );
}

#[test]
fn resume_of_a_finished_calibration_runs_nothing_and_its_counts_agree() {
    // Item 2: before, a resume of a finished folder ran the answer's run-ups again
    // ("dynamic cases run now" > 0) and progress, report and log counted differently.
    let d = tempdir("finished");
    let spec = write(&d, &dynamic_spec(28));
    let out = d.join("out");
    let (code, err) = calibrate(&spec, &out, &["--progress-interval-s", "0"]);
    assert_eq!(code, 0, "{err}");
    let log = std::fs::read_to_string(out.join("candidates.jsonl")).unwrap();
    let n = log.lines().count();
    let rep = json_file(&out.join("report.json"));
    assert_eq!(rep["candidates_evaluated"], n, "report and log count alike");
    assert!(
        err.contains(&format!("calibrate: {n} candidates to run (0 already done)")),
        "{err}"
    );
    assert!(err.contains(&format!("calibrate: {n}/{n} candidates")), "{err}");
    let (code, err) = calibrate(&spec, &out, &["--resume", "--progress-interval-s", "0"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains(&format!("calibrate: 0 candidates to run ({n} already done)")),
        "{err}"
    );
    assert!(err.contains("calibrate: 0/0 candidates"), "{err}");
    let rep2 = json_file(&out.join("report.json"));
    assert_eq!(rep2["dynamic_cases_run"], 0, "a finished folder runs nothing");
    assert_eq!(rep2["candidates_evaluated"], n);
    assert_eq!(std::fs::read_to_string(out.join("candidates.jsonl")).unwrap(), log);
    assert_eq!(rep2["misfit_weighted_mean_square"], rep["misfit_weighted_mean_square"]);
}

#[test]
fn a_calibration_whose_window_is_shorter_than_a_pinion_revolution_is_refused() {
    // Item 4: before, every dynamic target came out "simulated null, residual 10",
    // misfit 100, exit 0 and not a word. A window (output periods) of one pinion
    // revolution plus the two periods a gauged tooth needs (26 + 2 = 28) always holds
    // the gauged tooth; this one never does, for any candidate.
    let d = tempdir("short");
    // With 36 mesh periods and the last 4 in the window, tooth 0 (every gauge's) never
    // meshes in it (`gearsweep run` says so for this config).
    let spec = write(&d, &dynamic_spec(4));
    let out = d.join("out");
    let (code, err) = calibrate(&spec, &out, &[]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("warning: set.simulation.output_periods = 4: null dynamic coefficients"),
        "{err}"
    );
    assert!(
        err.contains("set.simulation.output_periods` = 4") && err.contains("need ≥ 28") && err.contains("did not mesh"),
        "{err}"
    );
    assert!(
        !out.join("report.md").exists(),
        "no answer is written from unread targets"
    );
}
