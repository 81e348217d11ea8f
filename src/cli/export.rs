//! `gearsweep export DIR --csv|--parquet [--out FILE]`: CSV or Parquet from a sweep's results.jsonl.

use anyhow::{bail, Result};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `gearsweep export`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Result directory of a sweep.
    dir: PathBuf,
    /// Write CSV (flattened dotted columns).
    #[arg(long)]
    csv: bool,
    /// Write Parquet (one row per case, per-gauge and per-bearing columns, vectors as lists).
    #[arg(long, conflicts_with = "csv")]
    parquet: bool,
    /// Output file; DIR/results.csv or DIR/results.parquet by default.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs `gearsweep export`.
pub fn run(a: Args) -> Result<ExitCode> {
    let n;
    let out;
    if a.csv {
        out = a.out.unwrap_or_else(|| a.dir.join("results.csv"));
        n = gearsweep::sweep::export::export_csv(&a.dir, &out)?;
    } else if a.parquet {
        out = a.out.unwrap_or_else(|| a.dir.join("results.parquet"));
        n = gearsweep::sweep::parquet::export_parquet(&a.dir, &out)?;
    } else {
        bail!("give a format: --csv or --parquet");
    }
    eprintln!("{n} cases written to {}", out.display());
    Ok(ExitCode::SUCCESS)
}
