//! `gearsweep optimize`: design optimisation on the batch engine (docs/optimize.md).
//! An optimisation spec (`spec.rs`) names design variables (tip relief, crowning,
//! bearing layout, any config key), operating points, one or two objectives built from
//! case outputs reduced over the operating points, and constraints. The search is the
//! shared core in `crate::search` (the one `gearsweep calibrate` uses): differential
//! evolution for one objective, NSGA-II for two, every generation evaluated as one
//! batch (`evaluate.rs`: candidates × operating points as one lockstep batch).
//!
//! Outputs in the result folder: `manifest.json`, `candidates.jsonl` (every candidate
//! with its objectives, constraints and status; resumable and kill-safe), `best.json`
//! (the config of the best feasible design; one objective) or `pareto.csv` +
//! `pareto.json` (two), `report.json`, `report.md` and the figures `convergence`,
//! `pareto` (two objectives) and `curve` (baseline against optimum).

pub mod error;
pub mod evaluate;
pub mod report;
pub mod spec;

pub use error::OptimizeError;

pub use evaluate::{Evaluator, Measured, RigEvaluator};
pub use spec::{Optimization, OptimizeSpec};

use crate::search::nsga2::pareto_front;
use crate::search::{
    CandidateLog, DeSettings, DifferentialEvolution, Evaluation, LoggedCandidate, Nsga2, Nsga2Settings, Optimizer,
};
use crate::sweep::progress::Progress;
use serde::{Deserialize, Serialize};
use serde_json::Value;
use spec::{measure_name, Limit};
use std::path::{Path, PathBuf};

/// Manifest of an optimisation folder.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct OptimizationManifest {
    /// "gearsweep".
    pub tool: String,
    /// What the folder holds: "optimization".
    pub kind: String,
    /// Crate version.
    pub version: String,
    /// Spec hash.
    pub spec_hash: String,
    /// The spec.
    pub spec: OptimizeSpec,
}

/// How to run an optimisation (result folder, resume, backend, figures).
pub type OptimizeOptions = crate::search::result_dir::SearchOptions;

/// One constraint's outcome for one candidate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConstraintOutcome {
    /// Name.
    pub name: String,
    /// The measured value (null when it could not be read).
    pub value: Option<f64>,
    /// Normalised violation (0 = met): (value − limit)/|limit| past the limit; +∞ when
    /// the value or the limit cannot be read (`null` in JSON).
    #[serde(with = "crate::result_dir::json_f64::inf")]
    pub violation: f64,
    /// Why it is broken, when it is.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// One evaluated candidate as the optimisation sees it (the `details` of its line in
/// `candidates.jsonl`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// Stage (`baseline` or `search`).
    pub stage: String,
    /// Generation.
    pub generation: usize,
    /// Index in the generation.
    pub index: usize,
    /// Variable values (choices: the chosen value).
    pub values: Vec<Value>,
    /// Objectives (null when not available).
    #[serde(with = "evaluate::nan_null")]
    pub objectives: Vec<f64>,
    /// Constraint outcomes.
    pub constraints: Vec<ConstraintOutcome>,
    /// `feasible`, `infeasible` (a constraint broken) or `failed` (no result).
    pub status: String,
    /// Why it is infeasible or failed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// What the evaluator returned.
    pub outcome: Measured,
    /// What the optimizer was told.
    pub evaluation: Evaluation,
}

impl Candidate {
    /// Feasible (evaluated, every constraint met).
    pub fn feasible(&self) -> bool {
        self.status == "feasible"
    }
}

