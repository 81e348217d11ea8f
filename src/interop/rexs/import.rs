//! REXS model → [`RigConfig`]. The mapping table is `docs/rexs.md`.

use super::model::{Component, Model, Value};
use super::RexsError;
use crate::config::*;
use crate::gear::GearPairGeometry;
use serde::{Deserialize, Serialize};
use std::collections::{BTreeMap, BTreeSet};

/// Options of an import.
#[derive(Debug, Clone, Default)]
pub struct ImportOptions {
    /// Leave out unsupported components (listed in [`Import::ignored`]) instead of refusing the file.
    pub ignore_unsupported: bool,
    /// Load case to read the operating point from, when the load spectrum has several.
    pub load_case: Option<i64>,
}

/// An imported config and what the import left out or assumed.
#[derive(Debug, Clone)]
pub struct Import {
    /// The config (validated), with its `provenance` block filled.
    pub config: RigConfig,
    /// Components left out under `--ignore-unsupported`, as "id (type, name)".
    pub ignored: Vec<String>,
    /// Defaults taken and attributes seen but not used, one line each.
    pub notes: Vec<String>,
}

/// gearsweep settings REXS has no place for, carried in the custom string attribute
/// `custom_gearsweep_model_settings` of the `gear_unit` (JSON text).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields)]
pub(super) struct ModelSettings {
    #[serde(default)]
    pub mesh: MeshConfig,
    #[serde(default)]
    pub gauges: Vec<GaugeConfig>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elements_per_span: Option<usize>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub elements_per_shaft: Option<usize>,
    #[serde(default)]
    pub gear_body: GearBodyModel,
    #[serde(default)]
    pub simulation: SimulationConfig,
}

/// Accepted units of one quantity: (REXS unit, factor to our unit).
type Units = &'static [(&'static str, f64)];
const MM: Units = &[("mm", 1.0)];
const DEG: Units = &[("deg", 1.0), ("\u{b0}", 1.0)];
const NONE: Units = &[("none", 1.0), ("", 1.0)];
const MM_TO_UM: Units = &[("mm", 1000.0), ("mum", 1.0)];
const UM: Units = &[("mum", 1.0), ("mm", 1000.0)];
const KG_DM3: Units = &[("kg / dm^3", 1000.0)];
const N_MM2: Units = &[("N / mm^2", 1.0), ("MPa", 1.0)];
const MM2_S: Units = &[("mm^2 / s", 1.0)];
const N_M_STIFF: Units = &[("N / m", 1.0)];
const NMM_RAD: Units = &[("N mm / rad", 1e-3)];
const KG_M2: Units = &[("kg m^2", 1.0)];
const KG_M: Units = &[("kg m", 1.0)];
const CELSIUS: Units = &[("C", 1.0)];
const RAD_S: Units = &[("rad / s", 1.0)];
const RPM: Units = &[("1 / min", std::f64::consts::PI / 30.0)];
const N_M: Units = &[("N m", 1.0)];
const PA_TO_BAR: Units = &[("Pa", 1e-5), ("MPa", 10.0)];
const RAD_TO_MRAD: Units = &[("rad", 1000.0)];
const J_KGK: Units = &[("J / (kg K)", 1.0)];
const W_MK: Units = &[("W / (m K)", 1.0)];

/// Rounds a converted value to 15 significant digits, so that decimal values survive
/// a unit conversion and its inverse (7.8 kg/dm³ → 7800 kg/m³, not 7800.000000000001).
fn tidy(x: f64) -> f64 {
    format!("{x:.14e}").parse().unwrap_or(x)
}

fn unit_list(units: Units) -> String {
    units
        .iter()
        .filter(|(u, _)| !u.is_empty())
        .map(|(u, _)| format!("`{u}`"))
        .collect::<Vec<_>>()
        .join(" or ")
}

/// The factor from the attribute's unit to ours, or a [`RexsError::WrongUnit`].
fn unit_factor(c: &Component, a: &super::model::Attribute, units: Units) -> Result<f64, RexsError> {
    units
        .iter()
        .find(|(u, _)| *u == a.unit)
        .map(|&(_, f)| f)
        .ok_or_else(|| RexsError::WrongUnit {
            id: c.id,
            kind: c.kind.clone(),
            attribute: a.id.clone(),
            found: a.unit.clone(),
            expected: unit_list(units),
        })
}

fn wrong_value(c: &Component, id: &str, message: String) -> RexsError {
    RexsError::WrongValue {
        id: c.id,
        kind: c.kind.clone(),
        attribute: id.into(),
        message,
    }
}

/// Reads attribute `id` of `c` as a number in our unit; `None` when absent.
fn num(c: &Component, id: &str, units: Units) -> Result<Option<f64>, RexsError> {
    let Some(a) = c.attribute(id) else {
        return Ok(None);
    };
    let factor = unit_factor(c, a, units)?;
    let wrong = |message: String| wrong_value(c, id, message);
    let v = match &a.value {
        Value::Float(f) => *f,
        Value::Int(i) => *i as f64,
        Value::Text(s) => s
            .trim()
            .parse::<f64>()
            .map_err(|_| wrong(format!("`{s}` is not a number")))?,
        other => return Err(wrong(format!("expected a number, found {other:?}"))),
    };
    if !v.is_finite() {
        return Err(wrong(format!("{v} is not a finite number")));
    }
    Ok(Some(if factor == 1.0 { v } else { tidy(v * factor) }))
}

fn req(c: &Component, id: &str, units: Units, key: &str) -> Result<f64, RexsError> {
    num(c, id, units)?.ok_or_else(|| RexsError::MissingAttribute {
        id: c.id,
        kind: c.kind.clone(),
        attribute: id.into(),
        key: key.into(),
    })
}

fn text(c: &Component, id: &str) -> Option<String> {
    c.attribute(id).and_then(|a| match &a.value {
        Value::Text(s) => Some(s.clone()),
        _ => None,
    })
}

