//! `gearsweep optimize`: the search finds known optima (an analytic objective through the
//! evaluator hook; the paper spur rig's quasi-static TE against the single-pair mesh
//! deflection), a two-objective Pareto front, the optimizer against a brute-force grid
//! that ships as a sweep spec, kill-and-resume, failed candidates, bad input.

mod common;
#[path = "common/sweepdir.rs"]
mod sweepdir;

use gearsweep::gear::quasi_static_analysis;
use gearsweep::optimize::evaluate::{Evaluator, Measured};
use gearsweep::optimize::{self, Optimization, OptimizationResult, OptimizeOptions};
use gearsweep::sweep::progress::{Progress, ProgressMode};
use gearsweep::sweep::{BackendChoice, Sweep};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use sweepdir::tmp;

const CONFIGS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/configs");

fn opts(dir: &Path, resume: bool) -> OptimizeOptions {
    OptimizeOptions {
        dir: dir.to_path_buf(),
        resume,
        backend: BackendChoice::Cpu,
        figures: false,
    }
}

fn load(v: &Value) -> Optimization {
    Optimization::from_json_str(&v.to_string(), Path::new(CONFIGS)).unwrap()
}

fn run(o: &Optimization, dir: &Path, resume: bool) -> OptimizationResult {
    optimize::run(o, &opts(dir, resume), &mut Progress::new(ProgressMode::Quiet)).unwrap()
}

/// An analytic evaluator: the measures are functions of the variables' values; values
/// with x0 > 0.9 of its range "fail" (like a case that does not converge).
struct Analytic(fn(&[f64]) -> Vec<f64>);

impl Evaluator for Analytic {
    fn evaluate(&mut self, _: &Optimization, _: &[Result<Value, String>], values: &[Vec<f64>]) -> Vec<Measured> {
        values
            .iter()
            .map(|x| Measured {
                measures: (self.0)(x),
                failure: (x[0] > 36.0).then(|| "case at 300 rad/s failed: Newton did not converge".to_string()),
                points: Vec::new(),
                null_reason: None,
            })
            .collect()
    }
}

fn analytic_spec(objectives: Value, constraints: Value, population: usize, generations: usize) -> Value {
    json!({
        "name": "analytic",
        "base": {"builtin": "paper_spur"},
        "variables": [
            {"path": "gears.pinion.tip_relief.amplitude_um", "min": 0, "max": 40},
            {"path": "gears.gear.tip_relief.amplitude_um", "min": 0, "max": 40},
            {"path": "gears.pinion.lead_crowning_um", "min": 0, "max": 20}
        ],
        "objectives": objectives,
        "constraints": constraints,
        "search": {"seed": 7, "population": population, "generations": generations}
    })
}

