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

use crate::sweep::export::load_lines;
use crate::sweep::runner::{MANIFEST, RESULTS};
use crate::sweep::summary::Summary;
use crate::sweep::SweepError;
use serde_json::Value;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The kinds of result directory a report can be made of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// `gearsweep sweep` (manifest.json + results.jsonl).
    Sweep,
    /// `gearsweep speed-sweep` (results.jsonl of run records + backend.json).
    SpeedSweep,
    /// `gearsweep calibrate` (manifest.json, candidates.jsonl and report.json).
    Calibration,
}

impl Source {
    /// The kind of `dir`, from the files it holds.
    pub fn detect(dir: &Path) -> Result<Source, SweepError> {
        if dir.join("candidates.jsonl").is_file() && dir.join("report.json").is_file() {
            Ok(Source::Calibration)
        } else if dir.join(MANIFEST).is_file() {
            Ok(Source::Sweep)
        } else if dir.join(RESULTS).is_file() && dir.join("backend.json").is_file() {
            Ok(Source::SpeedSweep)
        } else {
            Err(SweepError::dir(
                dir,
                "is not a sweep or speed-sweep directory (no manifest.json, nor results.jsonl with backend.json)",
            ))
        }
    }
}

/// One row of the case table.
#[derive(Debug, Clone, Default)]
pub struct Row {
    /// Case id (the row's anchor: `#case-<id>`).
    pub id: String,
    /// ok / failed.
    pub status: String,
    /// Input values, one per input column.
    pub inputs: Vec<f64>,
    /// Output values, one per output column (NaN: null).
    pub outputs: Vec<f64>,
    /// Failure reason or warnings.
    pub note: String,
}

/// What a report page shows, whatever the directory kind.
#[derive(Debug, Clone, Default)]
pub struct Report {
    /// Page title.
    pub title: String,
    /// (key, value) lines of the manifest block.
    pub facts: Vec<(String, String)>,
    /// Warnings (with counts).
    pub warnings: Vec<String>,
    /// (file name, SVG text) of the figures.
    pub figures: Vec<(String, String)>,
    /// Input column names.
    pub input_names: Vec<String>,
    /// Output column names.
    pub output_names: Vec<String>,
    /// The cases.
    pub rows: Vec<Row>,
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

/// The SVG files under `dir` (one level of sub-folders: figures-E*/, maps/), sorted.
fn svgs(dir: &Path) -> Vec<(String, String)> {
    let mut files: Vec<PathBuf> = Vec::new();
    let mut scan = |d: &Path| {
        if let Ok(rd) = std::fs::read_dir(d) {
            for e in rd.flatten() {
                let p = e.path();
                if p.extension().is_some_and(|x| x == "svg") {
                    files.push(p);
                }
            }
        }
    };
    scan(dir);
    if let Ok(rd) = std::fs::read_dir(dir) {
        for e in rd.flatten() {
            if e.path().is_dir() {
                scan(&e.path());
            }
        }
    }
    files.sort();
    files
        .into_iter()
        .filter_map(|p| {
            let text = std::fs::read_to_string(&p).ok()?;
            let start = text.find("<svg")?;
            let name = p.strip_prefix(dir).unwrap_or(&p).display().to_string();
            Some((name, text[start..].to_string()))
        })
        .collect()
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
pub fn read(dir: &Path) -> Result<Report, SweepError> {
    match Source::detect(dir)? {
        Source::Sweep => read_sweep(dir),
        Source::SpeedSweep => read_speed_sweep(dir),
        Source::Calibration => read_calibration(dir),
    }
}

fn read_sweep(dir: &Path) -> Result<Report, SweepError> {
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
                inputs: sweep.paths.iter().map(|p| num(&l["inputs"][p])).collect(),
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
        input_names: sweep.paths.clone(),
        output_names: MAIN_OUTPUTS.iter().map(|s| s.to_string()).collect(),
        rows,
    })
}

