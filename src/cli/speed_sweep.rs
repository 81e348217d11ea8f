//! `gearsweep speed-sweep [CONFIG] [--from 50 --to 700 --step 10] [--spacing-mm 640] [--torque-n-m 1540] --out DIR`.

use anyhow::{Context, Result};
use gearsweep::dynamics::{run_batch, CaseResult, CaseSpec, RunOptions};
use gearsweep::sweep::cases::speed_range;
use gearsweep::sweep::export::speed_sweep_table;
use std::io::Write;
use std::path::PathBuf;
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
    /// Lockstep batches on a batch backend (GPU) as two halves that ping-pong, the
    /// host integrating one while the device solves the other (2, the default), or as
    /// one (1); the results are the same bit for bit. The CPU backend runs each case
    /// alone either way.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=2))]
    pipeline_halves: Option<u8>,
    /// Output folder (results.csv, results.jsonl, config.json: the config that ran, figures).
    #[arg(long)]
    out: PathBuf,
    /// No figures.
    #[arg(long)]
    no_plots: bool,
}

/// Runs `gearsweep speed-sweep`.
pub fn run(a: Args) -> Result<ExitCode> {
    let mut cfg = super::load_config_quiet(a.config.as_deref())?;
    if let Some(n) = a.mesh_periods {
        cfg.simulation.set_mesh_periods(n);
    }
    let speeds = speed_range(a.from, a.to, a.step)
        .map_err(|e| anyhow::anyhow!("--from {} --to {} --step {}: {e}", a.from, a.to, a.step))?;
    let torque = a.torque_n_m.unwrap_or(cfg.operating.torque_n_m);
    let spacing = super::spacing_flag(&cfg, a.spacing_mm)?;
    let (mut backend, why) = a.backend.build_for_rig(&cfg)?;
    let flags = [
        ("operating.speed_rad_s", "--from", true),
        ("operating.torque_n_m", "--torque-n-m", a.torque_n_m.is_some()),
        ("shafts.bearing_spacing_mm", "--spacing-mm", a.spacing_mm.is_some()),
    ];
    super::validate_with_flags(&CaseSpec::new(&cfg, speeds[0], torque, spacing).config, &flags)?;
    // Warnings of the fastest case (the speed-dependent ones are largest there).
    let last = CaseSpec::new(&cfg, speeds[speeds.len() - 1], torque, spacing);
    super::validate_with_flags(
        &last.config,
        &[("operating.speed_rad_s", "--to", true), flags[1], flags[2]],
    )?;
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
    let opts = RunOptions {
        pipeline_halves: a.pipeline_halves.map(usize::from),
        ..RunOptions::default()
    };
    let results: Vec<CaseResult> = run_batch(&specs, backend.as_mut(), &opts)
        .into_iter()
        .zip(&specs)
        .map(|((mut r, _), spec)| {
            let mut w = spec.config.plausibility_warnings();
            // The advance null-coefficient warning is a forecast: dropped where every gauge meshed.
            if r.dynamic_coefficient.iter().all(|x| x.is_finite()) {
                w.retain(|w| !gearsweep::config::plausibility::is_null_coefficient_forecast(w));
            }
            w.append(&mut r.warnings);
            r.warnings = w;
            r
        })
        .collect();
    let mut jl = std::fs::File::create(a.out.join("results.jsonl"))?;
    for r in &results {
        writeln!(jl, "{}", serde_json::to_string(r)?)?;
    }
    speed_sweep_table(&results).write_csv(&a.out.join("results.csv"))?;
    // The config that ran (at its first speed; torque and spacing as swept), for
    // `gearsweep rexs-export DIR` and for rerunning one case.
    std::fs::write(
        a.out.join("config.json"),
        serde_json::to_string_pretty(&specs[0].config)?,
    )?;
    // The backend (and GPU adapter) that produced the results.
    std::fs::write(
        a.out.join("backend.json"),
        serde_json::to_string_pretty(&serde_json::json!({ "backend": backend.name(), "backend_choice": why }))?,
    )?;
    if !a.no_plots {
        let ctx = super::figures::FigureContext {
            mesh_periods: (cfg.simulation.mesh_periods, cfg.simulation.output_periods),
            backend: backend.name(),
            ..Default::default()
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
