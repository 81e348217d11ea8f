//! The calibration's report: local identifiability (finite-difference Jacobian of the
//! weighted residuals), `report.json`, `report.md`, `calibrated.json` and the figures.

use super::spec::{speeds_of, Calibration, TargetKind};
use super::CalibrateError;
use super::{CalibrationResult, Candidate, IDENTIFIABLE_SENSITIVITY};
use crate::plot::{diamond, write_figure, Panel, Series};
use crate::sweep::cases::number;
use serde::Serialize;
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;

/// Local identifiability of one parameter at the answer.
#[derive(Debug, Clone, Serialize)]
pub struct Identifiability {
    /// Config path.
    pub path: String,
    /// ‖∂r_w/∂u‖: change of the weighted residual vector (tolerances) per unit of the
    /// normalised range (u = 0 … 1 spans the bounds, log or linear).
    pub sensitivity: f64,
    /// ∂²(misfit)/∂u² by central differences (per unit range squared).
    pub curvature: f64,
    /// sensitivity ≥ `IDENTIFIABLE_SENSITIVITY` (0.5 tolerance across the range).
    pub identifiable: bool,
    /// Why not, when not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub warning: Option<String>,
}

fn weighted(cal: &Calibration, s: &Candidate) -> Vec<f64> {
    cal.spec
        .targets
        .iter()
        .zip(&s.targets)
        .flat_map(|(t, o)| o.residuals.iter().map(move |r| t.weight.sqrt() * r))
        .collect()
}

/// Identifiability from the ± steps around the answer (`steps[2j]` = +h on parameter
/// j, `steps[2j+1]` = −h, clamped into the bounds).
pub fn identifiability(cal: &Calibration, best: &Candidate, steps: &[Candidate], h: f64) -> Vec<Identifiability> {
    let r0 = weighted(cal, best);
    cal.space
        .variables
        .iter()
        .enumerate()
        .map(|(j, (path, _))| {
            let (p, m) = (&steps[2 * j], &steps[2 * j + 1]);
            let du = p.unit[j] - m.unit[j];
            let (rp, rm) = (weighted(cal, p), weighted(cal, m));
            let ok = rp.len() == r0.len() && rm.len() == r0.len() && du > 0.0;
            let sensitivity = if ok {
                rp.iter().zip(&rm).map(|(a, b)| ((a - b) / du).powi(2)).sum::<f64>().sqrt()
            } else {
                f64::NAN
            };
            let curvature = if ok {
                (p.misfit - 2.0 * best.misfit + m.misfit) / (0.5 * du).powi(2)
            } else {
                f64::NAN
            };
            let identifiable = sensitivity >= IDENTIFIABLE_SENSITIVITY;
            let warning = (!identifiable).then(|| {
                if sensitivity.is_finite() {
                    format!(
                        "not identifiable from these targets: moving `{path}` across its whole range changes the residuals by {sensitivity:.3} tolerances (< {IDENTIFIABLE_SENSITIVITY}); its value is arbitrary within the bounds (step ±{h} of the range)"
                    )
                } else {
                    format!("not identifiable: the steps around the answer failed ({:?} / {:?})", p.failure, m.failure)
                }
            });
            Identifiability {
                path: path.clone(),
                sensitivity,
                curvature,
                identifiable,
                warning,
            }
        })
        .collect()
}

fn fmt(x: f64) -> String {
    if !x.is_finite() {
        return "—".into();
    }
    let a = x.abs();
    if a != 0.0 && !(1e-2..1e5).contains(&a) {
        format!("{x:.3e}")
    } else {
        format!("{:.4}", x)
            .trim_end_matches('0')
            .trim_end_matches('.')
            .to_string()
    }
}