fn read_speed_sweep(dir: &Path) -> Result<Report, SweepError> {
    let path = dir.join(RESULTS);
    let text = std::fs::read_to_string(&path).map_err(|e| SweepError::io(&path, e))?;
    let backend: Value = std::fs::read_to_string(dir.join("backend.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Value::Null);
    let mut summary = Summary::default();
    let mut rows = Vec::new();
    for (k, line) in text.lines().filter(|l| !l.trim().is_empty()).enumerate() {
        let r: Value =
            serde_json::from_str(line).map_err(|e| SweepError::dir(dir, format!("{RESULTS} line {}: {e}", k + 1)))?;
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
    })
}

/// A JSON file of `dir`, parsed.
fn json_file(dir: &Path, name: &str) -> Result<Value, SweepError> {
    let path = dir.join(name);
    let text = std::fs::read_to_string(&path).map_err(|e| SweepError::io(&path, e))?;
    serde_json::from_str(&text).map_err(|e| SweepError::dir(dir, format!("{name}: {e}")))
}

/// A number as the calibration's report writes it (`null`, a number, or "inf").
fn short(v: &Value) -> String {
    match v {
        Value::Number(n) => {
            let x = n.as_f64().unwrap_or(f64::NAN);
            if x != 0.0 && (x.abs() >= 1e5 || x.abs() < 1e-3) {
                format!("{x:.4e}")
            } else {
                format!("{:.6}", x).trim_end_matches('0').trim_end_matches('.').to_string()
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
fn read_calibration(dir: &Path) -> Result<Report, SweepError> {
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
            format!("{} {}", m["tool"].as_str().unwrap_or("?"), m["version"].as_str().unwrap_or("?")),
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
                if p["at_bound"].as_bool() == Some(true) { " (at a bound)" } else { "" }
            ),
        ));
        if let Some(w) = p["identifiability"]["warning"].as_str() {
            warnings.push(w.to_string());
        }
    }
    for t in rep["targets"].as_array().into_iter().flatten() {
        let o = &t["outcome"];
        let measured = if t["value"].is_null() { short(&t["values"]) } else { short(&t["value"]) };
        facts.push((
            format!("misfit {} at {}", t["target"].as_str().unwrap_or("?"), t["at"]),
            format!(
                "measured {measured} ± {}, simulated {}, residual {} tolerances ({})",
                short(&t["tolerance"]),
                short(&o["simulated"]),
                short(&o["residuals"]),
                if o["modal"].as_bool() == Some(true) { "modal" } else { "dynamic" }
            ),
        ));
    }
    let path = dir.join("candidates.jsonl");
    let text = std::fs::read_to_string(&path).map_err(|e| SweepError::io(&path, e))?;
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
            status: if failure.is_none() && misfit.is_finite() { "ok" } else { "failed" }.into(),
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
    })
}

/// HTML-escapes text.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A table cell number (empty for null).
fn cell(v: f64) -> String {
    if v.is_finite() {
        let t = format!("{v:.4}");
        let t = t.trim_end_matches('0').trim_end_matches('.');
        t.to_string()
    } else {
        String::new()
    }
}

