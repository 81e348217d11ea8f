//! The optimisation's outputs: `best.json` (one objective) or `pareto.csv` +
//! `pareto.json` (two), `report.json`, `report.md` and the figures `convergence`,
//! `pareto` and `curve` (the baseline against the optimum: the dynamic coefficient
//! over the speeds per torque, or for a quasi-static problem the static transmission
//! error over one mesh period).

use super::evaluate::{outputs_of, PointOutputs};
use super::spec::{apply_value, Optimization, Output};
use super::OptimizeError;
use super::{constraint_names, design_config, objective_names, Candidate, OptimizationResult};
use crate::plot::{diamond, write_figure, Panel, Series};
use crate::sweep::cases::number;
use serde_json::{json, Value};
use std::fmt::Write as _;
use std::path::Path;

fn write(path: &Path, text: &str) -> Result<(), OptimizeError> {
    std::fs::write(path, text).map_err(|e| OptimizeError::io(path, e))
}

fn nums(x: &[f64]) -> Vec<Value> {
    x.iter().map(|&v| number(v)).collect()
}

fn summary(opt: &Optimization, c: &Candidate) -> Value {
    let vars: serde_json::Map<String, Value> = opt
        .spec
        .variables
        .iter()
        .zip(&c.values)
        .map(|(dv, v)| (dv.path.clone(), v.clone()))
        .collect();
    json!({
        "stage": c.stage, "generation": c.generation, "index": c.index,
        "variables": vars,
        "objectives": objective_names(opt).into_iter().zip(nums(&c.objectives)).collect::<serde_json::Map<_, _>>(),
        "constraints": c.constraints,
        "status": c.status,
        "reason": c.reason,
    })
}

/// Writes every output file of a finished (or stopped) optimisation.
pub fn write_all(opt: &Optimization, r: &OptimizationResult, dir: &Path, figures: bool) -> Result<(), OptimizeError> {
    let two = opt.spec.objectives.len() > 1;
    let onames = objective_names(opt);
    if !two {
        if let Some(b) = &r.best {
            let cfg = design_config(opt, b)?;
            write(
                &dir.join("best.json"),
                &serde_json::to_string_pretty(&cfg).expect("serialise"),
            )?;
        }
    } else {
        let mut csv = String::new();
        let vnames: Vec<&str> = opt.spec.variables.iter().map(|v| v.path.as_str()).collect();
        let _ = writeln!(csv, "generation,index,{},{}", vnames.join(","), onames.join(","));
        let mut entries = Vec::new();
        for c in &r.pareto {
            let vals: Vec<String> = c
                .values
                .iter()
                .map(|v| v.to_string().trim_matches('"').to_string())
                .collect();
            let objs: Vec<String> = c.objectives.iter().map(|x| format!("{x}")).collect();
            let _ = writeln!(
                csv,
                "{},{},{},{}",
                c.generation,
                c.index,
                vals.join(","),
                objs.join(",")
            );
            let mut e = summary(opt, c);
            e["config"] = design_config(opt, c)?;
            entries.push(e);
        }
        write(&dir.join("pareto.csv"), &csv)?;
        write(
            &dir.join("pareto.json"),
            &serde_json::to_string_pretty(&json!({"objectives": onames, "points": entries})).expect("serialise"),
        )?;
    }
    let report = json!({
        "name": opt.spec.name,
        "spec_hash": opt.hash,
        "baseline": summary(opt, &r.baseline),
        "best": r.best.as_ref().map(|b| summary(opt, b)),
        "pareto_points": r.pareto.len(),
        "evaluations": r.evaluations,
        "generations": r.generations,
        "stopped_by": r.stopped_by,
        "feasible": r.all.iter().filter(|c| c.feasible()).count(),
        "infeasible": r.all.iter().filter(|c| c.status == "infeasible").count(),
        "failed": r.all.iter().filter(|c| c.status == "failed").count(),
        "dynamic_cases_run": r.dynamic_cases_run,
        "wall_s": r.wall_s,
        "backend": r.backend,
        "convergence": r.convergence.iter().map(|&(g, a, b, n)| json!([g, number(a), number(b), n])).collect::<Vec<_>>(),
    });
    write(
        &dir.join("report.json"),
        &serde_json::to_string_pretty(&report).expect("serialise"),
    )?;
    write(&dir.join("report.md"), &markdown(opt, r))?;
    if figures {
        write_figures(opt, r, dir).map_err(|message| OptimizeError::Figure {
            dir: dir.display().to_string(),
            message,
        })?;
    }
    Ok(())
}

