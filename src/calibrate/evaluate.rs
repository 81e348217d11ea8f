//! Evaluating calibration candidates: the modal surrogate (tooth critical speeds and
//! natural frequencies of the linearised rig, milliseconds per candidate) and the
//! dynamic runs (one lockstep batch for a whole generation: candidates × operating
//! points × speeds), then the residual of every target.

use super::spec::{speeds_of, Calibration, Compare, OperatingPoint, Target, TargetKind};
use crate::backend::Backend;
use crate::config::RigConfig;
use crate::dynamics::CaseSpec;
use crate::gear::mesh::averaged_stiffness_matrix;
use crate::run_up;
use crate::shaft::modes::rig_modes;
use crate::shaft::{isotropic_bearings, ModeKind, ModeReport, Rig};
use crate::sweep::cases::{apply_number, config_from_value};
use rayon::prelude::*;
use serde::Serialize;

/// Residual given to a target whose quantity cannot be read (no peak in the window, a
/// failed case): ten tolerances.
pub const MISSING_RESIDUAL: f64 = 10.0;

/// A candidate's config: the base with the parameter values set (an error if the
/// values make it invalid).
pub fn candidate_config(cal: &Calibration, values: &[f64]) -> Result<RigConfig, String> {
    let mut v = cal.base.clone();
    for ((path, _), &x) in cal.space.variables.iter().zip(values) {
        apply_number(&mut v, "parameters", path, x).map_err(|e| e.to_string())?;
    }
    config_from_value(v).map_err(|e| e.to_string())
}

/// The rig config of an operating point.
fn at_point(cfg: &RigConfig, p: &OperatingPoint) -> (f64, f64) {
    (
        p.spacing_mm.unwrap_or(cfg.shafts.bearing_spacing_mm),
        p.torque_n_m.unwrap_or(cfg.operating.torque_n_m),
    )
}

/// One target's outcome for one candidate.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct TargetOutcome {
    /// Target name.
    pub target: String,
    /// Simulated quantity (NaN → null when it could not be read); for
    /// `critical_speeds_rad_s` the matched speeds, for `curve` the RMS difference.
    #[serde(with = "crate::result_dir::json_f64::nans")]
    pub simulated: Vec<f64>,
    /// Residuals (tolerances off), one per compared number.
    #[serde(with = "crate::result_dir::json_f64::nans")]
    pub residuals: Vec<f64>,
    /// Evaluated by the modal surrogate rather than by dynamic runs.
    pub modal: bool,
    /// Why the simulated quantity is null, when the engine said (a case's null
    /// dynamic coefficient, a failed case).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

/// K̄_M of a config at a torque, memoised by the gear pair, material and torque (the
/// mesh does not change when the parameters are shaft or machine values, and building
/// it is most of a modal evaluation's cost).
fn mesh_matrix(cfg: &RigConfig, torque: f64) -> Result<crate::gear::mesh::Mat12, String> {
    use std::collections::HashMap;
    use std::sync::{Mutex, OnceLock};
    static CACHE: OnceLock<Mutex<HashMap<String, crate::gear::mesh::Mat12>>> = OnceLock::new();
    let key = serde_json::to_string(&(&cfg.gears, &cfg.material, torque)).expect("configs serialise");
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(k) = cache.lock().expect("cache lock").get(&key) {
        return Ok(*k);
    }
    let k = averaged_stiffness_matrix(cfg, torque).map_err(|e| e.to_string())?;
    let mut c = cache.lock().expect("cache lock");
    if c.len() > 64 {
        c.clear();
    }
    c.insert(key, k);
    Ok(k)
}

/// Modes of a candidate at (spacing, torque), linear isotropic bearings of stiffness `kb`.
pub fn candidate_modes(cfg: &RigConfig, spacing: f64, torque: f64, kb: f64) -> Result<Vec<ModeReport>, String> {
    let rig = Rig::with_spacing(cfg, spacing).map_err(|e| e.to_string())?;
    let kbar = mesh_matrix(cfg, torque)?;
    rig_modes(&rig, &kbar, &isotropic_bearings(kb))
        .map(|(m, _)| m)
        .map_err(|e| e.to_string())
}

