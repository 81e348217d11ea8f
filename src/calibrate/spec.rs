//! The calibration spec (JSON): base config, unknown parameters with bounds, measured
//! targets on named operating points, weights and search settings. Every check names
//! the spec key and the value (docs/calibration.md).

use crate::config::RigConfig;
use crate::search::{DeSettings, Space, Variable};
use crate::sweep::cases::{apply_number, config_from_value};
use crate::sweep::spec::Base;
use crate::sweep::SweepError;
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

/// How a target's quantity is compared with its value.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum Compare {
    /// Residual (q − value)/tolerance.
    #[default]
    Equal,
    /// Zero when q ≥ value, else (value − q)/tolerance.
    AtLeast,
    /// Zero when q ≤ value, else (q − value)/tolerance.
    AtMost,
}

/// One measured target. `target` selects the quantity; `at` the operating point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// `top_critical_speed_rad_s`, `critical_speeds_rad_s`, `max_dynamic_coefficient`,
    /// `band_mean`, `curve` or `modal_frequency_hz`.
    pub target: TargetKind,
    /// Operating point it is evaluated on.
    pub at: OperatingPoint,
    /// Measured value (all but `critical_speeds_rad_s` and `curve`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// Measured critical speeds (`critical_speeds_rad_s`), each matched to the nearest peak.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<f64>>,
    /// Tolerance (the quantity's units; for `band_mean` with `ratio_to`, of the ratio):
    /// one tolerance off = residual 1.
    pub tolerance: f64,
    /// Weight in the misfit (default 1).
    #[serde(default = "one")]
    pub weight: f64,
    /// `equal` (default), `at_least`, `at_most`.
    #[serde(default)]
    pub compare: Compare,
    /// Speed window of `top_critical_speed_rad_s` [lo, hi] (rad/s); the speed range when left out.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub window_rad_s: Option<[f64; 2]>,
    /// Speed band of `band_mean` [lo, hi] (rad/s).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub band_rad_s: Option<[f64; 2]>,
    /// `band_mean`: compare the ratio of this band mean to the same band mean at another
    /// operating point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ratio_to: Option<OperatingPoint>,
    /// Gauge whose dynamic coefficient is read (default: the largest of all gauges).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gauge: Option<String>,
    /// `curve`: CSV file (relative to the spec) with a `speed_rad_s` column and one
    /// column named `column`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub csv: Option<String>,
    /// `curve`: the measured column: a gauge name (dynamic coefficient) or `dte_rms_um`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub column: Option<String>,
    /// `modal_frequency_hz`: kind of mode (`bending`, `torsional`, `axial`, `coupled`, `any`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mode_kind: Option<String>,
    /// `modal_frequency_hz` (and the modal pre-stage's critical speeds): least mesh-energy
    /// share of the mode (default 0 for `modal_frequency_hz`, 0.1 for critical speeds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_mesh_energy_share: Option<f64>,
    /// `modal_frequency_hz`: which of the matching modes, ascending (default 0).
    #[serde(default)]
    pub rank: usize,
    /// Peak prominence for dynamic critical speeds (default `run_up::DEFAULT_MIN_PROMINENCE`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_prominence: Option<f64>,
}

fn one() -> f64 {
    1.0
}

/// The quantity a target measures.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum TargetKind {
    /// Speed of the resonance peak at the highest speed in the window (run_up::top_peak).
    TopCriticalSpeedRadS,
    /// Peak speeds, each measured one matched to the nearest simulated peak.
    CriticalSpeedsRadS,
    /// Largest dynamic coefficient over the speeds.
    MaxDynamicCoefficient,
    /// Mean dynamic coefficient over a speed band.
    BandMean,
    /// A measured run-up curve (weighted RMS of the difference at the measured speeds).
    Curve,
    /// A natural frequency of the linearised rig (Hz).
    ModalFrequencyHz,
}

