//! `gearsweep._native`: the Rust library behind the Python package. Every function
//! takes and returns JSON text (the CLI's JSON, the same serialiser) or plain lists;
//! the Python layer (`gearsweep/__init__.py`) turns them into `Rig`, result objects,
//! NumPy arrays and pandas DataFrames. No physics here: each function calls the
//! library as the matching CLI command does. The GIL is released while cases run.

use gearsweep::bearing::report::{solve_bearing, BearingQuery};
use gearsweep::config::{self, BuiltinRig, ConfigError, RigConfig};
use gearsweep::dynamics::{run_batch, run_case, CaseSpec, HistoryRow, RunOptions};
use gearsweep::gear::{geometry_report, quasi_static_analysis};
use gearsweep::interop::{read_config as read_config_file, ReadConfigError};
use gearsweep::shaft::rig_modes::rig_modes;
use gearsweep::sweep::cases::{apply_number, config_from_value, speed_range};
use gearsweep::sweep::export::{results_table, speed_sweep_table, Cell, Table};
use gearsweep::sweep::progress::{Progress, ProgressMode};
use gearsweep::sweep::runner::default_batch_size;
use gearsweep::sweep::spec::DEFAULT_CONFIRM_ABOVE;
use gearsweep::sweep::{make_backend, BackendChoice, Shard, Sweep, SweepError, SweepRunner};
use pyo3::prelude::*;
use pyo3::types::PyList;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// `gearsweep._errors.<name>(message, *args)` as a Python exception.
fn py_error(py: Python<'_>, name: &str, args: (String, Option<String>, Option<String>, Option<String>)) -> PyErr {
    let made = py
        .import("gearsweep._errors")
        .and_then(|m| m.getattr(name))
        .and_then(|cls| cls.call1(args));
    match made {
        Ok(e) => PyErr::from_value(e),
        Err(e) => e,
    }
}

/// Any other failure of the library, as `gearsweep.GearsweepError`.
fn other_error(e: impl std::fmt::Display) -> PyErr {
    Python::attach(|py| py_error(py, "GearsweepError", (error_chain(&e), None, None, None)))
}

fn error_chain(e: &impl std::fmt::Display) -> String {
    e.to_string()
}

/// A config error as `gearsweep.ConfigError(message, key, value, rule)`.
fn config_error(e: &ConfigError) -> PyErr {
    let (key, value, rule) = match e {
        ConfigError::Invalid { key, value, rule } => (key.clone(), Some(value.clone()), rule.clone()),
        ConfigError::Parse { key, message } => (key.clone(), None, message.clone()),
        ConfigError::Io { path, source } => (String::new(), Some(path.clone()), source.to_string()),
        ConfigError::Syntax {
            path,
            line,
            column,
            message,
        } => (String::new(), Some(format!("{path}:{line}:{column}")), message.clone()),
    };
    Python::attach(|py| py_error(py, "ConfigError", (e.to_string(), Some(key), value, Some(rule))))
}

/// A sweep error: spec and case-config problems as `ConfigError`, the rest as `GearsweepError`.
fn sweep_error(e: &SweepError) -> PyErr {
    let (key, value, rule) = match e {
        SweepError::Invalid { key, value, rule, .. } => (key.clone(), Some(value.clone()), rule.clone()),
        SweepError::Parse { key, message, .. } => (key.clone(), None, message.clone()),
        SweepError::Path { key, path, problem, .. } => (key.clone(), Some(path.clone()), problem.clone()),
        SweepError::Config { source, .. } | SweepError::Base { source, .. } => return config_error(source),
        _ => return other_error(e),
    };
    Python::attach(|py| py_error(py, "ConfigError", (e.to_string(), Some(key), value, Some(rule))))
}

/// A calibration's error: its spec and runs as [`sweep_error`] says them, the rest as `GearsweepError`.
fn calibrate_error(e: &gearsweep::calibrate::CalibrateError) -> PyErr {
    match e {
        gearsweep::calibrate::CalibrateError::Sweep(s) => sweep_error(s),
        other => other_error(other),
    }
}

