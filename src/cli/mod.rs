//! Subcommands of the `gearsweep` binary. Each file holds one subcommand's
//! arguments and its run function; JSON goes to stdout with `--json`.

mod backend;
mod bearing;
mod bearing_figure;
mod bench;
mod bench_case;
mod bench_film;
mod bench_overlap;
mod calibrate;
mod dry_run_memory;
mod export;
mod figures;
mod geometry;
mod import;
mod merge;
mod mesh;
mod modes;
mod optimize;
mod plot;
mod report;
mod rexs_export;
mod run;
mod schema;
mod search_run;
mod speed_sweep;
mod sweep;

use anyhow::Result;
use clap::{Parser, Subcommand};
use gearsweep::config::{self, BuiltinRig, RigConfig};
use std::process::ExitCode;

/// Dynamics of geared transmissions on hydrodynamic journal bearings.
#[derive(Debug, Parser)]
#[command(name = "gearsweep", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Gear pair geometry (ISO 21771), contact ratios and mean mesh stiffness.
    Geometry(geometry::Args),
    /// Quasi-static loaded mesh analysis: transmission error, mesh stiffness, root stresses.
    Mesh(mesh::Args),
    /// Plain journal bearing: static and thermal equilibrium, film, friction, K and C.
    Bearing(bearing::Args),
    /// Natural modes of the rig (linear bearings, averaged mesh), tooth critical speeds, Campbell diagram.
    Modes(modes::Args),
    /// One dynamic case: static start, Newmark + Newton, dynamic coefficients, bearings.
    Run(run::Args),
    /// Dynamic coefficient and bearings over a speed range, with the paper's figures.
    SpeedSweep(speed_sweep::Args),
    /// Import a REXS model (.rexsj / .rexs) into a config (with provenance).
    Import(import::Args),
    /// Write a config (and computed results) as a REXS model.
    RexsExport(rexs_export::Args),
    /// A sweep over any config keys (spec JSON), streamed to DIR/results.jsonl; resumable, shardable.
    /// Without SPEC: the paper study. Exit code 0 all ok, 1 some case failed, 2 usage/input error.
    Sweep(sweep::Args),
    /// Joins shard directories of one sweep, checking every case is there exactly once.
    Merge(merge::Args),
    /// Design-space heat map (two axes) or line plot (one axis) of a sweep output.
    Plot(plot::Args),
    /// CSV or Parquet from a sweep's results.jsonl.
    Export(export::Args),
    /// One self-contained HTML page of a sweep, speed-sweep, calibration or optimisation
    /// directory: manifest, warnings, figures, sortable/filterable case table, heat map.
    Report(report::Args),
    /// Throughput of the cpu and gpu backends vs batch size (fields/s, slices/s, case-steps/s).
    Bench(bench::Args),
    /// Identify a rig's unknowns from measured run-ups / resonances (docs/calibration.md).
    Calibrate(calibrate::Args),
    /// Design optimisation (tip relief, crowning, bearing layout, …) against the static or
    /// dynamic response, one lockstep batch per generation (docs/optimize.md).
    Optimize(optimize::Args),
    /// JSON Schema of a rig config (or, with --sweep-spec, --calibration-spec or
    /// --optimize-spec, of that spec), for editors.
    Schema(schema::Args),
}

/// Runs the parsed command line; the exit code is 0 on success.
pub fn run(cli: Cli) -> Result<ExitCode> {
    match cli.command {
        Command::Geometry(a) => geometry::run(a),
        Command::Mesh(a) => mesh::run(a),
        Command::Bearing(a) => bearing::run(a),
        Command::Modes(a) => modes::run(a),
        Command::Run(a) => run::run(a),
        Command::Schema(a) => schema::run(a),
        Command::Calibrate(a) => calibrate::run(a),
        Command::Optimize(a) => optimize::run(a),
        Command::SpeedSweep(a) => speed_sweep::run(a),
        Command::Import(a) => import::run(a),
        Command::RexsExport(a) => rexs_export::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Plot(a) => plot::run(a),
        Command::Export(a) => export::run(a),
        Command::Report(a) => report::run(a),
        Command::Bench(a) => bench::run(a),
    }
}

/// Loads CONFIG (`.json`, or a REXS `.rexsj`/`.rexs` model, imported strictly: unsupported
/// components refuse the file), or the built-in paper spur rig when none is given.
/// Prints the config's plausibility warnings (values outside their typical range) on stderr.
pub fn load_config(path: Option<&std::path::Path>) -> Result<RigConfig> {
    let cfg = load_config_quiet(path)?;
    warn_plausibility(&cfg);
    Ok(cfg)
}

/// Prints `warning: …` on stderr for each plausibility warning of `cfg`.
pub fn warn_plausibility(cfg: &RigConfig) {
    for w in cfg.plausibility_warnings() {
        eprintln!("warning: {w}");
    }
}

/// [`load_config`] without the warnings, for commands that change the config first
/// (they print the warnings of the config they run).
pub fn load_config_quiet(path: Option<&std::path::Path>) -> Result<RigConfig> {
    Ok(match path {
        Some(p) => {
            let (cfg, notes) = gearsweep::interop::read_config(p).map_err(|e| match looks_like_sweep_spec(p) {
                true => anyhow::anyhow!(
                    "{e}\n  {} looks like a sweep spec (it has `base` and `axes`/`design`), not a rig config: run it with `gearsweep sweep {}`",
                    p.display(),
                    p.display()
                ),
                false => e.into(),
            })?;
            for n in &notes {
                eprintln!("note: {n}");
            }
            cfg
        }
        None => config::builtin(BuiltinRig::PaperSpur),
    })
}

/// Whether the JSON file at `p` has the top-level keys of a sweep spec (`base` and
/// `axes` or `design`).
fn looks_like_sweep_spec(p: &std::path::Path) -> bool {
    let Ok(text) = std::fs::read_to_string(p) else {
        return false;
    };
    let Ok(serde_json::Value::Object(top)) = serde_json::from_str::<serde_json::Value>(&text) else {
        return false;
    };
    top.contains_key("base") && (top.contains_key("axes") || top.contains_key("design"))
}

/// The bearing spacing of a case (mm): `--spacing-mm` or the config's. The flag is
/// refused when a shaft places its bearings itself (it would change nothing there).
pub fn spacing_flag(cfg: &RigConfig, flag: Option<f64>) -> Result<f64> {
    if let Some(s) = flag {
        for (key, sh) in [("pinion", &cfg.shafts.pinion), ("gear", &cfg.shafts.gear)] {
            if let Some(p) = sh.bearing_positions_mm {
                anyhow::bail!(
                    "--spacing-mm {s}: shafts.{key}.bearing_positions_mm = [{}, {}] places that shaft's bearings explicitly, so a spacing does not apply; edit the positions instead",
                    p[0],
                    p[1]
                );
            }
        }
    }
    Ok(flag.unwrap_or(cfg.shafts.bearing_spacing_mm))
}

/// Validates a config some of whose keys were set by flags, each `(key, flag, given)`:
/// an error about such a key names the flag (the same rules for a flag as for its key).
pub fn validate_with_flags(cfg: &RigConfig, flags: &[(&str, &str, bool)]) -> Result<()> {
    cfg.validate().map_err(|e| {
        flags
            .iter()
            .filter(|f| f.2)
            .fold(e, |e, (key, flag, _)| e.for_flag(key, flag))
    })?;
    Ok(())
}

/// Prints a value as pretty JSON on stdout.
pub fn print_json<T: serde::Serialize>(v: &T) -> Result<()> {
    println!("{}", serde_json::to_string_pretty(v)?);
    Ok(())
}