fn compare(t: &Target, q: f64, value: f64) -> f64 {
    if !q.is_finite() {
        return MISSING_RESIDUAL;
    }
    let r = (q - value) / t.tolerance;
    match t.compare {
        Compare::Equal => r,
        Compare::AtLeast => r.min(0.0),
        Compare::AtMost => r.max(0.0),
    }
}

fn matched(t: &Target, found: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let measured = t.values.clone().unwrap_or_default();
    let sim: Vec<f64> = measured
        .iter()
        .map(|&m| {
            found
                .iter()
                .copied()
                .min_by(|a, b| (a - m).abs().total_cmp(&(b - m).abs()))
                .unwrap_or(f64::NAN)
        })
        .collect();
    let res = sim.iter().zip(&measured).map(|(&s, &m)| compare(t, s, m)).collect();
    (sim, res)
}

fn window(t: &Target) -> (f64, f64) {
    match (t.window_rad_s, t.at.speeds_rad_s) {
        (Some([lo, hi]), _) => (lo, hi),
        (None, Some(r)) => (r[0], r[1]),
        (None, None) => (0.0, f64::INFINITY),
    }
}

/// The modal outcome of a target with a modal form (`modal_surrogate`), from the
/// candidate's modes at the target's operating point.
pub fn modal_outcome(t: &Target, modes: &[ModeReport], pinion_teeth: u32) -> TargetOutcome {
    let share = t.min_mesh_energy_share;
    let crit: Vec<f64> = modes
        .iter()
        .filter(|m| m.mesh_energy_share >= share.unwrap_or(crate::shaft::modes::MESH_ENERGY_THRESHOLD))
        .map(|m| std::f64::consts::TAU * m.frequency_hz / pinion_teeth as f64)
        .collect();
    let (lo, hi) = window(t);
    let (simulated, residuals) = match t.target {
        TargetKind::TopCriticalSpeedRadS => {
            let top = crit
                .iter()
                .copied()
                .filter(|w| *w >= lo && *w <= hi)
                .fold(f64::NAN, f64::max);
            (vec![top], vec![compare(t, top, t.value.unwrap_or(f64::NAN))])
        }
        TargetKind::CriticalSpeedsRadS => {
            let inside: Vec<f64> = crit.iter().copied().filter(|w| *w >= lo && *w <= hi).collect();
            matched(t, &inside)
        }
        TargetKind::ModalFrequencyHz => {
            let kind = t.mode_kind.as_deref().unwrap_or("any");
            let f = modes
                .iter()
                .filter(|m| m.mesh_energy_share >= share.unwrap_or(0.0))
                .filter(|m| {
                    kind == "any"
                        || matches!(
                            (kind, m.kind),
                            ("bending", ModeKind::Bending)
                                | ("torsional", ModeKind::Torsional)
                                | ("axial", ModeKind::Axial)
                                | ("coupled", ModeKind::Coupled)
                        )
                })
                .nth(t.rank)
                .map_or(f64::NAN, |m| m.frequency_hz);
            (vec![f], vec![compare(t, f, t.value.unwrap_or(f64::NAN))])
        }
        _ => (vec![], vec![]),
    };
    TargetOutcome {
        target: t.target.name().into(),
        simulated,
        residuals,
        modal: true,
        reason: None,
    }
}

/// Modal outcomes of all targets that have a modal form (the others are left out) for
/// every candidate, in parallel. A candidate whose config or modes fail gets `Err`.
pub fn modal_generation(
    cal: &Calibration,
    values: &[Vec<f64>],
    only_modal_kind: bool,
) -> Vec<Result<Vec<TargetOutcome>, String>> {
    let kb = cal.spec.search.modal_bearing_stiffness_n_per_m;
    values
        .par_iter()
        .map(|x| {
            let cfg = candidate_config(cal, x)?;
            let mut out = Vec::new();
            let mut cache: Vec<((f64, f64), Vec<ModeReport>)> = Vec::new();
            for t in &cal.spec.targets {
                let use_it = if only_modal_kind {
                    t.target == TargetKind::ModalFrequencyHz
                } else {
                    t.target.modal_surrogate()
                };
                if !use_it {
                    continue;
                }
                let key = at_point(&cfg, &t.at);
                if !cache.iter().any(|(k, _)| *k == key) {
                    cache.push((key, candidate_modes(&cfg, key.0, key.1, kb)?));
                }
                let modes = &cache.iter().find(|(k, _)| *k == key).expect("cached").1;
                out.push(modal_outcome(t, modes, cfg.gears.pinion.teeth));
            }
            Ok(out)
        })
        .collect()
}

