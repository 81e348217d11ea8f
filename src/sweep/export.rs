//! CSV from a result directory's JSON lines: one row per case, in case order; the
//! inputs, then status, failure reason, backend and wall time, then every numeric
//! output flattened to a dotted column (`bearings.0.temperature_c`,
//! `dynamic_coefficient.2`); the same table for Python (`results_table`), the speed
//! sweep's table, and Parquet ([`super::parquet`]).

use super::runner::{read_results, Manifest, RESULTS};
use super::SweepError;
use crate::dynamics::CaseResult;
use serde_json::Value;
use std::io::Write;
use std::path::Path;

/// How [`flatten`] names the elements of a JSON array.
#[derive(Debug, Clone, Copy)]
pub enum Arrays<'g> {
    /// Every array element is its own leaf (or subtree) named by its index
    /// (`bearings.0.temperature_c`, `dynamic_coefficient.2`): the CSV export's columns.
    Indexed,
    /// The Parquet export's columns, at the top level of a record's `outputs`: `gauges`
    /// and the record's own columns left out, the per-gauge arrays named by these
    /// gauges (`dynamic_coefficient.<gauge>`); at every level, an array of objects that
    /// all have a string `name` is named by it (`bearings.<name>.<key>`, the `name` key
    /// itself left out), and any other array is one leaf (a list column).
    Named {
        /// The gauge names of the record, in the order of `outputs.gauges`.
        gauges: &'g [String],
    },
}

/// Flattens `v` into `(dotted key, leaf)` pairs in document order: objects open into
/// `key.sub` names, arrays as `arrays` says; a leaf is a scalar (or, with
/// [`Arrays::Named`], a list).
pub fn flatten<'v>(v: &'v Value, arrays: Arrays) -> Vec<(String, &'v Value)> {
    let mut out = Vec::new();
    walk("", v, arrays, None, &mut out);
    out
}

/// The numbers of `v` as `(dotted key, value)` pairs ([`flatten`] with
/// [`Arrays::Indexed`]); a JSON null is `None`, strings and booleans are skipped.
pub fn flatten_numbers(v: &Value) -> Vec<(String, Option<f64>)> {
    flatten(v, Arrays::Indexed)
        .into_iter()
        .filter_map(|(k, x)| match x {
            Value::Number(n) => Some((k, n.as_f64())),
            Value::Null => Some((k, None)),
            _ => None,
        })
        .collect()
}

/// One step of [`flatten`]: `v` at name `prefix`, the key `skip` of an object left out.
fn walk<'v>(prefix: &str, v: &'v Value, arrays: Arrays, skip: Option<&str>, out: &mut Vec<(String, &'v Value)>) {
    let join = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match (v, arrays) {
        (Value::Object(m), Arrays::Indexed) => {
            for (k, x) in m {
                walk(&join(k), x, arrays, None, out);
            }
        }
        (Value::Array(a), Arrays::Indexed) => {
            for (i, x) in a.iter().enumerate() {
                walk(&join(&i.to_string()), x, arrays, None, out);
            }
        }
        (Value::Object(m), Arrays::Named { gauges }) => {
            let top = prefix.is_empty();
            for (k, x) in m.iter().filter(|(k, _)| Some(k.as_str()) != skip) {
                if top && (k == "gauges" || FIXED.contains(&k.as_str())) {
                    continue; // gauge names are in the column names
                }
                match x {
                    Value::Array(a) if top && PER_GAUGE.contains(&k.as_str()) => {
                        for (i, y) in a.iter().enumerate() {
                            let g = gauges.get(i).cloned().unwrap_or_else(|| i.to_string());
                            out.push((format!("{k}.{g}"), y));
                        }
                    }
                    Value::Array(a)
                        if !a.is_empty() && a.iter().all(|y| y.get("name").is_some_and(Value::is_string)) =>
                    {
                        for y in a {
                            let name = y["name"].as_str().unwrap_or_default();
                            walk(&format!("{}.{name}", join(k)), y, arrays, Some("name"), out);
                        }
                    }
                    Value::Object(_) => walk(&join(k), x, arrays, None, out),
                    _ => out.push((join(k), x)),
                }
            }
        }
        _ => out.push((prefix.to_string(), v)),
    }
}