fn markdown(opt: &Optimization, r: &OptimizationResult) -> String {
    let onames = objective_names(opt);
    let mut md = String::new();
    let _ = writeln!(md, "# Optimisation `{}`\n", opt.spec.name);
    if !opt.spec.description.is_empty() {
        let _ = writeln!(md, "{}\n", opt.spec.description);
    }
    let _ = writeln!(
        md,
        "Spec hash {}; {} candidates in {} generations (stopped by {}), {} dynamic cases run now on {} in {:.1} s.\n",
        opt.hash, r.evaluations, r.generations, r.stopped_by, r.dynamic_cases_run, r.backend, r.wall_s
    );
    let _ = writeln!(
        md,
        "Feasible {}, infeasible {}, failed {}. Operating points: torques {:?} N·m{}.\n",
        r.all.iter().filter(|c| c.feasible()).count(),
        r.all.iter().filter(|c| c.status == "infeasible").count(),
        r.all.iter().filter(|c| c.status == "failed").count(),
        opt.torques,
        if opt.speeds.is_empty() {
            String::new()
        } else {
            format!(
                ", {} speeds {}–{} rad/s",
                opt.speeds.len(),
                opt.speeds[0],
                opt.speeds.last().unwrap()
            )
        }
    );
    let mut head = vec!["design".to_string()];
    head.extend(opt.spec.variables.iter().map(|v| format!("`{}`", v.path)));
    head.extend(onames.iter().map(|n| format!("**{n}**")));
    head.extend(constraint_names(opt));
    head.push("status".into());
    let _ = writeln!(md, "| {} |", head.join(" | "));
    let _ = writeln!(md, "|{}", "---|".repeat(head.len()));
    let row = |label: &str, c: &Candidate| {
        let mut cells = vec![label.to_string()];
        cells.extend(c.values.iter().map(|v| v.to_string()));
        cells.extend(c.objectives.iter().map(|x| format!("{x:.5}")));
        cells.extend(
            c.constraints
                .iter()
                .map(|k| k.value.map_or("–".into(), |v| format!("{v:.5}"))),
        );
        cells.push(c.status.clone());
        format!("| {} |", cells.join(" | "))
    };
    let _ = writeln!(md, "{}", row("baseline", &r.baseline));
    if let Some(b) = &r.best {
        let _ = writeln!(md, "{}", row("best", b));
    }
    for (k, c) in r.pareto.iter().enumerate() {
        let _ = writeln!(md, "{}", row(&format!("Pareto {}", k + 1), c));
    }
    if let Some(reason) = &r.baseline.reason {
        let _ = writeln!(md, "\nBaseline: {reason}");
    }
    let _ = writeln!(
        md,
        "\nFigures: `convergence.png`{}, `curve.png`. Every candidate: `candidates.jsonl`.",
        if r.pareto.is_empty() { "" } else { ", `pareto.png`" }
    );
    md
}

/// The config (spec `set` applied) of a candidate's values.
fn config_of(opt: &Optimization, c: &Candidate) -> Option<crate::config::RigConfig> {
    let mut v = opt.base.clone();
    for (dv, val) in opt.spec.variables.iter().zip(&c.values) {
        for p in std::iter::once(&dv.path).chain(&dv.also) {
            apply_value(&mut v, "variables", p, val).ok()?;
        }
    }
    crate::sweep::cases::config_from_value(v).ok()
}

fn curve_panels(opt: &Optimization, designs: &[(String, &Candidate)]) -> Vec<Panel> {
    if opt.dynamic() {
        let k = outputs_of(true)
            .iter()
            .position(|o| *o == Output::DynamicCoefficientMax)
            .expect("dynamic output");
        opt.torques
            .iter()
            .map(|&t| Panel {
                title: format!("{}: dynamic coefficient at {t} N·m", opt.spec.name),
                x_label: "pinion speed (rad/s)".into(),
                y_label: "dynamic coefficient (max of gauges)".into(),
                series: designs
                    .iter()
                    .map(|(label, c)| Series {
                        label: label.clone(),
                        points: c
                            .outcome
                            .points
                            .iter()
                            .filter(|p: &&PointOutputs| p.torque_n_m == t)
                            .filter_map(|p| p.speed_rad_s.map(|w| (w, p.values[k])))
                            .collect(),
                        ..Default::default()
                    })
                    .collect(),
                no_data: "the case failed".into(),
                ..Default::default()
            })
            .collect()
    } else {
        opt.torques
            .iter()
            .map(|&t| Panel {
                title: format!("{}: static transmission error at {t} N·m", opt.spec.name),
                x_label: "mesh position (mesh periods)".into(),
                y_label: "quasi-static TE (µm)".into(),
                series: designs
                    .iter()
                    .map(|(label, c)| {
                        let pts = config_of(opt, c)
                            .and_then(|cfg| {
                                crate::gear::quasi_static_analysis(&cfg, t, opt.spec.search.static_positions).ok()
                            })
                            .map(|a| {
                                a.roll_positions
                                    .iter()
                                    .copied()
                                    .zip(a.transmission_error_um.iter().copied())
                                    .collect()
                            })
                            .unwrap_or_default();
                        Series {
                            label: label.clone(),
                            points: pts,
                            ..Default::default()
                        }
                    })
                    .collect(),
                no_data: "the analysis failed".into(),
                ..Default::default()
            })
            .collect()
    }
}

