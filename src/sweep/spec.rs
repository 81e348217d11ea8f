//! The JSON sweep spec: a base config (built-in, by path, or inline), fixed
//! settings, axes naming numeric config keys by their dotted paths, and a design.
//!
//! ```json
//! {
//!   "name": "spacing-x-speed",
//!   "base": { "builtin": "paper_spur" },
//!   "set": { "simulation.mesh_periods": 64, "simulation.output_periods": 32 },
//!   "axes": [
//!     { "path": "shafts.bearing_spacing_mm", "values": [320, 640] },
//!     { "path": "operating.speed_rad_s", "range": { "from": 50, "to": 700, "step": 10 } },
//!     { "path": "gears.pinion.tip_relief.amplitude_um", "linspace": { "from": 0, "to": 40, "count": 5 } }
//!   ],
//!   "design": { "type": "grid" }
//! }
//! ```
//!
//! Designs: `grid` (every combination, the last axis fastest), `latin_hypercube`
//! (`samples`, `seed`; axes give bounds with `uniform`, `range` or `linspace`, or
//! a list to pick from) and `cases` (an explicit list of `{path: value}` objects,
//! no axes). [`Sweep::from_spec`] checks everything it can before a case runs, and
//! every error names the spec key and the value.

mod axis;
mod base;
mod design;
pub mod search_spec;
pub mod steps;

pub use self::base::{base_with_set, fnv1a, parse_json, read_spec, resolve_base, Base};
pub(crate) use self::base::{check_name, struct_hash};
use super::json_path::{config_from_value, round_sig};
use super::{SpecKind, SweepError};
use crate::config::RigConfig;
pub use crate::search::spec_diff::{differences_sentence, value_differences};
use serde::{Deserialize, Serialize};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// Most cases one spec may expand to, with or without `--yes` (the expansion is
/// held in memory and every shard expands it).
pub const HARD_CASE_LIMIT: usize = 5_000_000;

/// Default threshold above which a sweep needs `--yes`.
pub const DEFAULT_CONFIRM_ABOVE: usize = 10_000;

/// A sweep spec as written in a JSON file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SweepSpec {
    /// Short name used in outputs.
    pub name: String,
    /// Free text.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub description: String,
    /// The rig every case starts from.
    pub base: Base,
    /// Fixed settings applied onto the base before the axes (`path` → value).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub set: BTreeMap<String, f64>,
    /// The swept config keys.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub axes: Vec<Axis>,
    /// How the axes combine into cases.
    #[serde(default)]
    pub design: Design,
    /// Cases run in lockstep per batch (and fsynced per batch); by default 2 × the cores.
    /// Not part of the spec hash: a resume may change it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub batch_size: Option<usize>,
}

impl SweepSpec {
    /// Parses a spec from JSON text. Before the typed parse, the top level is checked
    /// as a whole: every missing required key is named at once, and a spec that sweeps
    /// nothing (no `axes` and no `design`) is refused. An explicit `{"type": "grid"}`
    /// without axes is defined as one case: the base alone.
    pub fn parse(text: &str) -> Result<SweepSpec, SweepError> {
        if let Ok(Value::Object(top)) = serde_json::from_str::<Value>(text) {
            let missing: Vec<&str> = ["name", "base"].into_iter().filter(|k| !top.contains_key(*k)).collect();
            if !missing.is_empty() {
                let list: Vec<String> = missing.iter().map(|k| format!("`{k}`")).collect();
                return Err(SweepError::Parse {
                    spec: SpecKind::Sweep,
                    key: ".".into(),
                    message: format!(
                        "missing required key{} {} (a spec needs `name` and `base`, then `axes` and/or `design`; see `gearsweep schema --sweep-spec`)",
                        if missing.len() > 1 { "s" } else { "" },
                        list.join(" and ")
                    ),
                });
            }
            let no_axes = top.get("axes").is_none_or(|a| a.as_array().is_some_and(Vec::is_empty));
            if no_axes && !top.contains_key("design") {
                return Err(SweepError::invalid(
                    "axes",
                    top.get("axes").map_or("(missing)".to_string(), |a| a.to_string()),
                    "the spec sweeps nothing: add an axis (`{\"path\": …, \"values\": […]}`), or a `design` (`{\"type\": \"cases\", …}`; `{\"type\": \"grid\"}` without axes runs the base once)",
                ));
            }
        }
        parse_json(text)
    }
}