/// The heat map over the first two inputs of the first output: one cell per (x, y)
/// pair (the max over the other axes), hover text with the value and the cases,
/// linking to the first case's row.
fn heat_map(r: &Report) -> String {
    if r.input_names.len() < 2 || r.rows.is_empty() {
        return String::new();
    }
    let mut xs: Vec<f64> = r.rows.iter().map(|c| c.inputs[0]).filter(|v| v.is_finite()).collect();
    let mut ys: Vec<f64> = r.rows.iter().map(|c| c.inputs[1]).filter(|v| v.is_finite()).collect();
    for v in [&mut xs, &mut ys] {
        v.sort_by(f64::total_cmp);
        v.dedup();
    }
    if xs.len() > 60 || ys.len() > 60 {
        return String::new();
    }
    // The first output some case has a value of.
    let k = (0..r.output_names.len())
        .find(|&k| r.rows.iter().any(|c| c.outputs[k].is_finite()))
        .unwrap_or(0);
    // (value, ids) per cell.
    let mut grid: Vec<(f64, Vec<&str>)> = vec![(f64::NAN, Vec::new()); xs.len() * ys.len()];
    for c in &r.rows {
        let (Some(i), Some(j)) = (
            xs.iter().position(|&x| x == c.inputs[0]),
            ys.iter().position(|&y| y == c.inputs[1]),
        ) else {
            continue;
        };
        let g = &mut grid[j * xs.len() + i];
        g.1.push(&c.id);
        let v = c.outputs[k];
        if v.is_finite() && (g.0.is_nan() || v > g.0) {
            g.0 = v;
        }
    }
    let fin: Vec<f64> = grid.iter().map(|g| g.0).filter(|v| v.is_finite()).collect();
    let lo = fin.iter().copied().fold(f64::MAX, f64::min);
    let hi = fin.iter().copied().fold(f64::MIN, f64::max);
    let mut h = String::new();
    let _ = write!(
        h,
        "<h2>Map: {} (max over the other axes)</h2><table class=\"heat\" id=\"heat\"><tr><th>{} \\ {}</th>",
        esc(&r.output_names[k]),
        esc(&r.input_names[1]),
        esc(&r.input_names[0])
    );
    for x in &xs {
        let _ = write!(h, "<th>{}</th>", cell(*x));
    }
    h.push_str("</tr>");
    for (j, y) in ys.iter().enumerate().rev() {
        let _ = write!(h, "<tr><th>{}</th>", cell(*y));
        for i in 0..xs.len() {
            let (v, ids) = &grid[j * xs.len() + i];
            let tip = format!(
                "{} = {}, {} = {}: {} = {} ({})",
                r.input_names[0],
                cell(xs[i]),
                r.input_names[1],
                cell(*y),
                r.output_names[k],
                if v.is_finite() { cell(*v) } else { "no data".into() },
                if ids.is_empty() {
                    "no case".to_string()
                } else {
                    ids.join(", ")
                }
            );
            let style = if v.is_finite() {
                let t = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
                let c = crate::plot::viridis(t);
                format!(
                    "background:rgb({},{},{});color:{}",
                    c.0,
                    c.1,
                    c.2,
                    if t > 0.6 { "#000" } else { "#fff" }
                )
            } else {
                "background:#c8c8c8".into()
            };
            let text = if v.is_finite() { cell(*v) } else { "–".into() };
            match ids.first() {
                Some(id) => {
                    let _ = write!(
                        h,
                        "<td style=\"{style}\" title=\"{}\"><a href=\"#case-{id}\">{text}</a></td>",
                        esc(&tip)
                    );
                }
                None => {
                    let _ = write!(h, "<td style=\"{style}\" title=\"{}\">{text}</td>", esc(&tip));
                }
            }
        }
        h.push_str("</tr>");
    }
    h.push_str("</table><p class=\"note\">Grey: no data (no case here, failed, or null). Hover a cell for its value; click it for its case.</p>");
    h
}

const STYLE: &str = "body{font:14px/1.4 sans-serif;margin:1.5em;color:#222}h1{font-size:1.4em}h2{font-size:1.15em;margin-top:1.5em}\
table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:2px 6px;text-align:right}th{background:#f0f0f0}\
#cases th{cursor:pointer;user-select:none}#cases td.t{text-align:left}\
#cases td.n{text-align:left;white-space:nowrap;overflow:hidden;text-overflow:ellipsis;max-width:28em}.scroll{overflow-x:auto}tr.failed td{background:#fde8e8}\
tr:target td{outline:2px solid #d62728}.facts td{text-align:left}.warn{color:#8a4b00}.heat td{min-width:3.5em;text-align:center}\
.heat a{color:inherit;text-decoration:none}.fig{margin:1em 0;max-width:100%}.fig svg{max-width:100%;height:auto}.note{color:#555}";

