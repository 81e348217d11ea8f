//! The axes of a sweep spec: each axis checked and turned into its values (a grid's,
//! or those a Latin hypercube picks from) or its interval (a Latin hypercube's), and
//! each value (or both bounds) probed alone on the base config.

use super::super::json_path::{apply_number, apply_text, config_from_value, error_is_about, fmt_num, round_sig};
use super::super::{SpecKind, SweepError};
use super::steps::{rounded_steps, step_count};
use super::{is_integer_key, Axis, AxisDomain, SweepSpec, HARD_CASE_LIMIT};
use serde_json::Value;

/// Per axis of a spec: its path, whether it is an integer key, its domain, and the
/// names of a choice axis.
pub(super) type CheckedAxes = (Vec<String>, Vec<bool>, Vec<AxisDomain>, Vec<Option<Vec<String>>>);

/// The checked axes of a grid or Latin-hypercube spec: per axis its path, whether the
/// path is an integer key of the base, and its domain. Each value (or both bounds of
/// an interval) applied alone onto `base` must not break the axis's own key.
pub(super) fn checked_axes(spec: &SweepSpec, base: &Value, lhs: bool) -> Result<CheckedAxes, SweepError> {
    let mut paths: Vec<String> = Vec::new();
    let mut integer = Vec::new();
    let mut domains = Vec::new();
    let mut choices = Vec::new();
    for (i, ax) in spec.axes.iter().enumerate() {
        let key = format!("axes[{i}]");
        if ax.path.trim().is_empty() {
            return Err(SweepError::invalid(format!("{key}.path"), "\"\"", "name a config key"));
        }
        if let Some(j) = paths.iter().position(|p| p == &ax.path) {
            return Err(SweepError::invalid(
                format!("{key}.path"),
                &ax.path,
                format!("already swept by axes[{j}]"),
            ));
        }
        if spec.set.contains_key(&ax.path) {
            return Err(SweepError::invalid(
                format!("{key}.path"),
                &ax.path,
                "also fixed in `set`: keep one",
            ));
        }
        let int = is_integer_key(base, &ax.path);
        let dom = axis_domain(ax, &key, lhs)?;
        if let Some(names) = &ax.choices {
            check_choices(names, &key, &ax.path, base)?;
            paths.push(ax.path.clone());
            integer.push(false);
            domains.push(dom);
            choices.push(Some(names.clone()));
            continue;
        }
        // Every value (or both bounds) applied alone onto the base must be valid for this key.
        let probes: Vec<(String, f64)> = match &dom {
            AxisDomain::Discrete(v) => {
                let field = if ax.values.is_some() {
                    "values"
                } else if ax.range.is_some() {
                    "range"
                } else {
                    "linspace"
                };
                v.iter()
                    .enumerate()
                    .map(|(j, &x)| {
                        let k = if field == "values" {
                            format!("{key}.values[{j}]")
                        } else {
                            format!("{key}.{field}")
                        };
                        (k, x)
                    })
                    .collect()
            }
            AxisDomain::Continuous(a, b) => {
                let f = if ax.uniform.is_some() { "uniform" } else { "range" };
                vec![(format!("{key}.{f}.from"), *a), (format!("{key}.{f}.to"), *b)]
            }
        };
        for (k, x) in probes {
            let x = if int && lhs { x.round() } else { x };
            let mut v = base.clone();
            apply_number(&mut v, &k, &ax.path, x)?;
            // Only an error about this key itself is fatal here: one about another
            // key may be fixed by another axis (e.g. mesh_periods with output_periods),
            // and an impossible combination fails as a case.
            if let Err(source) = config_from_value(v) {
                if error_is_about(source.key(), &ax.path) {
                    return Err(SweepError::Config {
                        spec: SpecKind::Sweep,
                        key: k.clone(),
                        path: ax.path.clone(),
                        value: fmt_num(x),
                        source: Box::new(source),
                    });
                }
            }
        }
        paths.push(ax.path.clone());
        integer.push(int);
        domains.push(dom);
        choices.push(None);
    }
    Ok((paths, integer, domains, choices))
}

/// Each name of a choice axis applied alone onto `base` must be valid for its key
/// (`axes[i].choices[j]` names the one that is not, with the config's own error).
fn check_choices(names: &[String], key: &str, path: &str, base: &Value) -> Result<(), SweepError> {
    for (j, name) in names.iter().enumerate() {
        let k = format!("{key}.choices[{j}]");
        if names[..j].contains(name) {
            return Err(SweepError::invalid(k, name, "given twice"));
        }
        let mut v = base.clone();
        apply_text(&mut v, &k, path, name)?;
        if let Err(source) = config_from_value(v) {
            if error_is_about(source.key(), path) {
                return Err(SweepError::Config {
                    spec: SpecKind::Sweep,
                    key: k,
                    path: path.to_string(),
                    value: name.clone(),
                    source: Box::new(source),
                });
            }
        }
    }
    Ok(())
}

