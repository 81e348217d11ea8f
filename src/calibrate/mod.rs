//! `gearsweep calibrate`: identifying a rig's unknowns from measurements (model
//! updating). A calibration spec (`spec.rs`, docs/calibration.md) names the parameters
//! with bounds and the measured targets on their operating points; the search
//! (`crate::search`, differential evolution) runs a cheap modal pre-stage (tooth
//! critical speeds from the linearised rig) and then a dynamic stage in which every
//! generation is one batch of the lockstep engine; the answer gets a local
//! identifiability analysis (finite-difference Jacobian of the residuals).
//!
//! Outputs in the result folder: `manifest.json`, `candidates.jsonl` (every evaluated
//! candidate, resumable), `calibrated.json`, `report.json`, `report.md`,
//! `convergence.png/svg` and `runups.png/svg` (simulated run-ups of the answer with
//! the measured targets).

pub mod error;
pub mod evaluate;
pub mod report;
pub mod spec;

pub use error::CalibrateError;

pub use spec::{Calibration, CalibrationSpec};

use crate::search::{CandidateLog, DifferentialEvolution, Evaluation, LoggedCandidate, Optimizer};
use crate::sweep::progress::Progress;
use evaluate::{dynamic_generation, dynamic_outcome, modal_generation, RunUp, TargetOutcome};
use serde::{Deserialize, Serialize};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Identifiability threshold: a parameter whose move across its whole range changes the
/// weighted residual vector by less than this (in tolerances) is not identifiable
/// from the targets.
pub const IDENTIFIABLE_SENSITIVITY: f64 = 0.5;

/// Manifest of a calibration folder.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CalibrationManifest {
    /// "gearsweep".
    pub tool: String,
    /// Crate version.
    pub version: String,
    /// Spec hash.
    pub spec_hash: String,
    /// The spec.
    pub spec: CalibrationSpec,
}

/// How to run a calibration (result folder, resume, backend, figures).
pub type CalibrateOptions = crate::search::result_dir::SearchOptions;

/// One evaluated candidate as the calibration sees it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Candidate {
    /// Unit-cube point.
    pub unit: Vec<f64>,
    /// Parameter values.
    pub values: Vec<f64>,
    /// Weighted mean square residual (+∞ for a failed candidate; `null` in JSON).
    #[serde(with = "crate::result_dir::json_f64::inf")]
    pub misfit: f64,
    /// Per-target outcomes.
    pub targets: Vec<TargetOutcome>,
    /// Failure, if any.
    pub failure: Option<String>,
    /// Run-ups (dynamic candidates only; logged for the answer alone, the last point
    /// of the Jacobian stage, so that a resume has its figures without running it).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub runs: Vec<RunUp>,
}

/// The answer of a calibration.
#[derive(Debug, Clone, Serialize)]
pub struct CalibrationResult {
    /// The best candidate.
    pub best: Candidate,
    /// Best misfit after every generation: (stage, generation, misfit).
    pub convergence: Vec<(String, usize, f64)>,
    /// Identifiability per parameter.
    pub identifiability: Vec<report::Identifiability>,
    /// Candidates evaluated (incl. those taken from the log).
    pub evaluated: usize,
    /// Dynamic cases run now.
    pub dynamic_cases_run: usize,
    /// Wall time (s).
    pub wall_s: f64,
    /// Backend name.
    pub backend: String,
}

fn misfit_of(cal: &Calibration, outcomes: &[TargetOutcome], modal_only: bool) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    let mut k = 0;
    for t in &cal.spec.targets {
        let used = if modal_only { t.target.modal_surrogate() } else { true };
        if !used {
            continue;
        }
        if let Some(o) = outcomes.get(k) {
            for r in &o.residuals {
                num += t.weight * r * r;
                den += t.weight;
            }
        }
        k += 1;
    }
    if den > 0.0 {
        num / den
    } else {
        0.0
    }
}