/// An optimisation's error: its spec and runs as [`sweep_error`] says them, the rest as `GearsweepError`.
fn optimize_error(e: &gearsweep::optimize::OptimizeError) -> PyErr {
    match e {
        gearsweep::optimize::OptimizeError::Sweep(s) => sweep_error(s),
        other => other_error(other),
    }
}

/// The library's error enum: config problems as `ConfigError`, the rest as `GearsweepError`.
fn lib_error(e: &gearsweep::Error) -> PyErr {
    match e {
        gearsweep::Error::Config(c) => config_error(c),
        other => other_error(other),
    }
}

fn to_json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(other_error)
}

fn parse_config(text: &str) -> PyResult<RigConfig> {
    config::from_json_str(text).map_err(|e| config_error(&e))
}

/// A built-in rig's JSON: `paper_spur` or `paper_helical`.
#[pyfunction]
fn builtin_config(name: &str) -> PyResult<String> {
    let rig = match name {
        "paper_spur" => BuiltinRig::PaperSpur,
        "paper_helical" => BuiltinRig::PaperHelical,
        other => {
            return Err(config_error(&ConfigError::invalid(
                "builtin",
                other,
                "use paper_spur or paper_helical",
            )))
        }
    };
    to_json(&config::builtin(rig))
}

/// Reads a config file (JSON, or REXS `.rexsj`/`.rexs` imported strictly): the validated
/// config's JSON and the import notes.
#[pyfunction]
fn read_config(path: PathBuf) -> PyResult<(String, Vec<String>)> {
    match read_config_file(&path) {
        Ok((cfg, notes)) => Ok((to_json(&cfg)?, notes)),
        Err(ReadConfigError::Config(e)) => Err(config_error(&e)),
        Err(e @ ReadConfigError::Rexs { .. }) => {
            let msg = match std::error::Error::source(&e) {
                Some(s) => format!("{e}: {s}"),
                None => e.to_string(),
            };
            Err(other_error(msg))
        }
    }
}

/// Parses and validates a config's JSON; returns the canonical JSON (every key).
#[pyfunction]
fn validate_config(text: &str) -> PyResult<String> {
    to_json(&parse_config(text)?)
}

/// The config with `path = value` applied (dotted config paths, as in sweep specs), validated.
#[pyfunction]
fn with_values(text: &str, values: Vec<(String, f64)>) -> PyResult<String> {
    let mut v: serde_json::Value = serde_json::from_str(&to_json(&parse_config(text)?)?).map_err(other_error)?;
    for (path, x) in &values {
        apply_number(&mut v, path, path, *x).map_err(|e| sweep_error(&e))?;
    }
    to_json(&config_from_value(v).map_err(|e| config_error(&e))?)
}

/// `gearsweep geometry --json`.
#[pyfunction]
fn geometry(py: Python<'_>, config: &str) -> PyResult<String> {
    let cfg = parse_config(config)?;
    let r = py.detach(|| geometry_report(&cfg)).map_err(|e| lib_error(&e.into()))?;
    to_json(&r)
}

/// `gearsweep mesh --json`.
#[pyfunction]
#[pyo3(signature = (config, torque_n_m=None, positions=64))]
fn mesh(py: Python<'_>, config: &str, torque_n_m: Option<f64>, positions: usize) -> PyResult<String> {
    let cfg = parse_config(config)?;
    let torque = torque_n_m.unwrap_or(cfg.operating.torque_n_m);
    if !(torque.is_finite() && torque >= 0.0) {
        return Err(config_error(&ConfigError::invalid(
            "torque_n_m",
            torque,
            "must be a finite number ≥ 0",
        )));
    }
    if !(8..=100_000).contains(&positions) {
        return Err(config_error(&ConfigError::invalid(
            "positions",
            positions,
            "must lie in [8, 100000]",
        )));
    }
    let r = py
        .detach(|| quasi_static_analysis(&cfg, torque, positions))
        .map_err(|e| lib_error(&e.into()))?;
    to_json(&r)
}

