//! The optimisation spec (JSON, docs/optimize.md): base config, design variables,
//! operating points, objectives (case outputs reduced over the operating points),
//! constraints and search settings. Every check names the spec key, the value and the
//! rule, and runs before anything is evaluated.

use crate::config::RigConfig;
use crate::search::{Space, Variable};
use crate::sweep::cases::{apply_number, config_from_value};
use crate::sweep::spec::Base;
use crate::sweep::SweepError;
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

/// A case output an objective or constraint reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Output {
    /// Quasi-static transmission error, peak-to-peak over a mesh period (µm); per torque.
    StaticTePeakToPeakUm,
    /// Quasi-static transmission error, RMS about its mean (µm); per torque.
    StaticTeRmsUm,
    /// Largest quasi-static root stress ratio σ/σ_ref of the gauges; per torque.
    StaticRootStressRatioMax,
    /// Largest dynamic coefficient of the gauges; per torque and speed.
    DynamicCoefficientMax,
    /// Largest dynamic root stress ratio (dynamic coefficient × static ratio) of the
    /// gauges; per torque and speed.
    RootStressRatioMax,
    /// Dynamic transmission error RMS (µm); per torque and speed.
    DteRmsUm,
    /// Dynamic transmission error peak-to-peak (µm); per torque and speed.
    DtePeakToPeakUm,
    /// Dynamic mesh force factor (max / static); per torque and speed.
    MeshForceFactor,
    /// Smallest dynamic film thickness of the bearings (µm); per torque and speed.
    MinFilmThicknessUm,
    /// Hottest bearing (°C); per torque and speed.
    BearingTemperatureC,
    /// Contact loss: 1 where the total mesh force drops to 0 (every slice of the
    /// contact open) at some step of the output window, else 0; per torque and speed
    /// (`reduce: "max"`: whether any operating point loses contact, `"mean"`: the
    /// share of operating points that do).
    ContactLost,
}

impl Output {
    /// Every output, in spec-name order.
    pub const ALL: [Output; 11] = [
        Output::StaticTePeakToPeakUm,
        Output::StaticTeRmsUm,
        Output::StaticRootStressRatioMax,
        Output::DynamicCoefficientMax,
        Output::RootStressRatioMax,
        Output::DteRmsUm,
        Output::DtePeakToPeakUm,
        Output::MeshForceFactor,
        Output::MinFilmThicknessUm,
        Output::BearingTemperatureC,
        Output::ContactLost,
    ];
    /// The spec name.
    pub fn name(self) -> &'static str {
        match self {
            Output::StaticTePeakToPeakUm => "static_te_peak_to_peak_um",
            Output::StaticTeRmsUm => "static_te_rms_um",
            Output::StaticRootStressRatioMax => "static_root_stress_ratio_max",
            Output::DynamicCoefficientMax => "dynamic_coefficient_max",
            Output::RootStressRatioMax => "root_stress_ratio_max",
            Output::DteRmsUm => "dte_rms_um",
            Output::DtePeakToPeakUm => "dte_peak_to_peak_um",
            Output::MeshForceFactor => "mesh_force_factor",
            Output::MinFilmThicknessUm => "min_film_thickness_um",
            Output::BearingTemperatureC => "bearing_temperature_c",
            Output::ContactLost => "contact_lost",
        }
    }
    /// Needs dynamic runs (per speed); else one quasi-static analysis per torque.
    pub fn dynamic(self) -> bool {
        !matches!(
            self,
            Output::StaticTePeakToPeakUm | Output::StaticTeRmsUm | Output::StaticRootStressRatioMax
        )
    }
}

/// How the values of an output over the operating points become one number.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum Reduce {
    /// Largest value.
    #[default]
    Max,
    /// Smallest value.
    Min,
    /// Arithmetic mean.
    Mean,
    /// Root mean square.
    Rms,
    /// The `quantile` (0–1) by linear interpolation between order statistics.
    Quantile,
}

/// A reduced output: which output, over which of the operating points, reduced how.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Measure {
    /// The case output.
    pub output: Output,
    /// Reduction over the operating points (default `max`).
    #[serde(default)]
    pub reduce: Reduce,
    /// The quantile of `reduce: "quantile"` (0–1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub quantile: Option<f64>,
    /// Only this torque of the operating points (N·m); all torques when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_n_m: Option<f64>,
    /// Only the speeds in [lo, hi] (rad/s) of the operating points; all when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_window_rad_s: Option<[f64; 2]>,
}

