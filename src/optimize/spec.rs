//! The optimisation spec (JSON, docs/optimize.md): base config, design variables,
//! operating points, objectives (case outputs reduced over the operating points),
//! constraints and search settings. Every check names the spec key, the value and the
//! rule, and runs before anything is evaluated.

mod measure;

use self::measure::check_measure;
pub use self::measure::{measure_name, reduce, BaselineWord, Constraint, Limit, Measure, Objective, Output, Reduce};
use super::OptimizeError;
use crate::config::RigConfig;
use crate::search::{Space, Variable};
use crate::sweep::cases::config_from_value;
pub use crate::sweep::spec::search_spec::apply_value;
use crate::sweep::spec::search_spec::{
    check_bounds, check_ends, check_spacing, check_speeds, check_torque, check_variable_path, named_base,
};
use crate::sweep::spec::{parse_json, read_spec, struct_hash, Base};
use crate::sweep::{SpecKind, SweepError};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// An optimisation spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OptimizeSpec {
    /// Name (used for the default output folder).
    pub name: String,
    /// Free text.
    #[serde(default)]
    pub description: String,
    /// Base config: `{"builtin": "paper_spur"}`, `{"path": "rig.json"}` (relative to the
    /// spec's folder) or `{"inline": {...}}`.
    pub base: Base,
    /// Config values set on the base before anything else (dotted path → number), e.g.
    /// shorter runs: `simulation.mesh_periods`. Not written into `best.json`.
    #[serde(default)]
    pub set: BTreeMap<String, f64>,
    /// The design variables (at least one).
    pub variables: Vec<DesignVariable>,
    /// Where every candidate is evaluated.
    #[serde(default)]
    pub operating_points: OperatingPoints,
    /// One objective (single best) or two (Pareto front); all minimised.
    pub objectives: Vec<Objective>,
    /// Constraints: a candidate that breaks one is infeasible, with the reason recorded.
    #[serde(default)]
    pub constraints: Vec<Constraint>,
    /// Search settings.
    #[serde(default)]
    pub search: SearchSettings,
}

/// One design variable: a dotted config path (as in sweep specs) that is continuous
/// (`min`, `max`), integer (`"type": "integer"`, `min`, `max`) or a choice list
/// (`choices`: any JSON values, e.g. `["linear", "parabolic"]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct DesignVariable {
    /// Dotted path of the config key.
    pub path: String,
    /// Further paths set to the same value (e.g. the same relief on both gears).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub also: Vec<String>,
    /// `continuous` (default), `integer` or `choice` (implied by `choices`).
    #[serde(default, rename = "type")]
    pub kind: VariableKind,
    /// Lower bound (continuous and integer; config units).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min: Option<f64>,
    /// Upper bound (continuous and integer; config units).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max: Option<f64>,
    /// The values of a choice variable.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choices: Option<Vec<Value>>,
}

/// Kind of a design variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum VariableKind {
    /// A real value in [min, max].
    #[default]
    Continuous,
    /// A whole number in [min, max].
    Integer,
    /// One of `choices`.
    Choice,
}

/// The operating points every candidate is evaluated on: every torque × every speed
/// (speeds only when an objective or constraint reads a dynamic output).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct OperatingPoints {
    /// Brake torques (N·m); the base config's when left out.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub torques_n_m: Vec<f64>,
    /// Pinion speeds [from, to, step] (rad/s), for dynamic outputs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speeds_rad_s: Option<[f64; 3]>,
    /// Bearing spacing E_p (mm); the base config's when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing_mm: Option<f64>,
}

/// Search settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SearchSettings {
    /// Seed (same seed, same candidates, same answer).
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Candidates per generation (≥ 4): differential evolution for one objective,
    /// NSGA-II for two.
    #[serde(default = "default_population")]
    pub population: usize,
    /// Most generations (the first is the initial Latin hypercube).
    #[serde(default = "default_generations")]
    pub generations: usize,
    /// Stop before a generation that would take the candidates evaluated past this.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_evaluations: Option<usize>,
    /// Stop after the generation during which this wall time (s) of this invocation
    /// passed (not deterministic: a resumed run counts afresh).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_wall_s: Option<f64>,
    /// Stop when the best objective (one objective) or the Pareto front (two) has not
    /// improved by more than `stagnation_tolerance` for this many generations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stagnation_generations: Option<usize>,
    /// Relative improvement below which a generation counts as stagnant (default 1e-4).
    #[serde(default = "default_stagnation_tol")]
    pub stagnation_tolerance: f64,
    /// Mesh positions per mesh period of the quasi-static analyses (static outputs).
    #[serde(default = "default_positions")]
    pub static_positions: usize,
}