/// `gearsweep modes --json`.
#[pyfunction]
#[pyo3(signature = (config, bearing_stiffness_n_per_m=1e8, spacing_mm=None, count=15, max_speed_rad_s=1000.0))]
fn modes(
    py: Python<'_>,
    config: &str,
    bearing_stiffness_n_per_m: f64,
    spacing_mm: Option<f64>,
    count: usize,
    max_speed_rad_s: f64,
) -> PyResult<String> {
    let cfg = parse_config(config)?;
    if !(bearing_stiffness_n_per_m.is_finite() && bearing_stiffness_n_per_m > 0.0) {
        return Err(config_error(&ConfigError::invalid(
            "bearing_stiffness_n_per_m",
            bearing_stiffness_n_per_m,
            "must be a positive number of N/m",
        )));
    }
    if count == 0 {
        return Err(config_error(&ConfigError::invalid("count", count, "must be ≥ 1")));
    }
    let spacing = spacing_mm.unwrap_or(cfg.shafts.bearing_spacing_mm);
    let r = py
        .detach(|| rig_modes(&cfg, bearing_stiffness_n_per_m, spacing, count, max_speed_rad_s))
        .map_err(|e| lib_error(&e.into()))?;
    to_json(&r.report)
}

/// `gearsweep bearing --json`.
#[pyfunction]
#[pyo3(signature = (diameter_mm, length_mm, clearance_um, speed_rad_s, load_n=None, load_angle_deg=None,
    eccentricity=None, viscosity_pa_s=None, lubricant=None, supply_temp_c=None, heat_to_oil=None,
    groove_width_deg=None, supply_pressure_bar=None, nodes=None))]
#[allow(clippy::too_many_arguments)]
fn bearing(
    py: Python<'_>,
    diameter_mm: f64,
    length_mm: f64,
    clearance_um: f64,
    speed_rad_s: f64,
    load_n: Option<f64>,
    load_angle_deg: Option<f64>,
    eccentricity: Option<f64>,
    viscosity_pa_s: Option<f64>,
    lubricant: Option<String>,
    supply_temp_c: Option<f64>,
    heat_to_oil: Option<f64>,
    groove_width_deg: Option<f64>,
    supply_pressure_bar: Option<f64>,
    nodes: Option<usize>,
) -> PyResult<String> {
    let mut q = BearingQuery::new(diameter_mm, length_mm, clearance_um, speed_rad_s);
    q.load_n = load_n;
    q.eccentricity = eccentricity;
    q.viscosity_pa_s = viscosity_pa_s;
    q.load_angle_deg = load_angle_deg.unwrap_or(q.load_angle_deg);
    q.lubricant = lubricant.unwrap_or(q.lubricant);
    q.supply_temp_c = supply_temp_c.unwrap_or(q.supply_temp_c);
    q.heat_to_oil = heat_to_oil.unwrap_or(q.heat_to_oil);
    q.groove_width_deg = groove_width_deg.unwrap_or(q.groove_width_deg);
    q.supply_pressure_bar = supply_pressure_bar.unwrap_or(q.supply_pressure_bar);
    q.nodes = nodes.unwrap_or(q.nodes);
    match py.detach(|| solve_bearing(&q)) {
        Ok(r) => to_json(&r),
        Err(gearsweep::bearing::BearingError::Config(c)) => Err(config_error(&c)),
        Err(e) => Err(other_error(e)),
    }
}

fn backend_choice(name: &str) -> PyResult<BackendChoice> {
    name.parse().map_err(|e: SweepError| other_error(e))
}

/// A case's config: `config` with the optional speed, torque and mesh-period overrides.
fn case_config(
    config: &str,
    speed_rad_s: Option<f64>,
    torque_n_m: Option<f64>,
    mesh_periods: Option<usize>,
) -> PyResult<RigConfig> {
    let mut cfg = parse_config(config)?;
    if let Some(n) = mesh_periods {
        cfg.simulation.set_mesh_periods(n);
    }
    let speed = speed_rad_s.unwrap_or(cfg.operating.speed_rad_s);
    let torque = torque_n_m.unwrap_or(cfg.operating.torque_n_m);
    let spacing = cfg.shafts.bearing_spacing_mm;
    let spec = CaseSpec::new(&cfg, speed, torque, spacing);
    spec.config.validate().map_err(|e| config_error(&e))?;
    Ok(spec.config)
}