/// Output arrays that hold one value per gauge, in the order of `outputs.gauges`.
const PER_GAUGE: [&str; 2] = ["dynamic_coefficient", "static_root_stress_ratio"];

fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One cell of a results table.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number (written with Rust's shortest round-trip form; NaN as `NaN`).
    Number(f64),
    /// A whole number (a case index).
    Integer(u64),
    /// Text (quoted in CSV when it holds a comma, a quote or a line break).
    Text(String),
    /// No value (an empty CSV field).
    Empty,
}

impl Cell {
    fn csv(&self) -> String {
        match self {
            Cell::Number(v) => v.to_string(),
            Cell::Integer(v) => v.to_string(),
            Cell::Text(s) => csv_text(s),
            Cell::Empty => String::new(),
        }
    }
}

/// A results table: named columns, one row per case.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Column names (units in the names).
    pub columns: Vec<String>,
    /// Rows, each as long as `columns`.
    pub rows: Vec<Vec<Cell>>,
}

impl Table {
    /// Writes the table as CSV (a header line, then one line per row).
    pub fn write_csv(&self, out: &Path) -> Result<(), SweepError> {
        let io = |e| SweepError::io(out, e);
        let mut f = std::io::BufWriter::new(std::fs::File::create(out).map_err(io)?);
        writeln!(
            f,
            "{}",
            self.columns.iter().map(|h| csv_text(h)).collect::<Vec<_>>().join(",")
        )
        .map_err(io)?;
        for row in &self.rows {
            writeln!(f, "{}", row.iter().map(Cell::csv).collect::<Vec<_>>().join(",")).map_err(io)?;
        }
        f.flush().map_err(io)
    }
}

/// The lines of a result directory (a torn last line is left out), sorted by case index.
pub fn load_lines(dir: &Path) -> Result<(Manifest, Vec<Value>), SweepError> {
    let m = Manifest::read(dir)?;
    let mut lines = read_results(&dir.join(RESULTS))?.lines;
    lines.sort_by_key(|l| l["index"].as_u64());
    lines.dedup_by_key(|l| l["index"].as_u64());
    Ok((m, lines))
}

/// The table of `dir` as the CSV export writes it: `case_id`, `index`, the inputs,
/// `status`, `failure_reason`, `backend`, `wall_time_s`, then every numeric output
/// flattened to a dotted column.
pub fn results_table(dir: &Path) -> Result<Table, SweepError> {
    let (_, lines) = load_lines(dir)?;
    let mut input_cols: Vec<String> = Vec::new();
    let mut output_cols: Vec<String> = Vec::new();
    let mut flat = Vec::with_capacity(lines.len());
    for l in &lines {
        let (ins, outs) = row_pairs(l);
        for (k, _) in &ins {
            if !input_cols.contains(k) {
                input_cols.push(k.clone());
            }
        }
        for (k, _) in &outs {
            // The record's own columns (its wall time) are not repeated from the outputs.
            if !output_cols.contains(k) && !FIXED.contains(&k.as_str()) {
                output_cols.push(k.clone());
            }
        }
        flat.push((ins, outs));
    }
    let mut columns = vec!["case_id".to_string(), "index".to_string()];
    columns.extend(input_cols.iter().cloned());
    columns.extend(FIXED[2..].iter().map(|c| c.to_string()));
    columns.extend(output_cols.iter().cloned());
    let cell = |pairs: &[(String, Option<f64>)], k: &str| {
        pairs
            .iter()
            .find(|(c, _)| c == k)
            .and_then(|(_, v)| *v)
            .map_or(Cell::Empty, Cell::Number)
    };
    let text = |v: &Value| Cell::Text(v.as_str().unwrap_or("").to_string());
    let rows = lines
        .iter()
        .zip(&flat)
        .map(|(l, (ins, outs))| {
            let mut row = vec![
                text(&l["case_id"]),
                l["index"].as_u64().map_or(Cell::Empty, Cell::Integer),
            ];
            row.extend(input_cols.iter().map(|k| match input_text(l, k) {
                Some(name) => Cell::Text(name.to_string()),
                None => cell(ins, k),
            }));
            row.extend([text(&l["status"]), text(&l["failure_reason"]), text(&l["backend"])]);
            row.push(l["wall_time_s"].as_f64().map_or(Cell::Empty, Cell::Number));
            row.extend(output_cols.iter().map(|k| cell(outs, k)));
            row
        })
        .collect();
    Ok(Table { columns, rows })
}

