//! `gearsweep schema [--sweep-spec | --calibration-spec | --optimize-spec]`: the JSON Schema of a rig config (or of a sweep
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
    /// The schema of an optimisation spec (`configs/optimize/*.json`).
    #[arg(long, conflicts_with_all = ["sweep_spec", "calibration_spec"])]
    optimize_spec: bool,
}

/// Prints the schema as pretty JSON on stdout.
pub fn run(a: Args) -> Result<ExitCode> {
    if a.optimize_spec {
        super::print_json(&schemars::schema_for!(gearsweep::optimize::OptimizeSpec))?;
    } else if a.calibration_spec {
        super::print_json(&schemars::schema_for!(gearsweep::calibrate::CalibrationSpec))?;
    } else if a.sweep_spec {
        super::print_json(&schemars::schema_for!(gearsweep::sweep::spec::SweepSpec))?;
    } else {
        let mut v = serde_json::to_value(schemars::schema_for!(gearsweep::config::RigConfig))?;
        add_plausibility(&mut v);
        super::print_json(&v)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Adds each plausibility rule to the property it is reported on: the physical and
/// typical ranges as `x-physical-range` / `x-typical-range` (of the rule's quantity,
/// `x-range-quantity`, which may be derived from the key), and a sentence in the
/// description, which editors show.
fn add_plausibility(schema: &mut serde_json::Value) {
    use gearsweep::config::plausibility::RULES;
    for r in RULES {
        let mut path: Vec<&str> = Vec::new();
        for seg in r.key.split('.') {
            path.push(if seg == "{b}" { "pinion" } else { seg });
        }
        // The JSON pointer of the property, following `$ref`s into the definitions.
        let mut ptr = String::new();
        let mut found = true;
        for (k, seg) in path.iter().enumerate() {
            let prop = format!("{ptr}/properties/{seg}");
            let Some(p) = schema.pointer(&prop) else {
                found = false;
                break;
            };
            let rf = p
                .get("$ref")
                .or_else(|| p.pointer("/allOf/0/$ref"))
                .or_else(|| p.pointer("/anyOf/0/$ref"))
                .and_then(|r| r.as_str());
            ptr = match rf {
                Some(r) if k + 1 < path.len() => r.trim_start_matches('#').to_string(),
                _ => prop,
            };
        }
        let Some(node) = schema.pointer_mut(&ptr).filter(|_| found) else {
            continue;
        };
        let fmt = |x: f64| if x.is_finite() { x.to_string() } else { "inf".into() };
        let text = format!(
            " Plausibility: the {} must lie in [{}, {}] {} (else an error) and is typically in [{}, {}] {} (else a warning).",
            r.quantity,
            fmt(r.physical[0]),
            fmt(r.physical[1]),
            r.unit,
            fmt(r.typical[0]),
            fmt(r.typical[1]),
            r.unit
        );
        if let Some(o) = node.as_object_mut() {
            let d = o.get("description").and_then(|d| d.as_str()).unwrap_or("").to_string();
            o.insert("description".into(), (d + &text).into());
            o.insert("x-range-quantity".into(), format!("{} ({})", r.quantity, r.unit).into());
            // JSON has no infinity: an open end is null.
            let num = |x: f64| {
                if x.is_finite() {
                    serde_json::json!(x)
                } else {
                    serde_json::Value::Null
                }
            };
            o.insert(
                "x-physical-range".into(),
                serde_json::json!([num(r.physical[0]), num(r.physical[1])]),
            );
            o.insert(
                "x-typical-range".into(),
                serde_json::json!([num(r.typical[0]), num(r.typical[1])]),
            );
        }
    }
}
