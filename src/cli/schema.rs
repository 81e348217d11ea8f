//! `gearsweep schema [--sweep-spec | --calibration-spec]`: the JSON Schema of a rig config (or of a sweep
//! spec), generated from the types the parser uses, with their doc comments as
//! descriptions — for editors that validate and complete JSON as it is written.

use anyhow::Result;
use clap::Parser;
use std::process::ExitCode;

#[derive(Parser, Debug)]
pub struct Args {
    /// The schema of a sweep spec (`configs/sweeps/*.json`) instead of a rig config.
    #[arg(long)]
    sweep_spec: bool,
    /// The schema of a calibration spec (`configs/calibration/*.json`).
    #[arg(long, conflicts_with = "sweep_spec")]
    calibration_spec: bool,
}

/// Prints the schema as pretty JSON on stdout.
pub fn run(a: Args) -> Result<ExitCode> {
    let schema = if a.calibration_spec {
        schemars::schema_for!(gearsweep::calibrate::CalibrationSpec)
    } else if a.sweep_spec {
        schemars::schema_for!(gearsweep::sweep::spec::SweepSpec)
    } else {
        schemars::schema_for!(gearsweep::config::RigConfig)
    };
    super::print_json(&schema)?;
    Ok(ExitCode::SUCCESS)
}