/// Scores candidates of one stage: modal (surrogates of the targets that have one) or
/// dynamic (every target; the modal-only `modal_frequency_hz` targets still modally).
fn score(
    cal: &Calibration,
    units: &[Vec<f64>],
    dynamic: bool,
    backend: &mut Box<dyn Backend>,
    backend_name: &mut String,
) -> (Vec<Candidate>, usize) {
    let values: Vec<Vec<f64>> = units.iter().map(|u| cal.space.decode(u)).collect();
    let modal = modal_generation(cal, &values, dynamic);
    let mut cases = 0;
    let runs = if dynamic {
        let r = dynamic_generation(cal, &values, backend, backend_name);
        cases = r
            .iter()
            .filter_map(|x| x.as_ref().ok())
            .map(|v| v.iter().map(|u| u.speeds_rad_s.len()).sum::<usize>())
            .sum();
        r
    } else {
        vec![Ok(Vec::new()); units.len()]
    };
    let out = units
        .iter()
        .zip(values)
        .zip(modal.into_iter().zip(runs))
        .map(|((u, x), (m, r))| match (m, r) {
            (Ok(m), Ok(runs)) => {
                let outcomes: Vec<TargetOutcome> = if dynamic {
                    let mut mi = m.into_iter();
                    (0..cal.spec.targets.len())
                        .map(|ti| {
                            if cal.spec.targets[ti].target.dynamic() {
                                dynamic_outcome(cal, ti, &runs)
                            } else {
                                mi.next().expect("one modal outcome per modal target")
                            }
                        })
                        .collect()
                } else {
                    m
                };
                Candidate {
                    unit: u.clone(),
                    values: x,
                    misfit: misfit_of(cal, &outcomes, !dynamic),
                    targets: outcomes,
                    failure: None,
                    runs,
                }
            }
            (Err(e), _) | (_, Err(e)) => Candidate {
                unit: u.clone(),
                values: x,
                misfit: f64::INFINITY,
                targets: Vec::new(),
                failure: Some(e),
                runs: Vec::new(),
            },
        })
        .collect();
    (out, cases)
}

use crate::backend::Backend;

/// What one generation's evaluation did now (the rest came from the log).
#[derive(Debug, Default, Clone, Copy)]
struct Ran {
    /// Candidates evaluated now.
    candidates: usize,
    /// Of them, failed (no misfit).
    failed: usize,
    /// Dynamic cases run now.
    cases: usize,
}

/// Evaluates one generation (from the log where it is there already), logs it. With
/// `answer_runs` the last point is the answer, whose run-ups (for the figures and
/// report.json) are logged with it: a logged answer without them is run again.
#[allow(clippy::too_many_arguments)]
fn generation(
    cal: &Calibration,
    log: &mut CandidateLog,
    stage: &str,
    g: usize,
    units: &[Vec<f64>],
    dynamic: bool,
    backend: &mut Box<dyn Backend>,
    backend_name: &mut String,
    answer_runs: bool,
) -> Result<(Vec<Candidate>, Ran), CalibrateError> {
    let mut out: Vec<Option<Candidate>> = vec![None; units.len()];
    let mut todo = Vec::new();
    for (i, u) in units.iter().enumerate() {
        let keeps_runs = answer_runs && i + 1 == units.len();
        out[i] = log
            .lookup(stage, g, i, u)
            .and_then(|c| serde_json::from_value::<Candidate>(c.details.clone()).ok())
            .filter(|s| !keeps_runs || !s.runs.is_empty());
        if out[i].is_none() {
            todo.push(i);
        }
    }
    let mut ran = Ran::default();
    if !todo.is_empty() {
        let pts: Vec<Vec<f64>> = todo.iter().map(|&i| units[i].clone()).collect();
        let (scored, n) = score(cal, &pts, dynamic, backend, backend_name);
        ran = Ran {
            candidates: todo.len(),
            failed: scored.iter().filter(|s| s.failure.is_some()).count(),
            cases: n,
        };
        let mut logged = Vec::new();
        for (&i, mut s) in todo.iter().zip(scored) {
            if !(answer_runs && i + 1 == units.len()) {
                s.runs.clear();
            }
            logged.push(LoggedCandidate {
                stage: stage.into(),
                generation: g,
                index: i,
                unit: units[i].clone(),
                evaluation: evaluation_of(&s),
                details: serde_json::to_value(&s).expect("scores serialise"),
            });
            out[i] = Some(s);
        }
        log.append(&logged)?;
    }
    Ok((
        out.into_iter().map(|s| s.expect("every candidate scored")).collect(),
        ran,
    ))
}