/// The columns of a record (outputs of these names are not repeated).
pub(crate) const FIXED: [&str; 6] = ["case_id", "index", "status", "failure_reason", "backend", "wall_time_s"];

/// The table of `gearsweep speed-sweep`'s `results.csv`: one row per speed, per-gauge
/// dynamic coefficients and per-bearing operating points (`b1_…` to `b4_…`, empty at a
/// linear support), then Newton iterations, wall time, the minimum total mesh force
/// `min_mesh_force_n` (N) and the step halvings `halvings` of each case.
pub fn speed_sweep_table(results: &[CaseResult]) -> Table {
    let gauges = results.first().map(|r| r.gauges.len()).unwrap_or_default();
    let mut columns: Vec<String> = [
        "speed_rad_s",
        "torque_n_m",
        "spacing_mm",
        "status",
        "dynamic_coefficient_max",
    ]
    .map(String::from)
    .to_vec();
    columns.extend((1..=gauges).map(|i| format!("dynamic_coefficient_g{i}")));
    columns.extend(["dte_rms_um", "dte_peak_to_peak_um", "mesh_force_factor"].map(String::from));
    for b in 1..=4 {
        for q in [
            "eccentricity",
            "attitude_deg",
            "temperature_c",
            "viscosity_pa_s",
            "force_n",
            "x_um",
            "y_um",
            "min_film_um",
        ] {
            columns.push(format!("b{b}_{q}"));
        }
    }
    columns.extend(["newton_iterations_mean", "wall_time_s", "min_mesh_force_n", "halvings"].map(String::from));
    let n = Cell::Number;
    let rows = results
        .iter()
        .map(|r| {
            let max = r.dynamic_coefficient.iter().cloned().fold(f64::NAN, f64::max);
            let mut row = vec![
                n(r.speed_rad_s),
                n(r.torque_n_m),
                n(r.spacing_mm),
                Cell::Text(r.status.clone()),
                n(max),
            ];
            row.extend(r.dynamic_coefficient.iter().map(|&v| n(v)));
            row.extend([n(r.dte_rms_um), n(r.dte_peak_to_peak_um), n(r.mesh_force_factor)]);
            // By name: a linear support (no journal bearing) leaves its columns empty.
            for b in 1..=4 {
                let name = format!("B{b}");
                match r.bearings.iter().find(|x| x.name == name) {
                    Some(x) => row.extend(
                        [
                            x.eccentricity_ratio,
                            x.attitude_angle_deg,
                            x.temperature_c,
                            x.viscosity_pa_s,
                            x.force_n,
                            x.journal_position_um[0],
                            x.journal_position_um[1],
                            x.min_film_thickness_um,
                        ]
                        .map(n),
                    ),
                    None => row.extend(std::iter::repeat_n(Cell::Empty, 8)),
                }
            }
            row.extend([
                n(r.newton_iterations_mean),
                n(r.wall_time_s),
                n(r.min_mesh_force_n),
                n(r.halvings as f64),
            ]);
            row
        })
        .collect();
    Table { columns, rows }
}

