//! Physical validation of a parsed config. Every rule names its key, the value and the limit.

use super::{ConfigError, GearConfig, JournalBearingConfig, RigConfig, ShaftConfig};
use crate::gear::GearPairGeometry;

type R = Result<(), ConfigError>;

fn finite(key: &str, v: f64) -> R {
    if v.is_finite() {
        Ok(())
    } else {
        Err(ConfigError::invalid(key, v, "must be a finite number"))
    }
}

/// `v > 0`.
fn positive(key: &str, v: f64) -> R {
    finite(key, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::invalid(key, v, "must be > 0"))
    }
}

/// `v ≥ 0`.
fn non_negative(key: &str, v: f64) -> R {
    finite(key, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(ConfigError::invalid(key, v, "must be ≥ 0"))
    }
}

/// `lo ≤ v ≤ hi` (or `lo < v < hi` where `open`).
fn within(key: &str, v: f64, lo: f64, hi: f64, open: bool) -> R {
    finite(key, v)?;
    let ok = if open { v > lo && v < hi } else { v >= lo && v <= hi };
    if ok {
        Ok(())
    } else {
        let (l, r) = if open { ("(", ")") } else { ("[", "]") };
        Err(ConfigError::invalid(key, v, format!("must lie in {l}{lo}, {hi}{r}")))
    }
}

fn gear(key: &str, g: &GearConfig) -> R {
    let k = |s: &str| format!("gears.{key}.{s}");
    if g.teeth < 6 {
        return Err(ConfigError::invalid(k("teeth"), g.teeth, "must be ≥ 6"));
    }
    positive(&k("face_width_mm"), g.face_width_mm)?;
    within(&k("profile_shift"), g.profile_shift, -1.5, 1.5, false)?;
    within(&k("addendum_coefficient"), g.addendum_coefficient, 0.0, 2.0, true)?;
    within(&k("dedendum_coefficient"), g.dedendum_coefficient, 0.0, 2.5, true)?;
    non_negative(&k("rack_tip_radius_coefficient"), g.rack_tip_radius_coefficient)?;
    positive(&k("bore_diameter_mm"), g.bore_diameter_mm)?;
    non_negative(&k("tip_relief.amplitude_um"), g.tip_relief.amplitude_um)?;
    within(
        &k("tip_relief.extent_fraction"),
        g.tip_relief.extent_fraction,
        0.0,
        0.5,
        false,
    )?;
    if g.tip_relief.amplitude_um > 0.0 && g.tip_relief.extent_fraction <= 0.0 {
        return Err(ConfigError::invalid(
            k("tip_relief.extent_fraction"),
            g.tip_relief.extent_fraction,
            "must be > 0 when tip_relief.amplitude_um > 0",
        ));
    }
    non_negative(&k("lead_crowning_um"), g.lead_crowning_um)?;
    let pe = &g.pitch_errors;
    finite(&k("pitch_errors.phase_deg"), pe.phase_deg)?;
    match (&pe.per_tooth_um, pe.sinusoidal_peak_to_peak_um) {
        (Some(_), Some(v)) => {
            return Err(ConfigError::invalid(
                k("pitch_errors.sinusoidal_peak_to_peak_um"),
                v,
                "give either per_tooth_um or sinusoidal_peak_to_peak_um, not both",
            ))
        }
        (Some(list), None) => {
            if list.len() != g.teeth as usize {
                return Err(ConfigError::invalid(
                    k("pitch_errors.per_tooth_um"),
                    format!("[{} values]", list.len()),
                    format!("needs one value per tooth ({})", g.teeth),
                ));
            }
            for (i, v) in list.iter().enumerate() {
                within(
                    &k(&format!("pitch_errors.per_tooth_um[{i}]")),
                    *v,
                    -1000.0,
                    1000.0,
                    false,
                )?;
            }
        }
        (None, Some(v)) => within(&k("pitch_errors.sinusoidal_peak_to_peak_um"), v, 0.0, 1000.0, false)?,
        (None, None) => {}
    }
    Ok(())
}

fn shaft(key: &str, s: &ShaftConfig) -> R {
    let k = |n: &str| format!("shafts.{key}.{n}");
    positive(&k("outer_diameter_mm"), s.outer_diameter_mm)?;
    non_negative(&k("inner_diameter_mm"), s.inner_diameter_mm)?;
    if s.inner_diameter_mm >= s.outer_diameter_mm {
        return Err(ConfigError::invalid(
            k("inner_diameter_mm"),
            s.inner_diameter_mm,
            format!("must be < outer_diameter_mm ({})", s.outer_diameter_mm),
        ));
    }
    positive(&k("length_mm"), s.length_mm)?;
    within(&k("gear_position_mm"), s.gear_position_mm, 0.0, s.length_mm, true)?;
    positive(
        &k("thrust_bearing_stiffness_n_per_m"),
        s.thrust_bearing_stiffness_n_per_m,
    )?;
    non_negative(
        &k("coupling.lateral_stiffness_n_per_m"),
        s.coupling.lateral_stiffness_n_per_m,
    )?;
    positive(
        &k("coupling.torsional_stiffness_n_m_per_rad"),
        s.coupling.torsional_stiffness_n_m_per_rad,
    )?;
    positive(&k("coupling.machine_inertia_kg_m2"), s.coupling.machine_inertia_kg_m2)?;
    Ok(())
}

