//! `gearsweep calibrate SPEC [--out DIR] [--resume] [--backend cpu|gpu|auto] [--quiet]
//! [--no-plots]`: identifies a rig's unknowns from measured targets (docs/calibration.md).
//! Exit codes as `sweep`: 0 done, 1 done with failed candidates, 2 bad input or I/O.

use super::search_run::SearchRunArgs;
use anyhow::{Context, Result};
use gearsweep::calibrate::{self, CalibrateOptions, Calibration};
use gearsweep::sweep::progress::Progress;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `gearsweep calibrate`.
#[derive(Debug, clap::Args)]
#[command(
    mut_arg("out", |a| a.help("Result folder (default gearsweep-out/calibrate/NAME)")),
    mut_arg("resume", |a| a.help("Continue the calibration in --out (candidates already in candidates.jsonl are not rerun)"))
)]
pub struct Args {
    /// Calibration spec (JSON; `gearsweep schema --calibration-spec`).
    spec: PathBuf,
    #[command(flatten)]
    run: SearchRunArgs,
}

/// Runs `gearsweep calibrate`.
pub fn run(a: Args) -> Result<ExitCode> {
    let backend = a.run.backend_choice()?;
    let cal = Calibration::load(&a.spec).with_context(|| format!("calibration spec {}", a.spec.display()))?;
    let dir = a.run.out.clone().unwrap_or_else(|| calibrate::default_dir(&cal));
    if !a.run.quiet {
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
        resume: a.run.resume,
        backend,
        figures: !a.run.no_plots,
    };
    let r = calibrate::run(&cal, &opts, &mut Progress::new(a.run.progress_mode()))?;
    if !a.run.quiet {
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