fn finite(key: &str, x: f64) -> Result<f64, SweepError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(SweepError::invalid(key, x, "must be a finite number"))
    }
}

/// Checks one axis and gives its values (discrete) or bounds (continuous).
pub(super) fn axis_domain(ax: &Axis, key: &str, lhs: bool) -> Result<AxisDomain, SweepError> {
    let given = [
        ax.values.is_some(),
        ax.range.is_some(),
        ax.linspace.is_some(),
        ax.uniform.is_some(),
        ax.choices.is_some(),
    ]
    .iter()
    .filter(|&&b| b)
    .count();
    if given != 1 {
        return Err(SweepError::invalid(
            key,
            format!("`{}` with {given} value kinds", ax.path),
            "give exactly one of values, range, linspace, uniform, choices",
        ));
    }
    if let Some(names) = &ax.choices {
        if names.is_empty() {
            return Err(SweepError::invalid(
                format!("{key}.choices"),
                "[]",
                "list at least one name",
            ));
        }
        if names.len() > HARD_CASE_LIMIT {
            return Err(SweepError::invalid(
                format!("{key}.choices"),
                names.len(),
                "too many names",
            ));
        }
        return Ok(AxisDomain::Discrete((0..names.len()).map(|j| j as f64).collect()));
    }
    if let Some(v) = &ax.values {
        if v.is_empty() {
            return Err(SweepError::invalid(
                format!("{key}.values"),
                "[]",
                "list at least one value",
            ));
        }
        if v.len() > HARD_CASE_LIMIT {
            return Err(SweepError::invalid(format!("{key}.values"), v.len(), "too many values"));
        }
        for (j, &x) in v.iter().enumerate() {
            finite(&format!("{key}.values[{j}]"), x)?;
        }
        return Ok(AxisDomain::Discrete(v.clone()));
    }
    if let Some(r) = ax.range {
        let k = format!("{key}.range");
        finite(&format!("{k}.from"), r.from)?;
        finite(&format!("{k}.to"), r.to)?;
        finite(&format!("{k}.step"), r.step)?;
        if r.step <= 0.0 {
            return Err(SweepError::invalid(format!("{k}.step"), r.step, "must be > 0"));
        }
        if r.to < r.from {
            return Err(SweepError::invalid(
                format!("{k}.to"),
                r.to,
                format!("the range is empty: to < from = {}", r.from),
            ));
        }
        if lhs {
            if r.to == r.from {
                return Err(SweepError::invalid(
                    format!("{k}.to"),
                    r.to,
                    "a sampled interval needs to > from",
                ));
            }
            return Ok(AxisDomain::Continuous(r.from, r.to));
        }
        let n = step_count(r.from, r.to, r.step);
        if !(n.is_finite() && n <= HARD_CASE_LIMIT as f64) {
            return Err(SweepError::invalid(
                format!("{k}.step"),
                r.step,
                format!("more than {HARD_CASE_LIMIT} values"),
            ));
        }
        return Ok(AxisDomain::Discrete(rounded_steps(r.from, r.to, r.step)));
    }
    if let Some(l) = ax.linspace {
        let k = format!("{key}.linspace");
        finite(&format!("{k}.from"), l.from)?;
        finite(&format!("{k}.to"), l.to)?;
        if l.count == 0 {
            return Err(SweepError::invalid(
                format!("{k}.count"),
                0,
                "the linspace is empty: count ≥ 1",
            ));
        }
        if l.count > HARD_CASE_LIMIT {
            return Err(SweepError::invalid(format!("{k}.count"), l.count, "too many values"));
        }
        if lhs {
            if l.to <= l.from {
                return Err(SweepError::invalid(
                    format!("{k}.to"),
                    l.to,
                    "a sampled interval needs to > from",
                ));
            }
            return Ok(AxisDomain::Continuous(l.from, l.to));
        }
        if l.count == 1 {
            return Ok(AxisDomain::Discrete(vec![l.from]));
        }
        let d = (l.to - l.from) / (l.count - 1) as f64;
        return Ok(AxisDomain::Discrete(
            (0..l.count)
                .map(|i| {
                    if i + 1 == l.count {
                        l.to
                    } else {
                        round_sig(l.from + i as f64 * d)
                    }
                })
                .collect(),
        ));
    }
    let u = ax.uniform.expect("one kind given");
    let k = format!("{key}.uniform");
    if !lhs {
        return Err(SweepError::invalid(
            k,
            format!("{{from: {}, to: {}}}", u.from, u.to),
            "a grid needs discrete values: give values, range or linspace (uniform is for latin_hypercube)",
        ));
    }
    finite(&format!("{k}.from"), u.from)?;
    finite(&format!("{k}.to"), u.to)?;
    if u.to <= u.from {
        return Err(SweepError::invalid(
            format!("{k}.to"),
            u.to,
            format!("the interval is empty: need to > from = {}", u.from),
        ));
    }
    Ok(AxisDomain::Continuous(u.from, u.to))
}