/// One swept config key and its values. Give exactly one of `values`, `range`,
/// `linspace`, `uniform` (numeric keys) or `choices` (a key that holds a name).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// Dotted path of a numeric config key, e.g. `gears.pinion.tip_relief.amplitude_um`
    /// or `gears.gauges.0.position_mm`.
    pub path: String,
    /// An explicit list.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub values: Option<Vec<f64>>,
    /// from, from + step, … ≤ to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub range: Option<Range>,
    /// `count` values evenly from `from` to `to` (both included).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub linspace: Option<Linspace>,
    /// A continuous interval for a Latin hypercube.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub uniform: Option<Bounds>,
    /// The names of a key that holds one, in the order swept, e.g.
    /// `bearings.pinion.model`: `["rhode_li", "jfo_2d"]` (the cases record the name).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub choices: Option<Vec<String>>,
}

/// A stepped range.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// First value.
    pub from: f64,
    /// Last value (included when on the step).
    pub to: f64,
    /// Step (> 0).
    pub step: f64,
}

/// Evenly spaced values.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Linspace {
    /// First value.
    pub from: f64,
    /// Last value.
    pub to: f64,
    /// Number of values (≥ 1; 1 gives `from`).
    pub count: usize,
}

/// An interval.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Lower bound.
    pub from: f64,
    /// Upper bound (> from).
    pub to: f64,
}

/// How axes combine into cases.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default, schemars::JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Design {
    /// Every combination of the axes' values (the last axis varies fastest).
    #[default]
    Grid,
    /// `samples` points, one per stratum of every axis, shuffled by `seed`.
    LatinHypercube {
        /// Number of cases.
        samples: usize,
        /// Seed of the (portable, SplitMix64) generator.
        seed: u64,
    },
    /// An explicit list of cases; keys a case leaves out keep the base value.
    Cases {
        /// `{config path: value}` per case.
        cases: Vec<BTreeMap<String, f64>>,
    },
}

/// The values one axis takes, checked.
#[derive(Debug, Clone, PartialEq)]
pub enum AxisDomain {
    /// Discrete values (grid, or picked by a Latin hypercube).
    Discrete(Vec<f64>),
    /// A continuous interval (Latin hypercube only).
    Continuous(f64, f64),
}

/// A checked sweep: the spec with its base resolved inline, the base config (with
/// `set` applied) as JSON, the spec hash, and what each case varies.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The spec, `base` replaced by the resolved config (this is what the manifest stores).
    pub spec: SweepSpec,
    /// Base config with `set` applied.
    pub base: Value,
    /// Hex FNV-1a 64 of the canonical JSON of the resolved spec (without `batch_size`).
    pub hash: String,
    /// Config paths the cases vary, in column order.
    pub paths: Vec<String>,
    /// Whether each path is an integer key (`simulation.mesh_periods`, `…teeth`).
    pub integer: Vec<bool>,
    /// Per axis (grid and Latin hypercube).
    pub domains: Vec<AxisDomain>,
    /// Per path: the names of a choice axis (its case values are their indices 0, 1,
    /// …), `None` for a numeric key.
    pub choices: Vec<Option<Vec<String>>>,
    /// Precomputed values per case (Latin hypercube and case lists).
    pub(crate) table: Option<Vec<Vec<f64>>>,
    /// Number of cases.
    pub count: usize,
}

impl Sweep {
    /// Parses a spec from JSON text; a `base.path` is relative to `dir`.
    pub fn from_json_str(text: &str, dir: &Path) -> Result<Sweep, SweepError> {
        Sweep::from_spec(SweepSpec::parse(text)?, dir)
    }

    /// Reads and checks a spec file.
    pub fn load(path: &Path) -> Result<Sweep, SweepError> {
        let (text, dir) = read_spec(path)?;
        Sweep::from_json_str(&text, dir)
    }

    /// Checks a parsed spec: base, `set`, axes, design and the case count.
    pub fn from_spec(mut spec: SweepSpec, dir: &Path) -> Result<Sweep, SweepError> {
        check_name(&spec.name, "sweep")?;
        if spec.batch_size == Some(0) {
            return Err(SweepError::invalid("batch_size", 0, "must be at least 1"));
        }
        let base_cfg = resolve_base(&spec.base, dir)?;
        let mut base = serde_json::to_value(&base_cfg).expect("configs serialise");
        spec.base = Base::Inline(base.clone());
        base::apply_set(&mut base, &spec.set)?;
        if !spec.set.is_empty() {
            base::config_with_set(base.clone(), &spec.set)?;
        }
        design::refuse_swept_spacing(&spec, &base_cfg)?;
        let e = match &spec.design {
            Design::Cases { cases } => design::case_list(&spec, cases, &base)?,
            d => design::axes_design(&spec, d, &base)?,
        };
        let hash = spec_hash(&spec);
        Ok(Sweep {
            spec,
            base,
            hash,
            paths: e.paths,
            integer: e.integer,
            domains: e.domains,
            choices: e.choices,
            table: e.table,
            count: e.count,
        })
    }