fn num_array(c: &Component, id: &str, units: Units) -> Result<Option<Vec<f64>>, RexsError> {
    let Some(a) = c.attribute(id) else {
        return Ok(None);
    };
    let factor = unit_factor(c, a, units)?;
    let wrong = |message: String| wrong_value(c, id, message);
    let xs: Vec<f64> = match &a.value {
        Value::FloatArray(xs) => xs.clone(),
        Value::TextArray(xs) => xs
            .iter()
            .map(|s| {
                s.parse::<f64>()
                    .map_err(|_| wrong(format!("array item `{s}` is not a number")))
            })
            .collect::<Result<_, _>>()?,
        other => return Err(wrong(format!("expected a floating_point_array, found {other:?}"))),
    };
    Ok(Some(
        xs.into_iter()
            .map(|v| if factor == 1.0 { v } else { tidy(v * factor) })
            .collect(),
    ))
}

/// Component types this reader maps (everything else is unsupported).
const SUPPORTED: &[&str] = &[
    "gear_unit",
    "gear_casing",
    "cylindrical_stage",
    "cylindrical_gear",
    "cylindrical_gear_flank",
    "flank_geometry",
    "stage_gear_data",
    "cylindrical_stage_gear_data",
    "rack_shaped_tool",
    "cylindrical_gear_manufacturing_settings",
    "tip_relief",
    "helix_crowning",
    "shaft",
    "shaft_section",
    "material",
    "lubricant",
    "coupling",
    "slide_bearing",
];

struct Ctx<'a> {
    m: &'a Model,
    load_case: Option<&'a super::model::LoadCase>,
    notes: Vec<String>,
    prov: BTreeMap<String, i64>,
}

impl<'a> Ctx<'a> {
    fn comp(&self, id: i64) -> &'a Component {
        self.m.component(id).expect("references checked")
    }
    /// The load-case view of a component, if the load case has it.
    fn lc(&self, id: i64) -> Option<&'a Component> {
        self.load_case.and_then(|lc| lc.components.iter().find(|c| c.id == id))
    }
    /// A number from the load case first, then the model component.
    fn op_num(&self, id: i64, attr: &str, units: Units) -> Result<Option<f64>, RexsError> {
        if let Some(c) = self.lc(id) {
            if let Some(v) = num(c, attr, units)? {
                return Ok(Some(v));
            }
        }
        num(self.comp(id), attr, units)
    }
    /// Ids of components related to `id` by a relation of one of `kinds`, where `id`
    /// has role `my_role` and the other has role `other_role`.
    fn related(&self, id: i64, kinds: &[&str], my_role: &str, other_role: &str) -> Vec<i64> {
        self.m
            .relations
            .iter()
            .filter(|r| kinds.contains(&r.kind.as_str()) && r.role(my_role) == Some(id))
            .filter_map(|r| r.role(other_role))
            .collect()
    }
    fn of_type(&self, ids: Vec<i64>, kind: &str) -> Vec<i64> {
        ids.into_iter().filter(|&i| self.comp(i).kind == kind).collect()
    }
}

/// A value read from several components that must agree (a gear and its flanks…).
fn agree(ctx: &Ctx, ids: &[i64], attr: &str, units: Units) -> Result<Option<(f64, i64)>, RexsError> {
    let mut found: Option<(f64, i64)> = None;
    for &i in ids {
        let c = ctx.comp(i);
        if let Some(v) = num(c, attr, units)? {
            match found {
                None => found = Some((v, i)),
                Some((w, j)) if w != v => {
                    return Err(RexsError::NotRepresentable {
                        id: c.id,
                        kind: c.kind.clone(),
                        attribute: attr.into(),
                        message: format!(
                            "{v} differs from {w} on component {j}; gearsweep models both flanks of a gear alike"
                        ),
                    })
                }
                _ => {}
            }
        }
    }
    Ok(found)
}

fn agree_req(ctx: &Ctx, ids: &[i64], attr: &str, units: Units, key: &str) -> Result<f64, RexsError> {
    agree(ctx, ids, attr, units)?.map(|(v, _)| v).ok_or_else(|| {
        let c = ctx.comp(ids[0]);
        RexsError::MissingAttribute {
            id: c.id,
            kind: c.kind.clone(),
            attribute: attr.into(),
            key: key.into(),
        }
    })
}

struct GearParts {
    gear: i64,
    flanks: Vec<i64>,
    tools: Vec<i64>,
    tip_reliefs: Vec<i64>,
    crownings: Vec<i64>,
    shaft: i64,
}

fn gear_parts(ctx: &Ctx, gear: i64, side: &str) -> Result<GearParts, RexsError> {
    let mut flanks = ctx.related(gear, &["flank"], "gear", "left");
    flanks.extend(ctx.related(gear, &["flank"], "gear", "right"));
    flanks.sort_unstable();
    flanks.dedup();
    let mut work = vec![gear];
    work.extend(&flanks);
    let mut tools = Vec::new();
    let mut mods = Vec::new();
    for &w in &work {
        for r in ctx.m.relations.iter().filter(|r| r.role("workpiece") == Some(w)) {
            tools.extend(r.role("tool"));
            tools.extend(r.role("manufacturing_settings"));
        }
        mods.extend(ctx.related(w, &["assembly", "ordered_assembly"], "assembly", "part"));
    }
    tools.sort_unstable();
    tools.dedup();
    mods.sort_unstable();
    mods.dedup();
    let tip_reliefs = ctx.of_type(mods.clone(), "tip_relief");
    let crownings = ctx.of_type(mods, "helix_crowning");
    let shafts = ctx.of_type(ctx.related(gear, &["assembly"], "part", "assembly"), "shaft");
    let shaft = match shafts.as_slice() {
        [s] => *s,
        [] => {
            return Err(RexsError::MissingComponent(format!(
                "no shaft carries cylindrical_gear {gear} ({side}): an `assembly` relation with the shaft as `assembly` and the gear as `part` is needed"
            )))
        }
        _ => {
            return Err(RexsError::NotRepresentable {
                id: gear,
                kind: "cylindrical_gear".into(),
                attribute: "assembly".into(),
                message: format!("the gear sits on several shafts {shafts:?}"),
            })
        }
    };
    Ok(GearParts {
        gear,
        flanks,
        tools,
        tip_reliefs,
        crownings,
        shaft,
    })
}