/// A run-up of one candidate at one operating point.
#[derive(Debug, Clone, PartialEq, Serialize, serde::Deserialize)]
pub struct RunUp {
    /// Spacing (mm).
    pub spacing_mm: f64,
    /// Torque (N·m).
    pub torque_n_m: f64,
    /// Speeds (rad/s).
    pub speeds_rad_s: Vec<f64>,
    /// Gauge names.
    pub gauges: Vec<String>,
    /// Dynamic coefficient per speed and gauge (NaN for a failed case).
    #[serde(with = "crate::result_dir::json_f64::nan_rows")]
    pub dynamic_coefficient: Vec<Vec<f64>>,
    /// DTE RMS per speed (µm).
    #[serde(with = "crate::result_dir::json_f64::nans")]
    pub dte_rms_um: Vec<f64>,
    /// Why a case of this run-up gave no dynamic coefficient (the first: a failed
    /// case, or the engine's null-coefficient warning).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

impl RunUp {
    /// The curve a target reads: the named gauge, or the largest of all gauges.
    pub fn curve(&self, gauge: Option<&str>) -> Vec<f64> {
        let gi = gauge.and_then(|g| self.gauges.iter().position(|x| x == g));
        self.dynamic_coefficient
            .iter()
            .map(|dc| match gi {
                Some(i) => dc.get(i).copied().unwrap_or(f64::NAN),
                None => run_up::gauge_max(dc),
            })
            .collect()
    }
}

/// The distinct dynamic operating points of a calibration (targets' `at` and
/// `ratio_to`), resolved against the base config: (spacing, torque, speeds range).
pub fn dynamic_points(cal: &Calibration) -> Vec<(f64, f64, [f64; 3])> {
    let mut pts: Vec<(f64, f64, [f64; 3])> = Vec::new();
    for t in cal.spec.targets.iter().filter(|t| t.target.dynamic()) {
        for p in std::iter::once(&t.at).chain(t.ratio_to.as_ref()) {
            let (s, q) = at_point(&cal.base_config, p);
            let r = p.speeds_rad_s.expect("checked: dynamic targets have speeds");
            if !pts.contains(&(s, q, r)) {
                pts.push((s, q, r));
            }
        }
    }
    pts
}

fn find<'a>(runs: &'a [RunUp], cfg: &RigConfig, p: &OperatingPoint) -> Option<&'a RunUp> {
    let (s, q) = at_point(cfg, p);
    let r = speeds_of(p.speeds_rad_s?);
    runs.iter()
        .find(|u| u.spacing_mm == s && u.torque_n_m == q && u.speeds_rad_s == r)
}

