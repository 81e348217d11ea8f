//! Dotted JSON paths onto a rig config's JSON form: setting a number at `path`
//! ([`apply_number`]), parsing and validating the result ([`config_from_value`]), and
//! the number formatting of the specs (JSON numbers, 12 significant digits). Shared by
//! the sweep spec and its case expansion (and the calibration/optimisation specs).

use super::{SpecKind, SweepError};
use crate::config::{ConfigError, RigConfig};
use serde_json::Value;

/// Formats a number for messages.
pub(crate) fn fmt_num(x: f64) -> String {
    format!("{x}")
}

/// A JSON number (null for a non-finite value, which JSON cannot hold).
pub fn number(x: f64) -> Value {
    crate::result_dir::json_f64::number(x)
}

/// Rounds to 12 significant digits (so that 0.1 + 2 × 0.1 reads 0.3).
pub fn round_sig(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{x:.11e}").parse().unwrap_or(x)
}

/// Whether a config error at `error_key` is about the config path `path` itself (the
/// key, a key below it, or the object above it that names an unknown key), and not
/// about another key that another axis or case may set.
pub fn error_is_about(error_key: &str, path: &str) -> bool {
    error_key == path || error_key.starts_with(&format!("{path}.")) || path.starts_with(error_key)
}

/// Parses a config from its JSON form and validates it (errors name the config key).
pub fn config_from_value(v: Value) -> Result<RigConfig, ConfigError> {
    let cfg: RigConfig = serde_path_to_error::deserialize(v).map_err(|e| ConfigError::Parse {
        key: e.path().to_string(),
        message: e.into_inner().to_string(),
    })?;
    cfg.validate()?;
    Ok(cfg)
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "an object",
    }
}

/// The slot at dotted `path` (object keys, list indices) in a config's JSON: an
/// existing value, or a new null for a key an existing object lacks (an optional key:
/// the config parser then decides). `err` words a path that does not exist.
fn slot_at<'v>(
    root: &'v mut Value,
    path: &str,
    err: &dyn Fn(String) -> SweepError,
) -> Result<&'v mut Value, SweepError> {
    let segs: Vec<&str> = path.split('.').collect();
    if path.is_empty() || segs.iter().any(|s| s.is_empty()) {
        return Err(err("is not a dotted path (empty segment)".into()));
    }
    let mut cur = root;
    let mut done = String::new();
    for (i, seg) in segs.iter().enumerate() {
        let last = i + 1 == segs.len();
        let here = if done.is_empty() {
            "the config".to_string()
        } else {
            format!("`{done}`")
        };
        cur = match cur {
            Value::Object(m) => {
                if !m.contains_key(*seg) {
                    if last {
                        m.insert(seg.to_string(), Value::Null);
                    } else {
                        return Err(err(format!("does not exist: {here} has no key `{seg}`")));
                    }
                }
                m.get_mut(*seg).expect("present")
            }
            Value::Array(a) => {
                let n = a.len();
                match seg.parse::<usize>() {
                    Ok(j) if j < n => &mut a[j],
                    _ => {
                        return Err(err(format!(
                            "does not exist: {here} is a list of {n}, `{seg}` is no index in it"
                        )))
                    }
                }
            }
            other => {
                return Err(err(format!("does not exist: {here} is {}, not an object", kind(other))));
            }
        };
        if !done.is_empty() {
            done.push('.');
        }
        done.push_str(seg);
    }
    Ok(cur)
}

/// Sets the text at dotted `path` (a choice axis: `bearings.pinion.model`). The key
/// must hold a string, or be absent in an existing object (an optional key with its
/// default left out of the config's JSON); the config parser then checks the name.
pub fn apply_text(root: &mut Value, key: &str, path: &str, text: &str) -> Result<(), SweepError> {
    let err = |problem: String| SweepError::Path {
        spec: SpecKind::Sweep,
        key: key.to_string(),
        path: path.to_string(),
        problem,
    };
    let cur = slot_at(root, path, &err)?;
    match &*cur {
        Value::String(_) | Value::Null => {
            *cur = Value::String(text.to_string());
            Ok(())
        }
        other => Err(err(format!(
            "is {}, not a name: sweep it with values, range or linspace",
            kind(other)
        ))),
    }
}

/// Sets the number at dotted `path` (object keys, list indices) in a config's JSON.
/// The key must hold a number (or be absent/null in an existing object, for optional
/// keys: the config parser then decides). An integer key needs an integral value.
/// `key` is where the path comes from in the spec, for the error.
pub fn apply_number(root: &mut Value, key: &str, path: &str, x: f64) -> Result<(), SweepError> {
    let err = |problem: String| SweepError::Path {
        spec: SpecKind::Sweep,
        key: key.to_string(),
        path: path.to_string(),
        problem,
    };
    if !x.is_finite() {
        return Err(SweepError::invalid(
            key,
            fmt_num(x),
            format!("`{path}` needs a finite number"),
        ));
    }
    let cur = slot_at(root, path, &err)?;
    let new = match &*cur {
        Value::Number(n) if n.is_u64() || n.is_i64() => {
            if x.fract() != 0.0 || x.abs() > 9.0e15 {
                return Err(SweepError::invalid(
                    key,
                    fmt_num(x),
                    format!("`{path}` is an integer key: give a whole number"),
                ));
            }
            if x < 0.0 {
                Value::from(x as i64)
            } else {
                Value::from(x as u64)
            }
        }
        // An absent optional key may be an integer one (`shafts.elements_per_shaft`):
        // a whole number goes in as an integer, which float keys accept as well.
        Value::Null if x.fract() == 0.0 && x.abs() <= 9.0e15 => {
            if x < 0.0 {
                Value::from(x as i64)
            } else {
                Value::from(x as u64)
            }
        }
        Value::Number(_) | Value::Null => number(x),
        Value::String(_) => return Err(err("is a string, not a number: sweep a name with `choices`".into())),
        other => return Err(err(format!("is {}, not a number", kind(other)))),
    };
    *cur = new;
    Ok(())
}
