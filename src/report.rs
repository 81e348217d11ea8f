//! `gearsweep report DIR`: one self-contained HTML page (every script and style
//! inline, no network) of a result directory: its manifest, its warnings, its figures
//! (SVG inline), a sortable and filterable table of the cases with their main outputs
//! and failure reasons, and for sweeps over two or more axes a heat map whose cells
//! show their values on hover and link to the case's row.
//!
//! A directory is read into a [`Report`] by its kind ([`Source`]): a sweep (manifest
//! and `results.jsonl`) or a speed sweep (`results.jsonl` of `gearsweep run` records
//! and `backend.json`), or a calibration (manifest, `candidates.jsonl`, `report.json`: the
//! answer, its misfit per target and every candidate). Optimisation directories plug in as another kind
//! that fills the same [`Report`].
//!
//! Opened with `#selftest`, the page checks itself (rows, a sort, a filter, no script
//! errors) and writes the verdict into `<pre id="selftest">`, for a headless browser's
//! `--dump-dom`.

pub use crate::page::{html, svgs, Report, Row};
use crate::sweep::export::load_lines;
use crate::sweep::runner::{MANIFEST, RESULTS};
use crate::sweep::summary::Summary;
use crate::sweep::SweepError;
use serde_json::Value;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a result directory's page cannot be made: the sweep layer's reading of a sweep
/// directory, the optimisation's of its own, or the page's own files.
#[derive(Debug, Error)]
pub enum ReportError {
    /// A sweep directory's manifest or results (as the sweep layer reads them).
    #[error(transparent)]
    Sweep(#[from] SweepError),
    /// An optimisation directory (as the optimisation reads it back).
    #[error(transparent)]
    Optimize(#[from] crate::optimize::OptimizeError),
    /// A file of the directory could not be read or written, or the directory is none
    /// of gearsweep's, or one of its files is damaged.
    #[error(transparent)]
    Dir(#[from] crate::result_dir::DirError),
}

impl ReportError {
    /// The error of reading or writing file `path`.
    fn io(path: &Path, source: std::io::Error) -> Self {
        ReportError::Dir(crate::result_dir::DirError::io(path, source))
    }

    /// A problem with directory `dir`.
    fn dir(dir: &Path, problem: impl Into<String>) -> Self {
        ReportError::Dir(crate::result_dir::DirError::dir(dir, problem))
    }
}

/// The kinds of result directory a report can be made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// `gearsweep sweep` (manifest.json + results.jsonl).
    Sweep,
    /// `gearsweep speed-sweep` (results.jsonl of run records + backend.json).
    SpeedSweep,
    /// `gearsweep calibrate` (manifest.json, candidates.jsonl and report.json).
    Calibration,
    /// `gearsweep optimize` (manifest.json of kind `optimization` + candidates.jsonl).
    Optimization,
}

impl Source {
    /// The kind of `dir`, from the files it holds.
    pub fn detect(dir: &Path) -> Result<Source, ReportError> {
        // An optimisation directory also holds candidates.jsonl and report.json: its
        // manifest's kind decides first.
        if crate::optimize::report::is_optimization_dir(dir) {
            Ok(Source::Optimization)
        } else if dir.join("candidates.jsonl").is_file() && dir.join("report.json").is_file() {
            Ok(Source::Calibration)
        } else if dir.join(MANIFEST).is_file() {
            Ok(Source::Sweep)
        } else if dir.join(RESULTS).is_file() && dir.join("backend.json").is_file() {
            Ok(Source::SpeedSweep)
        } else {
            Err(ReportError::dir(
                dir,
                "is not a sweep or speed-sweep directory (no manifest.json, nor results.jsonl with backend.json)",
            ))
        }
    }
}

/// The outputs the table shows (keys of a sweep record's `outputs`).
const MAIN_OUTPUTS: [&str; 5] = [
    "dynamic_coefficient_max",
    "dte_rms_um",
    "bearing_temperature_c_max",
    "dynamic_min_film_thickness_um_min",
    "orbit_radius_um_max",
];

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn unix_date(s: u64) -> String {
    // Civil date from days since 1970-01-01 (Howard Hinnant's algorithm), UTC.
    let days = (s / 86400) as i64;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    let t = s % 86400;
    format!("{y:04}-{m:02}-{d:02} {:02}:{:02} UTC", t / 3600, t / 60 % 60)
}

/// Reads a result directory into a [`Report`].
pub fn read(dir: &Path) -> Result<Report, ReportError> {
    match Source::detect(dir)? {
        Source::Sweep => read_sweep(dir),
        Source::SpeedSweep => read_speed_sweep(dir),
        Source::Calibration => read_calibration(dir),
        Source::Optimization => Ok(crate::optimize::report::page(dir)?),
    }
}

fn read_sweep(dir: &Path) -> Result<Report, ReportError> {
    let (m, lines) = load_lines(dir)?;
    let sweep = m.sweep(dir)?;
    let summary = m.summary.clone().unwrap_or_else(|| Summary::of_records(&lines));
    let wall: f64 = lines
        .iter()
        .map(|l| num(&l["wall_time_s"]))
        .filter(|x| x.is_finite())
        .sum();
    let mut facts = vec![
        ("spec".to_string(), format!("{} (hash {})", m.spec.name, m.spec_hash)),
        ("tool".into(), format!("{} {}", m.tool, m.version)),
        ("backend".into(), m.backend.clone()),
        ("created".into(), unix_date(m.created_unix_s)),
        (
            "cases".into(),
            format!(
                "{} in this directory of {} in the spec{}",
                lines.len(),
                m.cases,
                m.shard
                    .map_or(String::new(), |s| format!(" (shard {}/{})", s.index, s.count))
            ),
        ),
        ("result".into(), summary.line()),
        ("case wall time".into(), format!("{wall:.1} s summed over the cases")),
    ];
    if !m.spec.description.is_empty() {
        facts.insert(1, ("description".into(), m.spec.description.clone()));
    }
    if !m.merged_from.is_empty() {
        facts.push(("merged from".into(), m.merged_from.join(", ")));
    }
    let rows = lines
        .iter()
        .map(|l| {
            let note = match l["failure_reason"].as_str() {
                Some(r) => r.to_string(),
                None => l["warnings"]
                    .as_array()
                    .map(|w| w.iter().filter_map(Value::as_str).collect::<Vec<_>>().join("; "))
                    .unwrap_or_default(),
            };
            Row {
                id: l["case_id"].as_str().unwrap_or("?").to_string(),
                status: l["status"].as_str().unwrap_or("?").to_string(),
                inputs: (0..sweep.paths.len())
                    .map(|i| sweep.input_coordinate(i, &l["inputs"][&sweep.paths[i]]))
                    .collect(),
                outputs: MAIN_OUTPUTS.iter().map(|k| num(&l["outputs"][k])).collect(),
                note,
            }
        })
        .collect();
    Ok(Report {
        title: format!("gearsweep sweep `{}`", m.spec.name),
        facts,
        warnings: summary.warning_lines(),
        figures: svgs(dir),
        input_names: (0..sweep.paths.len()).map(|i| sweep.axis_label(i)).collect(),
        output_names: MAIN_OUTPUTS.iter().map(|s| s.to_string()).collect(),
        rows,
        sections: Vec::new(),
    })
}

fn read_speed_sweep(dir: &Path) -> Result<Report, ReportError> {
    let path = dir.join(RESULTS);
    let text = std::fs::read_to_string(&path).map_err(|e| ReportError::io(&path, e))?;
    let backend: Value = std::fs::read_to_string(dir.join("backend.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Value::Null);
    let mut summary = Summary::default();
    let mut rows = Vec::new();
    for (k, line) in text.lines().filter(|l| !l.trim().is_empty()).enumerate() {
        let r: Value =
            serde_json::from_str(line).map_err(|e| ReportError::dir(dir, format!("{RESULTS} line {}: {e}", k + 1)))?;
        let dc: Vec<f64> = r["dynamic_coefficient"]
            .as_array()
            .map(|a| a.iter().map(num).collect())
            .unwrap_or_default();
        let dc_max = dc.iter().copied().filter(|x| x.is_finite()).fold(f64::NAN, f64::max);
        let bearings = r["bearings"].as_array().cloned().unwrap_or_default();
        let bmax = |key: &str| {
            bearings
                .iter()
                .map(|b| num(&b[key]))
                .filter(|x| x.is_finite())
                .fold(f64::NAN, f64::max)
        };
        let bmin = |key: &str| {
            bearings
                .iter()
                .map(|b| num(&b[key]))
                .filter(|x| x.is_finite())
                .fold(f64::NAN, f64::min)
        };
        let warnings: Vec<String> = r["warnings"]
            .as_array()
            .map(|w| w.iter().filter_map(|x| x.as_str().map(String::from)).collect())
            .unwrap_or_default();
        let status = r["status"].as_str().unwrap_or("?").to_string();
        summary.add(status == "ok", !dc_max.is_finite(), &warnings);
        rows.push(Row {
            id: format!("s{k:03}"),
            note: if status == "ok" {
                warnings.join("; ")
            } else {
                status.clone()
            },
            status: if status == "ok" { status } else { "failed".into() },
            inputs: vec![num(&r["speed_rad_s"]), num(&r["torque_n_m"]), num(&r["spacing_mm"])],
            outputs: vec![
                dc_max,
                num(&r["dte_rms_um"]),
                bmax("temperature_c"),
                bmin("dynamic_min_film_thickness_um"),
                bmax("orbit_radius_um"),
            ],
        });
    }
    Ok(Report {
        title: format!("gearsweep speed-sweep {}", dir.display()),
        facts: vec![
            ("directory".into(), dir.display().to_string()),
            ("backend".into(), backend["backend"].as_str().unwrap_or("?").to_string()),
            ("cases".into(), rows.len().to_string()),
            ("result".into(), summary.line()),
        ],
        warnings: summary.warning_lines(),
        figures: svgs(dir),
        input_names: vec!["speed_rad_s".into(), "torque_n_m".into(), "spacing_mm".into()],
        output_names: MAIN_OUTPUTS.iter().map(|s| s.to_string()).collect(),
        rows,
        sections: Vec::new(),
    })
}

/// A JSON file of `dir`, parsed.
fn json_file(dir: &Path, name: &str) -> Result<Value, ReportError> {
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path).map_err(|e| ReportError::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| ReportError::dir(dir, format!("{name}: {e}")))
}

/// A number as the calibration's report writes it (`null`, a number, or "inf").
fn short(v: &Value) -> String {
    match v {
        Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) {
                format!("{x:.4e}")
            } else {
                format!("{:.6}", x)
                    .trim_end_matches('0')
                    .trim_end_matches('.')
                    .to_string()
            }
        }
        Value::Null => "null".into(),
        Value::Array(a) => a.iter().map(short).collect::<Vec<_>>().join(", "),
        other => other.to_string(),
    }
}

/// A calibration directory: the manifest's spec, the answer and its misfit per target
/// (`report.json`), the convergence and run-up figures, and every evaluated candidate
/// of `candidates.jsonl` (stage, generation, parameter values, misfit) as the table.
fn read_calibration(dir: &Path) -> Result<Report, ReportError> {
    let m = json_file(dir, MANIFEST)?;
    let rep = json_file(dir, "report.json")?;
    let spec = &m["spec"];
    let params: Vec<String> = spec["parameters"]
        .as_array()
        .map(|a| a.iter().filter_map(|p| p["path"].as_str().map(String::from)).collect())
        .unwrap_or_default();
    let mut facts = vec![
        (
            "spec".to_string(),
            format!(
                "{} (hash {})",
                spec["name"].as_str().unwrap_or("?"),
                m["spec_hash"].as_str().unwrap_or("?")
            ),
        ),
        (
            "tool".into(),
            format!(
                "{} {}",
                m["tool"].as_str().unwrap_or("?"),
                m["version"].as_str().unwrap_or("?")
            ),
        ),
        ("backend".into(), rep["backend"].as_str().unwrap_or("?").to_string()),
        ("wall time".into(), format!("{:.1} s", num(&rep["wall_s"]))),
        (
            "candidates".into(),
            format!(
                "{} evaluated, {} dynamic cases run",
                short(&rep["candidates_evaluated"]),
                short(&rep["dynamic_cases_run"])
            ),
        ),
        (
            "misfit".into(),
            format!(
                "{} (weighted mean square of the residuals in tolerances)",
                short(&rep["misfit_weighted_mean_square"])
            ),
        ),
    ];
    if let Some(d) = spec["description"].as_str().filter(|d| !d.is_empty()) {
        facts.insert(1, ("description".into(), d.to_string()));
    }
    let mut warnings = Vec::new();
    for p in rep["parameters"].as_array().into_iter().flatten() {
        let path = p["path"].as_str().unwrap_or("?");
        facts.push((
            format!("answer {path}"),
            format!(
                "{} in [{}, {}]{}",
                short(&p["value"]),
                short(&p["min"]),
                short(&p["max"]),
                if p["at_bound"].as_bool() == Some(true) {
                    " (at a bound)"
                } else {
                    ""
                }
            ),
        ));
        if let Some(w) = p["identifiability"]["warning"].as_str() {
            warnings.push(w.to_string());
        }
    }
    for t in rep["targets"].as_array().into_iter().flatten() {
        let o = &t["outcome"];
        let measured = if t["value"].is_null() {
            short(&t["values"])
        } else {
            short(&t["value"])
        };
        facts.push((
            format!("misfit {} at {}", t["target"].as_str().unwrap_or("?"), t["at"]),
            format!(
                "measured {measured} ± {}, simulated {}, residual {} tolerances ({})",
                short(&t["tolerance"]),
                short(&o["simulated"]),
                short(&o["residuals"]),
                if o["modal"].as_bool() == Some(true) {
                    "modal"
                } else {
                    "dynamic"
                }
            ),
        ));
    }
    let path = dir.join("candidates.jsonl");
    let text = std::fs::read_to_string(&path).map_err(|e| ReportError::io(&path, e))?;
    let mut rows = Vec::new();
    for (k, line) in text.lines().filter(|l| !l.trim().is_empty()).enumerate() {
        let Ok(c) = serde_json::from_str::<Value>(line) else {
            // A torn last line of a killed run: resume drops it too.
            warnings.push(format!("candidates.jsonl line {}: unreadable, left out", k + 1));
            continue;
        };
        let d = &c["details"];
        let misfit = num(&d["misfit"]);
        let failure = d["failure"].as_str().map(String::from);
        let values: Vec<f64> = d["values"]
            .as_array()
            .map(|a| a.iter().map(num).collect())
            .unwrap_or_default();
        rows.push(Row {
            id: format!(
                "{}-{}-{}",
                c["stage"].as_str().unwrap_or("?"),
                c["generation"].as_u64().unwrap_or(0),
                c["index"].as_u64().unwrap_or(0)
            ),
            status: if failure.is_none() && misfit.is_finite() {
                "ok"
            } else {
                "failed"
            }
            .into(),
            inputs: Vec::new(),
            outputs: (0..params.len())
                .map(|i| values.get(i).copied().unwrap_or(f64::NAN))
                .chain([misfit])
                .collect(),
            note: failure.unwrap_or_default(),
        });
    }
    Ok(Report {
        title: format!("gearsweep calibrate `{}`", spec["name"].as_str().unwrap_or("?")),
        facts,
        warnings,
        figures: svgs(dir),
        // The parameters as output columns: candidates scatter, a heat map of them
        // would suggest a grid that is not there.
        input_names: Vec::new(),
        output_names: params.into_iter().chain(["misfit".to_string()]).collect(),
        rows,
        sections: Vec::new(),
    })
}

/// Writes the report of `dir` to `out` (default `dir/report.html`); returns the path.
pub fn write(dir: &Path, out: Option<&Path>) -> Result<PathBuf, ReportError> {
    let r = read(dir)?;
    let path = out.map_or_else(|| dir.join("report.html"), Path::to_path_buf);
    std::fs::write(&path, html(&r)).map_err(|e| ReportError::io(&path, e))?;
    Ok(path)
}