/// History columns: name → values (one list per row for the vector quantities).
type History = Vec<(String, Vec<Vec<f64>>)>;

fn history_columns(rows: &[HistoryRow]) -> History {
    let col = |f: &dyn Fn(&HistoryRow) -> Vec<f64>| rows.iter().map(f).collect::<Vec<_>>();
    vec![
        ("time_s".into(), col(&|h| vec![h.time_s])),
        ("mesh_position".into(), col(&|h| vec![h.mesh_position])),
        ("dte_um".into(), col(&|h| vec![h.dte_um])),
        ("mesh_force_n".into(), col(&|h| vec![h.mesh_force_n])),
        ("root_stress_ratio".into(), col(&|h| h.root_stress_ratio.clone())),
        ("journals_um".into(), col(&|h| h.journals_um.clone())),
    ]
}

/// `gearsweep run --json` (the result JSON with `backend`), and the history when asked.
#[pyfunction]
#[pyo3(signature = (config, speed_rad_s=None, torque_n_m=None, mesh_periods=None, backend="auto", history=false))]
fn run(
    py: Python<'_>,
    config: &str,
    speed_rad_s: Option<f64>,
    torque_n_m: Option<f64>,
    mesh_periods: Option<usize>,
    backend: &str,
    history: bool,
) -> PyResult<(String, Option<History>)> {
    let cfg = case_config(config, speed_rad_s, torque_n_m, mesh_periods)?;
    let choice = backend_choice(backend)?;
    let (r, hist, name) = py
        .detach(|| -> Result<_, SweepError> {
            let mut b = make_backend(choice)?;
            let (r, hist) = run_case(
                &CaseSpec { config: cfg },
                b.as_mut(),
                &RunOptions {
                    history,
                    ..Default::default()
                },
            );
            Ok((r, hist, b.name()))
        })
        .map_err(|e| sweep_error(&e))?;
    let mut v = serde_json::to_value(&r).map_err(other_error)?;
    if let Some(m) = v.as_object_mut() {
        m.insert("backend".into(), serde_json::Value::String(name));
    }
    Ok((to_json(&v)?, history.then(|| history_columns(&hist))))
}

fn table_columns(py: Python<'_>, t: &Table) -> PyResult<(Vec<String>, Vec<Py<PyList>>)> {
    let mut cols = Vec::with_capacity(t.columns.len());
    for j in 0..t.columns.len() {
        let list = PyList::empty(py);
        for row in &t.rows {
            match row.get(j).unwrap_or(&Cell::Empty) {
                Cell::Number(v) => list.append(*v)?,
                Cell::Integer(v) => list.append(*v)?,
                Cell::Text(s) => list.append(s)?,
                Cell::Empty => list.append(py.None())?,
            }
        }
        cols.push(list.unbind());
    }
    Ok((t.columns.clone(), cols))
}

/// `gearsweep speed-sweep`: the columns of its `results.csv` and the results' JSON lines.
#[pyfunction]
#[pyo3(signature = (config, from_=50.0, to=700.0, step=10.0, torque_n_m=None, mesh_periods=None, backend="auto"))]
#[allow(clippy::too_many_arguments)]
fn speed_sweep(
    py: Python<'_>,
    config: &str,
    from_: f64,
    to: f64,
    step: f64,
    torque_n_m: Option<f64>,
    mesh_periods: Option<usize>,
    backend: &str,
) -> PyResult<(Vec<String>, Vec<Py<PyList>>, String)> {
    let speeds = speed_range(from_, to, step).map_err(|e| config_error(&e))?;
    let base = case_config(config, Some(speeds[0]), torque_n_m, mesh_periods)?;
    let choice = backend_choice(backend)?;
    let specs: Vec<CaseSpec> = speeds
        .iter()
        .map(|&w| CaseSpec::new(&base, w, base.operating.torque_n_m, base.shafts.bearing_spacing_mm))
        .collect();
    let results = py
        .detach(|| -> Result<_, SweepError> {
            let mut b = make_backend(choice)?;
            Ok(run_batch(&specs, b.as_mut(), &RunOptions::default()))
        })
        .map_err(|e| sweep_error(&e))?;
    let results: Vec<_> = results.into_iter().map(|(r, _)| r).collect();
    let (cols, values) = table_columns(py, &speed_sweep_table(&results))?;
    Ok((cols, values, to_json(&results)?))
}