fn default_seed() -> u64 {
    1
}
fn default_population() -> usize {
    16
}
fn default_generations() -> usize {
    20
}
fn default_stagnation_tol() -> f64 {
    1e-4
}
fn default_positions() -> usize {
    64
}

impl Default for SearchSettings {
    fn default() -> Self {
        SearchSettings {
            seed: default_seed(),
            population: default_population(),
            generations: default_generations(),
            max_evaluations: None,
            max_wall_s: None,
            stagnation_generations: None,
            stagnation_tolerance: default_stagnation_tol(),
            static_positions: default_positions(),
        }
    }
}

/// A checked optimisation.
#[derive(Debug, Clone)]
pub struct Optimization {
    /// The spec as given.
    pub spec: OptimizeSpec,
    /// Base config as JSON, `set` applied.
    pub base: Value,
    /// Base config, `set` applied.
    pub base_config: RigConfig,
    /// Search space (one variable per design variable).
    pub space: Space,
    /// Torques of the operating points (N·m).
    pub torques: Vec<f64>,
    /// Speeds of the operating points (rad/s; empty when no output is dynamic).
    pub speeds: Vec<f64>,
    /// Bearing spacing (mm).
    pub spacing_mm: f64,
    /// Spec hash (FNV-1a of the canonical JSON).
    pub hash: String,
    /// Folder of the spec file.
    pub dir: PathBuf,
}

fn invalid(key: impl Into<String>, value: impl std::fmt::Display, rule: impl Into<String>) -> SweepError {
    SweepError::invalid(key, value, rule)
}

impl Optimization {
    /// Reads and checks a spec file.
    pub fn load(path: &Path) -> Result<Optimization, OptimizeError> {
        let (text, dir) = read_spec(path)?;
        Optimization::from_json_str(&text, dir)
    }

    /// Parses and checks a spec (`dir`: its folder, for relative paths).
    pub fn from_json_str(text: &str, dir: &Path) -> Result<Optimization, OptimizeError> {
        let spec = parse_json(text).map_err(|e| e.in_spec(SpecKind::Optimization))?;
        Optimization::from_spec(spec, dir)
    }

    /// The value variable `i` takes at `x` (its decoded search coordinate): the number,
    /// or the choice.
    pub fn value_of(&self, i: usize, x: f64) -> Value {
        let v = &self.spec.variables[i];
        match &v.choices {
            Some(c) => c[(x as usize).min(c.len() - 1)].clone(),
            None => crate::sweep::cases::number(crate::sweep::cases::round_sig(x)),
        }
    }

    /// A candidate's config JSON: the base (`set` applied) with the variables' values.
    pub fn candidate_value(&self, x: &[f64]) -> Result<Value, OptimizeError> {
        let mut v = self.base.clone();
        for (i, (dv, &xi)) in self.spec.variables.iter().zip(x).enumerate() {
            let val = self.value_of(i, xi);
            for p in std::iter::once(&dv.path).chain(&dv.also) {
                apply_value(&mut v, &format!("variables[{i}].path"), p, &val)
                    .map_err(|e| e.in_spec(SpecKind::Optimization))?;
            }
        }
        Ok(v)
    }

    /// A candidate's config (an error naming the config key if the values make it invalid).
    pub fn candidate_config(&self, x: &[f64]) -> Result<RigConfig, String> {
        let v = self.candidate_value(x).map_err(|e| e.to_string())?;
        config_from_value(v).map_err(|e| e.to_string())
    }

    /// Every measure of the spec: objectives, then constraints.
    pub fn measures(&self) -> impl Iterator<Item = &Measure> {
        self.spec
            .objectives
            .iter()
            .map(|o| &o.measure)
            .chain(self.spec.constraints.iter().map(|c| &c.measure))
    }

    /// Whether any objective or constraint needs dynamic runs.
    pub fn dynamic(&self) -> bool {
        self.measures().any(|m| m.output.dynamic())
    }

