//! CSV from a result directory's JSON lines: one row per case, in case order; the
//! inputs, then status, failure reason, backend and wall time, then every numeric
//! output flattened to a dotted column (`bearings.0.temperature_c`,
//! `dynamic_coefficient.2`). Parquet is not built (see docs/sweeps.md).

use super::runner::{read_results, Manifest, RESULTS};
use super::SweepError;
use serde_json::Value;
use std::io::Write;
use std::path::Path;

/// Flattens the numbers of `v` into `(dotted key, value)` pairs (strings and booleans are skipped).
pub fn flatten_numbers(prefix: &str, v: &Value, out: &mut Vec<(String, Option<f64>)>) {
    let join = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                flatten_numbers(&join(k), x, out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                flatten_numbers(&join(&i.to_string()), x, out);
            }
        }
        Value::Number(n) => out.push((prefix.to_string(), n.as_f64())),
        Value::Null => out.push((prefix.to_string(), None)),
        _ => {}
    }
}

fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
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

/// Writes the CSV of `dir` to `out`; returns the number of rows. Streams: a first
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
        row.extend(input_cols.iter().map(|k| cell(&ins, k)));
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

fn row_pairs(l: &Value) -> (Pairs, Pairs) {
    let mut ins = Vec::new();
    flatten_numbers("", &l["inputs"], &mut ins);
    let mut outs = Vec::new();
    if !l["outputs"].is_null() {
        flatten_numbers("", &l["outputs"], &mut outs);
    }
    (ins, outs)
}