/// The table of a result directory, as the CSV export has it: column names and columns.
#[pyfunction]
fn load_results(py: Python<'_>, dir: PathBuf) -> PyResult<(Vec<String>, Vec<Py<PyList>>)> {
    let t = results_table(&dir).map_err(|e| sweep_error(&e))?;
    table_columns(py, &t)
}

/// `gearsweep export DIR --parquet [--out FILE]`; returns the rows written.
#[pyfunction]
fn export_parquet(dir: PathBuf, out: PathBuf) -> PyResult<usize> {
    gearsweep::sweep::parquet::export_parquet(&dir, &out).map_err(|e| sweep_error(&e))
}

/// `gearsweep export DIR --csv [--out FILE]`; returns the rows written.
#[pyfunction]
fn export_csv(dir: PathBuf, out: PathBuf) -> PyResult<usize> {
    gearsweep::sweep::export::export_csv(&dir, &out).map_err(|e| sweep_error(&e))
}

/// `gearsweep calibrate SPEC [--out DIR] [--resume] [--backend B] [--no-plots]` on the
/// same library call and files (`candidates.jsonl`, `calibrated.json`, `report.json`,
/// `report.md`, figures). Returns the calibration result as JSON (best candidate,
/// convergence, identifiability per parameter) and the result folder.
#[pyfunction]
#[pyo3(signature = (spec, out=None, resume=false, backend="auto", progress=true, figures=true))]
fn calibrate(
    py: Python<'_>,
    spec: PathBuf,
    out: Option<PathBuf>,
    resume: bool,
    backend: &str,
    progress: bool,
    figures: bool,
) -> PyResult<(String, String)> {
    use gearsweep::calibrate::{self as cal_mod, CalibrateOptions, Calibration};
    let choice = backend_choice(backend)?;
    let cal = Calibration::load(&spec).map_err(|e| calibrate_error(&e))?;
    let dir = out.unwrap_or_else(|| cal_mod::default_dir(&cal));
    let opts = CalibrateOptions {
        dir: dir.clone(),
        resume,
        backend: choice,
        figures,
    };
    let r = py
        .detach(|| {
            let mode = if progress {
                ProgressMode::Auto {
                    interval: Duration::from_secs(10),
                }
            } else {
                ProgressMode::Quiet
            };
            cal_mod::run(&cal, &opts, &mut Progress::new(mode))
        })
        .map_err(|e| calibrate_error(&e))?;
    Ok((to_json(&r)?, dir.display().to_string()))
}

/// `gearsweep optimize SPEC [--out DIR] [--resume] [--backend B] [--no-plots]` on the same
/// library call and files (`candidates.jsonl`, `best.json` or `pareto.csv`/`pareto.json`,
/// `report.json`, `report.md`, figures). Returns the result as JSON (baseline, best,
/// Pareto front, convergence, counts) and the result folder.
#[pyfunction]
#[pyo3(signature = (spec, out=None, resume=false, backend="auto", progress=true, figures=true))]
fn optimize(
    py: Python<'_>,
    spec: PathBuf,
    out: Option<PathBuf>,
    resume: bool,
    backend: &str,
    progress: bool,
    figures: bool,
) -> PyResult<(String, String)> {
    use gearsweep::optimize::{self as opt_mod, Optimization, OptimizeOptions};
    let choice = backend_choice(backend)?;
    let opt = Optimization::load(&spec).map_err(|e| optimize_error(&e))?;
    let dir = out.unwrap_or_else(|| opt_mod::default_dir(&opt));
    let opts = OptimizeOptions {
        dir: dir.clone(),
        resume,
        backend: choice,
        figures,
    };
    let r = py
        .detach(|| {
            let mode = if progress {
                ProgressMode::Auto {
                    interval: Duration::from_secs(10),
                }
            } else {
                ProgressMode::Quiet
            };
            opt_mod::run(&opt, &opts, &mut Progress::new(mode))
        })
        .map_err(|e| optimize_error(&e))?;
    Ok((to_json(&r)?, dir.display().to_string()))
}

