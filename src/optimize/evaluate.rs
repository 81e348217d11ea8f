//! Evaluating a generation of design candidates on the rig: the quasi-static outputs
//! (one loaded mesh analysis per candidate and torque, in parallel) and the dynamic
//! outputs (every candidate × torque × speed as ONE lockstep batch of the engine,
//! through the sweep runner's panic-guarded batch), then each measure reduced over the
//! operating points. A candidate whose config is invalid or one of whose cases fails is
//! given its reason, never a crash.

use super::spec::{reduce, Measure, Optimization, Output};
use crate::backend::Backend;
use crate::dynamics::{CaseResult, CaseSpec};
use crate::gear::quasi_static_analysis;
use crate::run_up::gauge_max;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// `Vec<f64>` with non-finite values as JSON `null` (read back as NaN): the crate's
/// one convention ([`crate::result_dir::json_f64`]).
pub use crate::result_dir::json_f64::nans as nan_null;

/// The outputs of one operating point of one candidate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PointOutputs {
    /// Brake torque (N·m).
    pub torque_n_m: f64,
    /// Pinion speed (rad/s); none for a quasi-static point.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_rad_s: Option<f64>,
    /// One value per output of the point's kind, in [`Output::ALL`] order (the static
    /// outputs at a static point, the dynamic ones at a dynamic point); NaN → null.
    #[serde(with = "nan_null")]
    pub values: Vec<f64>,
}

/// What an evaluator returns for one candidate: its measures (or why there are none).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measured {
    /// Every measure of the spec (objectives, then constraints), reduced over the
    /// operating points; NaN → null where it could not be read.
    #[serde(with = "nan_null")]
    pub measures: Vec<f64>,
    /// Why the candidate could not be evaluated (invalid config, a failed case).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
    /// Outputs per operating point (for the figures).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub points: Vec<PointOutputs>,
    /// Why a dynamic output came out null, when the engine said (the first case's
    /// null-coefficient warning: a gauged tooth that did not mesh in the window).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub null_reason: Option<String>,
}

/// Evaluates a generation of candidates as one batch. `configs[i]` is candidate i's
/// config JSON (or why it could not be built), `values[i]` its variables' values.
pub trait Evaluator {
    /// One outcome per candidate, in order.
    fn evaluate(&mut self, opt: &Optimization, configs: &[Result<Value, String>], values: &[Vec<f64>])
        -> Vec<Measured>;
    /// Dynamic cases run so far.
    fn cases_run(&self) -> usize {
        0
    }
    /// Backend name.
    fn backend_name(&self) -> String {
        "none".into()
    }
}

/// The outputs of a kind in [`Output::ALL`] order.
pub fn outputs_of(dynamic: bool) -> Vec<Output> {
    Output::ALL.into_iter().filter(|o| o.dynamic() == dynamic).collect()
}

/// The values of measure `m` over the operating points it selects.
pub fn measure_values(m: &Measure, points: &[PointOutputs]) -> Vec<f64> {
    let outs = outputs_of(m.output.dynamic());
    let k = outs.iter().position(|o| *o == m.output).expect("output of its kind");
    points
        .iter()
        .filter(|p| p.speed_rad_s.is_some() == m.output.dynamic())
        .filter(|p| m.torque_n_m.is_none_or(|t| t == p.torque_n_m))
        .filter(|p| match (m.speed_window_rad_s, p.speed_rad_s) {
            (Some([lo, hi]), Some(w)) => w >= lo && w <= hi,
            _ => true,
        })
        .map(|p| p.values[k])
        .collect()
}

/// The measures of the spec from a candidate's point outputs.
pub fn measures_of(opt: &Optimization, points: &[PointOutputs]) -> Vec<f64> {
    opt.measures().map(|m| reduce(m, &measure_values(m, points))).collect()
}

fn dynamic_values(r: &CaseResult) -> Vec<f64> {
    let dc = gauge_max(&r.dynamic_coefficient);
    let root = gauge_max(
        &r.dynamic_coefficient
            .iter()
            .zip(&r.static_root_stress_ratio)
            .map(|(d, s)| d * s)
            .collect::<Vec<_>>(),
    );
    let film = r
        .bearings
        .iter()
        .map(|b| b.dynamic_min_film_thickness_um)
        .fold(f64::NAN, f64::min);
    let temp = r.bearings.iter().map(|b| b.temperature_c).fold(f64::NAN, f64::max);
    outputs_of(true)
        .into_iter()
        .map(|o| match o {
            Output::DynamicCoefficientMax => dc,
            Output::RootStressRatioMax => root,
            Output::DteRmsUm => r.dte_rms_um,
            Output::DtePeakToPeakUm => r.dte_peak_to_peak_um,
            Output::MeshForceFactor => r.mesh_force_factor,
            Output::MinFilmThicknessUm => film,
            Output::BearingTemperatureC => temp,
            Output::ContactLost => contact_lost(r.min_mesh_force_n),
            _ => f64::NAN,
        })
        .collect()
}