/// The answer of an optimisation.
#[derive(Debug, Clone, Serialize)]
pub struct OptimizationResult {
    /// The base design, evaluated.
    pub baseline: Candidate,
    /// The best feasible candidate by the first objective (none feasible: None).
    pub best: Option<Candidate>,
    /// Two objectives: the feasible non-dominated candidates, by the first objective.
    pub pareto: Vec<Candidate>,
    /// Per generation: (generation, best feasible objective 1, best feasible
    /// objective 2 or NaN, Pareto points so far).
    pub convergence: Vec<(usize, f64, f64, usize)>,
    /// Candidates evaluated by the search (the baseline not counted), incl. those
    /// taken from the log on resume.
    pub evaluations: usize,
    /// Generations run.
    pub generations: usize,
    /// Why the search stopped.
    pub stopped_by: String,
    /// Dynamic cases run by this invocation.
    pub dynamic_cases_run: usize,
    /// Wall time of this invocation (s).
    pub wall_s: f64,
    /// Backend name.
    pub backend: String,
    /// Every candidate of the search, in order.
    #[serde(skip)]
    pub all: Vec<Candidate>,
}

/// Objective names.
pub fn objective_names(opt: &Optimization) -> Vec<String> {
    spec_objective_names(&opt.spec)
}

/// Objective names of a spec.
pub fn spec_objective_names(spec: &OptimizeSpec) -> Vec<String> {
    spec.objectives
        .iter()
        .map(|o| o.name.clone().unwrap_or_else(|| measure_name(&o.measure)))
        .collect()
}

/// Constraint names.
pub fn constraint_names(opt: &Optimization) -> Vec<String> {
    spec_constraint_names(&opt.spec)
}

/// Constraint names of a spec.
pub fn spec_constraint_names(spec: &OptimizeSpec) -> Vec<String> {
    spec.constraints
        .iter()
        .map(|c| c.name.clone().unwrap_or_else(|| measure_name(&c.measure)))
        .collect()
}

/// The baseline's variable values read from the base config (NaN where a value is not
/// a number; a choice: its index in `choices`, NaN if the base holds none of them).
pub fn baseline_values(opt: &Optimization) -> Vec<f64> {
    opt.spec
        .variables
        .iter()
        .map(|dv| {
            let v = dv.path.split('.').try_fold(&opt.base, |v, s| match v {
                Value::Object(m) => m.get(s),
                Value::Array(a) => s.parse::<usize>().ok().and_then(|j| a.get(j)),
                _ => None,
            });
            match (&dv.choices, v) {
                (Some(c), Some(v)) => c.iter().position(|x| x == v).map_or(f64::NAN, |j| j as f64),
                (None, Some(v)) => v.as_f64().unwrap_or(f64::NAN),
                _ => f64::NAN,
            }
        })
        .collect()
}

/// Resolves the limits (baseline measures → numbers) and scores one outcome.
fn judge(
    opt: &Optimization,
    baseline: Option<&[f64]>,
    stage: &str,
    generation: usize,
    index: usize,
    values: &[f64],
    outcome: Measured,
) -> Candidate {
    let n_obj = opt.spec.objectives.len();
    let names = constraint_names(opt);
    let mut constraints = Vec::new();
    for (k, c) in opt.spec.constraints.iter().enumerate() {
        let v = outcome.measures.get(n_obj + k).copied().unwrap_or(f64::NAN);
        let base = baseline.and_then(|b| b.get(n_obj + k).copied()).unwrap_or(v);
        let mut violation = 0.0;
        let mut reason = None;
        for (upper, l) in [(true, &c.at_most), (false, &c.at_least)] {
            let Some(l) = l else { continue };
            let (lim, what) = match l {
                Limit::Value(x) => (*x, format!("{x}")),
                Limit::Baseline(_) => (base, format!("{} (baseline)", fmt(base))),
            };
            if !v.is_finite() || !lim.is_finite() {
                violation = f64::INFINITY;
                reason = Some(format!("{}: not available", names[k]));
                continue;
            }
            let over = if upper { v - lim } else { lim - v };
            if over > 0.0 {
                violation += over / lim.abs().max(1e-12);
                reason = Some(format!(
                    "{} = {} {} {what}",
                    names[k],
                    fmt(v),
                    if upper { ">" } else { "<" }
                ));
            }
        }
        constraints.push(ConstraintOutcome {
            name: names[k].clone(),
            value: v.is_finite().then_some(v),
            violation,
            reason,
        });
    }
    let objectives: Vec<f64> = outcome.measures.iter().take(n_obj).copied().collect();
    let (status, reason, evaluation) = if let Some(f) = &outcome.failure {
        ("failed", Some(f.clone()), Evaluation::failed())
    } else if let Some(j) = objectives.iter().position(|x| !x.is_finite()) {
        let why = outcome.null_reason.as_ref().map_or(String::new(), |r| format!(": {r}"));
        (
            "failed",
            Some(format!("objective {} could not be read{why}", objective_names(opt)[j])),
            Evaluation::failed(),
        )
    } else {
        let violation: f64 = constraints.iter().map(|c| c.violation).sum();
        let reasons: Vec<String> = constraints.iter().filter_map(|c| c.reason.clone()).collect();
        (
            if violation > 0.0 { "infeasible" } else { "feasible" },
            (!reasons.is_empty()).then(|| reasons.join("; ")),
            Evaluation {
                objectives: objectives.clone(),
                violation,
            },
        )
    };
    Candidate {
        stage: stage.into(),
        generation,
        index,
        values: values.iter().enumerate().map(|(i, &x)| opt.value_of(i, x)).collect(),
        objectives,
        constraints,
        status: status.into(),
        reason,
        outcome,
        evaluation,
    }
}