    /// Checks a parsed spec; its errors name the optimisation spec.
    pub fn from_spec(spec: OptimizeSpec, dir: &Path) -> Result<Optimization, OptimizeError> {
        Ok(Optimization::checked(spec, dir).map_err(|e| e.in_spec(SpecKind::Optimization))?)
    }

    /// Checks a parsed spec (the errors as the shared readers say them).
    fn checked(spec: OptimizeSpec, dir: &Path) -> Result<Optimization, SweepError> {
        let (base, base_config) = named_base(&spec.name, "optimisation", &spec.base, &spec.set, dir)?;
        let space = design_space(&spec.variables, &base)?;
        let op = &spec.operating_points;
        let torques = if op.torques_n_m.is_empty() {
            vec![base_config.operating.torque_n_m]
        } else {
            op.torques_n_m.clone()
        };
        for (j, &t) in torques.iter().enumerate() {
            let key = format!("operating_points.torques_n_m[{j}]");
            check_torque(&key, t)?;
            if torques[..j].contains(&t) {
                return Err(invalid(key, t, "is given twice"));
            }
        }
        let spacing_mm = match op.spacing_mm {
            Some(s) => check_spacing("operating_points.spacing_mm", s)?,
            None => base_config.shafts.bearing_spacing_mm,
        };
        let n_obj = spec.objectives.len();
        if !(1..=2).contains(&n_obj) {
            return Err(invalid(
                "objectives",
                format!("{n_obj} objectives"),
                "give one objective (single best) or two (Pareto front)",
            ));
        }
        let measures: Vec<(String, &Measure)> = spec
            .objectives
            .iter()
            .enumerate()
            .map(|(i, o)| (format!("objectives[{i}]"), &o.measure))
            .chain(
                spec.constraints
                    .iter()
                    .enumerate()
                    .map(|(i, c)| (format!("constraints[{i}]"), &c.measure)),
            )
            .collect();
        let any_dynamic = measures.iter().any(|(_, m)| m.output.dynamic());
        let speeds = match (op.speeds_rad_s, any_dynamic) {
            (Some(r), _) => {
                let speeds = check_speeds("operating_points.speeds_rad_s", r)?;
                if any_dynamic {
                    speeds
                } else {
                    Vec::new()
                }
            }
            (None, true) => {
                return Err(invalid(
                    "operating_points.speeds_rad_s",
                    "null",
                    "a dynamic output (dynamic_coefficient_max, dte_rms_um, …) needs speeds [from, to, step]",
                ))
            }
            (None, false) => Vec::new(),
        };
        for (key, m) in &measures {
            check_measure(key, m, &torques, &speeds)?;
        }
        check_limits(&spec.constraints)?;
        check_search(&spec.search)?;
        let hash = struct_hash(&spec);
        Ok(Optimization {
            spec,
            base,
            base_config,
            space,
            torques,
            speeds,
            spacing_mm,
            hash,
            dir: dir.to_path_buf(),
        })
    }
}

/// The search space of the design variables, checked: every path (and `also` path) an
/// existing key of the base (a number unless the variable is a choice) set by one
/// variable only, the bounds (or choices) of each kind, and every end value (both
/// bounds, every choice) giving a valid config with the base.
fn design_space(variables: &[DesignVariable], base: &Value) -> Result<Space, SweepError> {
    if variables.is_empty() {
        return Err(invalid("variables", "[]", "give at least one design variable"));
    }
    let mut space = Space::default();
    let mut seen = Vec::new();
    for (i, dv) in variables.iter().enumerate() {
        let key = format!("variables[{i}]");
        for p in std::iter::once(&dv.path).chain(&dv.also) {
            check_variable_path(
                &format!("{key}.path"),
                p,
                base,
                dv.choices.is_none(),
                &mut seen,
                "variables",
            )?;
        }
        space.variables.push((dv.path.clone(), variable_of(&key, dv)?));
    }
    // Every value a variable can take must give a valid config with the base.
    for (i, (dv, (_, var))) in variables.iter().zip(&space.variables).enumerate() {
        let ends: Vec<(String, Value)> = match (&dv.choices, var) {
            (Some(c), _) => c
                .iter()
                .enumerate()
                .map(|(j, v)| (format!("variables[{i}].choices[{j}]"), v.clone()))
                .collect(),
            (None, v) => [("min", 0.0), ("max", 1.0)]
                .into_iter()
                .map(|(b, u)| (format!("variables[{i}].{b}"), Value::from(v.decode(u))))
                .collect(),
        };
        let paths: Vec<&String> = std::iter::once(&dv.path).chain(&dv.also).collect();
        check_ends(base, &paths, &ends)?;
    }
    Ok(space)
}