/// The `contact_lost` output of a case whose smallest total mesh force over the window
/// is `min_force_n` (N): 1 at or below 0 N, 0 above, NaN when it is not known.
pub fn contact_lost(min_force_n: f64) -> f64 {
    if min_force_n.is_nan() {
        f64::NAN
    } else if min_force_n <= 0.0 {
        1.0
    } else {
        0.0
    }
}

/// The rig evaluator: quasi-static analyses and lockstep dynamic batches.
pub struct RigEvaluator {
    backend: Box<dyn Backend>,
    name: String,
    cases: usize,
}

impl RigEvaluator {
    /// An evaluator running its dynamic cases on `backend`.
    pub fn new(backend: Box<dyn Backend>) -> Self {
        let name = backend.name();
        RigEvaluator {
            backend,
            name,
            cases: 0,
        }
    }
}

impl Evaluator for RigEvaluator {
    fn evaluate(
        &mut self,
        opt: &Optimization,
        configs: &[Result<Value, String>],
        _values: &[Vec<f64>],
    ) -> Vec<Measured> {
        let cfgs: Vec<Result<crate::config::RigConfig, String>> = configs
            .iter()
            .map(|c| {
                c.clone()
                    .and_then(|v| crate::sweep::cases::config_from_value(v).map_err(|e| format!("invalid design: {e}")))
            })
            .collect();
        let any_static = opt.measures().any(|m| !m.output.dynamic());
        let positions = opt.spec.search.static_positions;
        // Quasi-static points, in parallel over candidates and torques.
        let mut points: Vec<Result<Vec<PointOutputs>, String>> = cfgs
            .par_iter()
            .map(|c| {
                let cfg = c.as_ref().map_err(Clone::clone)?;
                let mut pts = Vec::new();
                if any_static {
                    for &t in &opt.torques {
                        let a = quasi_static_analysis(cfg, t, positions)
                            .map_err(|e| format!("quasi-static analysis at {t} N·m failed: {e}"))?;
                        let values = outputs_of(false)
                            .into_iter()
                            .map(|o| match o {
                                Output::StaticTePeakToPeakUm => a.te_peak_to_peak_um,
                                Output::StaticTeRmsUm => a.te_rms_um,
                                _ => gauge_max(&a.max_root_stress_ratio),
                            })
                            .collect();
                        pts.push(PointOutputs {
                            torque_n_m: t,
                            speed_rad_s: None,
                            values,
                        });
                    }
                }
                Ok(pts)
            })
            .collect();
        // Dynamic points: one batch of candidates × torques × speeds.
        let mut null_reasons: Vec<Option<String>> = vec![None; cfgs.len()];
        if opt.dynamic() {
            let mut specs = Vec::new();
            let mut owner = Vec::new();
            for (ci, c) in cfgs.iter().enumerate() {
                if let (Ok(cfg), Ok(_)) = (c, &points[ci]) {
                    for &t in &opt.torques {
                        for &w in &opt.speeds {
                            specs.push(CaseSpec::new(cfg, w, t, opt.spacing_mm));
                            owner.push((ci, t, w));
                        }
                    }
                }
            }
            let ids: Vec<String> = (0..specs.len()).map(|i| format!("optimisation case {i}")).collect();
            let ids: Vec<&str> = ids.iter().map(String::as_str).collect();
            let results = crate::sweep::runner::batch_with_cpu_fallback(
                &specs,
                &ids,
                &mut self.backend,
                &mut self.name,
                &crate::dynamics::RunOptions::default(),
                &crate::sweep::faults::Faults::from_env(),
                "this optimisation",
            )
            .results;
            self.cases += specs.len();
            for ((ci, t, w), (r, _)) in owner.into_iter().zip(results) {
                if let Ok(r) = &r {
                    if null_reasons[ci].is_none() {
                        null_reasons[ci] = crate::sweep::summary::null_coefficient_reason(r);
                    }
                }
                let failed = match &r {
                    Ok(r) if r.status == "ok" => None,
                    Ok(r) => Some(r.status.clone()),
                    Err(e) => Some(format!("failed: {e}")),
                };
                if let Ok(pts) = &mut points[ci] {
                    match (failed, r) {
                        (None, Ok(r)) => pts.push(PointOutputs {
                            torque_n_m: t,
                            speed_rad_s: Some(w),
                            values: dynamic_values(&r),
                        }),
                        (Some(f), _) | (None, Err(f)) => {
                            points[ci] = Err(format!("case at {w} rad/s, {t} N·m {f}"));
                        }
                    }
                }
            }
        }
        points
            .into_iter()
            .zip(null_reasons)
            .map(|(p, null_reason)| match p {
                Ok(pts) => Measured {
                    measures: measures_of(opt, &pts),
                    failure: None,
                    points: pts,
                    null_reason,
                },
                Err(e) => Measured {
                    measures: vec![f64::NAN; opt.measures().count()],
                    failure: Some(e),
                    points: Vec::new(),
                    null_reason: None,
                },
            })
            .collect()
    }

    fn cases_run(&self) -> usize {
        self.cases
    }

    fn backend_name(&self) -> String {
        self.name.clone()
    }
}