fn fmt(x: f64) -> String {
    format!("{}", crate::sweep::cases::round_sig(x))
}

/// Evaluates one generation, taking candidates already in the log from it, and logs
/// the new ones (one fsynced append per generation).
#[allow(clippy::too_many_arguments)]
fn generation(
    opt: &Optimization,
    log: &mut CandidateLog,
    evaluator: &mut dyn Evaluator,
    baseline: Option<&[f64]>,
    stage: &str,
    g: usize,
    units: &[Vec<f64>],
    values: &[Vec<f64>],
    configs: Vec<Result<Value, String>>,
) -> Result<Vec<Candidate>, OptimizeError> {
    let mut out: Vec<Option<Candidate>> = vec![None; units.len()];
    let mut todo = Vec::new();
    for (i, u) in units.iter().enumerate() {
        out[i] = log
            .lookup(stage, g, i, u)
            .and_then(|c| serde_json::from_value::<Candidate>(c.details.clone()).ok());
        if out[i].is_none() {
            todo.push(i);
        }
    }
    if !todo.is_empty() {
        let cfgs: Vec<Result<Value, String>> = todo.iter().map(|&i| configs[i].clone()).collect();
        let vals: Vec<Vec<f64>> = todo.iter().map(|&i| values[i].clone()).collect();
        let outcomes = evaluator.evaluate(opt, &cfgs, &vals);
        let mut logged = Vec::new();
        for (&i, o) in todo.iter().zip(outcomes) {
            let c = judge(opt, baseline, stage, g, i, &values[i], o);
            logged.push(LoggedCandidate {
                stage: stage.into(),
                generation: g,
                index: i,
                unit: units[i].clone(),
                evaluation: c.evaluation.clone(),
                details: serde_json::to_value(&c).expect("candidates serialise"),
            });
            out[i] = Some(c);
        }
        log.append(&logged)?;
    }
    Ok(out.into_iter().map(|c| c.expect("every candidate evaluated")).collect())
}

/// Runs an optimisation on the rig (see the module doc).
pub fn run(
    opt: &Optimization,
    opts: &OptimizeOptions,
    progress: &mut Progress,
) -> Result<OptimizationResult, OptimizeError> {
    let faults = crate::sweep::faults::Faults::from_env();
    let backend = match (opts.backend, faults.lossy_backend()) {
        (crate::backend::BackendChoice::Gpu | crate::backend::BackendChoice::Auto, Some(b)) => b,
        _ => crate::sweep::make_backend_for_rig_logged(opts.backend, &opt.base_config)?,
    };
    let mut ev = RigEvaluator::new(backend);
    run_with(opt, opts, &mut ev, progress)
}