fn bearing(key: &str, b: &JournalBearingConfig, shaft: &ShaftConfig) -> R {
    let k = |n: &str| format!("bearings.{key}.{n}");
    positive(&k("diameter_mm"), b.diameter_mm)?;
    positive(&k("length_mm"), b.length_mm)?;
    positive(&k("radial_clearance_um"), b.radial_clearance_um)?;
    within(&k("groove_width_deg"), b.groove_width_deg, 0.0, 90.0, false)?;
    non_negative(&k("supply_pressure_bar"), b.supply_pressure_bar)?;
    within(&k("heat_to_oil_fraction"), b.heat_to_oil_fraction, 0.0, 1.0, false)?;
    if let Some(h) = b.min_film_thickness_um {
        // A limit at or above the clearance rejects every equilibrium (ε ≥ 0).
        within(&k("min_film_thickness_um"), h, 0.0, b.radial_clearance_um, true)?;
    }
    // A clearance ratio c/R beyond 1/100 is not a journal bearing any more.
    let ratio = b.radial_clearance_um * 1e-3 / (0.5 * b.diameter_mm);
    if ratio > 0.01 {
        return Err(ConfigError::invalid(
            k("radial_clearance_um"),
            b.radial_clearance_um,
            format!("clearance ratio c/R = {ratio:.4} must be ≤ 0.01"),
        ));
    }
    if (b.diameter_mm - shaft.outer_diameter_mm).abs() > 0.25 * shaft.outer_diameter_mm {
        return Err(ConfigError::invalid(
            k("diameter_mm"),
            b.diameter_mm,
            format!(
                "journal diameter must be within 25% of the shaft's outer diameter ({} mm)",
                shaft.outer_diameter_mm
            ),
        ));
    }
    Ok(())
}

impl RigConfig {
    /// Checks every value against its physical rule; the first broken rule is returned.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let g = &self.gears;
        positive("gears.normal_module_mm", g.normal_module_mm)?;
        // A module in the wrong unit breaks every diameter: say so before them.
        super::plausibility::check_physical_module(self)?;
        within(
            "gears.normal_pressure_angle_deg",
            g.normal_pressure_angle_deg,
            10.0,
            35.0,
            false,
        )?;
        within("gears.helix_angle_deg", g.helix_angle_deg, 0.0, 45.0, false)?;
        positive("gears.centre_distance_mm", g.centre_distance_mm)?;
        gear("pinion", &g.pinion)?;
        gear("gear", &g.gear)?;
        within(
            "gears.misalignment.deviation_mrad",
            g.misalignment.deviation_mrad,
            -10.0,
            10.0,
            false,
        )?;
        within(
            "gears.misalignment.inclination_mrad",
            g.misalignment.inclination_mrad,
            -10.0,
            10.0,
            false,
        )?;
        if !(4..=400).contains(&g.mesh.slices) {
            return Err(ConfigError::invalid(
                "gears.mesh.slices",
                g.mesh.slices,
                "must lie in [4, 400]",
            ));
        }
        let geo = GearPairGeometry::from_config(g)?;
        let half_b = 0.5 * geo.common_face_width * 1e3;
        for (i, ga) in g.gauges.iter().enumerate() {
            if ga.tooth >= g.pinion.teeth {
                return Err(ConfigError::invalid(
                    format!("gears.gauges[{i}].tooth"),
                    ga.tooth,
                    format!("must be < pinion teeth ({})", g.pinion.teeth),
                ));
            }
            within(
                &format!("gears.gauges[{i}].position_mm"),
                ga.position_mm,
                -half_b,
                half_b,
                false,
            )?;
        }
        let m = &self.material;
        positive("material.young_modulus_mpa", m.young_modulus_mpa)?;
        within("material.poisson_ratio", m.poisson_ratio, 0.0, 0.5, true)?;
        positive("material.density_kg_m3", m.density_kg_m3)?;