fn evaluation_of(s: &Candidate) -> Evaluation {
    if s.misfit.is_finite() {
        Evaluation::single(s.misfit)
    } else {
        Evaluation::failed()
    }
}

/// Runs a calibration into `opts.dir` (see the module doc).
pub fn run(
    cal: &Calibration,
    opts: &CalibrateOptions,
    progress: &mut Progress,
) -> Result<CalibrationResult, CalibrateError> {
    let t0 = std::time::Instant::now();
    let dir = &opts.dir;
    let manifest = CalibrationManifest {
        tool: "gearsweep".into(),
        version: env!("CARGO_PKG_VERSION").into(),
        spec_hash: cal.hash.clone(),
        spec: cal.spec.clone(),
    };
    if let Some(w) = evaluate::window_forecast(cal) {
        progress.warn(&w);
    }
    let _lock = crate::search::result_dir::open(dir, "a calibration", opts.resume, &manifest)?;
    let mut log = CandidateLog::open(&dir.join("candidates.jsonl"), opts.resume)?;
    let faults = crate::sweep::faults::Faults::from_env();
    let mut backend = match (opts.backend, faults.lossy_backend()) {
        (crate::backend::BackendChoice::Gpu | crate::backend::BackendChoice::Auto, Some(b)) => b,
        _ => crate::sweep::make_backend_for_rig_logged(opts.backend, &cal.base_config)?,
    };
    let mut backend_name = backend.name();
    let s = &cal.spec.search;
    let dim = cal.space.dim();
    let any_dynamic = cal.spec.targets.iter().any(|t| t.target.dynamic());
    let any_modal = cal.spec.targets.iter().any(|t| t.target.modal_surrogate());
    let modal_gens = if any_modal { s.modal.generations } else { 0 };
    let dyn_gens = if any_dynamic { s.dynamic.generations + 1 } else { 0 };
    let total = planned_candidates(s, dim, modal_gens, dyn_gens, any_dynamic);
    let logged = log.len().min(total);
    progress.set_words("calibrate", "candidates");
    progress.start(total - logged, logged);
    let mut now = Ran::default();
    let mut tally = |ran: Ran, progress: &mut Progress| {
        now.candidates += ran.candidates;
        now.failed += ran.failed;
        now.cases += ran.cases;
        progress.update(now.candidates, now.failed);
        now
    };
    let mut convergence = Vec::new();
    let mut evaluated = 0;
    let mut best: Option<Candidate> = None;
    let keep_best = |b: &mut Option<Candidate>, sc: &[Candidate]| {
        for x in sc {
            if b.as_ref().is_none_or(|y| x.misfit < y.misfit) {
                *b = Some(x.clone());
            }
        }
    };
    // Modal pre-stage.
    let mut ranked: Vec<Vec<f64>> = Vec::new();
    if modal_gens > 0 {
        let mut de = DifferentialEvolution::new(dim, s.de(s.modal));
        for g in 0..=modal_gens {
            let pts = de.ask();
            let (sc, ran) = generation(
                cal,
                &mut log,
                "modal",
                g,
                &pts,
                false,
                &mut backend,
                &mut backend_name,
                false,
            )?;
            evaluated += sc.len();
            de.tell(sc.iter().map(evaluation_of).collect());
            if !any_dynamic {
                keep_best(&mut best, &sc);
            }
            tally(ran, progress);
            convergence.push(("modal".into(), g, de.best().map_or(f64::NAN, |b| b.1.objectives[0])));
        }
        let (members, scores) = de.population();
        let mut idx: Vec<usize> = (0..members.len()).collect();
        idx.sort_by(|&a, &b| scores[a].objectives[0].total_cmp(&scores[b].objectives[0]));
        ranked = idx.into_iter().map(|i| members[i].clone()).collect();
    }
    // Dynamic stage.
    if any_dynamic {
        let mut de = dynamic_start(dim, s, ranked);
        for g in 0..dyn_gens {
            let pts = de.ask();
            let (sc, ran) = generation(
                cal,
                &mut log,
                "dynamic",
                g,
                &pts,
                true,
                &mut backend,
                &mut backend_name,
                false,
            )?;
            evaluated += sc.len();
            de.tell(sc.iter().map(evaluation_of).collect());
            keep_best(&mut best, &sc);
            tally(ran, progress);
            evaluate::never_read(cal, &sc).map_err(|e| e.in_spec(crate::sweep::SpecKind::Calibration))?;
            report_nulls(&sc, "dynamic", g, progress);
            convergence.push(("dynamic".into(), g, de.best().map_or(f64::NAN, |b| b.1.objectives[0])));
        }
    }
    let mut best = best.ok_or_else(|| CalibrateError::NothingEvaluated {
        dir: dir.display().to_string(),
    })?;
    // The answer's run-ups (for the figures) and the identifiability Jacobian: one batch.
    let h = s.jacobian_step;
    let pts = jacobian_points(&best.unit, h, any_dynamic);
    let (sc, ran) = generation(
        cal,
        &mut log,
        "jacobian",
        0,
        &pts,
        any_dynamic,
        &mut backend,
        &mut backend_name,
        any_dynamic,
    )?;
    evaluated += sc.len();
    let now = tally(ran, progress);
    if any_dynamic {
        best.runs = sc.last().map(|x| x.runs.clone()).unwrap_or_default();
    }
    progress.finish(now.candidates, now.failed);
    let identifiability = report::identifiability(cal, &best, &sc[..2 * dim], h);
    let result = CalibrationResult {
        best,
        convergence,
        identifiability,
        evaluated,
        dynamic_cases_run: now.cases,
        wall_s: t0.elapsed().as_secs_f64(),
        backend: backend_name,
    };
    report::write(cal, &result, dir, opts.figures)?;
    Ok(result)
}