/// Runs an optimisation with any evaluator (the rig's, or an analytic one in tests).
pub fn run_with(
    opt: &Optimization,
    opts: &OptimizeOptions,
    evaluator: &mut dyn Evaluator,
    progress: &mut Progress,
) -> Result<OptimizationResult, OptimizeError> {
    let t0 = std::time::Instant::now();
    let dir = &opts.dir;
    let manifest = OptimizationManifest {
        tool: "gearsweep".into(),
        kind: "optimization".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        spec_hash: opt.hash.clone(),
        spec: opt.spec.clone(),
    };
    let _lock = crate::search::result_dir::open(dir, "an optimisation", opts.resume, &manifest)?;
    let mut log = CandidateLog::open(&dir.join("candidates.jsonl"), opts.resume)?;
    let s = &opt.spec.search;
    let dim = opt.space.dim();
    let n_obj = opt.spec.objectives.len();
    let cases0 = evaluator.cases_run();
    let baseline = baseline_candidate(opt, &mut log, evaluator)?;
    let bmeasures = baseline.outcome.measures.clone();
    let mut optimizer = optimizer_for(dim, n_obj, s);
    // NSGA-II rounds the population up to an even number: plan and stop on the
    // generation it evaluates, not the spec's number.
    let per_gen = optimizer.generation_size();
    let planned = match s.max_evaluations {
        Some(m) => m.min(s.generations * per_gen),
        None => s.generations * per_gen,
    };
    progress.set_words("optimize", "candidates");
    progress.start(planned, 0);
    let mut all: Vec<Candidate> = Vec::new();
    let mut convergence = Vec::new();
    let mut stopped_by = format!("generations ({})", s.generations);
    let mut stagnant = 0usize;
    let mut last_best = f64::NAN;
    let mut last_front: Vec<Vec<f64>> = Vec::new();
    let mut failed = 0;
    for g in 0..s.generations {
        if let Some(m) = s.max_evaluations {
            if all.len() + per_gen > m {
                stopped_by = format!("max_evaluations ({m})");
                break;
            }
        }
        let units = optimizer.ask();
        let values: Vec<Vec<f64>> = units.iter().map(|u| opt.space.decode(u)).collect();
        let configs = values
            .iter()
            .map(|x| opt.candidate_value(x).map_err(|e| format!("invalid design: {e}")))
            .collect();
        let gen = generation(
            opt,
            &mut log,
            evaluator,
            Some(&bmeasures),
            "search",
            g,
            &units,
            &values,
            configs,
        )?;
        optimizer.tell(gen.iter().map(|c| c.evaluation.clone()).collect());
        failed += gen.iter().filter(|c| c.status == "failed").count();
        all.extend(gen);
        // Convergence: best feasible objectives so far, the front so far.
        let evals: Vec<Evaluation> = all.iter().map(|c| c.evaluation.clone()).collect();
        let front = pareto_front(&evals);
        let best_k = |k: usize| {
            all.iter()
                .filter(|c| c.feasible())
                .map(|c| c.objectives[k])
                .fold(f64::NAN, f64::min)
        };
        let (b1, b2) = (best_k(0), if n_obj > 1 { best_k(1) } else { f64::NAN });
        convergence.push((g, b1, b2, if n_obj > 1 { front.len() } else { 0 }));
        progress.set_note(if n_obj == 1 {
            format!("best {} = {}", objective_names(opt)[0], fmt(b1))
        } else {
            format!("{} Pareto points; best {} / {}", front.len(), fmt(b1), fmt(b2))
        });
        progress.update(all.len(), failed);
        // Stagnation.
        let improved = if n_obj == 1 {
            progress_of_best(&mut last_best, b1, s.stagnation_tolerance)
        } else {
            let f: Vec<Vec<f64>> = front.iter().map(|&i| all[i].objectives.clone()).collect();
            let changed = f != last_front;
            last_front = f;
            changed
        };
        stagnant = if improved { 0 } else { stagnant + 1 };
        if let Some(n) = s.stagnation_generations {
            if stagnant >= n {
                stopped_by = format!("stagnation ({n} generations without improvement)");
                break;
            }
        }
        if let Some(w) = s.max_wall_s {
            if t0.elapsed().as_secs_f64() >= w && g + 1 < s.generations {
                stopped_by = format!("max_wall_s ({w} s)");
                break;
            }
        }
    }
    progress.finish(all.len(), failed);
    let best = crate::search::best_by(all.iter().filter(|c| c.feasible()), |c| &c.evaluation).cloned();
    let mut pareto: Vec<Candidate> = if n_obj > 1 {
        let evals: Vec<Evaluation> = all.iter().map(|c| c.evaluation.clone()).collect();
        pareto_front(&evals).into_iter().map(|i| all[i].clone()).collect()
    } else {
        Vec::new()
    };
    pareto.sort_by(|a, b| a.objectives[0].total_cmp(&b.objectives[0]));
    let result = OptimizationResult {
        baseline,
        best,
        pareto,
        generations: convergence.len(),
        convergence,
        evaluations: all.len(),
        stopped_by,
        dynamic_cases_run: evaluator.cases_run() - cases0,
        wall_s: t0.elapsed().as_secs_f64(),
        backend: evaluator.backend_name(),
        all,
    };
    report::write_all(opt, &result, dir, opts.figures)?;
    Ok(result)
}

