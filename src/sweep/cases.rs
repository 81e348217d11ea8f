//! Deterministic expansion of a [`Sweep`] into cases, case ids, and applying
//! `path = value` onto a rig config through its JSON form (then re-validating).

pub use super::json_path::{apply_number, apply_text, config_from_value, number, round_sig};
use super::spec::steps::{step_count, steps};
use super::spec::{AxisDomain, Sweep};
use super::{SpecKind, SweepError};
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
        for (i, (p, &x)) in self.paths.iter().zip(&case.values).enumerate() {
            match self.choice(i, x) {
                Some(name) => apply_text(&mut v, &case.id, p, name)?,
                None => apply_number(&mut v, &case.id, p, x)?,
            }
        }
        config_from_value(v).map_err(|source| SweepError::Config {
            spec: SpecKind::Sweep,
            key: case.id.clone(),
            path: self.paths.join(", "),
            value: format!("{:?}", self.inputs_json(case).values().collect::<Vec<_>>()),
            source: Box::new(source),
        })
    }

    /// The config that decides the sweep's backend ([`crate::backend::BackendChoice::for_rig`]):
    /// the first one a choice axis makes that needs the CPU backend (a `jfo_2d`
    /// bearing), each name applied alone onto the base, else the base.
    pub fn backend_config(&self) -> RigConfig {
        let base = self.base_config();
        if crate::backend::factory::cpu_only_reason(&base).is_some() {
            return base;
        }
        for (p, names) in self.paths.iter().zip(&self.choices) {
            for name in names.iter().flatten() {
                let mut v = self.base.clone();
                let Ok(()) = apply_text(&mut v, "", p, name) else {
                    continue;
                };
                if let Ok(cfg) = config_from_value(v) {
                    if crate::backend::factory::cpu_only_reason(&cfg).is_some() {
                        return cfg;
                    }
                }
            }
        }
        base
    }

    /// The name that case value `x` stands for on path `i`, when that path is a choice
    /// axis (its values are the names' indices).
    pub fn choice(&self, i: usize, x: f64) -> Option<&str> {
        let names = self.choices.get(i)?.as_ref()?;
        names.get(x as usize).map(String::as_str)
    }

    /// The coordinate of a recorded input on path `i` (maps, report tables): the number,
    /// or a choice's index in its axis (NaN when neither).
    pub fn input_coordinate(&self, i: usize, v: &Value) -> f64 {
        if let Some(x) = v.as_f64() {
            return x;
        }
        let names = self.choices.get(i).and_then(Option::as_ref);
        match (names, v.as_str()) {
            (Some(names), Some(s)) => names.iter().position(|n| n == s).map_or(f64::NAN, |j| j as f64),
            _ => f64::NAN,
        }
    }

    /// The name of path `i` on a figure's axis: the path, and for a choice axis what
    /// its coordinates stand for (`bearings.pinion.model (0 rhode_li, 1 jfo_2d)`).
    pub fn axis_label(&self, i: usize) -> String {
        match self.choices.get(i).and_then(Option::as_ref) {
            Some(names) => {
                let legend: Vec<String> = names.iter().enumerate().map(|(j, n)| format!("{j} {n}")).collect();
                format!("{} ({})", self.paths[i], legend.join(", "))
            }
            None => self.paths[i].clone(),
        }
    }

    /// `{path: value}` of a case, for result records: a number, or a choice axis's name.
    pub fn inputs_json(&self, case: &Case) -> serde_json::Map<String, Value> {
        self.paths
            .iter()
            .zip(&case.values)
            .enumerate()
            .map(|(i, (p, &x))| {
                let v = self
                    .choice(i, x)
                    .map_or_else(|| number(x), |n| Value::String(n.to_string()));
                (p.clone(), v)
            })
            .collect()
    }
}

/// The pinion speeds `from..=to` by `step` (rad/s) of a speed sweep, as computed
/// (not rounded); at most 100000.
pub fn speed_range(from: f64, to: f64, step: f64) -> Result<Vec<f64>, ConfigError> {
    if !(from.is_finite() && to.is_finite() && step.is_finite()) || from <= 0.0 || to < from || step <= 0.0 {
        return Err(ConfigError::invalid(
            "from, to, step",
            format!("{from}, {to}, {step}"),
            "need 0 < from ≤ to and step > 0",
        ));
    }
    let n = step_count(from, to, step) as usize;
    if n > 100_000 {
        return Err(ConfigError::invalid(
            "step",
            step,
            format!("{n} speeds is more than 100000"),
        ));
    }
    // As computed, not rounded: the speeds speed-sweep has always run (the specs'
    // ranges round, `spec::steps::rounded_steps`).
    Ok(steps(from, step, n).collect())
}