/// The dynamic outcome of a target from the candidate's run-ups.
pub fn dynamic_outcome(cal: &Calibration, ti: usize, runs: &[RunUp]) -> TargetOutcome {
    let t = &cal.spec.targets[ti];
    let cfg = &cal.base_config;
    let Some(run) = find(runs, cfg, &t.at) else {
        return TargetOutcome {
            target: t.target.name().into(),
            simulated: vec![f64::NAN],
            residuals: vec![MISSING_RESIDUAL],
            modal: false,
            reason: Some("no run-up at the target's operating point".into()),
        };
    };
    let y = run.curve(t.gauge.as_deref());
    let s = &run.speeds_rad_s;
    let prom = t.min_prominence.unwrap_or(run_up::DEFAULT_MIN_PROMINENCE);
    let (lo, hi) = window(t);
    let v = t.value.unwrap_or(f64::NAN);
    let (simulated, residuals) = match t.target {
        TargetKind::TopCriticalSpeedRadS => {
            let top = run_up::peaks(s, &y, prom)
                .into_iter()
                .rfind(|p| p.speed_rad_s >= lo && p.speed_rad_s <= hi)
                .map_or(f64::NAN, |p| p.speed_rad_s);
            (vec![top], vec![compare(t, top, v)])
        }
        TargetKind::CriticalSpeedsRadS => {
            let found: Vec<f64> = run_up::peaks(s, &y, prom)
                .into_iter()
                .filter(|p| p.speed_rad_s >= lo && p.speed_rad_s <= hi)
                .map(|p| p.speed_rad_s)
                .collect();
            matched(t, &found)
        }
        TargetKind::MaxDynamicCoefficient => {
            let m = run_up::max_value(&y);
            (vec![m], vec![compare(t, m, v)])
        }
        TargetKind::BandMean => {
            let [a, b] = t.band_rad_s.expect("checked");
            let mut q = run_up::band_mean(s, &y, a, b);
            if let Some(r) = &t.ratio_to {
                q /= find(runs, cfg, r).map_or(f64::NAN, |u| {
                    run_up::band_mean(&u.speeds_rad_s, &u.curve(t.gauge.as_deref()), a, b)
                });
            }
            (vec![q], vec![compare(t, q, v)])
        }
        TargetKind::Curve => {
            let m = cal.curves[ti].as_ref().expect("checked: curve targets have a curve");
            let col = t.column.as_deref().unwrap_or("");
            let sim_y = if col == "dte_rms_um" {
                run.dte_rms_um.clone()
            } else {
                run.curve(Some(col))
            };
            // Alignment: the simulated curve interpolated linearly onto the measured speeds.
            let diffs: Vec<f64> = m
                .speeds
                .iter()
                .zip(&m.values)
                .filter(|(w, _)| **w >= s[0] && **w <= *s.last().unwrap())
                .map(|(&w, &mv)| interp(s, &sim_y, w) - mv)
                .collect();
            let rms = if diffs.is_empty() || diffs.iter().any(|d| !d.is_finite()) {
                f64::NAN
            } else {
                (diffs.iter().map(|d| d * d).sum::<f64>() / diffs.len() as f64).sqrt()
            };
            (
                vec![rms],
                vec![if rms.is_finite() {
                    rms / t.tolerance
                } else {
                    MISSING_RESIDUAL
                }],
            )
        }
        TargetKind::ModalFrequencyHz => (vec![], vec![]),
    };
    let reason = if simulated.iter().any(|x| !x.is_finite()) {
        run.reason.clone()
    } else {
        None
    };
    TargetOutcome {
        target: t.target.name().into(),
        simulated,
        residuals,
        modal: false,
        reason,
    }
}

/// Linear interpolation of (xs, ys) at x (xs ascending; clamped at the ends).
pub fn interp(xs: &[f64], ys: &[f64], x: f64) -> f64 {
    let j = xs.partition_point(|&v| v < x).clamp(1, xs.len() - 1);
    let (x0, x1, y0, y1) = (xs[j - 1], xs[j], ys[j - 1], ys[j]);
    if x1 == x0 {
        return y0;
    }
    y0 + (y1 - y0) * ((x - x0) / (x1 - x0)).clamp(0.0, 1.0)
}

