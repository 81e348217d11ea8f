//! `gearsweep speed-sweep [CONFIG] [--from 50 --to 700 --step 10] [--spacing-mm 640] [--torque-n-m 1540] --out DIR`.

use anyhow::{bail, Context, Result};
use gearsweep::dynamics::{run_batch, CaseResult, CaseSpec, RunOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Arguments of `gearsweep speed-sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Rig config (JSON); the built-in paper spur rig when left out.
    config: Option<PathBuf>,
    /// First pinion speed (rad/s).
    #[arg(long, default_value_t = 50.0, allow_negative_numbers = true)]
    from: f64,
    /// Last pinion speed (rad/s).
    #[arg(long, default_value_t = 700.0, allow_negative_numbers = true)]
    to: f64,
    /// Speed step (rad/s).
    #[arg(long, default_value_t = 10.0, allow_negative_numbers = true)]
    step: f64,
    /// Bearing spacing E_p (mm); the config's by default.
    #[arg(long = "spacing-mm", allow_negative_numbers = true)]
    spacing_mm: Option<f64>,
    /// Brake torque C_r (N·m); the config's by default.
    #[arg(long = "torque-n-m", allow_negative_numbers = true)]
    torque_n_m: Option<f64>,
    /// Mesh periods simulated per speed (overrides simulation.mesh_periods; the output
    /// window keeps its share).
    #[arg(long = "mesh-periods")]
    mesh_periods: Option<usize>,
    #[command(flatten)]
    backend: super::backend::BackendArgs,
    /// Output folder (results.csv, results.jsonl, figures).
    #[arg(long)]
    out: PathBuf,
    /// No figures.
    #[arg(long)]
    no_plots: bool,
}

/// The speeds from..=to by step (rad/s).
pub fn speeds(from: f64, to: f64, step: f64) -> Result<Vec<f64>> {
    if !(from.is_finite() && to.is_finite() && step.is_finite()) || from <= 0.0 || to < from || step <= 0.0 {
        bail!("--from {from} --to {to} --step {step}: need 0 < from ≤ to and step > 0");
    }
    let n = ((to - from) / step + 1e-9).floor() as usize + 1;
    if n > 100_000 {
        bail!("--step {step}: {n} speeds is more than 100000");
    }
    Ok((0..n).map(|i| from + i as f64 * step).collect())
}

/// Writes results.csv: one row per speed.
pub fn write_csv(path: &Path, results: &[CaseResult]) -> Result<()> {
    let mut f = std::fs::File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    let gauges = results.first().map(|r| r.gauges.clone()).unwrap_or_default();
    let mut head = String::from("speed_rad_s,torque_n_m,spacing_mm,status,dynamic_coefficient_max");
    for i in 0..gauges.len() {
        head += &format!(",dynamic_coefficient_g{}", i + 1);
    }
    head += ",dte_rms_um,dte_peak_to_peak_um,mesh_force_factor";
    for b in 1..=4 {
        head += &format!(
            ",b{b}_eccentricity,b{b}_attitude_deg,b{b}_temperature_c,b{b}_viscosity_pa_s,b{b}_force_n,b{b}_x_um,b{b}_y_um,b{b}_min_film_um"
        );
    }
    head += ",newton_iterations_mean,wall_time_s";
    writeln!(f, "{head}")?;
    for r in results {
        let max = r.dynamic_coefficient.iter().cloned().fold(f64::NAN, f64::max);
        let mut line = format!(
            "{},{},{},{},{}",
            r.speed_rad_s,
            r.torque_n_m,
            r.spacing_mm,
            csv_text(&r.status),
            max
        );
        for v in &r.dynamic_coefficient {
            line += &format!(",{v}");
        }
        line += &format!(",{},{},{}", r.dte_rms_um, r.dte_peak_to_peak_um, r.mesh_force_factor);
        for b in 0..4 {
            match r.bearings.get(b) {
                Some(x) => {
                    line += &format!(
                        ",{},{},{},{},{},{},{},{}",
                        x.eccentricity_ratio,
                        x.attitude_angle_deg,
                        x.temperature_c,
                        x.viscosity_pa_s,
                        x.force_n,
                        x.journal_position_um[0],
                        x.journal_position_um[1],
                        x.min_film_thickness_um
                    )
                }
                None => line += ",,,,,,,,",
            }
        }
        line += &format!(",{},{}", r.newton_iterations_mean, r.wall_time_s);
        writeln!(f, "{line}")?;
    }
    Ok(())
}

fn csv_text(s: &str) -> String {
    if s.contains(',') || s.contains('"') {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// Runs `gearsweep speed-sweep`.
pub fn run(a: Args) -> Result<ExitCode> {
    let mut cfg = super::load_config_quiet(a.config.as_deref())?;
    if let Some(n) = a.mesh_periods {
        cfg.simulation.set_mesh_periods(n);
    }
    let speeds = speeds(a.from, a.to, a.step)?;
    let torque = a.torque_n_m.unwrap_or(cfg.operating.torque_n_m);
    let spacing = super::spacing_flag(&cfg, a.spacing_mm)?;
    let mut backend = a.backend.build()?;
    CaseSpec::new(&cfg, speeds[0], torque, spacing).config.validate()?;
    // Warnings of the fastest case (the speed-dependent ones are largest there).
    let last = CaseSpec::new(&cfg, speeds[speeds.len() - 1], torque, spacing);
    last.config.validate()?;
    super::warn_plausibility(&last.config);
    std::fs::create_dir_all(&a.out).with_context(|| format!("cannot create {}", a.out.display()))?;
    let specs: Vec<CaseSpec> = speeds
        .iter()
        .map(|&w| CaseSpec::new(&cfg, w, torque, spacing))
        .collect();
    eprintln!(
        "speed-sweep: {} speeds, {} N·m, E_p = {} mm, backend {}",
        specs.len(),
        torque,
        spacing,
        backend.name()
    );
    // Each result's warnings: its config's plausibility warnings, then the run's own.
    let results: Vec<CaseResult> = run_batch(&specs, backend.as_mut(), &RunOptions::default())
        .into_iter()
        .zip(&specs)
        .map(|((mut r, _), spec)| {
            let mut w = spec.config.plausibility_warnings();
            w.append(&mut r.warnings);
            r.warnings = w;
            r
        })
        .collect();
    let mut jl = std::fs::File::create(a.out.join("results.jsonl"))?;
    for r in &results {
        writeln!(jl, "{}", serde_json::to_string(r)?)?;
    }
    write_csv(&a.out.join("results.csv"), &results)?;
    // The backend (and GPU adapter) that produced the results.
    std::fs::write(
        a.out.join("backend.json"),
        serde_json::to_string_pretty(&serde_json::json!({ "backend": backend.name() }))?,
    )?;
    if !a.no_plots {
        let ctx = super::figures::FigureContext {
            mesh_periods: (cfg.simulation.mesh_periods, cfg.simulation.output_periods),
            backend: backend.name(),
        };
        super::figures::speed_sweep_figures(&a.out, &cfg.name, &results, spacing, &ctx)?;
    }
    let failed = results.iter().filter(|r| r.status != "ok").count();
    let mut summary = gearsweep::sweep::summary::Summary::default();
    for r in &results {
        let null = !r.dynamic_coefficient.iter().any(|x| x.is_finite());
        summary.add(r.status == "ok", null, &r.warnings);
    }
    for w in summary.warning_lines() {
        eprintln!("  {w}");
    }
    eprintln!("speed-sweep: {}; written to {}", summary.line(), a.out.display());
    Ok(if failed == 0 {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