/// Writes `calibrated.json`, `report.json`, `report.md` and (with `figures`) the figures.
pub fn write(cal: &Calibration, r: &CalibrationResult, dir: &Path, figures: bool) -> Result<(), CalibrateError> {
    let cfg = super::calibrated_config(cal, r, &cal.spec.name)?;
    let p = dir.join("calibrated.json");
    std::fs::write(&p, serde_json::to_string_pretty(&cfg).expect("serialise") + "\n")
        .map_err(|e| CalibrateError::io(&p, e))?;
    let rep = json!({
        "name": cal.spec.name,
        "spec_hash": cal.hash,
        "parameters": cal.spec.parameters.iter().zip(&r.best.values).zip(&r.identifiability).map(|((p, &x), id)| json!({
            "path": p.path, "value": number(x), "min": p.min, "max": p.max, "scale": p.scale,
            "at_bound": (x - p.min).abs() <= 1e-6 * (p.max - p.min) || (p.max - x).abs() <= 1e-6 * (p.max - p.min),
            "identifiability": id})).collect::<Vec<_>>(),
        "misfit_weighted_mean_square": number(r.best.misfit),
        "targets": cal.spec.targets.iter().zip(&r.best.targets).map(|(t, o)| json!({
            "target": t.target.name(), "at": t.at, "value": t.value, "values": t.values, "tolerance": t.tolerance,
            "compare": t.compare, "weight": t.weight, "outcome": o})).collect::<Vec<_>>(),
        "convergence": r.convergence,
        "candidates_evaluated": r.evaluated,
        "dynamic_cases_run": r.dynamic_cases_run,
        "wall_s": r.wall_s,
        "backend": r.backend,
        "runups": r.best.runs,
    });
    let p = dir.join("report.json");
    std::fs::write(&p, serde_json::to_string_pretty(&rep).expect("serialise") + "\n")
        .map_err(|e| CalibrateError::io(&p, e))?;
    let mut md = String::new();
    let _ = writeln!(md, "# Calibration `{}`\n\n{}\n", cal.spec.name, cal.spec.description);
    let _ = writeln!(
        md,
        "Spec hash {}; {} candidates evaluated, {} dynamic cases run now, {:.0} s on {}. Misfit (weighted mean square of the residuals in tolerances): **{}**.\n",
        cal.hash, r.evaluated, r.dynamic_cases_run, r.wall_s, r.backend, fmt(r.best.misfit)
    );
    let _ = writeln!(md, "## Identified values\n\n| parameter | value | bounds | scale | sensitivity (tol./range) | curvature | identifiable |\n|---|---|---|---|---|---|---|");
    for ((p, &x), id) in cal.spec.parameters.iter().zip(&r.best.values).zip(&r.identifiability) {
        let _ = writeln!(
            md,
            "| `{}` | {} | {} – {} | {:?} | {} | {} | {} |",
            p.path,
            fmt(x),
            fmt(p.min),
            fmt(p.max),
            p.scale,
            fmt(id.sensitivity),
            fmt(id.curvature),
            if id.identifiable { "yes" } else { "**no**" }
        );
    }
    for id in r.identifiability.iter().filter_map(|i| i.warning.as_ref()) {
        let _ = writeln!(md, "\n> warning: {id}");
    }
    let _ = writeln!(md, "\n## Misfit per target\n\n| target | at | measured | simulated | residual (tolerances) | source |\n|---|---|---|---|---|---|");
    for (t, o) in cal.spec.targets.iter().zip(&r.best.targets) {
        let measured = match (t.value, &t.values) {
            (Some(v), _) => format!("{} {:?} ±{}", fmt(v), t.compare, fmt(t.tolerance)),
            (None, Some(v)) => format!("{v:?} ±{}", fmt(t.tolerance)),
            _ => format!("curve ±{}", fmt(t.tolerance)),
        };
        let _ = writeln!(
            md,
            "| {}{} | {} | {} | {} | {} | {} |",
            t.target.name(),
            t.gauge.as_ref().map_or(String::new(), |g| format!(" ({g})")),
            serde_json::to_string(&t.at).unwrap_or_default(),
            measured,
            o.simulated.iter().map(|&x| fmt(x)).collect::<Vec<_>>().join(", "),
            o.residuals.iter().map(|&x| fmt(x)).collect::<Vec<_>>().join(", "),
            if o.modal { "modal" } else { "dynamic" }
        );
    }
    // Why a simulated quantity is null (the engine's words), under the table.
    for (t, o) in cal.spec.targets.iter().zip(&r.best.targets) {
        if let Some(why) = &o.reason {
            let _ = writeln!(md, "\n> {} simulated null: {why}", t.target.name());
        }
    }
    let _ = writeln!(
        md,
        "\nFigures: `convergence.png`, `runups.png` (simulated run-ups of the answer, ◇ = measured targets)."
    );
    let p = dir.join("report.md");
    std::fs::write(&p, md).map_err(|e| CalibrateError::io(&p, e))?;
    if figures {
        figures_of(cal, r, dir).map_err(|message| CalibrateError::Figure {
            dir: dir.display().to_string(),
            message,
        })?;
    }
    Ok(())
}