/// `gearsweep sweep SPEC --out DIR [--resume] [--backend B] [--shard i/n] [--yes]` on the
/// same runner and files. `spec` is JSON text (relative base paths from `spec_dir`).
/// Ctrl-C stops after the batch in flight (its cases are written) and raises
/// KeyboardInterrupt. Returns the run summary as JSON and the result directory.
#[pyfunction]
#[pyo3(signature = (spec, spec_dir, out=None, resume=true, backend="auto", progress=true, batch_size=None, shard=None, yes=false))]
#[allow(clippy::too_many_arguments)]
fn sweep(
    py: Python<'_>,
    spec: &str,
    spec_dir: PathBuf,
    out: Option<PathBuf>,
    resume: bool,
    backend: &str,
    progress: bool,
    batch_size: Option<usize>,
    shard: Option<String>,
    yes: bool,
) -> PyResult<(String, String)> {
    let choice = backend_choice(backend)?;
    let shard = shard
        .as_deref()
        .map(Shard::parse)
        .transpose()
        .map_err(|e| sweep_error(&e))?;
    let sw = Sweep::from_json_str(spec, &spec_dir).map_err(|e| sweep_error(&e))?;
    let n = shard.map_or(sw.count, |s| s.size(sw.count));
    sw.confirm(n, DEFAULT_CONFIRM_ABOVE, yes).map_err(|e| sweep_error(&e))?;
    let dir = out.unwrap_or_else(|| Path::new("gearsweep-out").join(&sw.spec.name));
    let stop = Arc::new(AtomicBool::new(false));
    let worker = {
        let (stop, dir) = (stop.clone(), dir.clone());
        std::thread::spawn(move || {
            let runner = SweepRunner {
                batch_size: batch_size.unwrap_or_else(|| default_batch_size(&sw, choice)),
                sweep: &sw,
                dir,
                shard,
                resume,
                backend: choice,
                retry_failed: false,
                case_timeout_s: None,
                pipeline_halves: None,
            };
            let mode = if progress {
                ProgressMode::Auto {
                    interval: Duration::from_secs(10),
                }
            } else {
                ProgressMode::Quiet
            };
            runner.run_until(&mut Progress::new(mode), &stop)
        })
    };
    let mut interrupted = None;
    while !worker.is_finished() {
        py.detach(|| std::thread::sleep(Duration::from_millis(50)));
        if interrupted.is_none() {
            if let Err(e) = py.check_signals() {
                stop.store(true, Ordering::SeqCst);
                interrupted = Some(e);
            }
        }
    }
    let summary = worker
        .join()
        .unwrap_or_else(|_| Err(SweepError::dir(&dir, "the sweep thread panicked")));
    if let Some(e) = interrupted {
        return Err(e);
    }
    let s = summary.map_err(|e| sweep_error(&e))?;
    let v = serde_json::json!({
        "cases": s.cases, "skipped": s.skipped, "ran": s.ran, "failed_now": s.failed_now,
        "failed_total": s.failed_total, "dropped_torn_line": s.dropped_torn_line,
        "backend": s.backend, "wall_s": s.wall_s, "stopped": s.stopped,
    });
    Ok((to_json(&v)?, dir.display().to_string()))
}

/// The Rust half of the `gearsweep` Python package.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(builtin_config, m)?)?;
    m.add_function(wrap_pyfunction!(read_config, m)?)?;
    m.add_function(wrap_pyfunction!(validate_config, m)?)?;
    m.add_function(wrap_pyfunction!(with_values, m)?)?;
    m.add_function(wrap_pyfunction!(geometry, m)?)?;
    m.add_function(wrap_pyfunction!(mesh, m)?)?;
    m.add_function(wrap_pyfunction!(modes, m)?)?;
    m.add_function(wrap_pyfunction!(bearing, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    m.add_function(wrap_pyfunction!(speed_sweep, m)?)?;
    m.add_function(wrap_pyfunction!(load_results, m)?)?;
    m.add_function(wrap_pyfunction!(export_parquet, m)?)?;
    m.add_function(wrap_pyfunction!(export_csv, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(calibrate, m)?)?;
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    Ok(())
}