/// Every candidate of the three stages, the answer's rerun for its run-ups included:
/// the modal generations (and the initial population), the dynamic ones, the
/// Jacobian's two points per coordinate.
fn planned_candidates(
    s: &spec::SearchSettings,
    dim: usize,
    modal_gens: usize,
    dyn_gens: usize,
    any_dynamic: bool,
) -> usize {
    (if modal_gens > 0 {
        (modal_gens + 1) * s.modal.population
    } else {
        0
    }) + dyn_gens * s.dynamic.population
        + 2 * dim
        + usize::from(any_dynamic)
}

/// The dynamic stage's evolution: the modal stage's best members (`ranked`, best
/// first), filled up to the population with the Latin hypercube of a fresh start.
fn dynamic_start(dim: usize, s: &spec::SearchSettings, ranked: Vec<Vec<f64>>) -> DifferentialEvolution {
    let n = s.dynamic.population;
    let mut init: Vec<Vec<f64>> = ranked.into_iter().take(n).collect();
    let mut filler = DifferentialEvolution::new(
        dim,
        crate::search::DeSettings {
            population: n,
            ..s.de(s.dynamic)
        },
    );
    let lhs = filler.ask();
    init.extend(lhs.into_iter().take(n.saturating_sub(init.len())));
    DifferentialEvolution::with_initial(dim, s.de(s.dynamic), init)
}