/// An objective (minimised).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Objective {
    /// Name in outputs (default: output, reduction and torque).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// What is minimised.
    #[serde(flatten)]
    pub measure: Measure,
}

/// A limit: a number, or `"baseline"` (the base design's value of the same measure).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
pub enum Limit {
    /// A fixed value in the output's units.
    Value(f64),
    /// The baseline's value.
    Baseline(BaselineWord),
}

/// The word `baseline`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum BaselineWord {
    /// The base design's value.
    Baseline,
}

/// A constraint on a reduced output: `at_most` and/or `at_least`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Constraint {
    /// Name in outputs (default: output, reduction and torque).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// What is constrained.
    #[serde(flatten)]
    pub measure: Measure,
    /// Upper limit (number or "baseline").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_most: Option<Limit>,
    /// Lower limit (number or "baseline").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub at_least: Option<Limit>,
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

/// Sets the JSON `value` at dotted `path` of a config's JSON: a number through
/// [`apply_number`] (its checks), anything else (a choice such as `"parabolic"`) in
/// place of an existing key.
pub fn apply_value(root: &mut Value, key: &str, path: &str, value: &Value) -> Result<(), SweepError> {
    if let Some(x) = value.as_f64() {
        return apply_number(root, key, path, x);
    }
    let mut cur = root;
    for seg in path.split('.') {
        cur = match cur {
            Value::Object(m) => m.get_mut(seg),
            Value::Array(a) => seg.parse::<usize>().ok().and_then(|j| a.get_mut(j)),
            _ => None,
        }
        .ok_or_else(|| SweepError::Path {
            key: key.to_string(),
            path: path.to_string(),
            problem: format!("does not exist (no key `{seg}`)"),
        })?;
    }
    *cur = value.clone();
    Ok(())
}