#[test]
fn analytic_objective_reaches_its_known_optimum_and_failures_are_infeasible() {
    // f = (a_p − 12)² + (a_g − 25)² + (c − 3)², minimum 0 at (12, 25, 3) µm; constraint
    // g = a_p + a_g ≤ 40 (met at the optimum, 37). Differential evolution (DE/rand/1/bin)
    // reaches f < 1e-3 in 60 generations of 15 in 3-D. Candidates with a_p > 36 fail
    // (the hook's stand-in for a diverging case): they must be logged as failed with the
    // reason, never abort the search.
    let v = analytic_spec(
        json!([{"name": "f", "output": "static_te_peak_to_peak_um"}]),
        json!([{"name": "g", "output": "static_te_rms_um", "at_most": 40.0}]),
        15,
        60,
    );
    let o = load(&v);
    let dir = tmp("analytic");
    let mut ev = Analytic(|x| {
        vec![
            (x[0] - 12.0).powi(2) + (x[1] - 25.0).powi(2) + (x[2] - 3.0).powi(2),
            x[0] + x[1],
        ]
    });
    let r = optimize::run_with(&o, &opts(&dir, false), &mut ev, &mut Progress::new(ProgressMode::Quiet)).unwrap();
    let b = r.best.as_ref().unwrap();
    let x: Vec<f64> = b.values.iter().map(|v| v.as_f64().unwrap()).collect();
    assert!(b.objectives[0] < 1e-3, "f = {} at {x:?}", b.objectives[0]);
    assert!((x[0] - 12.0).abs() < 0.05 && (x[1] - 25.0).abs() < 0.05 && (x[2] - 3.0).abs() < 0.05);
    let failed: Vec<_> = r.all.iter().filter(|c| c.status == "failed").collect();
    assert!(!failed.is_empty(), "the initial hypercube has points with a_p > 36");
    assert!(failed
        .iter()
        .all(|c| c.reason.as_deref().unwrap().contains("Newton did not converge")));
    let infeasible: Vec<_> = r.all.iter().filter(|c| c.status == "infeasible").collect();
    assert!(!infeasible.is_empty());
    assert!(infeasible
        .iter()
        .all(|c| c.reason.as_deref().unwrap().starts_with("g = ") && c.reason.as_deref().unwrap().contains("> 40")));
    // Every candidate is in candidates.jsonl with its status.
    let lines = std::fs::read_to_string(dir.join("candidates.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), r.evaluations + 1, "search + baseline");
    assert!(lines.contains("\"status\":\"failed\""));
}

#[test]
fn analytic_two_objectives_give_schaffers_front() {
    // Schaffer's problem in a_p (Deb 2002, SCH): f1 = (a_p − 10)², f2 = (a_p − 20)²;
    // Pareto set a_p ∈ [10, 20] µm. NSGA-II: every front point lies in it (±0.2 µm) and
    // the front spans most of it (≥ 8 of 10 µm).
    let v = analytic_spec(
        json!([{"name": "f1", "output": "static_te_peak_to_peak_um"}, {"name": "f2", "output": "static_te_rms_um"}]),
        json!([]),
        16,
        25,
    );
    let o = load(&v);
    let dir = tmp("schaffer");
    let mut ev = Analytic(|x| vec![(x[0] - 10.0).powi(2), (x[0] - 20.0).powi(2)]);
    let r = optimize::run_with(&o, &opts(&dir, false), &mut ev, &mut Progress::new(ProgressMode::Quiet)).unwrap();
    let xs: Vec<f64> = r.pareto.iter().map(|c| c.values[0].as_f64().unwrap()).collect();
    assert!(xs.len() >= 5, "{xs:?}");
    assert!(xs.iter().all(|x| (9.8..=20.2).contains(x)), "{xs:?}");
    let span = xs.iter().cloned().fold(f64::MIN, f64::max) - xs.iter().cloned().fold(f64::MAX, f64::min);
    assert!(span >= 8.0, "span {span}: {xs:?}");
    assert!(dir.join("pareto.csv").exists() && dir.join("pareto.json").exists());
}

fn relief_spec(name: &str, objectives: Value, population: usize, generations: usize) -> Value {
    json!({
        "name": name,
        "base": {"path": "paper-spur.json"},
        "variables": [
            {"path": "gears.pinion.tip_relief.amplitude_um", "min": 0, "max": 40},
            {"path": "gears.pinion.tip_relief.extent_fraction", "min": 0.1, "max": 0.5},
            {"path": "gears.gear.tip_relief.amplitude_um", "min": 0, "max": 40},
            {"path": "gears.gear.tip_relief.extent_fraction", "min": 0.1, "max": 0.5}
        ],
        "operating_points": {"torques_n_m": [1540, 770]},
        "objectives": objectives,
        "search": {"seed": 3, "population": population, "generations": generations, "static_positions": 48}
    })
}

/// Linear relief (µm) of amplitude `a` over `e` of the path of contact at distance `d`
/// (fraction of the path) from the tip end.
fn relief(a: f64, e: f64, d: f64) -> f64 {
    if d < e {
        a * (1.0 - d / e)
    } else {
        0.0
    }
}

#[test]
fn te_optimum_relief_matches_the_single_pair_mesh_deflection() {
    // Hand value (Harris 1958; Welbourn's review 1979): the loaded TE is constant when,
    // in the double-contact zones, the two pairs' reliefs add up to the deflection of
    // ONE pair carrying the whole load: r_p + r_g = F/k₁ (TE = (F/k₁ + r_p + r_g)/2 with
    // two equal pairs must equal the single-pair TE F/k₁). F = C_r / r_b2 is the normal
    // mesh force at 1540 N·m; k₁ the model's single-pair mesh stiffness (its smallest
    // over the mesh period, where one pair carries the load) without the bodies' twist. The F/k̄ (mean
    // mesh stiffness) is the mean deflection: with ε_α = 1.72 two pairs share the load
    // over 72 % of the period, so F/k̄ is ≈ F/k₁ / 1.6, not the relief that flattens the
    // TE; it is stated here beside it. (Measured at 549e66f: F/k₁ with the twist 17.48 µm,
    // F·C_body 6.39 µm, so F (1/k₁ − C_body) = 11.09 µm; optimum 11.51 µm.) Check: at the optimum found (4 variables, 20
    // generations of 16), the reliefs at the middle of the double-contact zone (each
    // gear's relief at (ε_α − 1)/(2ε_α) of the path from its tip) sum to F/k₁ within
    // 15 % (k varies ±8 % along the single-pair zone), and the TE peak-to-peak falls to
    // under a fifth of the baseline's (20 µm, 20 % on both gears).
    let v = relief_spec(
        "te-1540",
        json!([{"output": "static_te_peak_to_peak_um", "torque_n_m": 1540}]),
        16,
        20,
    );
    let o = load(&v);
    let dir = tmp("te1540");
    let r = run(&o, &dir, false);
    let cfg = o.base_config.clone();
    let a = quasi_static_analysis(&cfg, 1540.0, 48).unwrap();
    let rb2 = 0.5 * 590.127e-3; // gear base radius (m): `gearsweep geometry`, 590.127 mm
    let force = 1540.0 / rb2;
    let k1 = a.mesh_stiffness_n_per_m.iter().cloned().fold(f64::MAX, f64::min);
    // Since issue 24 the bodies' twist between bore and root, C_body, is in series with
    // the whole mesh (k = 1/(1/K + C_body)), so the mesh stiffness's minimum includes it.
    // Its deflection F·C_body is the same at every mesh position (one load path for all
    // pairs): it shifts the TE without making it vary, so the relief that flattens the
    // TE is the deflection of the single PAIR alone, F (1/k₁ − C_body).
    let c_body = gearsweep::gear::MeshModel::new(&cfg, 1540.0)
        .unwrap()
        .stiffness
        .body_series;
    let hand_single = force * (1.0 / k1 - c_body) * 1e6;
    let hand_mean = force / a.mean_mesh_stiffness_n_per_m * 1e6;
    let b = r.best.as_ref().unwrap();
    let x: Vec<f64> = b.values.iter().map(|v| v.as_f64().unwrap()).collect();
    let eps = 1.7206; // transverse contact ratio (`gearsweep geometry`)
    let mid = (eps - 1.0) / (2.0 * eps);
    let sum = relief(x[0], x[1], mid) + relief(x[2], x[3], mid);
    eprintln!(
        "hand F/k1 = {hand_single:.2} um (F/kbar = {hand_mean:.2} um); optimum {x:?}: relief sum at mid double zone {sum:.2} um; TE p-p {:.3} vs baseline {:.3} um ({} candidates)",
        b.objectives[0], r.baseline.objectives[0], r.evaluations
    );
    assert!((sum / hand_single - 1.0).abs() < 0.15, "{sum} vs {hand_single}");
    assert!(b.objectives[0] < 0.2 * r.baseline.objectives[0]);
    assert!(dir.join("best.json").exists());
    // best.json is a loadable config with the optimum's relief.
    let best = gearsweep::interop::read_config(&dir.join("best.json")).unwrap().0;
    assert_eq!(best.gears.pinion.tip_relief.amplitude_um, x[0]);
}

#[test]
fn two_loads_give_a_pareto_front_of_at_least_five_points() {
    // TE peak-to-peak at 1540 and at 770 N·m conflict (the best relief scales with the
    // load, see the test above): NSGA-II (12 generations of 16) returns ≥ 5 distinct
    // non-dominated feasible designs, each better than the baseline at both loads or at
    // least at one, and none dominating another.
    let v = relief_spec(
        "te-pareto",
        json!([
            {"output": "static_te_peak_to_peak_um", "torque_n_m": 1540},
            {"output": "static_te_peak_to_peak_um", "torque_n_m": 770}
        ]),
        16,
        12,
    );
    let o = load(&v);
    let dir = tmp("pareto");
    let r = run(&o, &dir, false);
    let f: Vec<(f64, f64)> = r.pareto.iter().map(|c| (c.objectives[0], c.objectives[1])).collect();
    eprintln!(
        "Pareto front ({} points of {} candidates): {f:?}",
        f.len(),
        r.evaluations
    );
    assert!(f.len() >= 5, "{f:?}");
    for (i, a) in f.iter().enumerate() {
        for (j, b) in f.iter().enumerate() {
            assert!(i == j || !(a.0 <= b.0 && a.1 <= b.1 && a != b), "{a:?} dominates {b:?}");
        }
        assert!(f.windows(2).all(|w| w[0].0 <= w[1].0 && w[0].1 >= w[1].1));
    }
    let csv = std::fs::read_to_string(dir.join("pareto.csv")).unwrap();
    assert_eq!(csv.lines().count(), f.len() + 1);
}

#[test]
fn optimiser_beats_the_brute_force_grid_with_a_fifth_of_its_evaluations() {
    // The 2-variable problem of configs/sweeps/paper-spur-relief-grid.json (pinion ×
    // gear relief amplitude, long reliefs, 1540 N·m): the grid's 441 quasi-static TE
    // peak-to-peaks against differential evolution with 8 × 11 = 88 evaluations
    // (≤ 441 / 5). Target (issue 13): within 2 % of the grid's best.
    let grid_path = PathBuf::from(CONFIGS).join("sweeps/paper-spur-relief-grid.json");
    let sweep = Sweep::load(&grid_path).unwrap();
    let mut grid_best = f64::INFINITY;
    let mut n_grid = 0;
    for case in sweep.cases() {
        let cfg = sweep.config_of(&case).unwrap();
        let a = quasi_static_analysis(&cfg, 1540.0, 48).unwrap();
        grid_best = grid_best.min(a.te_peak_to_peak_um);
        n_grid += 1;
    }
    let v = json!({
        "name": "grid-2d",
        "base": {"path": "paper-spur.json"},
        "set": {"gears.pinion.tip_relief.extent_fraction": 0.42, "gears.gear.tip_relief.extent_fraction": 0.42},
        "variables": [
            {"path": "gears.pinion.tip_relief.amplitude_um", "min": 0, "max": 40},
            {"path": "gears.gear.tip_relief.amplitude_um", "min": 0, "max": 40}
        ],
        "operating_points": {"torques_n_m": [1540]},
        "objectives": [{"output": "static_te_peak_to_peak_um"}],
        "search": {"seed": 1, "population": 8, "generations": 11, "static_positions": 48}
    });
    let o = load(&v);
    let r = run(&o, &tmp("grid"), false);
    let best = r.best.as_ref().unwrap().objectives[0];
    eprintln!(
        "grid: {n_grid} evaluations, best {grid_best:.4} um; optimizer: {} evaluations, best {best:.4} um",
        r.evaluations
    );
    assert_eq!(n_grid, 441);
    assert!(r.evaluations * 5 <= n_grid, "{} evaluations", r.evaluations);
    assert!(best <= 1.02 * grid_best, "{best} vs grid {grid_best}");
}

#[test]
fn killed_and_resumed_optimisation_ends_as_an_uninterrupted_one() {
    // Same seed: the run killed after some generations (candidates.jsonl cut to its
    // first 37 lines plus a torn half line, as a kill during a write leaves it) and
    // resumed must evaluate the same candidates and give the same answer, bit for bit,
    // without re-evaluating the logged ones.
    let v = relief_spec(
        "resume",
        json!([
            {"output": "static_te_peak_to_peak_um", "torque_n_m": 1540},
            {"output": "static_te_rms_um", "torque_n_m": 770}
        ]),
        8,
        6,
    );
    let o = load(&v);
    let full = tmp("resume-full");
    let a = run(&o, &full, false);
    let cut = tmp("resume-cut");
    let text = std::fs::read_to_string(full.join("candidates.jsonl")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 49);
    let mut partial: String = lines[..37].iter().map(|l| format!("{l}\n")).collect();
    partial.push_str(&lines[37][..lines[37].len() / 2]);
    std::fs::write(cut.join("candidates.jsonl"), partial).unwrap();
    std::fs::copy(full.join("manifest.json"), cut.join("manifest.json")).unwrap();
    // Without --resume the folder is refused.
    let e = optimize::run(&o, &opts(&cut, false), &mut Progress::new(ProgressMode::Quiet)).unwrap_err();
    assert!(e.to_string().contains("--resume"), "{e}");
    let b = run(&o, &cut, true);
    assert_eq!(a.all, b.all);
    assert_eq!(a.pareto, b.pareto);
    let again = std::fs::read_to_string(cut.join("candidates.jsonl")).unwrap();
    assert_eq!(again, text, "the resumed log is the uninterrupted one");
    // A resume by another spec (another seed) is refused before anything runs, and the
    // refusal names the key that differs, as a sweep's resume does.
    let mut other = v.clone();
    other["search"]["seed"] = json!(4);
    let e = optimize::run(
        &load(&other),
        &opts(&cut, true),
        &mut Progress::new(ProgressMode::Quiet),
    )
    .unwrap_err();
    let e = e.to_string();
    assert!(
        e.contains("another spec") && e.contains("differ in 1 key") && e.contains("search.seed: 3 → 4"),
        "{e}"
    );
}

#[test]
fn bad_specs_name_key_value_and_rule_before_anything_runs() {
    let base = relief_spec("bad", json!([{"output": "static_te_peak_to_peak_um"}]), 8, 2);
    let check = |edit: &dyn Fn(&mut Value), want: &[&str]| {
        let mut v = base.clone();
        edit(&mut v);
        let e = Optimization::from_json_str(&v.to_string(), Path::new(CONFIGS))
            .unwrap_err()
            .to_string();
        for w in want {
            assert!(e.contains(w), "`{w}` not in: {e}");
        }
    };
    // The config refuses an extent above half the path of contact.
    check(
        &|v| v["variables"][1]["max"] = json!(0.6),
        &["variables[1].max", "0.6", "[0, 0.5]"],
    );
    check(
        &|v| v["variables"][0]["min"] = json!(50),
        &["variables[0].min", "50", "below max = 40"],
    );
    check(
        &|v| v["variables"][0]["path"] = json!("gears.pinion.tip_relief.amplitude"),
        &["variables[0].path", "gears.pinion.tip_relief.amplitude"],
    );
    check(
        &|v| v["objectives"][0]["torque_n_m"] = json!(1000),
        &["objectives[0].torque_n_m", "1000", "[1540.0, 770.0]"],
    );
    check(
        &|v| v["objectives"][0]["output"] = json!("dynamic_coefficient_max"),
        &["operating_points.speeds_rad_s", "needs speeds"],
    );
    check(
        &|v| v["objectives"][0]["reduce"] = json!("quantile"),
        &["objectives[0].quantile", "[0, 1]"],
    );
    check(
        &|v| {
            let o = v["objectives"][0].clone();
            v["objectives"] = json!([o.clone(), o.clone(), o]);
        },
        &["objectives", "3 objectives", "one objective"],
    );
    check(
        &|v| v["constraints"] = json!([{"output": "static_te_rms_um"}]),
        &["constraints[0]", "at_most"],
    );
    check(
        &|v| v["search"]["population"] = json!(2),
        &["search.population", "2", "at least 4"],
    );
    check(
        &|v| v["operating_points"]["torques_n_m"] = json!([-5]),
        &["operating_points.torques_n_m[0]", "-5"],
    );
}

#[test]
fn cli_dry_run_plans_and_the_shipped_examples_parse() {
    let (code, out, err) = common::gearsweep(&[
        "optimize",
        &format!("{CONFIGS}/optimize/paper-spur-relief.json"),
        "--dry-run",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("22 dynamic cases per candidate"), "{err}");
    assert!(out.contains("gears.pinion.lead_crowning_um"), "{out}");
    let (code, _, err) = common::gearsweep(&[
        "optimize",
        &format!("{CONFIGS}/optimize/paper-spur-relief-static.json"),
        "--dry-run",
    ]);
    assert_eq!(code, 0, "{err}");
    let (code, schema, _) = common::gearsweep(&["schema", "--optimize-spec"]);
    assert_eq!(code, 0);
    assert!(schema.contains("static_te_peak_to_peak_um") && schema.contains("quantile"));
}

#[test]
fn min_mesh_force_lies_below_the_static_force_and_contact_lost_reads_it() {
    // Torque balance of the gear: the total mesh force oscillates about the static
    // normal force F = C_r / r_b2 (spur: along the line of action), so over the output
    // window its minimum (`min_mesh_force_n`) lies below F and its maximum
    // (`mesh_force_factor` · F) above. At the paper's 1540 N·m and 300 rad/s the teeth
    // stay in contact (min > 0): `contact_lost` is 0; it is 1 at 0 N and unknown (NaN)
    // for a case without result.
    use gearsweep::config::{builtin, BuiltinRig};
    use gearsweep::dynamics::{run_batch, CaseSpec, RunOptions};
    let mut c = builtin(BuiltinRig::PaperSpur);
    c.simulation.mesh_periods = 32;
    c.simulation.output_periods = 16;
    let spec = CaseSpec::new(&c, 300.0, 1540.0, c.shafts.bearing_spacing_mm);
    let r = run_batch(
        &[spec],
        &mut gearsweep::backend::CpuBackend::new(),
        &RunOptions::default(),
    )
    .remove(0)
    .0;
    let rb2 = 0.5 * 590.127e-3; // gear base radius (m): `gearsweep geometry`, 590.127 mm
    let f = 1540.0 / rb2;
    let (min, max) = (r.min_mesh_force_n, r.mesh_force_factor * f);
    eprintln!("F = {f:.1} N, window min {min:.1} N, max {max:.1} N");
    assert!(0.0 < min && min < f && f < max, "min {min} N, F {f} N, max {max} N");
    assert_eq!(gearsweep::optimize::evaluate::contact_lost(min), 0.0);
    assert_eq!(gearsweep::optimize::evaluate::contact_lost(0.0), 1.0);
    assert!(gearsweep::optimize::evaluate::contact_lost(f64::NAN).is_nan());
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["min_mesh_force_n"].as_f64(), Some(min));
}

#[test]
fn max_evaluations_counts_the_rounded_up_nsga2_population() {
    // Issue 27, item 6: NSGA-II rounds population 5 up to 6; with max_evaluations 11 the
    // check used 5 (0 + 5 ≤ 11, then 6 + 5 ≤ 11) and evaluated 12. A generation that
    // would pass the limit is not started: one generation of 6 (6 + 6 > 11).
    let mut v = analytic_spec(
        json!([{"name": "f1", "output": "static_te_peak_to_peak_um"}, {"name": "f2", "output": "static_te_rms_um"}]),
        json!([]),
        5,
        10,
    );
    v["search"]["max_evaluations"] = json!(11);
    let o = load(&v);
    let dir = tmp("max-evaluations");
    let mut ev = Analytic(|x| vec![(x[0] - 10.0).powi(2), (x[0] - 20.0).powi(2)]);
    let r = optimize::run_with(&o, &opts(&dir, false), &mut ev, &mut Progress::new(ProgressMode::Quiet)).unwrap();
    assert!(r.evaluations <= 11, "{} evaluated", r.evaluations);
    assert_eq!((r.evaluations, r.generations), (6, 1));
    assert_eq!(r.stopped_by, "max_evaluations (11)");
}
