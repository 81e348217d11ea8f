//! The calibration spec (JSON): base config, unknown parameters with bounds, measured
//! targets on named operating points, weights and search settings. Every check names
//! the spec key and the value (docs/calibration.md).

mod target;

use self::target::check_target;
pub use self::target::{Compare, MeasuredCurve, Target, TargetKind};
use super::CalibrateError;
use crate::config::RigConfig;
use crate::search::{DeSettings, Space, Variable};
pub use crate::sweep::spec::search_spec::speeds_of;
use crate::sweep::spec::search_spec::{check_bounds, check_ends, check_variable_path, named_base};
use crate::sweep::spec::{parse_json, read_spec, struct_hash, Base};
use crate::sweep::{SpecKind, SweepError};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::path::{Path, PathBuf};

/// A calibration spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct CalibrationSpec {
    /// Name (used for the default output folder).
    pub name: String,
    /// Free text: where the measurements come from.
    #[serde(default)]
    pub description: String,
    /// Base config: `{"builtin": "paper_spur"}`, `{"path": "rig.json"}` (relative to the
    /// spec's folder) or `{"inline": {...}}`.
    pub base: Base,
    /// Config values set on the base before anything else (dotted path → number), e.g.
    /// shorter runs: `simulation.mesh_periods`.
    #[serde(default)]
    pub set: std::collections::BTreeMap<String, f64>,
    /// The unknowns (at least one).
    pub parameters: Vec<Parameter>,
    /// The measurements (at least one).
    pub targets: Vec<Target>,
    /// Search settings.
    #[serde(default)]
    pub search: SearchSettings,
}

/// One unknown of the rig.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// Dotted path of a numeric config key, as in sweep specs.
    pub path: String,
    /// Lower bound (config units).
    pub min: f64,
    /// Upper bound (config units).
    pub max: f64,
    /// `linear` (default) or `log` (min > 0).
    #[serde(default)]
    pub scale: Scale,
}

/// Scale of a parameter's search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// Uniform in the value.
    #[default]
    Linear,
    /// Uniform in the logarithm.
    Log,
}

/// Where a target is evaluated: spacing, torque and (for dynamic targets) the run-up
/// speeds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct OperatingPoint {
    /// Bearing spacing E_p (mm); the base config's when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing_mm: Option<f64>,
    /// Brake torque (N·m); the base config's when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_n_m: Option<f64>,
    /// Run-up speeds [from, to, step] (rad/s), for dynamic targets.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speeds_rad_s: Option<[f64; 3]>,
}

/// Search settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SearchSettings {
    /// Seed of the optimizer.
    #[serde(default = "default_seed")]
    pub seed: u64,
    /// Modal pre-stage: population and generations (0 generations: no pre-stage).
    #[serde(default = "default_modal")]
    pub modal: StageSettings,
    /// Dynamic stage: the best `population` modal candidates, then `generations` more
    /// generations of DE on the full misfit (0: the modal answer is final; only when
    /// every target has a modal form).
    #[serde(default = "default_dynamic")]
    pub dynamic: StageSettings,
    /// Isotropic stiffness of the journal bearings in the modal pre-stage (N/m).
    #[serde(default = "default_kb")]
    pub modal_bearing_stiffness_n_per_m: f64,
    /// Unit-cube step of the identifiability finite differences (default 0.05 = 5% of
    /// each parameter's range).
    #[serde(default = "default_fd")]
    pub jacobian_step: f64,
}

/// One stage's size.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct StageSettings {
    /// Candidates per generation.
    pub population: usize,
    /// Generations.
    pub generations: usize,
}

fn default_seed() -> u64 {
    1
}
fn default_modal() -> StageSettings {
    StageSettings {
        population: 16,
        generations: 30,
    }
}
fn default_dynamic() -> StageSettings {
    StageSettings {
        population: 8,
        generations: 2,
    }
}
fn default_kb() -> f64 {
    1e8
}
fn default_fd() -> f64 {
    0.05
}

impl Default for SearchSettings {
    fn default() -> Self {
        SearchSettings {
            seed: default_seed(),
            modal: default_modal(),
            dynamic: default_dynamic(),
            modal_bearing_stiffness_n_per_m: default_kb(),
            jacobian_step: default_fd(),
        }
    }
}

impl SearchSettings {
    /// DE settings of a stage.
    pub fn de(&self, stage: StageSettings) -> DeSettings {
        DeSettings {
            population: stage.population,
            seed: self.seed,
            ..Default::default()
        }
    }
}