impl TargetKind {
    /// The spec name.
    pub fn name(self) -> &'static str {
        match self {
            TargetKind::TopCriticalSpeedRadS => "top_critical_speed_rad_s",
            TargetKind::CriticalSpeedsRadS => "critical_speeds_rad_s",
            TargetKind::MaxDynamicCoefficient => "max_dynamic_coefficient",
            TargetKind::BandMean => "band_mean",
            TargetKind::Curve => "curve",
            TargetKind::ModalFrequencyHz => "modal_frequency_hz",
        }
    }
    /// Needs dynamic runs.
    pub fn dynamic(self) -> bool {
        self != TargetKind::ModalFrequencyHz
    }
    /// Has a modal surrogate for the pre-stage (tooth critical speeds of mesh modes).
    pub fn modal_surrogate(self) -> bool {
        matches!(
            self,
            TargetKind::ModalFrequencyHz | TargetKind::TopCriticalSpeedRadS | TargetKind::CriticalSpeedsRadS
        )
    }
}

/// Search settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SearchSettings {
    /// Seed of the optimiser.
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

/// A measured curve read from CSV.
#[derive(Debug, Clone, PartialEq)]
pub struct MeasuredCurve {
    /// Speeds (rad/s).
    pub speeds: Vec<f64>,
    /// Values.
    pub values: Vec<f64>,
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

/// The speeds of a `[from, to, step]` range.
pub fn speeds_of(r: [f64; 3]) -> Vec<f64> {
    let n = ((r[1] - r[0]) / r[2] + 1e-9).floor() as usize + 1;
    (0..n)
        .map(|i| crate::sweep::cases::round_sig(r[0] + i as f64 * r[2]))
        .collect()
}

impl Calibration {
    /// Reads and checks a spec file.
    pub fn load(path: &Path) -> Result<Calibration, SweepError> {
        let text = std::fs::read_to_string(path).map_err(|e| SweepError::io(path, e))?;
        Calibration::from_json_str(&text, path.parent().unwrap_or(Path::new(".")))
    }

    /// Parses and checks a spec (`dir`: its folder, for relative paths).
    pub fn from_json_str(text: &str, dir: &Path) -> Result<Calibration, SweepError> {
        let de = &mut serde_json::Deserializer::from_str(text);
        let spec: CalibrationSpec = serde_path_to_error::deserialize(de).map_err(|e| SweepError::Parse {
            key: e.path().to_string(),
            message: e.into_inner().to_string(),
        })?;
        Calibration::from_spec(spec, dir)
    }