/// The search variable of design variable `key`: a choice (`choices`, at least two, no
/// bounds), an integer (whole-number bounds) or a continuous one (finite increasing
/// bounds).
fn variable_of(key: &str, dv: &DesignVariable) -> Result<Variable, SweepError> {
    let kind = if dv.choices.is_some() {
        VariableKind::Choice
    } else {
        dv.kind
    };
    if kind == VariableKind::Choice {
        let Some(c) = dv.choices.as_ref().filter(|c| c.len() >= 2) else {
            return Err(invalid(
                format!("{key}.choices"),
                format!("{:?}", dv.choices),
                "a choice variable needs a list of at least two values",
            ));
        };
        if dv.min.is_some() || dv.max.is_some() {
            return Err(invalid(
                format!("{key}.min"),
                format!("{:?}", dv.min),
                "a choice variable has `choices`, no bounds",
            ));
        }
        return Ok(Variable::Choice { n: c.len() });
    }
    let (Some(min), Some(max)) = (dv.min, dv.max) else {
        return Err(invalid(
            format!("{key}.min/max"),
            format!("[{:?}, {:?}]", dv.min, dv.max),
            "a continuous or integer variable needs both bounds",
        ));
    };
    check_bounds(key, min, max)?;
    if kind == VariableKind::Continuous {
        return Ok(Variable::Continuous { min, max, log: false });
    }
    if min.fract() != 0.0 || max.fract() != 0.0 {
        return Err(invalid(
            format!("{key}.min/max"),
            format!("[{min}, {max}]"),
            "an integer variable needs whole-number bounds",
        ));
    }
    Ok(Variable::Integer {
        min: min as i64,
        max: max as i64,
    })
}

/// Refuses a constraint without a limit, and a numeric limit that is not finite.
fn check_limits(constraints: &[Constraint]) -> Result<(), SweepError> {
    for (i, c) in constraints.iter().enumerate() {
        if c.at_most.is_none() && c.at_least.is_none() {
            return Err(invalid(
                format!("constraints[{i}]"),
                c.measure.output.name(),
                "give `at_most` and/or `at_least` (a number or \"baseline\")",
            ));
        }
        for (k, l) in [("at_most", &c.at_most), ("at_least", &c.at_least)] {
            if let Some(Limit::Value(x)) = l {
                if !x.is_finite() {
                    return Err(invalid(format!("constraints[{i}].{k}"), x, "must be finite"));
                }
            }
        }
    }
    Ok(())
}

/// Refuses search settings outside their ranges (population, generations, the stop
/// rules, the static positions).
fn check_search(s: &SearchSettings) -> Result<(), SweepError> {
    if s.population < 4 {
        return Err(invalid(
            "search.population",
            s.population,
            "needs at least 4 candidates",
        ));
    }
    if s.generations == 0 {
        return Err(invalid("search.generations", 0, "needs at least 1 generation"));
    }
    if let Some(m) = s.max_evaluations {
        if m < s.population {
            return Err(invalid(
                "search.max_evaluations",
                m,
                format!("must allow at least one generation (population = {})", s.population),
            ));
        }
    }
    if let Some(w) = s.max_wall_s {
        if !(w.is_finite() && w > 0.0) {
            return Err(invalid("search.max_wall_s", w, "must be a positive number of seconds"));
        }
    }
    if s.stagnation_generations == Some(0) {
        return Err(invalid("search.stagnation_generations", 0, "must be at least 1"));
    }
    if !(s.stagnation_tolerance.is_finite() && s.stagnation_tolerance >= 0.0) {
        return Err(invalid(
            "search.stagnation_tolerance",
            s.stagnation_tolerance,
            "must be ≥ 0",
        ));
    }
    if !(8..=4096).contains(&s.static_positions) {
        return Err(invalid(
            "search.static_positions",
            s.static_positions,
            "must lie in [8, 4096]",
        ));
    }
    Ok(())
}
