//! `gearsweep import MODEL.rexsj|MODEL.rexs --out CONFIG.json [--ignore-unsupported]
//! [--load-case ID] [--stage ID] [--rolling-bearing-stiffness-n-per-m K]`.

use anyhow::{Context, Result};
use gearsweep::interop::rexs::{self, ImportOptions};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `gearsweep import`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// REXS model: `.rexsj` (JSON) or `.rexs` (XML).
    model: PathBuf,
    /// Config file to write (JSON, with a `provenance` block); stdout when left out.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Leave out components gearsweep cannot model (shaft shoulders, grooves, fits…)
    /// instead of refusing the file; they are listed.
    #[arg(long = "ignore-unsupported")]
    ignore_unsupported: bool,
    /// Load case of the load spectrum to take the operating point from.
    #[arg(long = "load-case")]
    load_case: Option<i64>,
    /// Gear stage (component id) to import from a model of several stages; without it
    /// such a model is refused with the listing of its stages.
    #[arg(long)]
    stage: Option<i64>,
    /// Radial stiffness (N/m) of the rolling and concept bearings whose file gives none
    /// (each becomes a linear support).
    #[arg(long = "rolling-bearing-stiffness-n-per-m")]
    rolling_bearing_stiffness_n_per_m: Option<f64>,
}

/// Runs `gearsweep import`.
pub fn run(a: Args) -> Result<ExitCode> {
    let opts = ImportOptions {
        ignore_unsupported: a.ignore_unsupported,
        load_case: a.load_case,
        stage: a.stage,
        rolling_bearing_stiffness_n_per_m: a.rolling_bearing_stiffness_n_per_m,
    };
    if let Some(k) = a.rolling_bearing_stiffness_n_per_m {
        if !(k.is_finite() && k > 0.0) {
            anyhow::bail!("--rolling-bearing-stiffness-n-per-m = {k}: must be a finite stiffness > 0 N/m");
        }
    }
    let imp = rexs::read_file(&a.model, &opts).with_context(|| format!("cannot import {}", a.model.display()))?;
    for i in &imp.ignored {
        eprintln!("ignored: {i}");
    }
    for n in &imp.notes {
        eprintln!("note: {n}");
    }
    for d in &imp.defaulted {
        eprintln!("warning: defaulted: {d}");
    }
    let text = serde_json::to_string_pretty(&imp.config)? + "\n";
    match &a.out {
        Some(p) => {
            std::fs::write(p, text).with_context(|| format!("cannot write {}", p.display()))?;
            eprintln!("wrote {}", p.display());
        }
        None => print!("{text}"),
    }
    Ok(ExitCode::SUCCESS)
}
