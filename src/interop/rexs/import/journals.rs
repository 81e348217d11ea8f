//! The journal bearings of a shaft: the slide bearings that are its two main supports,
//! which gearsweep models alike.

use super::super::attributes::*;
use super::super::supports::{Bearing, BearingModel};
use super::super::RexsError;
use super::context::Ctx;
use crate::config::JournalBearingConfig;

/// The journal bearing of a shaft whose main supports `main` are slide bearings
/// (`key` = `pinion` or `gear`), None when they are not.
pub(super) fn journal(
    ctx: &mut Ctx,
    main: [&Bearing; 2],
    key: &str,
) -> Result<Option<JournalBearingConfig>, RexsError> {
    let slide: Vec<i64> = main
        .iter()
        .filter(|b| matches!(b.model, BearingModel::Journal))
        .map(|b| b.id)
        .collect();
    let bk = format!("bearings.{key}");
    let mut datas = Vec::new();
    for &b in &slide {
        let c = ctx.comp(b);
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
    if datas.len() == 2 {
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
    }
    if let Some(first) = datas.first() {
        for (k, name) in [
            "groove_width_deg (30)",
            "supply_pressure_bar (1)",
            "heat_to_oil_fraction (0.8)",
        ]
        .iter()
        .enumerate()
        {
            if first.2[k] {
                ctx.notes
                    .push(format!("{bk}.{name}: not in slide_bearing {}; default taken", first.0));
            }
        }
        ctx.prov.insert(bk.clone(), first.0);
        let d = first.1;
        Ok(Some(JournalBearingConfig {
            diameter_mm: d[0].1,
            length_mm: d[1].1,
            radial_clearance_um: d[2].1,
            groove_width_deg: d[3].1,
            supply_pressure_bar: d[4].1,
            heat_to_oil_fraction: d[5].1,
            min_film_thickness_um: None,
            model: Default::default(),
            film_grid: None,
        }))
    } else {
        Ok(None)
    }
}