/// The page's script: sorting (click a header; again for descending), filtering (text
/// in any cell, or `column<value` / `column>value` on a numeric column), and the
/// `#selftest` check.
const SCRIPT: &str = r#"
var errors = [];
window.addEventListener('error', function (e) { errors.push(String(e.message)); });
var table = document.getElementById('cases');
var body = table.tBodies[0];
var sortState = {col: -1, asc: true};
function cellValue(tr, col) {
  var t = tr.cells[col].textContent;
  var n = parseFloat(t);
  return isNaN(n) ? t : n;
}
function sortBy(col) {
  var asc = sortState.col === col ? !sortState.asc : true;
  sortState = {col: col, asc: asc};
  var rows = Array.prototype.slice.call(body.rows);
  rows.sort(function (a, b) {
    var x = cellValue(a, col), y = cellValue(b, col);
    // Empty cells (null values) last either way.
    if (x === '' || y === '') { return (x === '') - (y === ''); }
    var c = (typeof x === 'number' && typeof y === 'number') ? x - y : String(x).localeCompare(String(y));
    return asc ? c : -c;
  });
  rows.forEach(function (r) { body.appendChild(r); });
  Array.prototype.forEach.call(table.tHead.rows[0].cells, function (th, i) {
    th.setAttribute('data-sort', i === col ? (asc ? 'asc' : 'desc') : '');
  });
}
Array.prototype.forEach.call(table.tHead.rows[0].cells, function (th, i) {
  th.addEventListener('click', function () { sortBy(i); });
});
var names = Array.prototype.map.call(table.tHead.rows[0].cells, function (th) { return th.getAttribute('data-key'); });
function applyFilter(q) {
  q = q.trim();
  var m = q.match(/^([\w.]+)\s*([<>]=?|=)\s*(-?[\d.eE+-]+)$/);
  var shown = 0;
  Array.prototype.forEach.call(body.rows, function (tr) {
    var ok;
    if (m && names.indexOf(m[1]) >= 0) {
      var v = parseFloat(tr.cells[names.indexOf(m[1])].textContent), w = parseFloat(m[3]);
      ok = !isNaN(v) && ({'<': v < w, '<=': v <= w, '>': v > w, '>=': v >= w, '=': v === w})[m[2]];
    } else {
      ok = q === '' || tr.textContent.toLowerCase().indexOf(q.toLowerCase()) >= 0;
    }
    tr.style.display = ok ? '' : 'none';
    if (ok) { shown++; }
  });
  document.getElementById('shown').textContent = shown + ' of ' + body.rows.length + ' cases shown';
  return shown;
}
var filter = document.getElementById('filter');
filter.addEventListener('input', function () { applyFilter(filter.value); });
applyFilter('');
function selftest() {
  var out = [], fail = [];
  var n = body.rows.length, expected = parseInt(table.getAttribute('data-rows'), 10);
  (n === expected ? out : fail).push('rows ' + n + ' of ' + expected);
  var col = names.indexOf(table.getAttribute('data-sort-test'));
  sortBy(col); sortBy(col);
  var vals = Array.prototype.map.call(body.rows, function (tr) { return cellValue(tr, col); })
    .filter(function (v) { return typeof v === 'number'; });
  var sorted = vals.every(function (v, i) { return i === 0 || vals[i - 1] >= v; });
  (sorted && vals.length > 1 ? out : fail).push('sort descending by ' + names[col] + ' (' + vals.length + ' values)');
  var first = body.rows[0].cells[0].textContent;
  var shown = applyFilter(first);
  (shown >= 1 && shown < n ? out : fail).push('filter "' + first + '" shows ' + shown);
  applyFilter('');
  var links = document.querySelectorAll('#heat a').length;
  if (document.getElementById('heat')) { (links > 0 ? out : fail).push('heat map links ' + links); }
  (errors.length === 0 ? out : fail).push('script errors: ' + errors.length + (errors.length ? ' ' + errors.join(' | ') : ''));
  var el = document.getElementById('selftest');
  el.textContent = (fail.length ? 'SELFTEST FAIL: ' + fail.join('; ') + ' / ' : 'SELFTEST PASS: ') + out.join('; ');
  el.className = fail.length ? 'fail' : 'pass';
}
if (location.hash === '#selftest') { selftest(); }
"#;