    /// Checks a parsed spec.
    pub fn from_spec(spec: CalibrationSpec, dir: &Path) -> Result<Calibration, SweepError> {
        if spec.name.trim().is_empty() {
            return Err(invalid("name", "\"\"", "give the calibration a name"));
        }
        let (base, base_config) = crate::sweep::spec::base_with_set(&spec.base, &spec.set, dir)?;
        if spec.parameters.is_empty() {
            return Err(invalid("parameters", "[]", "give at least one parameter"));
        }
        let mut space = Space::default();
        for (i, p) in spec.parameters.iter().enumerate() {
            let key = format!("parameters[{i}]");
            if spec.parameters[..i].iter().any(|q| q.path == p.path) {
                return Err(invalid(format!("{key}.path"), &p.path, "is given twice"));
            }
            if !(p.min.is_finite() && p.max.is_finite()) {
                return Err(invalid(
                    format!("{key}.min/max"),
                    format!("[{}, {}]", p.min, p.max),
                    "bounds must be finite",
                ));
            }
            if p.min >= p.max {
                return Err(invalid(
                    format!("{key}.min"),
                    p.min,
                    format!("must be below max = {} (bounds reversed or empty)", p.max),
                ));
            }
            if p.scale == Scale::Log && p.min <= 0.0 {
                return Err(invalid(
                    format!("{key}.min"),
                    p.min,
                    "a log-scale parameter needs min > 0",
                ));
            }
            // The path must be an existing number of the config.
            let exists = p
                .path
                .split('.')
                .try_fold(&base, |v, s| match v {
                    Value::Object(m) => m.get(s),
                    Value::Array(a) => s.parse::<usize>().ok().and_then(|j| a.get(j)),
                    _ => None,
                })
                .is_some_and(Value::is_number);
            if !exists {
                return Err(SweepError::Path {
                    key: format!("{key}.path"),
                    path: p.path.clone(),
                    problem: "is not a numeric key of the base config".into(),
                });
            }
            for (bound, x) in [("min", p.min), ("max", p.max)] {
                let mut v = base.clone();
                apply_number(&mut v, &format!("{key}.path"), &p.path, x)?;
                config_from_value(v).map_err(|source| SweepError::Config {
                    key: format!("{key}.{bound}"),
                    path: p.path.clone(),
                    value: format!("{x}"),
                    source: Box::new(source),
                })?;
            }
            space.variables.push((
                p.path.clone(),
                Variable::Continuous {
                    min: p.min,
                    max: p.max,
                    log: p.scale == Scale::Log,
                },
            ));
        }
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
        let canon = serde_json::to_string(&spec).expect("specs serialise");
        let hash = format!("{:016x}", crate::sweep::spec::fnv1a(canon.as_bytes()));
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

fn check_point(key: &str, p: &OperatingPoint, needs_speeds: bool, base: &RigConfig) -> Result<(), SweepError> {
    if let Some(s) = p.spacing_mm {
        if !(s.is_finite() && s > 0.0) {
            return Err(invalid(format!("{key}.spacing_mm"), s, "must be a positive length"));
        }
        if base.shafts.pinion.bearing_positions_mm.is_some() || base.shafts.gear.bearing_positions_mm.is_some() {
            return Err(invalid(
                format!("{key}.spacing_mm"),
                s,
                "the base config places its bearings explicitly (shafts.*.bearing_positions_mm): a spacing changes nothing",
            ));
        }
    }
    if let Some(t) = p.torque_n_m {
        if !(t.is_finite() && t > 0.0) {
            return Err(invalid(format!("{key}.torque_n_m"), t, "must be a positive torque"));
        }
    }
    match p.speeds_rad_s {
        Some(r) => {
            if !(r.iter().all(|x| x.is_finite()) && r[0] > 0.0 && r[1] >= r[0] && r[2] > 0.0) {
                return Err(invalid(
                    format!("{key}.speeds_rad_s"),
                    format!("{r:?}"),
                    "must be [from > 0, to ≥ from, step > 0] in rad/s",
                ));
            }
            if needs_speeds && speeds_of(r).len() < 3 {
                return Err(invalid(
                    format!("{key}.speeds_rad_s"),
                    format!("{r:?}"),
                    "needs at least 3 speeds to find peaks",
                ));
            }
        }
        None if needs_speeds => {
            return Err(invalid(
                format!("{key}.speeds_rad_s"),
                "null",
                "a dynamic target needs run-up speeds [from, to, step]",
            ))
        }
        None => {}
    }
    Ok(())
}

fn check_target(key: &str, t: &Target, base: &RigConfig, dir: &Path) -> Result<Option<MeasuredCurve>, SweepError> {
    let k = t.target;
    check_point(&format!("{key}.at"), &t.at, k.dynamic(), base)?;
    if !(t.tolerance.is_finite() && t.tolerance > 0.0) {
        return Err(invalid(format!("{key}.tolerance"), t.tolerance, "must be positive"));
    }
    if !(t.weight.is_finite() && t.weight >= 0.0) {
        return Err(invalid(format!("{key}.weight"), t.weight, "must be ≥ 0"));
    }
    let needs_value = !matches!(k, TargetKind::CriticalSpeedsRadS | TargetKind::Curve);
    if needs_value && !t.value.is_some_and(f64::is_finite) {
        return Err(invalid(
            format!("{key}.value"),
            "null",
            format!("`{}` needs a measured value", k.name()),
        ));
    }
    let range =
        t.at.speeds_rad_s
            .map(|r| (r[0], speeds_of(r).last().copied().unwrap_or(r[0])));
    let inside = |lo: f64, hi: f64| range.is_some_and(|(a, b)| lo < hi && hi > a && lo < b);
    if let Some(g) = &t.gauge {
        if !base.gears.gauges.iter().any(|x| &x.name == g) {
            let names: Vec<&str> = base.gears.gauges.iter().map(|x| x.name.as_str()).collect();
            return Err(invalid(
                format!("{key}.gauge"),
                format!("\"{g}\""),
                format!("the config's gauges are {names:?}"),
            ));
        }
    }
    match k {
        TargetKind::TopCriticalSpeedRadS => {
            if let Some([lo, hi]) = t.window_rad_s {
                if !inside(lo, hi) {
                    return Err(invalid(
                        format!("{key}.window_rad_s"),
                        format!("[{lo}, {hi}]"),
                        format!("no speed of the operating point ({range:?}) lies in it"),
                    ));
                }
            }
        }
        TargetKind::CriticalSpeedsRadS => match &t.values {
            Some(v) if !v.is_empty() && v.iter().all(|x| x.is_finite() && *x > 0.0) => {}
            _ => {
                return Err(invalid(
                    format!("{key}.values"),
                    "null",
                    "give the measured critical speeds (rad/s)",
                ))
            }
        },
        TargetKind::BandMean => match t.band_rad_s {
            Some([lo, hi]) if inside(lo, hi) || (lo == hi && range.is_some_and(|(a, b)| lo >= a && lo <= b)) => {
                if let Some(r) = &t.ratio_to {
                    check_point(&format!("{key}.ratio_to"), r, true, base)?;
                }
            }
            b => {
                return Err(invalid(
                    format!("{key}.band_rad_s"),
                    format!("{b:?}"),
                    format!("needs a band [lo, hi] overlapping the operating point's speeds {range:?}"),
                ))
            }
        },
        TargetKind::Curve => return read_curve(key, t, base, dir).map(Some),
        TargetKind::ModalFrequencyHz => {
            let kinds = ["bending", "torsional", "axial", "coupled", "any"];
            if let Some(m) = &t.mode_kind {
                if !kinds.contains(&m.as_str()) {
                    return Err(invalid(
                        format!("{key}.mode_kind"),
                        format!("\"{m}\""),
                        format!("one of {kinds:?}"),
                    ));
                }
            }
        }
        TargetKind::MaxDynamicCoefficient => {}
    }
    Ok(None)
}

fn read_curve(key: &str, t: &Target, base: &RigConfig, dir: &Path) -> Result<MeasuredCurve, SweepError> {
    let Some(csv) = &t.csv else {
        return Err(invalid(
            format!("{key}.csv"),
            "null",
            "a `curve` target needs a CSV file",
        ));
    };
    let Some(col) = &t.column else {
        return Err(invalid(
            format!("{key}.column"),
            "null",
            "name the measured column (a gauge or dte_rms_um)",
        ));
    };
    if col != "dte_rms_um" && !base.gears.gauges.iter().any(|g| &g.name == col) {
        return Err(invalid(
            format!("{key}.column"),
            format!("\"{col}\""),
            "must be a gauge of the config or dte_rms_um",
        ));
    }
    let path = dir.join(csv);
    let text = std::fs::read_to_string(&path).map_err(|e| SweepError::io(&path, e))?;
    let mut lines = text.lines().filter(|l| !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()
        .unwrap_or("")
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let si = header.iter().position(|h| h == "speed_rad_s");
    let ci = header.iter().position(|h| h == col);
    let (Some(si), Some(ci)) = (si, ci) else {
        return Err(invalid(
            format!("{key}.csv"),
            format!("\"{csv}\" (columns {header:?})"),
            format!("needs columns `speed_rad_s` and `{col}`"),
        ));
    };
    let (mut speeds, mut values) = (Vec::new(), Vec::new());
    for (n, l) in lines.enumerate() {
        let cells: Vec<&str> = l.split(',').map(str::trim).collect();
        let parse = |j: usize| {
            cells
                .get(j)
                .and_then(|c| c.parse::<f64>().ok())
                .filter(|x| x.is_finite())
        };
        match (parse(si), parse(ci)) {
            (Some(s), Some(v)) => {
                speeds.push(s);
                values.push(v);
            }
            _ => {
                return Err(invalid(
                    format!("{key}.csv"),
                    format!("\"{csv}\" line {}: `{l}`", n + 2),
                    "speed_rad_s and the measured column must be numbers",
                ))
            }
        }
    }
    if speeds.len() < 2 || speeds.windows(2).any(|w| w[1] <= w[0]) {
        return Err(invalid(
            format!("{key}.csv"),
            format!("\"{csv}\""),
            "needs at least two rows with increasing speed_rad_s",
        ));
    }
    let range = t.at.speeds_rad_s.map(|r| (r[0], r[1]));
    if !range.is_some_and(|(a, b)| speeds[0] < b && *speeds.last().unwrap() > a) {
        return Err(invalid(
            format!("{key}.at.speeds_rad_s"),
            format!("{:?}", t.at.speeds_rad_s),
            format!(
                "does not cover the measured speeds {}–{} rad/s",
                speeds[0],
                speeds.last().unwrap()
            ),
        ));
    }
    Ok(MeasuredCurve { speeds, values })
}