fn figures_of(cal: &Calibration, r: &CalibrationResult, dir: &Path) -> Result<(), String> {
    // Generations numbered on across the stages; the dynamic stage's points drawn as
    // diamonds too (it may have a single generation).
    let mut series = Vec::new();
    let offset = r.convergence.iter().filter(|c| c.0 == "modal").count();
    for stage in ["modal", "dynamic"] {
        let pts: Vec<(f64, f64)> = r
            .convergence
            .iter()
            .filter(|c| c.0 == stage)
            .map(|c| {
                let x = c.1 as f64 + if stage == "dynamic" { offset as f64 } else { 0.0 };
                (x, c.2.max(1e-12).log10())
            })
            .collect();
        if pts.is_empty() {
            continue;
        }
        // The dynamic stage as diamonds joined in order (it may have one generation).
        let points = if stage == "dynamic" {
            pts.iter().flat_map(|&(x, y)| diamond(x, y, 0.3, 0.01)).collect()
        } else {
            pts
        };
        series.push(Series {
            label: format!("{stage} stage"),
            points,
            ..Default::default()
        });
    }
    write_figure(
        &dir.join("convergence"),
        &[Panel {
            title: format!("{}: best misfit per generation", cal.spec.name),
            x_label: "generation (modal, then dynamic)".into(),
            y_label: "log10 misfit".into(),
            series,
            no_data: "no candidate evaluated yet".into(),
            ..Default::default()
        }],
        1,
        (900, 500),
        &[format!(
            "Best weighted mean-square misfit of the targets per generation of `{}` (modal pre-stage, then dynamic confirmation).",
            cal.spec.name
        )],
    )?;
    if r.best.runs.is_empty() {
        return Ok(());
    }
    let mut panels = Vec::new();
    for run in &r.best.runs {
        let mut series: Vec<Series> = run
            .gauges
            .iter()
            .map(|g| Series {
                label: format!("simulated {g}"),
                points: run.speeds_rad_s.iter().copied().zip(run.curve(Some(g))).collect(),
                ..Default::default()
            })
            .collect();
        let y = run.curve(None);
        let (y0, y1) = y
            .iter()
            .filter(|v| v.is_finite())
            .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
        let (x0, x1) = (run.speeds_rad_s[0], *run.speeds_rad_s.last().unwrap());
        let (dx, dy) = (0.012 * (x1 - x0), 0.03 * (y1 - y0).max(0.1));
        let mut marks = Vec::new();
        for (ti, t) in cal.spec.targets.iter().enumerate() {
            let here = t.at.speeds_rad_s.map(speeds_of) == Some(run.speeds_rad_s.clone())
                && t.at.spacing_mm.unwrap_or(cal.base_config.shafts.bearing_spacing_mm) == run.spacing_mm
                && t.at.torque_n_m.unwrap_or(cal.base_config.operating.torque_n_m) == run.torque_n_m;
            if !here {
                continue;
            }
            match t.target {
                TargetKind::TopCriticalSpeedRadS => {
                    if let Some(v) = t.value {
                        let max = cal
                            .spec
                            .targets
                            .iter()
                            .find(|u| u.target == TargetKind::MaxDynamicCoefficient && u.at == t.at);
                        let yy = max.and_then(|m| m.value).unwrap_or(crate::calibrate::evaluate::interp(
                            &run.speeds_rad_s,
                            &y,
                            v,
                        ));
                        marks.extend(diamond(v, yy, dx, dy));
                    }
                }
                TargetKind::CriticalSpeedsRadS => {
                    for &v in t.values.iter().flatten() {
                        marks.extend(diamond(
                            v,
                            crate::calibrate::evaluate::interp(&run.speeds_rad_s, &y, v),
                            dx,
                            dy,
                        ));
                    }
                }
                TargetKind::Curve => {
                    if let Some(c) = &cal.curves[ti] {
                        series.push(Series {
                            label: format!("measured {}", t.column.clone().unwrap_or_default()),
                            points: c.speeds.iter().copied().zip(c.values.iter().copied()).collect(),
                            ..Default::default()
                        });
                    }
                }
                _ => {}
            }
        }
        if !marks.is_empty() {
            series.push(Series {
                label: "measured (targets)".into(),
                points: marks,
                ..Default::default()
            });
        }
        panels.push(Panel {
            title: format!("E_p = {} mm, {} N·m", run.spacing_mm, run.torque_n_m),
            x_label: "pinion speed (rad/s)".into(),
            y_label: "dynamic coefficient".into(),
            series,
            no_data: "no finite dynamic coefficient in this run".into(),
            ..Default::default()
        });
    }
    let cols = panels.len().min(2);
    let rows = panels.len().div_ceil(cols) as u32;
    write_figure(
        &dir.join("runups"),
        &panels,
        cols,
        (700 * cols as u32, 450 * rows),
        &[
            "Dynamic coefficient R = max over the output window of the root stress of the gauged tooth / its quasi-static value at the same torque (σ_REF), the largest over the gauges; diamonds: the calibration targets.".to_string(),
        ],
    )
}