struct ShaftParts {
    sections: Vec<i64>,
    bearings: Vec<i64>,
    couplings: Vec<i64>,
    casings: Vec<i64>,
    materials: Vec<i64>,
}

fn shaft_parts(ctx: &Ctx, shaft: i64) -> ShaftParts {
    let sections = ctx.of_type(ctx.related(shaft, &["assembly"], "assembly", "part"), "shaft_section");
    let mut bearings = Vec::new();
    let mut casings = Vec::new();
    for r in ctx
        .m
        .relations
        .iter()
        .filter(|r| r.kind == "side" && r.role("inner_part") == Some(shaft))
    {
        bearings.extend(r.role("assembly"));
        casings.extend(r.role("outer_part"));
    }
    let mut couplings = Vec::new();
    for r in ctx.m.relations.iter().filter(|r| r.refs.iter().any(|f| f.id == shaft)) {
        for f in &r.refs {
            if f.id != shaft && ctx.comp(f.id).kind == "coupling" {
                couplings.push(f.id);
            }
        }
    }
    couplings.sort_unstable();
    couplings.dedup();
    let materials = ctx.related(shaft, &["reference", "material"], "origin", "referenced");
    ShaftParts {
        sections,
        bearings,
        couplings,
        casings,
        materials,
    }
}

fn check_version(v: &str) -> Result<(), RexsError> {
    let major = v.split('.').next().and_then(|s| s.trim().parse::<u32>().ok());
    let minor_ok = v
        .split('.')
        .nth(1)
        .map(|s| s.trim().parse::<u32>().is_ok())
        .unwrap_or(false);
    match (major, minor_ok) {
        (Some(1) | Some(2), true) => Ok(()),
        _ => Err(RexsError::UnsupportedVersion { version: v.into() }),
    }
}