/// Runs every dynamic operating point of every candidate as ONE batch of the lockstep
/// engine and returns the run-ups per candidate (`Err` for a candidate whose config is
/// invalid). Failed cases leave NaN in their curves, and a run-up says why its first
/// null came ([`RunUp::reason`]). A backend lost mid-batch is replaced by the CPU for
/// the rest of the calibration (`backend`, `backend_name`), its cases rerun there.
pub fn dynamic_generation(
    cal: &Calibration,
    values: &[Vec<f64>],
    backend: &mut Box<dyn Backend>,
    backend_name: &mut String,
) -> Vec<Result<Vec<RunUp>, String>> {
    let points = dynamic_points(cal);
    let mut specs = Vec::new();
    let mut owner = Vec::new();
    let mut out: Vec<Result<Vec<RunUp>, String>> = Vec::new();
    for (ci, x) in values.iter().enumerate() {
        match candidate_config(cal, x) {
            Ok(cfg) => {
                let gauges: Vec<String> = cfg.gears.gauges.iter().map(|g| g.name.clone()).collect();
                let mut runs = Vec::new();
                for (pi, &(s, q, r)) in points.iter().enumerate() {
                    let speeds = speeds_of(r);
                    for (si, &w) in speeds.iter().enumerate() {
                        specs.push(CaseSpec::new(&cfg, w, q, s));
                        owner.push((ci, pi, si));
                    }
                    runs.push(RunUp {
                        spacing_mm: s,
                        torque_n_m: q,
                        dynamic_coefficient: vec![vec![f64::NAN; gauges.len()]; speeds.len()],
                        dte_rms_um: vec![f64::NAN; speeds.len()],
                        speeds_rad_s: speeds,
                        gauges: gauges.clone(),
                        reason: None,
                    });
                }
                out.push(Ok(runs));
            }
            Err(e) => out.push(Err(e)),
        }
    }
    if !specs.is_empty() {
        let ids: Vec<String> = (0..specs.len()).map(|i| format!("calibration case {i}")).collect();
        let ids: Vec<&str> = ids.iter().map(String::as_str).collect();
        let results = crate::sweep::runner::batch_with_cpu_fallback(
            &specs,
            &ids,
            backend,
            backend_name,
            &crate::dynamics::RunOptions::default(),
            &crate::sweep::faults::Faults::from_env(),
            "this calibration",
        )
        .results;
        for ((ci, pi, si), (r, _)) in owner.into_iter().zip(results) {
            if let Ok(runs) = &mut out[ci] {
                let run = &mut runs[pi];
                let why = match &r {
                    Ok(r) if r.status == "ok" => {
                        run.dynamic_coefficient[si] = r.dynamic_coefficient.clone();
                        run.dte_rms_um[si] = r.dte_rms_um;
                        crate::sweep::summary::null_coefficient_reason(r)
                    }
                    Ok(r) => Some(format!("case at {} rad/s {}", run.speeds_rad_s[si], r.status)),
                    Err(e) => Some(format!("case at {} rad/s failed: {e}", run.speeds_rad_s[si])),
                };
                if run.reason.is_none() {
                    run.reason = why;
                }
            }
        }
    }
    out
}

/// The spec key that sets the output window of a calibration's cases.
fn window_key(cal: &Calibration) -> &'static str {
    if cal.spec.set.contains_key("simulation.output_periods") {
        "set.simulation.output_periods"
    } else {
        "base.simulation.output_periods"
    }
}

/// The advance warning of a calibration with dynamic targets whose output window is
/// shorter than one pinion revolution plus two mesh periods (the gauged teeth may
/// never mesh in it: [`crate::config::plausibility::null_dynamic_coefficient_reason`]).
pub fn window_forecast(cal: &Calibration) -> Option<String> {
    if !cal.spec.targets.iter().any(|t| t.target.dynamic()) {
        return None;
    }
    crate::config::plausibility::null_dynamic_coefficient_reason(&cal.base_config).map(|w| {
        format!(
            "warning: {} = {}: {w}",
            window_key(cal),
            cal.base_config.simulation.output_periods
        )
    })
}

/// Refuses a calibration whose dynamic targets can never be read: every candidate of
/// a dynamic generation `sc` had every dynamic target null because a gauged tooth did
/// not mesh in the output window (the engine's warning), and no parameter changes the
/// window or the gears, so every later candidate would read null too. The error names
/// the window's key, its value and the length that lets every gauged tooth mesh
/// (z₁ + 2 mesh periods).
pub fn never_read(cal: &Calibration, sc: &[super::Candidate]) -> Result<(), crate::sweep::SweepError> {
    let moves_window = cal
        .spec
        .parameters
        .iter()
        .any(|p| p.path.starts_with("simulation.") || p.path.starts_with("gears."));
    let null_window = |t: &TargetOutcome| {
        t.modal
            || (t.simulated.iter().any(|x| !x.is_finite())
                && t.reason.as_deref().is_some_and(|r| r.contains("did not mesh in the")))
    };
    let all_null = !sc.is_empty()
        && sc
            .iter()
            .all(|s| s.failure.is_none() && s.targets.iter().any(|t| !t.modal) && s.targets.iter().all(null_window));
    if moves_window || !all_null {
        return Ok(());
    }
    let cfg = &cal.base_config;
    let z1 = cfg.gears.pinion.teeth as usize;
    let reason = sc[0].targets.iter().find_map(|t| t.reason.clone()).unwrap_or_default();
    Err(crate::sweep::SweepError::invalid(
        window_key(cal),
        cfg.simulation.output_periods,
        format!(
            "no dynamic target could be read for any candidate ({reason}); the window is the same for every candidate, so they never can: need ≥ {} mesh periods (one pinion revolution of {z1} plus two)",
            z1 + 2
        ),
    ))
}