/// A checked calibration: the spec, its base config JSON (with `set` applied), the
/// search space and the curves read.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The spec as given.
    pub spec: CalibrationSpec,
    /// Base config as JSON, `set` applied.
    pub base: Value,
    /// Base config.
    pub base_config: RigConfig,
    /// Search space (one continuous variable per parameter).
    pub space: Space,
    /// Curve of each `curve` target (None for the others), in target order.
    pub curves: Vec<Option<MeasuredCurve>>,
    /// Spec hash (FNV-1a of the canonical JSON).
    pub hash: String,
    /// Folder of the spec file.
    pub dir: PathBuf,
}

fn invalid(key: impl Into<String>, value: impl std::fmt::Display, rule: impl Into<String>) -> SweepError {
    SweepError::invalid(key, value, rule)
}

impl Calibration {
    /// Reads and checks a spec file.
    pub fn load(path: &Path) -> Result<Calibration, CalibrateError> {
        let (text, dir) = read_spec(path)?;
        Calibration::from_json_str(&text, dir)
    }

    /// Parses and checks a spec (`dir`: its folder, for relative paths).
    pub fn from_json_str(text: &str, dir: &Path) -> Result<Calibration, CalibrateError> {
        let spec = parse_json(text).map_err(|e| e.in_spec(SpecKind::Calibration))?;
        Calibration::from_spec(spec, dir)
    }

    /// Checks a parsed spec; its errors name the calibration spec.
    pub fn from_spec(spec: CalibrationSpec, dir: &Path) -> Result<Calibration, CalibrateError> {
        Ok(Calibration::checked(spec, dir).map_err(|e| e.in_spec(SpecKind::Calibration))?)
    }

    /// Checks a parsed spec (the errors as the shared readers say them).
    fn checked(spec: CalibrationSpec, dir: &Path) -> Result<Calibration, SweepError> {
        let (base, base_config) = named_base(&spec.name, "calibration", &spec.base, &spec.set, dir)?;
        let space = parameter_space(&spec.parameters, &base)?;
        if spec.targets.is_empty() {
            return Err(invalid("targets", "[]", "give at least one target"));
        }
        let mut curves = Vec::new();
        for (i, t) in spec.targets.iter().enumerate() {
            curves.push(check_target(&format!("targets[{i}]"), t, &base_config, dir)?);
        }
        let s = &spec.search;
        for (k, st) in [("search.modal", s.modal), ("search.dynamic", s.dynamic)] {
            if st.generations > 0 && st.population < 4 {
                return Err(invalid(
                    format!("{k}.population"),
                    st.population,
                    "differential evolution needs at least 4",
                ));
            }
        }
        let any_dynamic = spec.targets.iter().any(|t| t.target.dynamic());
        if any_dynamic && s.dynamic.population == 0 {
            return Err(invalid(
                "search.dynamic.population",
                0,
                "dynamic targets need at least one dynamic candidate",
            ));
        }
        if !(s.modal_bearing_stiffness_n_per_m.is_finite() && s.modal_bearing_stiffness_n_per_m > 0.0) {
            return Err(invalid(
                "search.modal_bearing_stiffness_n_per_m",
                s.modal_bearing_stiffness_n_per_m,
                "must be a positive number of N/m",
            ));
        }
        if !(s.jacobian_step > 0.0 && s.jacobian_step <= 0.25) {
            return Err(invalid("search.jacobian_step", s.jacobian_step, "must be in (0, 0.25]"));
        }
        let hash = struct_hash(&spec);
        Ok(Calibration {
            spec,
            base,
            base_config,
            space,
            curves,
            hash,
            dir: dir.to_path_buf(),
        })
    }
}

/// The search space of the parameters: one continuous variable each (linear or log),
/// its path a number of the base config, its bounds finite and increasing, and both
/// bounds giving a valid config.
fn parameter_space(parameters: &[Parameter], base: &Value) -> Result<Space, SweepError> {
    if parameters.is_empty() {
        return Err(invalid("parameters", "[]", "give at least one parameter"));
    }
    let mut space = Space::default();
    let mut seen = Vec::new();
    for (i, p) in parameters.iter().enumerate() {
        let key = format!("parameters[{i}]");
        check_variable_path(&format!("{key}.path"), &p.path, base, true, &mut seen, "parameters")?;
        check_bounds(&key, p.min, p.max)?;
        if p.scale == Scale::Log && p.min <= 0.0 {
            return Err(invalid(
                format!("{key}.min"),
                p.min,
                "a log-scale parameter needs min > 0",
            ));
        }
        let ends = [("min", p.min), ("max", p.max)].map(|(b, x)| (format!("{key}.{b}"), Value::from(x)));
        check_ends(base, &[&p.path], &ends)?;
        space.variables.push((
            p.path.clone(),
            Variable::Continuous {
                min: p.min,
                max: p.max,
                log: p.scale == Scale::Log,
            },
        ));
    }
    Ok(space)
}