        let s = &self.shafts;
        positive("shafts.bearing_spacing_mm", s.bearing_spacing_mm)?;
        if !(1..=50).contains(&s.elements_per_span) {
            return Err(ConfigError::invalid(
                "shafts.elements_per_span",
                s.elements_per_span,
                "must lie in [1, 50]",
            ));
        }
        if let Some(n) = s.elements_per_shaft {
            if !(1..=500).contains(&n) {
                return Err(ConfigError::invalid(
                    "shafts.elements_per_shaft",
                    n,
                    "must lie in [1, 500]",
                ));
            }
        }
        let bearing_lengths = [self.bearings.pinion.length_mm, self.bearings.gear.length_mm];
        for (i, (key, sh)) in [("pinion", &s.pinion), ("gear", &s.gear)].into_iter().enumerate() {
            shaft(key, sh)?;
            if let Some(p) = sh.bearing_positions_mm {
                // Explicit positions: on the shaft, increasing, the bearings apart.
                let k = format!("shafts.{key}.bearing_positions_mm");
                for (j, x) in p.iter().enumerate() {
                    within(&format!("{k}[{j}]"), *x, 0.0, sh.length_mm, false)?;
                }
                if p[1] - p[0] < bearing_lengths[i] {
                    return Err(ConfigError::invalid(
                        format!("{k}[1]"),
                        p[1],
                        format!(
                            "must exceed {k}[0] ({}) by at least the bearing length bearings.{key}.length_mm ({})",
                            p[0], bearing_lengths[i]
                        ),
                    ));
                }
                continue;
            }
            // Bearings at gear_position ± spacing must lie on the shaft.
            let [lo, hi] = sh.bearing_positions(s.bearing_spacing_mm);
            if lo < -1e-9 || hi > sh.length_mm + 1e-9 {
                return Err(ConfigError::invalid(
                    "shafts.bearing_spacing_mm",
                    s.bearing_spacing_mm,
                    format!(
                        "bearings at {lo} and {hi} mm fall outside the {key} shaft [0, {}] mm",
                        sh.length_mm
                    ),
                ));
            }
        }
        bearing("pinion", &self.bearings.pinion, &s.pinion)?;
        bearing("gear", &self.bearings.gear, &s.gear)?;

        let l = &self.lubricant;
        positive("lubricant.nu40_mm2_s", l.nu40_mm2_s)?;
        positive("lubricant.nu100_mm2_s", l.nu100_mm2_s)?;
        if l.nu100_mm2_s >= l.nu40_mm2_s {
            return Err(ConfigError::invalid(
                "lubricant.nu100_mm2_s",
                l.nu100_mm2_s,
                format!("must be < nu40_mm2_s ({})", l.nu40_mm2_s),
            ));
        }
        positive("lubricant.density_15c_kg_m3", l.density_15c_kg_m3)?;
        positive("lubricant.specific_heat_j_per_kg_k", l.specific_heat_j_per_kg_k)?;
        positive(
            "lubricant.thermal_conductivity_w_per_m_k",
            l.thermal_conductivity_w_per_m_k,
        )?;
        within(
            "lubricant.supply_temperature_c",
            l.supply_temperature_c,
            -20.0,
            150.0,
            false,
        )?;

        positive("operating.torque_n_m", self.operating.torque_n_m)?;
        non_negative("operating.speed_rad_s", self.operating.speed_rad_s)?;
        within(
            "operating.pinion_unbalance_kg_m",
            self.operating.pinion_unbalance_kg_m,
            0.0,
            1.0,
            false,
        )?;
        within(
            "operating.gear_unbalance_kg_m",
            self.operating.gear_unbalance_kg_m,
            0.0,
            1.0,
            false,
        )?;

        let sim = &self.simulation;
        if sim.mesh_periods == 0 {
            return Err(ConfigError::invalid("simulation.mesh_periods", 0, "must be ≥ 1"));
        }
        if sim.steps_per_mesh_period < 8 {
            return Err(ConfigError::invalid(
                "simulation.steps_per_mesh_period",
                sim.steps_per_mesh_period,
                "must be ≥ 8",
            ));
        }
        if sim.output_periods == 0 || sim.output_periods > sim.mesh_periods {
            return Err(ConfigError::invalid(
                "simulation.output_periods",
                sim.output_periods,
                format!("must lie in [1, mesh_periods = {}]", sim.mesh_periods),
            ));
        }
        if !(2..=1000).contains(&sim.max_newton_iterations) {
            return Err(ConfigError::invalid(
                "simulation.max_newton_iterations",
                sim.max_newton_iterations,
                "must lie in [2, 1000] (a step converges only once a second iteration confirms the mesh contact set)",
            ));
        }
        within(
            "simulation.modal_damping_ratio",
            sim.modal_damping_ratio,
            0.0,
            1.0,
            false,
        )?;
        super::plausibility::check_physical(self)
    }

    /// Values inside their physical range but outside the typical one, and settings
    /// that make outputs null (see [`super::plausibility`]).
    pub fn plausibility_warnings(&self) -> Vec<String> {
        super::plausibility::warnings(self)
    }
}
