//! `gearsweep calibrate SPEC [--out DIR] [--resume] [--backend cpu|gpu|auto] [--quiet]
//! [--no-plots]`: identifies a rig's unknowns from measured targets (docs/calibration.md).
//! Exit codes as `sweep`: 0 done, 1 done with failed candidates, 2 bad input or I/O.

use anyhow::{Context, Result};
use gearsweep::calibrate::{self, CalibrateOptions, Calibration};
use gearsweep::sweep::progress::{Progress, ProgressMode};
use gearsweep::sweep::BackendChoice;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Duration;

/// Arguments of `gearsweep calibrate`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Calibration spec (JSON; `gearsweep schema --calibration-spec`).
    spec: PathBuf,
    /// Result folder (default gearsweep-out/calibrate/NAME).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Continue the calibration in --out (candidates already in candidates.jsonl are not rerun).
    #[arg(long)]
    resume: bool,
    /// Backend of the dynamic runs: cpu, gpu or auto.
    #[arg(long, default_value = "auto")]
    backend: String,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
    /// Seconds between plain progress lines when stderr is not a terminal.
    #[arg(long, default_value_t = 10.0)]
    progress_interval_s: f64,
    /// No figures.
    #[arg(long)]
    no_plots: bool,
}

/// Runs `gearsweep calibrate`.
pub fn run(a: Args) -> Result<ExitCode> {
    let backend: BackendChoice = a.backend.parse()?;
    let cal = Calibration::load(&a.spec).with_context(|| format!("calibration spec {}", a.spec.display()))?;
    let dir = a.out.clone().unwrap_or_else(|| calibrate::default_dir(&cal));
    let mode = if a.quiet {
        ProgressMode::Quiet
    } else {
        ProgressMode::Auto {
            interval: Duration::from_secs_f64(a.progress_interval_s.max(0.0)),
        }
    };
    if !a.quiet {
        eprintln!(
            "calibrate `{}`: {} parameters, {} targets (spec {}) into {}",
            cal.spec.name,
            cal.space.dim(),
            cal.spec.targets.len(),
            cal.hash,
            dir.display()
        );
    }
    let opts = CalibrateOptions {
        dir: dir.clone(),
        resume: a.resume,
        backend,
        figures: !a.no_plots,
    };
    let r = calibrate::run(&cal, &opts, &mut Progress::new(mode))?;
    if !a.quiet {
        for ((path, _), (x, id)) in cal
            .space
            .variables
            .iter()
            .zip(r.best.values.iter().zip(&r.identifiability))
        {
            eprintln!(
                "  {path} = {x:.6e}{}",
                if id.identifiable { "" } else { "  (NOT identifiable)" }
            );
        }
        eprintln!(
            "  misfit {:.4}; {} candidates, {} dynamic cases, {:.1} s on {}; report in {}",
            r.best.misfit,
            r.evaluated,
            r.dynamic_cases_run,
            r.wall_s,
            r.backend,
            dir.join("report.md").display()
        );
    }
    Ok(if r.best.failure.is_some() || !r.best.misfit.is_finite() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