/// Writes the CSV of `dir` to `out` (the columns of [`results_table`]); returns the
/// number of rows. Streams: a first
/// pass over `results.jsonl` finds the columns and where each case's line is, a
/// second writes the rows in case order reading each line by its byte range, so
/// memory holds the column names and 16 bytes per case, not the records.
pub fn export_csv(dir: &Path, out: &Path) -> Result<usize, SweepError> {
    use std::os::unix::fs::FileExt;
    Manifest::read(dir)?;
    let path = dir.join(RESULTS);
    let mut input_cols: Vec<String> = Vec::new();
    let mut output_cols: Vec<String> = Vec::new();
    let mut known: std::collections::HashSet<String> = std::collections::HashSet::new();
    let mut locs: Vec<(u64, u64, usize)> = Vec::new();
    let add = |cols: &mut Vec<String>,
               known: &mut std::collections::HashSet<String>,
               pairs: &[(String, Option<f64>)],
               tag: char| {
        for (k, _) in pairs {
            // The record's own columns (its wall time) are not repeated from the outputs,
            // as in [`results_table`].
            if tag == 'o' && FIXED.contains(&k.as_str()) {
                continue;
            }
            if known.insert(format!("{tag}{k}")) {
                cols.push(k.clone());
            }
        }
    };
    super::records::scan(&path, |l| {
        let (ins, outs) = row_pairs(&l.value);
        add(&mut input_cols, &mut known, &ins, 'i');
        add(&mut output_cols, &mut known, &outs, 'o');
        locs.push((l.value["index"].as_u64().unwrap_or(u64::MAX), l.offset, l.len));
        Ok(())
    })?;
    locs.sort_by_key(|l| l.0);
    locs.dedup_by_key(|l| l.0);
    let src = std::fs::File::open(&path).map_err(|e| SweepError::io(&path, e))?;
    let mut f = std::io::BufWriter::new(std::fs::File::create(out).map_err(|e| SweepError::io(out, e))?);
    let mut head = vec!["case_id".to_string(), "index".to_string()];
    head.extend(input_cols.iter().cloned());
    head.extend(["status", "failure_reason", "backend", "wall_time_s"].map(String::from));
    head.extend(output_cols.iter().cloned());
    let io = |e| SweepError::io(out, e);
    writeln!(f, "{}", head.iter().map(|h| csv_text(h)).collect::<Vec<_>>().join(",")).map_err(io)?;
    let cell = |pairs: &std::collections::HashMap<String, Option<f64>>, k: &str| {
        pairs.get(k).copied().flatten().map_or(String::new(), |v| v.to_string())
    };
    let mut buf = Vec::new();
    for &(_, offset, len) in &locs {
        buf.resize(len, 0);
        src.read_exact_at(&mut buf, offset)
            .map_err(|e| SweepError::io(&path, e))?;
        let l: Value = serde_json::from_slice(&buf)
            .map_err(|e| SweepError::dir(&path, format!("changed while exporting: {e}")))?;
        let (ins, outs) = row_pairs(&l);
        let (ins, outs): (std::collections::HashMap<_, _>, std::collections::HashMap<_, _>) =
            (ins.into_iter().collect(), outs.into_iter().collect());
        let mut row = vec![csv_text(l["case_id"].as_str().unwrap_or("")), l["index"].to_string()];
        row.extend(input_cols.iter().map(|k| match input_text(&l, k) {
            Some(name) => csv_text(name),
            None => cell(&ins, k),
        }));
        row.push(csv_text(l["status"].as_str().unwrap_or("")));
        row.push(csv_text(l["failure_reason"].as_str().unwrap_or("")));
        row.push(csv_text(l["backend"].as_str().unwrap_or("")));
        row.push(l["wall_time_s"].as_f64().map_or(String::new(), |v| v.to_string()));
        row.extend(output_cols.iter().map(|k| cell(&outs, k)));
        writeln!(f, "{}", row.join(",")).map_err(io)?;
    }
    f.flush().map_err(io)?;
    Ok(locs.len())
}

/// The flattened numeric inputs and outputs of a record.
type Pairs = Vec<(String, Option<f64>)>;

/// The flattened numeric inputs and outputs of record `l` (dotted keys).
fn row_pairs(l: &Value) -> (Pairs, Pairs) {
    let outs = if l["outputs"].is_null() {
        Vec::new()
    } else {
        flatten_numbers(&l["outputs"])
    };
    (input_pairs(l), outs)
}

/// The inputs of record `l`: a number, or for a choice axis (a name, e.g.
/// `bearings.pinion.model`) `None` here, its text read by [`input_text`].
fn input_pairs(l: &Value) -> Pairs {
    l["inputs"]
        .as_object()
        .map(|m| m.iter().map(|(k, v)| (k.clone(), v.as_f64())).collect())
        .unwrap_or_default()
}

/// The name recorded for a choice axis's input `k` of record `l`, if it is one.
fn input_text<'a>(l: &'a Value, k: &str) -> Option<&'a str> {
    l["inputs"][k].as_str()
}
