//! How a checked sweep spec expands: an explicit case list (`cases`), a grid of the
//! axes' values or a Latin hypercube over them, and the refusal of a swept bearing
//! spacing on a base that places its bearings itself.

use super::super::json_path::{apply_number, config_from_value, error_is_about, fmt_num};
use super::super::{SpecKind, SweepError};
use super::axis::checked_axes;
use super::{current_number, is_integer_key, latin_hypercube, AxisDomain, Design, SweepSpec, HARD_CASE_LIMIT};
use crate::config::RigConfig;
use serde_json::Value;
use std::collections::BTreeMap;

/// What a design expands to: the swept paths (column order), whether each is an
/// integer key, the axes' domains (grid and Latin hypercube), the precomputed rows
/// (Latin hypercube and case lists) and the case count.
pub(super) struct Expansion {
    pub paths: Vec<String>,
    pub integer: Vec<bool>,
    pub domains: Vec<AxisDomain>,
    pub choices: Vec<Option<Vec<String>>>,
    pub table: Option<Vec<Vec<f64>>>,
    pub count: usize,
}

/// Refuses a swept `shafts.bearing_spacing_mm` (an axis or a listed case) when a shaft
/// of the base places its bearings itself: the spacing would change nothing there.
pub(super) fn refuse_swept_spacing(spec: &SweepSpec, base_cfg: &RigConfig) -> Result<(), SweepError> {
    let explicit: Vec<&str> = [("pinion", &base_cfg.shafts.pinion), ("gear", &base_cfg.shafts.gear)]
        .into_iter()
        .filter(|(_, sh)| sh.bearing_positions_mm.is_some())
        .map(|(k, _)| k)
        .collect();
    if let Some(shaft) = explicit.first() {
        let swept = spec
            .axes
            .iter()
            .enumerate()
            .map(|(i, a)| (format!("axes[{i}].path"), a.path.clone()));
        let listed = match &spec.design {
            Design::Cases { cases } => cases
                .iter()
                .enumerate()
                .flat_map(|(k, c)| c.keys().map(move |p| (format!("design.cases[{k}]"), p.clone())))
                .collect(),
            _ => Vec::new(),
        };
        if let Some((key, _)) = swept.chain(listed).find(|(_, p)| p == "shafts.bearing_spacing_mm") {
            return Err(SweepError::invalid(
                key,
                "\"shafts.bearing_spacing_mm\"",
                format!(
                    "the base places the {shaft} shaft's bearings itself (shafts.{shaft}.bearing_positions_mm): sweep those positions (`shafts.{shaft}.bearing_positions_mm.0`, `.1`) instead"
                ),
            ));
        }
    }
    Ok(())
}

/// The expansion of a `cases` design: every path any case names is a column; a case
/// that leaves a path out takes the base value. Each case must give a valid config.
pub(super) fn case_list(
    spec: &SweepSpec,
    cases: &[BTreeMap<String, f64>],
    base: &Value,
) -> Result<Expansion, SweepError> {
    let mut integer = Vec::new();
    if !spec.axes.is_empty() {
        return Err(SweepError::invalid(
            "axes",
            format!("[{} axes]", spec.axes.len()),
            "a `cases` design lists its cases itself: leave `axes` out",
        ));
    }
    if cases.is_empty() {
        return Err(SweepError::invalid("design.cases", "[]", "list at least one case"));
    }
    if cases.len() > HARD_CASE_LIMIT {
        return Err(SweepError::invalid(
            "design.cases",
            cases.len(),
            format!("at most {HARD_CASE_LIMIT} cases"),
        ));
    }
    let mut all: Vec<String> = cases.iter().flat_map(|c| c.keys().cloned()).collect();
    all.sort();
    all.dedup();
    for p in &all {
        integer.push(is_integer_key(base, p));
    }
    // A path a case sets that the config does not know (a typo) is that case's fault:
    // say so there, with the keys it could be, as for an axis with the same typo —
    // before a case that leaves it out reads as "not set in this case".
    for (k, c) in cases.iter().enumerate() {
        for (p, &x) in c {
            if current_number(base, p).is_some() {
                continue;
            }
            let key = format!("design.cases[{k}].{p}");
            let mut v = base.clone();
            apply_number(&mut v, &key, p, x)?;
            if let Err(source) = config_from_value(v) {
                if error_is_about(source.key(), p) {
                    return Err(SweepError::Config {
                        spec: SpecKind::Sweep,
                        key,
                        path: p.clone(),
                        value: fmt_num(x),
                        source: Box::new(source),
                    });
                }
            }
        }
    }
    let mut rows = Vec::with_capacity(cases.len());
    for (k, c) in cases.iter().enumerate() {
        let mut row = Vec::with_capacity(all.len());
        for p in &all {
            let key = format!("design.cases[{k}].{p}");
            let x = match c.get(p) {
                Some(&x) => x,
                None => current_number(base, p).ok_or_else(|| SweepError::Path {
                    spec: SpecKind::Sweep,
                    key: key.clone(),
                    path: p.clone(),
                    problem: "is not set in this case and has no numeric base value".into(),
                })?,
            };
            row.push(x);
        }
        let mut v = base.clone();
        for (p, &x) in all.iter().zip(&row) {
            apply_number(&mut v, &format!("design.cases[{k}].{p}"), p, x)?;
        }
        config_from_value(v).map_err(|source| SweepError::Config {
            spec: SpecKind::Sweep,
            key: format!("design.cases[{k}]"),
            path: all.join(", "),
            value: format!("{row:?}"),
            source: Box::new(source),
        })?;
        rows.push(row);
    }
    Ok(Expansion {
        count: rows.len(),
        choices: vec![None; all.len()],
        paths: all,
        integer,
        domains: Vec::new(),
        table: Some(rows),
    })
}

/// The expansion of a grid (every combination, the last axis fastest) or a Latin
/// hypercube over the checked axes.
pub(super) fn axes_design(spec: &SweepSpec, design: &Design, base: &Value) -> Result<Expansion, SweepError> {
    let lhs = matches!(design, Design::LatinHypercube { .. });
    let (paths, integer, domains, choices) = checked_axes(spec, base, lhs)?;
    let (table, count) = match design {
        Design::LatinHypercube { samples, seed } => {
            if spec.axes.is_empty() {
                return Err(SweepError::invalid(
                    "axes",
                    "[]",
                    "a Latin hypercube needs at least one axis",
                ));
            }
            if *samples == 0 || *samples > HARD_CASE_LIMIT {
                return Err(SweepError::invalid(
                    "design.samples",
                    samples,
                    format!("need 1 ≤ samples ≤ {HARD_CASE_LIMIT}"),
                ));
            }
            (Some(latin_hypercube(&domains, &integer, *samples, *seed)), *samples)
        }
        _ => {
            let mut n: usize = 1;
            for (i, d) in domains.iter().enumerate() {
                let len = match d {
                    AxisDomain::Discrete(v) => v.len(),
                    AxisDomain::Continuous(..) => unreachable!("checked by axis_domain"),
                };
                n = n.checked_mul(len).filter(|&n| n <= HARD_CASE_LIMIT).ok_or_else(|| {
                    SweepError::invalid(
                        format!("axes[{i}]"),
                        format!("{len} values"),
                        format!("the grid would exceed {HARD_CASE_LIMIT} cases"),
                    )
                })?;
            }
            (None, n)
        }
    };
    Ok(Expansion {
        paths,
        integer,
        domains,
        choices,
        table,
        count,
    })
}