fn write_figures(opt: &Optimization, r: &OptimizationResult, dir: &Path) -> Result<(), String> {
    let onames = objective_names(opt);
    let mut panels = Vec::new();
    for (k, name) in onames.iter().enumerate() {
        let base = r.baseline.objectives.get(k).copied().unwrap_or(f64::NAN);
        let n = r.convergence.len() as f64;
        panels.push(Panel {
            title: format!("best feasible {name} per generation"),
            x_label: "generation".into(),
            y_label: name.clone(),
            series: vec![
                Series {
                    label: "best so far".into(),
                    points: r
                        .convergence
                        .iter()
                        .map(|c| (c.0 as f64, if k == 0 { c.1 } else { c.2 }))
                        .collect(),
                    ..Default::default()
                },
                Series {
                    label: "baseline".into(),
                    points: vec![(0.0, base), ((n - 1.0).max(1.0), base)],
                    ..Default::default()
                },
            ],
            no_data: "no feasible candidate yet".into(),
            x_integer: true,
            ..Default::default()
        });
    }
    let cols = panels.len();
    write_figure(
        &dir.join("convergence"),
        &panels,
        cols,
        (700 * cols as u32, 450),
        &[
            "Best objective among the feasible candidates up to each generation; the base design for reference."
                .to_string(),
        ],
    )?;
    if onames.len() > 1 {
        let (x0, x1, y0, y1) = r.pareto.iter().fold((f64::MAX, f64::MIN, f64::MAX, f64::MIN), |a, c| {
            (
                a.0.min(c.objectives[0]),
                a.1.max(c.objectives[0]),
                a.2.min(c.objectives[1]),
                a.3.max(c.objectives[1]),
            )
        });
        let (dx, dy) = (0.015 * (x1 - x0).abs().max(1e-6), 0.02 * (y1 - y0).abs().max(1e-6));
        let b = &r.baseline.objectives;
        write_figure(
            &dir.join("pareto"),
            &[Panel {
                title: format!("{}: Pareto front ({} points)", opt.spec.name, r.pareto.len()),
                x_label: onames[0].clone(),
                y_label: onames[1].clone(),
                series: vec![
                    Series {
                        label: "Pareto front (feasible, non-dominated)".into(),
                        points: r.pareto.iter().map(|c| (c.objectives[0], c.objectives[1])).collect(),
                        ..Default::default()
                    },
                    Series {
                        label: "baseline".into(),
                        points: diamond(b[0], b[1], dx, dy),
                        ..Default::default()
                    },
                ],
                no_data: "no feasible candidate".into(),
                ..Default::default()
            }],
            1,
            (800, 550),
            &["Non-dominated feasible candidates of the whole search (both objectives minimised); diamond: the base design.".to_string()],
        )?;
    }
    let mut designs: Vec<(String, &Candidate)> = vec![("baseline".into(), &r.baseline)];
    if let Some(b) = &r.best {
        designs.push((format!("optimum ({})", onames[0]), b));
    }
    if onames.len() > 1 {
        if let Some(c) = r.pareto.last() {
            designs.push((format!("Pareto end ({})", onames[1]), c));
        }
    }
    let panels = curve_panels(opt, &designs);
    let cols = panels.len().min(2);
    let rows = panels.len().div_ceil(cols) as u32;
    write_figure(
        &dir.join("curve"),
        &panels,
        cols,
        (700 * cols as u32, 450 * rows),
        &[if opt.dynamic() {
            "Dynamic coefficient (max over the gauges of the dynamic root stress / its quasi-static value) over the speeds, baseline against optimum.".to_string()
        } else {
            "Quasi-static loaded transmission error over one mesh period, baseline against optimum.".to_string()
        }],
    )
}