/// The identifiability Jacobian's points about `best` (unit coordinates, ± `h` per
/// coordinate, clamped to [0, 1]), and `best` itself last when its run-ups are wanted.
fn jacobian_points(best: &[f64], h: f64, rerun_best: bool) -> Vec<Vec<f64>> {
    let mut pts = Vec::new();
    for j in 0..best.len() {
        for sign in [1.0, -1.0] {
            let mut u = best.to_vec();
            u[j] = (u[j] + sign * h).clamp(0.0, 1.0);
            pts.push(u);
        }
    }
    if rerun_best {
        pts.push(best.to_vec());
    }
    pts
}

/// Says on stderr (and in the progress note) why targets of a generation came out
/// null, once per reason: the engine's words, so that a calibration never fits on
/// unread targets without a word.
fn report_nulls(sc: &[Candidate], stage: &str, g: usize, progress: &mut Progress) {
    let mut reasons: Vec<(&str, &str, usize)> = Vec::new();
    for t in sc.iter().flat_map(|s| &s.targets) {
        if let Some(r) = &t.reason {
            match reasons.iter_mut().find(|(n, x, _)| *n == t.target && *x == r) {
                Some(e) => e.2 += 1,
                None => reasons.push((&t.target, r, 1)),
            }
        }
    }
    for (target, reason, n) in &reasons {
        progress.warn(&format!(
            "warning: {stage} generation {g}: target {target} simulated null for {n} of {} candidates: {reason}",
            sc.len()
        ));
    }
    if let Some((target, _, n)) = reasons.first() {
        progress.set_note(format!("{target} null for {n}"));
    }
}

/// The calibrated config: the base (without the spec's `set`, which are run settings)
/// with the identified values and a `calibration` provenance block.
pub fn calibrated_config(cal: &Calibration, r: &CalibrationResult, spec_name: &str) -> Result<Value, CalibrateError> {
    let base_cfg = crate::sweep::spec::resolve_base(&cal.spec.base, &cal.dir)?;
    let mut v = serde_json::to_value(&base_cfg).expect("configs serialise");
    for ((path, _), &x) in cal.space.variables.iter().zip(&r.best.values) {
        crate::sweep::cases::apply_number(&mut v, "parameters", path, crate::sweep::cases::round_sig(x))?;
    }
    let params: Vec<Value> = cal
        .spec
        .parameters
        .iter()
        .zip(&r.best.values)
        .zip(&r.identifiability)
        .map(|((p, &x), id)| {
            json!({"path": p.path, "value": crate::sweep::cases::round_sig(x), "min": p.min, "max": p.max,
                   "scale": p.scale, "identifiable": id.identifiable})
        })
        .collect();
    let targets: Vec<Value> = cal
        .spec
        .targets
        .iter()
        .zip(&r.best.targets)
        .map(|(t, o)| json!({"target": t.target.name(), "at": t.at, "measured": t.value.map(Value::from).unwrap_or(json!(t.values)),
                             "simulated": o.simulated.iter().map(|&x| crate::sweep::cases::number(x)).collect::<Vec<_>>(),
                             "residuals": o.residuals.iter().map(|&x| crate::sweep::cases::number(x)).collect::<Vec<_>>()}))
        .collect();
    if let Value::Object(m) = &mut v {
        m.insert(
            "calibration".into(),
            json!({
                "note": "calibrated values: identified by `gearsweep calibrate` within bounds declared before the fit",
                "spec": spec_name,
                "spec_hash": cal.hash,
                "fitted_on": cal.spec.description,
                "parameters": params,
                "misfit_weighted_mean_square": crate::sweep::cases::number(r.best.misfit),
                "targets": targets,
            }),
        );
    }
    Ok(v)
}

/// The result folder's default: `gearsweep-out/calibrate/NAME`.
pub fn default_dir(cal: &Calibration) -> PathBuf {
    Path::new("gearsweep-out").join("calibrate").join(&cal.spec.name)
}