    /// The base config (with `set` applied).
    pub fn base_config(&self) -> RigConfig {
        config_from_value(self.base.clone()).expect("checked by from_spec")
    }

    /// Refuses more than `limit` cases unless `yes`.
    pub fn confirm(&self, count: usize, limit: usize, yes: bool) -> Result<(), SweepError> {
        if count > limit && !yes {
            return Err(SweepError::TooManyCases { count, limit });
        }
        Ok(())
    }
}

/// The hash identifying a spec's cases: FNV-1a 64 of its canonical JSON (sorted
/// keys) with `batch_size` left out, as 16 hex digits.
pub fn spec_hash(spec: &SweepSpec) -> String {
    let mut s = spec.clone();
    s.batch_size = None;
    let v = serde_json::to_value(&s).expect("specs serialise");
    let text = serde_json::to_string(&v).expect("values serialise");
    format!("{:016x}", fnv1a(text.as_bytes()))
}

fn is_integer_key(base: &Value, path: &str) -> bool {
    lookup(base, path).is_some_and(|v| v.is_u64() || v.is_i64())
}

/// The value at dotted `path` (object keys, list indices) in `v`.
pub(crate) fn lookup<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    let mut cur = v;
    for seg in path.split('.') {
        cur = match cur {
            Value::Object(m) => m.get(seg)?,
            Value::Array(a) => a.get(seg.parse::<usize>().ok()?)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn current_number(base: &Value, path: &str) -> Option<f64> {
    lookup(base, path).and_then(Value::as_f64)
}

/// `samples` rows: per axis one value in each of `samples` equal strata, the strata
/// shuffled independently per axis ([`crate::search::latin_hypercube`]).
fn latin_hypercube(domains: &[AxisDomain], integer: &[bool], samples: usize, seed: u64) -> Vec<Vec<f64>> {
    let unit = crate::search::latin_hypercube(domains.len(), samples, &mut crate::search::Rng::new(seed));
    let value = |u: f64, d: &AxisDomain, int: bool| match d {
        AxisDomain::Continuous(a, b) => {
            let x = round_sig(a + u * (b - a));
            if int {
                x.round()
            } else {
                x
            }
        }
        AxisDomain::Discrete(v) => v[((u * v.len() as f64) as usize).min(v.len() - 1)],
    };
    let row = |u: Vec<f64>| {
        u.into_iter()
            .zip(domains.iter().zip(integer))
            .map(|(u, (d, &int))| value(u, d, int))
    };
    unit.into_iter().map(|u| row(u).collect()).collect()
}

/// The spec keys whose values differ between `a` and `b` (`batch_size` left out: it
/// is not part of the hash), as `key: a → b` with `none` for a key one of them lacks.
pub fn spec_differences(a: &SweepSpec, b: &SweepSpec) -> Vec<String> {
    let value = |s: &SweepSpec| {
        let mut s = s.clone();
        s.batch_size = None;
        serde_json::to_value(&s).expect("specs serialise")
    };
    value_differences(&value(a), &value(b))
}

/// What to change so that a run of spec `now` may resume a directory written by spec
/// `dir`: the differing keys, and the flag that restores `--mesh-periods` when that is
/// the difference.
pub fn resume_hint(dir: &SweepSpec, now: &SweepSpec) -> String {
    let diff = spec_differences(dir, now);
    let mut hint = differences_sentence(&diff);
    let mp = "set.simulation.mesh_periods";
    if diff.iter().any(|d| d.starts_with(mp)) {
        match dir.set.get("simulation.mesh_periods") {
            Some(n) => hint += &format!(". The directory was run with `--mesh-periods {n}`: add it to resume"),
            None => hint += ". The directory was run without --mesh-periods: leave it out to resume",
        }
    } else {
        hint += ". Resume with the directory's own spec (`gearsweep sweep DIR --resume`) or choose another --out";
    }
    hint
}