/// Whether `dir` holds an optimisation (its manifest says `"kind": "optimization"`).
pub fn is_optimization_dir(dir: &Path) -> bool {
    std::fs::read_to_string(dir.join("manifest.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .is_some_and(|m| m["kind"] == "optimization")
}

/// The `gearsweep report` page of an optimisation folder: the spec, the stop reason and
/// counts (report.json), the figures, and one table row per candidate of
/// candidates.jsonl (variables; objectives and constraint values; status and reason).
pub fn page(dir: &Path) -> Result<crate::page::Report, OptimizeError> {
    use crate::page::{Report, Row};
    let mpath = dir.join("manifest.json");
    let text = std::fs::read_to_string(&mpath).map_err(|e| OptimizeError::io(&mpath, e))?;
    let m: super::OptimizationManifest = serde_json::from_str(&text)
        .map_err(|e| crate::result_dir::DirError::dir(dir, format!("manifest.json unreadable: {e}")))?;
    let log = dir.join("candidates.jsonl");
    let text = std::fs::read_to_string(&log).map_err(|e| OptimizeError::io(&log, e))?;
    let mut rows = Vec::new();
    let (mut feasible, mut infeasible, mut failed) = (0, 0, 0);
    for line in text.lines() {
        let Ok(l) = serde_json::from_str::<crate::search::LoggedCandidate>(line) else {
            continue;
        };
        let Ok(c) = serde_json::from_value::<Candidate>(l.details) else {
            continue;
        };
        match c.status.as_str() {
            "feasible" => feasible += 1,
            "infeasible" => infeasible += 1,
            _ => failed += 1,
        }
        let mut outputs = c.objectives.clone();
        outputs.extend(c.constraints.iter().map(|k| k.value.unwrap_or(f64::NAN)));
        rows.push(Row {
            id: if c.stage == "baseline" {
                "baseline".into()
            } else {
                format!("g{:03}-{:03}", c.generation, c.index)
            },
            status: c.status.clone(),
            inputs: c.values.iter().map(|v| v.as_f64().unwrap_or(f64::NAN)).collect(),
            outputs,
            note: c.reason.clone().unwrap_or_default(),
        });
    }
    let report: Value = std::fs::read_to_string(dir.join("report.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Value::Null);
    let mut facts = vec![
        ("spec".to_string(), format!("{} (hash {})", m.spec.name, m.spec_hash)),
        ("tool".into(), format!("{} {}", m.tool, m.version)),
        (
            "candidates".into(),
            format!(
                "{} (baseline included): {feasible} feasible, {infeasible} infeasible, {failed} failed",
                rows.len()
            ),
        ),
    ];
    if !m.spec.description.is_empty() {
        facts.insert(1, ("description".into(), m.spec.description.clone()));
    }
    if let Some(s) = report["stopped_by"].as_str() {
        facts.push((
            "search".into(),
            format!(
                "{} generations, stopped by {s}; {} s on {}",
                report["generations"],
                report["wall_s"].as_f64().map_or("?".into(), |w| format!("{w:.1}")),
                report["backend"].as_str().unwrap_or("?")
            ),
        ));
    } else {
        facts.push(("search".into(), "not finished (no report.json yet)".into()));
    }
    let mut output_names = super::spec_objective_names(&m.spec);
    output_names.extend(super::spec_constraint_names(&m.spec));
    let sections = vec![best_design(dir, &report, &rows)];
    Ok(Report {
        title: format!("gearsweep optimize `{}`", m.spec.name),
        facts,
        warnings: Vec::new(),
        figures: crate::page::svgs(dir),
        input_names: m.spec.variables.iter().map(|v| v.path.clone()).collect(),
        output_names,
        rows,
        sections,
    })
}

/// The page's "Best design" table, as report.md's: the baseline, the best feasible
/// candidate (report.json's `best`) or, for two objectives, the Pareto points
/// (pareto.json), each the row of its candidate.
fn best_design(dir: &Path, report: &Value, rows: &[crate::page::Row]) -> crate::page::Section {
    let id = |c: &Value| {
        format!(
            "g{:03}-{:03}",
            c["generation"].as_u64().unwrap_or(0),
            c["index"].as_u64().unwrap_or(0)
        )
    };
    let row = |id: &str| rows.iter().find(|r| r.id == id).cloned();
    let mut designs: Vec<(String, crate::page::Row)> =
        row("baseline").map(|r| ("baseline".into(), r)).into_iter().collect();
    let pareto: Value = std::fs::read_to_string(dir.join("pareto.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
        .unwrap_or(Value::Null);
    let points = pareto["points"].as_array().map_or(&[][..], Vec::as_slice);
    if report["best"].is_object() {
        designs.extend(row(&id(&report["best"])).map(|r| ("best".to_string(), r)));
    }
    for (k, p) in points.iter().enumerate() {
        designs.extend(row(&id(p)).map(|r| (format!("Pareto {}", k + 1), r)));
    }
    let text = if designs.len() > 1 {
        if points.is_empty() {
            "The base design and the best feasible candidate (its config: best.json); the labels link to their rows."
                .to_string()
        } else {
            format!(
                "The base design and the {} Pareto points (their configs: pareto.json); the labels link to their rows.",
                points.len()
            )
        }
    } else if report.is_null() {
        "Not finished: no report.json yet.".to_string()
    } else {
        "No feasible design found: only the base design is shown.".to_string()
    };
    crate::page::Section {
        title: "Best design".into(),
        text,
        rows: designs,
    }
}