/// Maps a parsed REXS model into a validated config.
pub fn import_model(m: &Model, file_name: &str, format: &str, opts: &ImportOptions) -> Result<Import, RexsError> {
    check_version(&m.version)?;
    for r in &m.relations {
        for f in &r.refs {
            if m.component(f.id).is_none() {
                return Err(RexsError::MissingReference {
                    relation: r.id,
                    kind: r.kind.clone(),
                    role: f.role.clone(),
                    id: f.id,
                });
            }
        }
    }
    for lc in &m.load_cases {
        for c in &lc.components {
            if m.component(c.id).is_none() {
                return Err(RexsError::MissingLoadCaseComponent {
                    load_case: lc.id,
                    id: c.id,
                });
            }
        }
    }
    let load_case = match (opts.load_case, m.load_cases.as_slice()) {
        (None, []) => None,
        (None, [lc]) => Some(lc),
        (None, many) => {
            return Err(RexsError::Structure(format!(
                "the load spectrum has {} load cases ({}): choose one with --load-case",
                many.len(),
                many.iter().map(|l| l.id.to_string()).collect::<Vec<_>>().join(", ")
            )))
        }
        (Some(id), lcs) => Some(
            lcs.iter()
                .find(|l| l.id == id)
                .ok_or_else(|| RexsError::Structure(format!("no load case {id} in the load spectrum")))?,
        ),
    };
    let mut ctx = Ctx {
        m,
        load_case,
        notes: Vec::new(),
        prov: BTreeMap::new(),
    };

    // The stage and its gears.
    let stages: Vec<&Component> = m.components.iter().filter(|c| c.kind == "cylindrical_stage").collect();
    let stage = *stages
        .first()
        .ok_or_else(|| RexsError::MissingComponent("no cylindrical_stage in the model".into()))?;
    let rel = m
        .relations
        .iter()
        .find(|r| r.kind == "stage" && r.role("stage") == Some(stage.id))
        .ok_or_else(|| {
            RexsError::MissingComponent(format!(
                "no `stage` relation names cylindrical_stage {} with roles gear_1 and gear_2",
                stage.id
            ))
        })?;
    let g1 = rel
        .role("gear_1")
        .ok_or_else(|| RexsError::MissingComponent(format!("stage relation {} has no `gear_1` ref", rel.id)))?;
    let g2 = rel
        .role("gear_2")
        .ok_or_else(|| RexsError::MissingComponent(format!("stage relation {} has no `gear_2` ref", rel.id)))?;
    for g in [g1, g2] {
        if ctx.comp(g).kind != "cylindrical_gear" {
            return Err(RexsError::NotRepresentable {
                id: g,
                kind: ctx.comp(g).kind.clone(),
                attribute: "stage".into(),
                message: "gear of the stage is not a cylindrical_gear".into(),
            });
        }
    }
    let pp = gear_parts(&ctx, g1, "pinion")?;
    let gp = gear_parts(&ctx, g2, "gear")?;
    if pp.shaft == gp.shaft {
        return Err(RexsError::NotRepresentable {
            id: pp.shaft,
            kind: "shaft".into(),
            attribute: "assembly".into(),
            message: "both gears of the stage sit on this shaft".into(),
        });
    }
    let ps = shaft_parts(&ctx, pp.shaft);
    let gs = shaft_parts(&ctx, gp.shaft);

    // Which components are used; everything else is unsupported.
    let mut kept: BTreeSet<i64> = BTreeSet::new();
    kept.insert(stage.id);
    kept.extend(ctx.related(stage.id, &["stage_gear_data"], "stage", "stage_gear_data"));
    for p in [&pp, &gp] {
        kept.insert(p.gear);
        kept.extend(&p.flanks);
        kept.extend(&p.tools);
        kept.extend(&p.tip_reliefs);
        kept.extend(&p.crownings);
        kept.insert(p.shaft);
        kept.extend(ctx.related(p.gear, &["reference", "material"], "origin", "referenced"));
    }
    for s in [&ps, &gs] {
        kept.extend(&s.sections);
        kept.extend(&s.bearings);
        kept.extend(&s.couplings);
        kept.extend(&s.casings);
        kept.extend(&s.materials);
    }
    for c in &m.components {
        if matches!(c.kind.as_str(), "gear_unit" | "gear_casing" | "lubricant") {
            kept.insert(c.id);
        }
    }
    let unsupported: Vec<String> = m
        .components
        .iter()
        .filter(|c| !kept.contains(&c.id) || !SUPPORTED.contains(&c.kind.as_str()))
        .map(|c| {
            if c.name.is_empty() {
                format!("{} ({})", c.id, c.kind)
            } else {
                format!("{} ({}, \"{}\")", c.id, c.kind, c.name)
            }
        })
        .collect();
    if !unsupported.is_empty() && !opts.ignore_unsupported {
        return Err(RexsError::Unsupported(unsupported));
    }
    let is_kept =
        |id: &i64| kept.contains(id) && SUPPORTED.contains(&m.component(*id).map(|c| c.kind.as_str()).unwrap_or(""));

    // Gear pair.
    let st = stage;
    ctx.prov.insert("gears".into(), st.id);
    let centre_distance_mm = req(st, "center_distance", MM, "gears.centre_distance_mm")?;
    let mut gear_ids = vec![pp.gear];
    gear_ids.extend(&pp.flanks);
    let mut wheel_ids = vec![gp.gear];
    wheel_ids.extend(&gp.flanks);
    let both: Vec<i64> = gear_ids.iter().chain(&wheel_ids).copied().collect();
    let normal_module_mm = agree_req(&ctx, &both, "normal_module", MM, "gears.normal_module_mm")?;
    let normal_pressure_angle_deg = agree_req(
        &ctx,
        &[gear_ids.clone(), wheel_ids.clone(), vec![st.id]].concat(),
        "normal_pressure_angle",
        DEG,
        "gears.normal_pressure_angle_deg",
    )?;
    let beta1 = req(
        ctx.comp(pp.gear),
        "helix_angle_reference_diameter",
        DEG,
        "gears.helix_angle_deg",
    )?;
    let beta2 = req(
        ctx.comp(gp.gear),
        "helix_angle_reference_diameter",
        DEG,
        "gears.helix_angle_deg",
    )?;
    if beta1.abs() != beta2.abs() {
        return Err(RexsError::NotRepresentable {
            id: gp.gear,
            kind: "cylindrical_gear".into(),
            attribute: "helix_angle_reference_diameter".into(),
            message: format!(
                "|{beta2}| differs from the pinion's |{beta1}|; a parallel-axis pair has equal helix angles of opposite hands"
            ),
        });
    }
    let misalignment = MisalignmentConfig {
        deviation_mrad: num(st, "custom_gearsweep_misalignment_deviation", RAD_TO_MRAD)?.unwrap_or(0.0),
        inclination_mrad: num(st, "custom_gearsweep_misalignment_inclination", RAD_TO_MRAD)?.unwrap_or(0.0),
    };

    let mut gears = Vec::new();
    for (p, key) in [(&pp, "gears.pinion"), (&gp, "gears.gear")] {
        ctx.prov.insert(key.into(), p.gear);
        let gc = ctx.comp(p.gear);
        let mut on_gear = vec![p.gear];
        on_gear.extend(&p.flanks);
        let mut rack = p.tools.clone();
        rack.extend(&on_gear);
        let teeth = req(gc, "number_of_teeth", NONE, &format!("{key}.teeth"))?;
        if teeth.fract() != 0.0 || teeth < 1.0 {
            return Err(RexsError::WrongValue {
                id: gc.id,
                kind: gc.kind.clone(),
                attribute: "number_of_teeth".into(),
                message: format!("{teeth} is not a positive integer"),
            });
        }
        let rack_tip = match agree(&ctx, &rack, "tip_radius_factor", NONE)? {
            Some((v, _)) => v,
            None => {
                ctx.notes.push(format!(
                    "{key}.rack_tip_radius_coefficient: no `tip_radius_factor` on cylindrical_gear {} or its tool; default 0.38",
                    p.gear
                ));
                0.38
            }
        };
        let mut tip_relief = TipReliefConfig::default();
        let mut extent_len_mm = None;
        if !p.tip_reliefs.is_empty() {
            tip_relief.amplitude_um = agree_req(
                &ctx,
                &p.tip_reliefs,
                "tip_relief_depth",
                MM_TO_UM,
                &format!("{key}.tip_relief.amplitude_um"),
            )?;
            match agree(
                &ctx,
                &p.tip_reliefs,
                "custom_gearsweep_tip_relief_extent_fraction",
                NONE,
            )? {
                Some((v, _)) => tip_relief.extent_fraction = v,
                None => {
                    extent_len_mm = Some(agree_req(
                        &ctx,
                        &p.tip_reliefs,
                        "tip_relief_datum_length",
                        MM,
                        &format!("{key}.tip_relief.extent_fraction"),
                    )?)
                }
            }
            let mut shapes = BTreeSet::new();
            for &t in &p.tip_reliefs {
                if let Some(s) = text(ctx.comp(t), "custom_gearsweep_relief_shape") {
                    shapes.insert(s);
                }
            }
            tip_relief.shape = match shapes.iter().next().map(String::as_str) {
                None | Some("linear") if shapes.len() <= 1 => ReliefShape::Linear,
                Some("parabolic") if shapes.len() == 1 => ReliefShape::Parabolic,
                _ => {
                    let c = ctx.comp(p.tip_reliefs[0]);
                    return Err(RexsError::WrongValue {
                        id: c.id,
                        kind: c.kind.clone(),
                        attribute: "custom_gearsweep_relief_shape".into(),
                        message: format!("{shapes:?}: expected one of `linear`, `parabolic`, the same on every flank"),
                    });
                }
            };
        }
        let lead_crowning_um = if p.crownings.is_empty() {
            0.0
        } else {
            let a = agree_req(
                &ctx,
                &p.crownings,
                "helix_crowning_amount_datum_face",
                MM_TO_UM,
                &format!("{key}.lead_crowning_um"),
            )?;
            let b = agree(&ctx, &p.crownings, "helix_crowning_amount_non_datum_face", MM_TO_UM)?;
            if let Some((b, id)) = b {
                if b != a {
                    return Err(RexsError::NotRepresentable {
                        id,
                        kind: "helix_crowning".into(),
                        attribute: "helix_crowning_amount_non_datum_face".into(),
                        message: format!(
                            "{b} µm differs from the datum face's {a} µm; gearsweep's lead crowning is symmetric"
                        ),
                    });
                }
            }
            a
        };
        if gc.attribute("single_pitch_deviation").is_some() {
            ctx.notes.push(format!(
                "cylindrical_gear {}: `single_pitch_deviation` (a tolerance) is not used; give cumulative pitch errors as custom_gearsweep_cumulative_pitch_error_*",
                p.gear
            ));
        }
        let pitch_errors = PitchErrorConfig {
            per_tooth_um: num_array(gc, "custom_gearsweep_cumulative_pitch_errors", UM)?,
            sinusoidal_peak_to_peak_um: num(gc, "custom_gearsweep_cumulative_pitch_error_peak_to_peak", UM)?,
            phase_deg: num(gc, "custom_gearsweep_cumulative_pitch_error_phase", DEG)?.unwrap_or(0.0),
        };
        gears.push((
            GearConfig {
                teeth: teeth as u32,
                face_width_mm: req(gc, "face_width", MM, &format!("{key}.face_width_mm"))?,
                profile_shift: agree_req(
                    &ctx,
                    &on_gear,
                    "addendum_modification_coefficient",
                    NONE,
                    &format!("{key}.profile_shift"),
                )?,
                addendum_coefficient: agree_req(
                    &ctx,
                    &rack,
                    "dedendum_coefficient_reference_profile",
                    NONE,
                    &format!("{key}.addendum_coefficient"),
                )?,
                dedendum_coefficient: agree_req(
                    &ctx,
                    &rack,
                    "addendum_coefficient_reference_profile",
                    NONE,
                    &format!("{key}.dedendum_coefficient"),
                )?,
                rack_tip_radius_coefficient: rack_tip,
                bore_diameter_mm: req(
                    gc,
                    "custom_gearsweep_body_bore_diameter",
                    MM,
                    &format!("{key}.bore_diameter_mm"),
                )?,
                tip_relief,
                lead_crowning_um,
                pitch_errors,
            },
            extent_len_mm,
        ));
    }
    let (mut gear_cfg, wheel_len) = gears.pop().expect("two gears");
    let (mut pinion_cfg, pinion_len) = gears.pop().expect("two gears");
    let settings: ModelSettings = match m
        .components
        .iter()
        .filter(|c| c.kind == "gear_unit")
        .find_map(|c| text(c, "custom_gearsweep_model_settings").map(|s| (c, s)))
    {
        Some((c, s)) => serde_json::from_str(&s).map_err(|e| RexsError::WrongValue {
            id: c.id,
            kind: c.kind.clone(),
            attribute: "custom_gearsweep_model_settings".into(),
            message: format!("not gearsweep settings JSON: {e}"),
        })?,
        None => ModelSettings::default(),
    };
    let mut gears_cfg = GearPairConfig {
        normal_module_mm,
        normal_pressure_angle_deg,
        helix_angle_deg: beta1.abs(),
        centre_distance_mm,
        pinion: pinion_cfg.clone(),
        gear: gear_cfg.clone(),
        misalignment,
        mesh: settings.mesh.clone(),
        gauges: settings.gauges.clone(),
    };
    if pinion_len.is_some() || wheel_len.is_some() {
        // Tip relief extent given as a roll length: a fraction of the path of contact g_α.
        let g = GearPairGeometry::from_config(&gears_cfg).map_err(|source| RexsError::Config {
            context: format!("gear pair of cylindrical_stage {}", st.id),
            source,
        })?;
        let g_alpha_mm = g.path_of_contact * 1e3;
        if let Some(l) = pinion_len {
            pinion_cfg.tip_relief.extent_fraction = tidy(l / g_alpha_mm);
        }
        if let Some(l) = wheel_len {
            gear_cfg.tip_relief.extent_fraction = tidy(l / g_alpha_mm);
        }
        ctx.notes.push(format!(
            "tip relief extent from `tip_relief_datum_length` (a roll length along the base tangent) over g_α = {g_alpha_mm:.4} mm"
        ));
        gears_cfg.pinion = pinion_cfg;
        gears_cfg.gear = gear_cfg;
    }

    // Shafts, couplings, bearings.
    let mut shafts = Vec::new();
    let mut bearings = Vec::new();
    let mut spacings = Vec::new();
    let mut material_ids: Vec<i64> = Vec::new();
    for (gpart, spart, key) in [(&pp, &ps, "pinion"), (&gp, &gs, "gear")] {
        let sc = ctx.comp(gpart.shaft);
        ctx.prov.insert(format!("shafts.{key}"), sc.id);
        material_ids.extend(spart.materials.iter().filter(|i| is_kept(i)));
        material_ids.extend(
            ctx.related(gpart.gear, &["reference", "material"], "origin", "referenced")
                .into_iter()
                .filter(|i| is_kept(i)),
        );
        let mut secs: Vec<(f64, i64)> = Vec::new();
        for (n, &s) in spart.sections.iter().enumerate() {
            let u = num(ctx.comp(s), "u_coordinate_on_shaft", MM)?.unwrap_or(f64::NAN);
            secs.push((if u.is_nan() { n as f64 * f64::MAX.sqrt() } else { u }, s));
        }
        secs.sort_by(|a, b| a.0.total_cmp(&b.0));
        let Some(&(_, first)) = secs.first() else {
            return Err(RexsError::MissingComponent(format!(
                "shaft {} has no shaft_section (an `assembly` relation with the shaft as `assembly` and each section as `part`)",
                sc.id
            )));
        };
        let f = ctx.comp(first);
        let outer = req(
            f,
            "outer_diameter_begin",
            MM,
            &format!("shafts.{key}.outer_diameter_mm"),
        )?;
        let inner = req(
            f,
            "inner_diameter_begin",
            MM,
            &format!("shafts.{key}.inner_diameter_mm"),
        )?;
        let u0 = num(f, "u_coordinate_on_shaft", MM)?.unwrap_or(0.0);
        let mut length = 0.0;
        for &(_, s) in &secs {
            let c = ctx.comp(s);
            for (attr, want) in [
                ("outer_diameter_begin", outer),
                ("outer_diameter_end", outer),
                ("inner_diameter_begin", inner),
                ("inner_diameter_end", inner),
            ] {
                let v = req(c, attr, MM, &format!("shafts.{key}"))?;
                if v != want {
                    return Err(RexsError::NotRepresentable {
                        id: c.id,
                        kind: c.kind.clone(),
                        attribute: attr.into(),
                        message: format!(
                            "{v} mm differs from {want} mm of section {first}: shaft {} is stepped or conical, and gearsweep models a uniform hollow shaft",
                            sc.id
                        ),
                    });
                }
            }
            if let Some(u) = num(c, "u_coordinate_on_shaft", MM)? {
                if (u - (u0 + length)).abs() > 1e-9 * (1.0 + u.abs()) {
                    return Err(RexsError::NotRepresentable {
                        id: c.id,
                        kind: c.kind.clone(),
                        attribute: "u_coordinate_on_shaft".into(),
                        message: format!(
                            "section starts at {u} mm, the previous one ends at {} mm: a gap or overlap",
                            u0 + length
                        ),
                    });
                }
            }
            length += req(c, "length", MM, &format!("shafts.{key}.length_mm"))?;
        }
        let gear_u = req(
            ctx.comp(gpart.gear),
            "u_coordinate_on_shaft",
            MM,
            &format!("shafts.{key}.gear_position_mm"),
        )?;
        let gear_position_mm = gear_u - u0;
        let couplings: Vec<i64> = spart.couplings.iter().copied().filter(|i| is_kept(i)).collect();
        let coupling = match couplings.as_slice() {
            [c] => ctx.comp(*c),
            [] => {
                return Err(RexsError::MissingComponent(format!(
                    "no coupling on shaft {} (the drive/brake coupling at its start)",
                    sc.id
                )))
            }
            many => {
                return Err(RexsError::NotRepresentable {
                    id: sc.id,
                    kind: sc.kind.clone(),
                    attribute: "coupling".into(),
                    message: format!("couplings {many:?}: gearsweep has one coupling per shaft"),
                })
            }
        };
        ctx.prov.insert(format!("shafts.{key}.coupling"), coupling.id);
        let ck = format!("shafts.{key}.coupling");
        let coupling_cfg = CouplingConfig {
            lateral_stiffness_n_per_m: req(
                coupling,
                "radial_stiffness",
                N_M_STIFF,
                &format!("{ck}.lateral_stiffness_n_per_m"),
            )?,
            torsional_stiffness_n_m_per_rad: req(
                coupling,
                "rotational_stiffness",
                NMM_RAD,
                &format!("{ck}.torsional_stiffness_n_m_per_rad"),
            )?,
            machine_inertia_kg_m2: req(
                coupling,
                "custom_gearsweep_machine_inertia",
                KG_M2,
                &format!("{ck}.machine_inertia_kg_m2"),
            )?,
        };
        shafts.push(ShaftConfig {
            outer_diameter_mm: Some(outer),
            inner_diameter_mm: Some(inner),
            length_mm: length,
            gear_position_mm,
            thrust_bearing_stiffness_n_per_m: req(
                sc,
                "custom_gearsweep_thrust_bearing_axial_stiffness",
                N_M_STIFF,
                &format!("shafts.{key}.thrust_bearing_stiffness_n_per_m"),
            )?,
            coupling: coupling_cfg,
            bearing_positions_mm: None,
            sections: None,
            supports: [crate::config::Support::Journal, crate::config::Support::Journal],
            extra_supports: Vec::new(),
            lumped_masses: Vec::new(),
        });

        let slide: Vec<i64> = spart
            .bearings
            .iter()
            .copied()
            .filter(|i| is_kept(i) && ctx.comp(*i).kind == "slide_bearing")
            .collect();
        if slide.len() != 2 {
            return Err(RexsError::MissingComponent(format!(
                "shaft {} has {} slide_bearing(s) {:?}: gearsweep needs two journal bearings per shaft (a `side` relation with the bearing as `assembly` and the shaft as `inner_part`)",
                sc.id,
                slide.len(),
                slide
            )));
        }
        let bk = format!("bearings.{key}");
        let mut datas = Vec::new();
        let mut pos = Vec::new();
        for &b in &slide {
            let c = ctx.comp(b);
            pos.push((
                req(c, "u_coordinate_on_shaft_inner_side", MM, "shafts.bearing_spacing_mm")? - u0,
                b,
            ));
            let groove = num(c, "custom_gearsweep_groove_width", DEG)?;
            let supply = num(c, "custom_gearsweep_supply_pressure", PA_TO_BAR)?;
            let heat = num(c, "custom_gearsweep_heat_to_oil_fraction", NONE)?;
            datas.push((
                b,
                [
                    (
                        "inner_diameter",
                        req(c, "inner_diameter", MM, &format!("{bk}.diameter_mm"))?,
                    ),
                    ("width", req(c, "width", MM, &format!("{bk}.length_mm"))?),
                    (
                        "custom_gearsweep_radial_clearance",
                        req(
                            c,
                            "custom_gearsweep_radial_clearance",
                            UM,
                            &format!("{bk}.radial_clearance_um"),
                        )?,
                    ),
                    ("custom_gearsweep_groove_width", groove.unwrap_or(30.0)),
                    ("custom_gearsweep_supply_pressure", supply.unwrap_or(1.0)),
                    ("custom_gearsweep_heat_to_oil_fraction", heat.unwrap_or(0.8)),
                ],
                [groove.is_none(), supply.is_none(), heat.is_none()],
            ));
        }
        for (i, (attr, v)) in datas[1].1.iter().enumerate() {
            let w = datas[0].1[i].1;
            if *v != w {
                return Err(RexsError::NotRepresentable {
                    id: datas[1].0,
                    kind: "slide_bearing".into(),
                    attribute: (*attr).into(),
                    message: format!(
                        "{v} differs from {w} of slide_bearing {}: gearsweep's two bearings of a shaft are identical",
                        datas[0].0
                    ),
                });
            }
        }
        for (k, name) in [
            "groove_width_deg (30)",
            "supply_pressure_bar (1)",
            "heat_to_oil_fraction (0.8)",
        ]
        .iter()
        .enumerate()
        {
            if datas[0].2[k] {
                ctx.notes.push(format!(
                    "{bk}.{name}: not in slide_bearing {}; default taken",
                    datas[0].0
                ));
            }
        }
        ctx.prov.insert(bk.clone(), datas[0].0);
        let d = datas[0].1;
        bearings.push(JournalBearingConfig {
            diameter_mm: d[0].1,
            length_mm: d[1].1,
            radial_clearance_um: d[2].1,
            groove_width_deg: d[3].1,
            supply_pressure_bar: d[4].1,
            heat_to_oil_fraction: d[5].1,
            min_film_thickness_um: None,
        });
        pos.sort_by(|a, b| a.0.total_cmp(&b.0));
        let lo = tidy(gear_position_mm - pos[0].0);
        let hi = tidy(pos[1].0 - gear_position_mm);
        // Bearings symmetric about the gear map onto the common spacing E_p; any
        // other layout onto the shaft's explicit `bearing_positions_mm`.
        let symmetric = (lo == hi && lo > 0.0).then_some(lo);
        spacings.push((symmetric, [tidy(pos[0].0), tidy(pos[1].0)]));
    }
    // The common spacing is the first shaft's symmetric one; every shaft whose bearings
    // do not sit at ∓ that spacing gets explicit positions.
    let common = spacings[0].0.or(spacings[1].0);
    for (i, key) in ["pinion", "gear"].iter().enumerate() {
        if spacings[i].0.is_none() || spacings[i].0 != common {
            shafts[i].bearing_positions_mm = Some(spacings[i].1);
            ctx.notes.push(format!(
                "shafts.{key}.bearing_positions_mm = [{}, {}]: these bearings do not sit symmetrically about the gear at the common spacing",
                spacings[i].1[0], spacings[i].1[1]
            ));
        }
    }
    let gear_shaft = shafts.pop().expect("two shafts");
    let pinion_shaft = shafts.pop().expect("two shafts");
    let gear_bearing = bearings.pop().expect("two bearings");
    let pinion_bearing = bearings.pop().expect("two bearings");

    // Material: one for everything.
    material_ids.sort_unstable();
    material_ids.dedup();
    let Some(&mat0) = material_ids.first() else {
        return Err(RexsError::MissingComponent(
            "no material referenced by the shafts or gears (a `reference` relation with the shaft/gear as `origin` and the material as `referenced`)".into(),
        ));
    };
    let read_mat = |id: i64| -> Result<[f64; 3], RexsError> {
        let c = ctx.comp(id);
        Ok([
            req(c, "elastic_modulus", N_MM2, "material.young_modulus_mpa")?,
            req(c, "poisson_ratio", NONE, "material.poisson_ratio")?,
            req(c, "density", KG_DM3, "material.density_kg_m3")?,
        ])
    };
    let mat = read_mat(mat0)?;
    for &other in &material_ids[1..] {
        let o = read_mat(other)?;
        for (i, attr) in ["elastic_modulus", "poisson_ratio", "density"].iter().enumerate() {
            if o[i] != mat[i] {
                return Err(RexsError::NotRepresentable {
                    id: other,
                    kind: "material".into(),
                    attribute: (*attr).into(),
                    message: format!(
                        "{} differs from {} of material {mat0}: gearsweep uses one material for gears and shafts",
                        o[i], mat[i]
                    ),
                });
            }
        }
    }
    ctx.prov.insert("material".into(), mat0);

    // Lubricant.
    let lubes: Vec<&Component> = m.components.iter().filter(|c| c.kind == "lubricant").collect();
    let lube = match lubes.as_slice() {
        [l] => *l,
        [] => return Err(RexsError::MissingComponent("no lubricant in the model".into())),
        many => {
            return Err(RexsError::NotRepresentable {
                id: many[1].id,
                kind: "lubricant".into(),
                attribute: "".into(),
                message: format!("{} lubricants: gearsweep has one", many.len()),
            })
        }
    };
    ctx.prov.insert("lubricant".into(), lube.id);
    let supply_temperature_c = match num(lube, "custom_gearsweep_supply_temperature", CELSIUS)? {
        Some(t) => t,
        None => {
            let casing = m
                .components
                .iter()
                .filter(|c| c.kind == "gear_casing")
                .find_map(|c| num(c, "temperature_lubricant", CELSIUS).transpose().map(|t| (c.id, t)));
            match casing {
                Some((id, t)) => {
                    let t = t?;
                    ctx.notes.push(format!(
                        "lubricant.supply_temperature_c: taken from gear_casing {id} `temperature_lubricant` (the operating oil temperature)"
                    ));
                    t
                }
                None => {
                    return Err(RexsError::MissingAttribute {
                        id: lube.id,
                        kind: lube.kind.clone(),
                        attribute: "custom_gearsweep_supply_temperature".into(),
                        key: "lubricant.supply_temperature_c (or gear_casing.temperature_lubricant)".into(),
                    })
                }
            }
        }
    };
    let lubricant = LubricantConfig {
        grade: text(lube, "name").unwrap_or_else(|| lube.name.clone()),
        nu40_mm2_s: req(lube, "viscosity_at_40_degree_celsius", MM2_S, "lubricant.nu40_mm2_s")?,
        nu100_mm2_s: req(lube, "viscosity_at_100_degree_celsius", MM2_S, "lubricant.nu100_mm2_s")?,
        density_15c_kg_m3: req(
            lube,
            "density_at_15_degree_celsius",
            KG_DM3,
            "lubricant.density_15c_kg_m3",
        )?,
        specific_heat_j_per_kg_k: req(
            lube,
            "custom_gearsweep_specific_heat",
            J_KGK,
            "lubricant.specific_heat_j_per_kg_k",
        )?,
        thermal_conductivity_w_per_m_k: req(
            lube,
            "custom_gearsweep_thermal_conductivity",
            W_MK,
            "lubricant.thermal_conductivity_w_per_m_k",
        )?,
        supply_temperature_c,
    };

    // Operating point: the load case first, then the model.
    let speed = match ctx.op_num(pp.shaft, "angular_velocity", RAD_S)? {
        Some(w) => w,
        None => ctx
            .op_num(pp.shaft, "rotational_speed", RPM)?
            .ok_or_else(|| RexsError::MissingAttribute {
                id: pp.shaft,
                kind: "shaft".into(),
                attribute: "angular_velocity (rad / s) or rotational_speed (1 / min)".into(),
                key: "operating.speed_rad_s".into(),
            })?,
    };
    let torque = ctx
        .op_num(gp.shaft, "torque", N_M)?
        .ok_or_else(|| RexsError::MissingAttribute {
            id: gp.shaft,
            kind: "shaft".into(),
            attribute: "torque".into(),
            key: "operating.torque_n_m".into(),
        })?;
    if speed < 0.0 || torque < 0.0 {
        ctx.notes.push(format!(
            "operating point: signs dropped (speed {speed} rad/s, torque {torque} N·m); gearsweep's pinion drives, the gear brakes"
        ));
    }
    let operating = OperatingConfig {
        torque_n_m: torque.abs(),
        speed_rad_s: speed.abs(),
        pinion_unbalance_kg_m: ctx.op_num(pp.gear, "custom_gearsweep_unbalance", KG_M)?.unwrap_or(0.0),
        gear_unbalance_kg_m: ctx.op_num(gp.gear, "custom_gearsweep_unbalance", KG_M)?.unwrap_or(0.0),
    };

    let unit = m.components.iter().find(|c| c.kind == "gear_unit");
    if let Some(u) = unit {
        ctx.prov.insert("name".into(), u.id);
    }
    let name = unit
        .map(|u| u.name.clone())
        .filter(|n| !n.is_empty())
        .unwrap_or_else(|| {
            file_name
                .trim_end_matches(".rexsj")
                .trim_end_matches(".rexs")
                .to_string()
        });
    let description = unit
        .and_then(|u| text(u, "custom_gearsweep_description"))
        .unwrap_or_default();
    let defaults = ShaftsDefaults::get();
    let config = RigConfig {
        name,
        description,
        gears: gears_cfg,
        material: MaterialConfig {
            young_modulus_mpa: mat[0],
            poisson_ratio: mat[1],
            density_kg_m3: mat[2],
        },
        shafts: ShaftsConfig {
            // With explicit positions on both shafts the spacing is unused; it then
            // keeps half the pinion's bearing distance as a nominal value.
            bearing_spacing_mm: common.unwrap_or_else(|| {
                let p = spacings[0].1;
                tidy(0.5 * (p[1] - p[0]))
            }),
            elements_per_span: settings.elements_per_span.unwrap_or(defaults.elements_per_span),
            elements_per_shaft: settings.elements_per_shaft,
            gear_body: settings.gear_body,
            pinion: pinion_shaft,
            gear: gear_shaft,
        },
        bearings: BearingsConfig {
            pinion: Some(pinion_bearing),
            gear: Some(gear_bearing),
        },
        lubricant,
        operating,
        simulation: settings.simulation,
        provenance: None,
        calibration: None,
    };
    config.validate().map_err(|source| {
        let key = source.key().to_string();
        let section = ctx
            .prov
            .iter()
            .filter(|(k, _)| key.starts_with(k.as_str()))
            .max_by_key(|(k, _)| k.len())
            .map(|(k, id)| format!("`{key}` comes from component {id} (`{k}`)"))
            .unwrap_or_else(|| format!("key `{key}`"));
        RexsError::Config {
            context: section,
            source,
        }
    })?;
    let ignored = if unsupported.is_empty() {
        Vec::new()
    } else {
        unsupported
    };
    let mut config = config;
    config.provenance = Some(Provenance {
        source_file: file_name.to_string(),
        format: format.to_string(),
        version: m.version.clone(),
        application: format!("{} {}", m.application_id, m.application_version)
            .trim()
            .to_string(),
        components: ctx.prov.clone(),
        ignored: ignored.clone(),
        defaulted: Vec::new(),
    });
    Ok(Import {
        config,
        ignored,
        notes: ctx.notes,
    })
}