impl Optimization {
    /// Reads and checks a spec file.
    pub fn load(path: &Path) -> Result<Optimization, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|e| SweepError::io(path, e))?;
        Optimization::from_json_str(&text, path.parent().unwrap_or(Path::new(".")))
    }

    /// Parses and checks a spec (`dir`: its folder, for relative paths).
    pub fn from_json_str(text: &str, dir: &Path) -> Result<Optimization, SweepError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let spec: OptimizeSpec = serde_path_to_error::deserialize(de).map_err(|e| SweepError::Parse {
            key: e.path().to_string(),
            message: e.into_inner().to_string(),
        })?;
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
    pub fn candidate_value(&self, x: &[f64]) -> Result<Value, SweepError> {
        let mut v = self.base.clone();
        for (i, (dv, &xi)) in self.spec.variables.iter().zip(x).enumerate() {
            let val = self.value_of(i, xi);
            for p in std::iter::once(&dv.path).chain(&dv.also) {
                apply_value(&mut v, &format!("variables[{i}].path"), p, &val)?;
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

    /// Checks a parsed spec.
    pub fn from_spec(spec: OptimizeSpec, dir: &Path) -> Result<Optimization, SweepError> {
        if spec.name.trim().is_empty() {
            return Err(invalid("name", "\"\"", "give the optimisation a name"));
        }
        let (base, base_config) = crate::sweep::spec::base_with_set(&spec.base, &spec.set, dir)?;
        if spec.variables.is_empty() {
            return Err(invalid("variables", "[]", "give at least one design variable"));
        }
        let mut space = Space::default();
        let mut seen: Vec<&str> = Vec::new();
        for (i, dv) in spec.variables.iter().enumerate() {
            let key = format!("variables[{i}]");
            for p in std::iter::once(&dv.path).chain(&dv.also) {
                if seen.contains(&p.as_str()) {
                    return Err(invalid(format!("{key}.path"), p, "is set by two variables"));
                }
                seen.push(p);
                let exists = p
                    .split('.')
                    .try_fold(&base, |v, s| match v {
                        Value::Object(m) => m.get(s),
                        Value::Array(a) => s.parse::<usize>().ok().and_then(|j| a.get(j)),
                        _ => None,
                    })
                    .is_some_and(|v| dv.choices.is_some() || v.is_number());
                if !exists {
                    return Err(SweepError::Path {
                        key: format!("{key}.path"),
                        path: p.clone(),
                        problem: if dv.choices.is_some() {
                            "is not a key of the base config".into()
                        } else {
                            "is not a numeric key of the base config".into()
                        },
                    });
                }
            }
            let kind = if dv.choices.is_some() {
                VariableKind::Choice
            } else {
                dv.kind
            };
            let var = match kind {
                VariableKind::Choice => {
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
                    Variable::Choice { n: c.len() }
                }
                VariableKind::Continuous | VariableKind::Integer => {
                    let (Some(min), Some(max)) = (dv.min, dv.max) else {
                        return Err(invalid(
                            format!("{key}.min/max"),
                            format!("[{:?}, {:?}]", dv.min, dv.max),
                            "a continuous or integer variable needs both bounds",
                        ));
                    };
                    if !(min.is_finite() && max.is_finite()) || min >= max {
                        return Err(invalid(
                            format!("{key}.min"),
                            min,
                            format!("must be finite and below max = {max}"),
                        ));
                    }
                    if kind == VariableKind::Integer {
                        if min.fract() != 0.0 || max.fract() != 0.0 {
                            return Err(invalid(
                                format!("{key}.min/max"),
                                format!("[{min}, {max}]"),
                                "an integer variable needs whole-number bounds",
                            ));
                        }
                        Variable::Integer {
                            min: min as i64,
                            max: max as i64,
                        }
                    } else {
                        Variable::Continuous { min, max, log: false }
                    }
                }
            };
            space.variables.push((dv.path.clone(), var));
        }
        // Every value a variable can take must give a valid config with the base.
        for (i, (dv, (_, var))) in spec.variables.iter().zip(&space.variables).enumerate() {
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
            for (key, val) in ends {
                let mut v = base.clone();
                for p in std::iter::once(&dv.path).chain(&dv.also) {
                    apply_value(&mut v, &key, p, &val)?;
                }
                config_from_value(v).map_err(|source| SweepError::Config {
                    key: key.clone(),
                    path: dv.path.clone(),
                    value: val.to_string(),
                    source: Box::new(source),
                })?;
            }
        }
        let op = &spec.operating_points;
        let torques = if op.torques_n_m.is_empty() {
            vec![base_config.operating.torque_n_m]
        } else {
            op.torques_n_m.clone()
        };
        for (j, &t) in torques.iter().enumerate() {
            if !(t.is_finite() && t > 0.0) {
                return Err(invalid(
                    format!("operating_points.torques_n_m[{j}]"),
                    t,
                    "must be a positive torque",
                ));
            }
            if torques[..j].contains(&t) {
                return Err(invalid(
                    format!("operating_points.torques_n_m[{j}]"),
                    t,
                    "is given twice",
                ));
            }
        }
        let spacing_mm = match op.spacing_mm {
            Some(s) if !(s.is_finite() && s > 0.0) => {
                return Err(invalid("operating_points.spacing_mm", s, "must be a positive length"))
            }
            Some(s) => s,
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
        let any_dynamic = spec
            .objectives
            .iter()
            .map(|o| &o.measure)
            .chain(spec.constraints.iter().map(|c| &c.measure))
            .any(|m| m.output.dynamic());
        let speeds = match (op.speeds_rad_s, any_dynamic) {
            (Some(r), _) => {
                if !(r.iter().all(|x| x.is_finite()) && r[0] > 0.0 && r[1] >= r[0] && r[2] > 0.0) {
                    return Err(invalid(
                        "operating_points.speeds_rad_s",
                        format!("{r:?}"),
                        "must be [from > 0, to ≥ from, step > 0] in rad/s",
                    ));
                }
                if any_dynamic {
                    crate::calibrate::spec::speeds_of(r)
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
        let names: Vec<(String, &Measure)> = spec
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
        for (key, m) in &names {
            check_measure(key, m, &torques, &speeds)?;
        }
        for (i, c) in spec.constraints.iter().enumerate() {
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
        let s = &spec.search;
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
        let canon = serde_json::to_string(&spec).expect("specs serialise");
        let hash = format!("{:016x}", crate::sweep::spec::fnv1a(canon.as_bytes()));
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

fn check_measure(key: &str, m: &Measure, torques: &[f64], speeds: &[f64]) -> Result<(), SweepError> {
    if let Some(t) = m.torque_n_m {
        if !torques.contains(&t) {
            return Err(invalid(
                format!("{key}.torque_n_m"),
                t,
                format!("is none of the operating points' torques {torques:?}"),
            ));
        }
    }
    match (m.reduce, m.quantile) {
        (Reduce::Quantile, Some(q)) if (0.0..=1.0).contains(&q) => {}
        (Reduce::Quantile, q) => {
            return Err(invalid(
                format!("{key}.quantile"),
                format!("{q:?}"),
                "`reduce: \"quantile\"` needs a quantile in [0, 1]",
            ))
        }
        (_, Some(q)) => {
            return Err(invalid(
                format!("{key}.quantile"),
                q,
                "only applies with `reduce: \"quantile\"`",
            ))
        }
        _ => {}
    }
    if let Some([lo, hi]) = m.speed_window_rad_s {
        if !m.output.dynamic() {
            return Err(invalid(
                format!("{key}.speed_window_rad_s"),
                format!("[{lo}, {hi}]"),
                format!("`{}` is quasi-static: it has no speeds", m.output.name()),
            ));
        }
        if !(lo <= hi && speeds.iter().any(|w| *w >= lo && *w <= hi)) {
            return Err(invalid(
                format!("{key}.speed_window_rad_s"),
                format!("[{lo}, {hi}]"),
                "no speed of the operating points lies in it",
            ));
        }
    }
    Ok(())
}

/// A measure's display name: output, reduction, torque, window.
pub fn measure_name(m: &Measure) -> String {
    let mut s = format!("{}_{}", m.output.name(), reduce_name(m));
    if let Some(t) = m.torque_n_m {
        s.push_str(&format!("@{t}Nm"));
    }
    if let Some([lo, hi]) = m.speed_window_rad_s {
        s.push_str(&format!("[{lo}-{hi}rad/s]"));
    }
    s
}

fn reduce_name(m: &Measure) -> String {
    match m.reduce {
        Reduce::Max => "max".into(),
        Reduce::Min => "min".into(),
        Reduce::Mean => "mean".into(),
        Reduce::Rms => "rms".into(),
        Reduce::Quantile => format!("q{}", m.quantile.unwrap_or(f64::NAN)),
    }
}

/// Reduces `values` (NaN if any is NaN or there are none).
pub fn reduce(m: &Measure, values: &[f64]) -> f64 {
    if values.is_empty() || values.iter().any(|v| !v.is_finite()) {
        return f64::NAN;
    }
    let n = values.len() as f64;
    match m.reduce {
        Reduce::Max => values.iter().copied().fold(f64::MIN, f64::max),
        Reduce::Min => values.iter().copied().fold(f64::MAX, f64::min),
        Reduce::Mean => values.iter().sum::<f64>() / n,
        Reduce::Rms => (values.iter().map(|v| v * v).sum::<f64>() / n).sqrt(),
        Reduce::Quantile => {
            let mut v = values.to_vec();
            v.sort_by(f64::total_cmp);
            let h = m.quantile.unwrap_or(0.5) * (v.len() - 1) as f64;
            let (j, f) = (h.floor() as usize, h.fract());
            if j + 1 < v.len() {
                v[j] + f * (v[j + 1] - v[j])
            } else {
                v[j]
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reductions_match_hand_values() {
        let m = |reduce, quantile| Measure {
            output: Output::DteRmsUm,
            reduce,
            quantile,
            torque_n_m: None,
            speed_window_rad_s: None,
        };
        let v = [1.0, 2.0, 3.0, 4.0];
        assert_eq!(reduce(&m(Reduce::Max, None), &v), 4.0);
        assert_eq!(reduce(&m(Reduce::Min, None), &v), 1.0);
        assert_eq!(reduce(&m(Reduce::Mean, None), &v), 2.5);
        assert!((reduce(&m(Reduce::Rms, None), &v) - 7.5f64.sqrt()).abs() < 1e-15);
        // Type-7 quantile (Hyndman & Fan 1996): q = 0.5 of 1..4 is 2.5, q = 0.9 is 3.7.
        assert!((reduce(&m(Reduce::Quantile, Some(0.9)), &v) - 3.7).abs() < 1e-12);
        assert!(reduce(&m(Reduce::Max, None), &[1.0, f64::NAN]).is_nan());
    }
}
