//! Deterministic expansion of a [`Sweep`] into cases, case ids, and applying
//! `path = value` onto a rig config through its JSON form (then re-validating).

use super::spec::{fmt_num, AxisDomain, Sweep};
use super::SweepError;
use crate::config::{ConfigError, RigConfig};
use serde_json::Value;

/// One case of a sweep: its position in the expansion and the values of the swept paths.
#[derive(Debug, Clone, PartialEq)]
pub struct Case {
    /// Position in the expansion (0-based); stable for a given spec hash.
    pub index: usize,
    /// `c` + the index, zero-padded to the width of the case count.
    pub id: String,
    /// Values of [`Sweep::paths`], in that order.
    pub values: Vec<f64>,
}

/// The id of case `index` in a sweep of `count` cases.
pub fn case_id(index: usize, count: usize) -> String {
    let width = count.saturating_sub(1).max(1).to_string().len().max(4);
    format!("c{index:0width$}")
}

impl Sweep {
    /// Case `index` (< [`Sweep::count`]). Grid order: the last axis varies fastest.
    pub fn case(&self, index: usize) -> Case {
        let values = match &self.table {
            Some(rows) => rows[index].clone(),
            None => {
                let mut rest = index;
                let mut vals = vec![0.0; self.domains.len()];
                for (slot, d) in vals.iter_mut().zip(&self.domains).rev() {
                    let AxisDomain::Discrete(v) = d else {
                        unreachable!("grids are discrete")
                    };
                    *slot = v[rest % v.len()];
                    rest /= v.len();
                }
                vals
            }
        };
        Case {
            index,
            id: case_id(index, self.count),
            values,
        }
    }

    /// All cases, in expansion order.
    pub fn cases(&self) -> impl Iterator<Item = Case> + '_ {
        (0..self.count).map(|i| self.case(i))
    }

    /// The rig config of a case: the base with the case's values applied, validated.
    /// The error names the case, the path(s) and the config key that broke.
    pub fn config_of(&self, case: &Case) -> Result<RigConfig, SweepError> {
        let mut v = self.base.clone();
        for (p, &x) in self.paths.iter().zip(&case.values) {
            apply_number(&mut v, &case.id, p, x)?;
        }
        config_from_value(v).map_err(|source| SweepError::Config {
            key: case.id.clone(),
            path: self.paths.join(", "),
            value: format!("{:?}", case.values),
            source: Box::new(source),
        })
    }

    /// `{path: value}` of a case, for result records.
    pub fn inputs_json(&self, case: &Case) -> serde_json::Map<String, Value> {
        self.paths
            .iter()
            .zip(&case.values)
            .map(|(p, &x)| (p.clone(), number(x)))
            .collect()
    }
}

/// A JSON number (null for a non-finite value, which JSON cannot hold).
pub fn number(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

/// Rounds to 12 significant digits (so that 0.1 + 2 × 0.1 reads 0.3).
pub fn round_sig(x: f64) -> f64 {
    if !x.is_finite() || x == 0.0 {
        return x;
    }
    format!("{x:.11e}").parse().unwrap_or(x)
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

/// Sets the number at dotted `path` (object keys, list indices) in a config's JSON.
/// The key must hold a number (or be absent/null in an existing object, for optional
/// keys: the config parser then decides). An integer key needs an integral value.
/// `key` is where the path comes from in the spec, for the error.
pub fn apply_number(root: &mut Value, key: &str, path: &str, x: f64) -> Result<(), SweepError> {
    let err = |problem: String| SweepError::Path {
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
        other => return Err(err(format!("is {}, not a number", kind(other)))),
    };
    *cur = new;
    Ok(())
}

/// The pinion speeds `from..=to` by `step` (rad/s) of a speed sweep; at most 100000.
pub fn speed_range(from: f64, to: f64, step: f64) -> Result<Vec<f64>, ConfigError> {
    if !(from.is_finite() && to.is_finite() && step.is_finite()) || from <= 0.0 || to < from || step <= 0.0 {
        return Err(ConfigError::invalid(
            "from, to, step",
            format!("{from}, {to}, {step}"),
            "need 0 < from ≤ to and step > 0",
        ));
    }
    let n = ((to - from) / step + 1e-9).floor() as usize + 1;
    if n > 100_000 {
        return Err(ConfigError::invalid(
            "step",
            step,
            format!("{n} speeds is more than 100000"),
        ));
    }
    Ok((0..n).map(|i| from + i as f64 * step).collect())
}