/// The serde default of `shafts.elements_per_span`, read through the config types.
struct ShaftsDefaults {
    elements_per_span: usize,
}

impl ShaftsDefaults {
    fn get() -> Self {
        let probe: serde_json::Value = serde_json::json!({
            "bearing_spacing_mm": 1.0,
            "pinion": {"outer_diameter_mm": 1.0, "inner_diameter_mm": 0.0, "length_mm": 1.0, "gear_position_mm": 0.5,
                       "thrust_bearing_stiffness_n_per_m": 1.0,
                       "coupling": {"lateral_stiffness_n_per_m": 1.0, "torsional_stiffness_n_m_per_rad": 1.0, "machine_inertia_kg_m2": 1.0}},
            "gear": {"outer_diameter_mm": 1.0, "inner_diameter_mm": 0.0, "length_mm": 1.0, "gear_position_mm": 0.5,
                     "thrust_bearing_stiffness_n_per_m": 1.0,
                     "coupling": {"lateral_stiffness_n_per_m": 1.0, "torsional_stiffness_n_m_per_rad": 1.0, "machine_inertia_kg_m2": 1.0}}
        });
        let s: ShaftsConfig = serde_json::from_value(probe).expect("probe shafts config parses");
        ShaftsDefaults {
            elements_per_span: s.elements_per_span,
        }
    }
}