/// The page of a report: one HTML document, no external resource.
pub fn html(r: &Report) -> String {
    let mut h = String::with_capacity(64 * 1024);
    let _ = write!(
        h,
        "<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\"><title>{}</title><style>{STYLE}</style></head><body><h1>{}</h1>",
        esc(&r.title),
        esc(&r.title)
    );
    h.push_str("<pre id=\"selftest\"></pre><table class=\"facts\">");
    for (k, v) in &r.facts {
        let _ = write!(h, "<tr><th>{}</th><td>{}</td></tr>", esc(k), esc(v));
    }
    h.push_str("</table><h2>Warnings</h2>");
    if r.warnings.is_empty() {
        h.push_str("<p>none</p>");
    } else {
        h.push_str("<ul>");
        for w in &r.warnings {
            let _ = write!(h, "<li class=\"warn\">{}</li>", esc(w));
        }
        h.push_str("</ul>");
    }
    h.push_str(&heat_map(r));
    let _ = write!(
        h,
        "<h2>Cases</h2><p><input id=\"filter\" size=\"50\" placeholder=\"filter: text, or e.g. dynamic_coefficient_max>1.2\"> <span id=\"shown\"></span> (click a header to sort)</p>\
<div class=\"scroll\"><table id=\"cases\" data-rows=\"{}\" data-sort-test=\"{}\"><thead><tr><th data-key=\"case_id\">case</th><th data-key=\"status\">status</th>",
        r.rows.len(),
        esc(r.input_names.first().map_or("case_id", String::as_str))
    );
    for n in r.input_names.iter().chain(&r.output_names) {
        let short = n.rsplit('.').next().unwrap_or(n);
        let _ = write!(
            h,
            "<th data-key=\"{}\" title=\"{}\">{}</th>",
            esc(n),
            esc(n),
            esc(short)
        );
    }
    h.push_str("<th data-key=\"note\">failure reason / warnings</th></tr></thead><tbody>");
    for c in &r.rows {
        let _ = write!(
            h,
            "<tr id=\"case-{}\" class=\"{}\"><td class=\"t\">{}</td><td class=\"t\">{}</td>",
            esc(&c.id),
            esc(&c.status),
            esc(&c.id),
            esc(&c.status)
        );
        for v in c.inputs.iter().chain(&c.outputs) {
            let _ = write!(h, "<td>{}</td>", cell(*v));
        }
        let _ = write!(
            h,
            "<td class=\"n\" title=\"{}\">{}</td></tr>",
            esc(&c.note),
            esc(&c.note)
        );
    }
    h.push_str("</tbody></table></div><h2>Figures</h2>");
    if r.figures.is_empty() {
        h.push_str("<p>none in this directory (`gearsweep plot DIR …` writes maps into DIR/maps/)</p>");
    }
    for (name, svg) in &r.figures {
        let _ = write!(
            h,
            "<figure class=\"fig\">{svg}<figcaption>{}</figcaption></figure>",
            esc(name)
        );
    }
    let _ = writeln!(h, "<script>{SCRIPT}</script></body></html>");
    h
}

/// Writes the report of `dir` to `out` (default `dir/report.html`); returns the path.
pub fn write(dir: &Path, out: Option<&Path>) -> Result<PathBuf, SweepError> {
    let r = read(dir)?;
    let path = out.map_or_else(|| dir.join("report.html"), Path::to_path_buf);
    std::fs::write(&path, html(&r)).map_err(|e| SweepError::io(&path, e))?;
    Ok(path)
}