/// Evaluates the baseline, the base config itself, as the log's first candidate.
fn baseline_candidate(
    opt: &Optimization,
    log: &mut CandidateLog,
    evaluator: &mut dyn Evaluator,
) -> Result<Candidate, OptimizeError> {
    let bvals = baseline_values(opt);
    let bunit: Vec<f64> = opt
        .space
        .encode(&bvals)
        .into_iter()
        .map(|u| if u.is_finite() { u } else { -1.0 })
        .collect();
    Ok(generation(
        opt,
        log,
        evaluator,
        None,
        "baseline",
        0,
        std::slice::from_ref(&bunit),
        std::slice::from_ref(&bvals),
        vec![Ok(opt.base.clone())],
    )?
    .remove(0))
}

/// The optimizer for `n_obj` objectives over `dim` coordinates: differential evolution
/// for one, NSGA-II for more, with the spec's population and seed.
fn optimizer_for(dim: usize, n_obj: usize, s: &spec::SearchSettings) -> Box<dyn Optimizer> {
    if n_obj == 1 {
        Box::new(DifferentialEvolution::new(
            dim,
            DeSettings {
                population: s.population,
                seed: s.seed,
                ..Default::default()
            },
        ))
    } else {
        Box::new(Nsga2::new(
            dim,
            Nsga2Settings {
                population: s.population,
                seed: s.seed,
                ..Default::default()
            },
        ))
    }
}

/// Whether the best objective `b1` improves on `last_best` by more than `tolerance`
/// relative; `last_best` takes `b1` when it does (or when none was finite yet).
fn progress_of_best(last_best: &mut f64, b1: f64, tolerance: f64) -> bool {
    let better =
        b1.is_finite() && (!last_best.is_finite() || *last_best - b1 > tolerance * last_best.abs().max(1e-300));
    if better || !last_best.is_finite() {
        *last_best = b1;
    }
    better
}

/// The result folder's default: `gearsweep-out/optimize/NAME`.
pub fn default_dir(opt: &Optimization) -> PathBuf {
    Path::new("gearsweep-out").join("optimize").join(&opt.spec.name)
}

/// The config of a candidate for `best.json` / `pareto.json`: the base as given
/// (without the spec's `set`, which are run settings) with the candidate's values.
pub fn design_config(opt: &Optimization, c: &Candidate) -> Result<Value, OptimizeError> {
    let base_cfg = crate::sweep::spec::resolve_base(&opt.spec.base, &opt.dir)?;
    let mut v = serde_json::to_value(&base_cfg).expect("configs serialise");
    for (i, (dv, val)) in opt.spec.variables.iter().zip(&c.values).enumerate() {
        for p in std::iter::once(&dv.path).chain(&dv.also) {
            spec::apply_value(&mut v, &format!("variables[{i}].path"), p, val)?;
        }
    }
    Ok(v)
}
