//! Physical validation of a parsed config. Every rule names its key, the value and the limit.

use super::involute::GearPairGeometry;
use super::{ConfigError, GearConfig, JournalBearingConfig, LinearSupport, RigConfig, ShaftConfig, Support};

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

/// The cross-section of a uniform shaft or the sections of a stepped one: exactly one
/// of the two forms; sections ordered, contiguous, covering [0, length_mm].
fn cross_sections(key: &str, s: &ShaftConfig) -> R {
    let k = |n: &str| format!("shafts.{key}.{n}");
    let Some(list) = &s.sections else {
        let (Some(od), Some(id)) = (s.outer_diameter_mm, s.inner_diameter_mm) else {
            let missing = if s.outer_diameter_mm.is_none() {
                "outer_diameter_mm"
            } else {
                "inner_diameter_mm"
            };
            return Err(ConfigError::invalid(
                k(missing),
                "missing",
                "a shaft needs outer_diameter_mm and inner_diameter_mm (uniform) or sections (stepped)",
            ));
        };
        positive(&k("outer_diameter_mm"), od)?;
        non_negative(&k("inner_diameter_mm"), id)?;
        if id >= od {
            return Err(ConfigError::invalid(
                k("inner_diameter_mm"),
                id,
                format!("must be < outer_diameter_mm ({od})"),
            ));
        }
        return Ok(());
    };
    for (name, v) in [
        ("outer_diameter_mm", s.outer_diameter_mm),
        ("inner_diameter_mm", s.inner_diameter_mm),
    ] {
        if let Some(v) = v {
            return Err(ConfigError::invalid(
                k(name),
                v,
                format!("give either shafts.{key}.{name} (uniform shaft) or shafts.{key}.sections (stepped), not both"),
            ));
        }
    }
    if list.is_empty() {
        return Err(ConfigError::invalid(k("sections"), "[]", "needs at least one section"));
    }
    // Boundaries match to 1 nm (values from another tool's mm arithmetic).
    let tol = 1e-6;
    for (i, sec) in list.iter().enumerate() {
        let ks = |n: &str| k(&format!("sections[{i}].{n}"));
        finite(&ks("from_mm"), sec.from_mm)?;
        finite(&ks("to_mm"), sec.to_mm)?;
        let expected_from = if i == 0 { 0.0 } else { list[i - 1].to_mm };
        if (sec.from_mm - expected_from).abs() > tol {
            let rule = if i == 0 {
                "the first section must start at the coupling end (0 mm)".to_string()
            } else {
                format!(
                    "must equal shafts.{key}.sections[{}].to_mm ({expected_from}): sections are ordered and contiguous (no gap, no overlap)",
                    i - 1
                )
            };
            return Err(ConfigError::invalid(ks("from_mm"), sec.from_mm, rule));
        }
        if sec.to_mm <= sec.from_mm {
            return Err(ConfigError::invalid(
                ks("to_mm"),
                sec.to_mm,
                format!("must be > from_mm ({})", sec.from_mm),
            ));
        }
        positive(&ks("outer_diameter_mm"), sec.outer_diameter_mm)?;
        non_negative(&ks("inner_diameter_mm"), sec.inner_diameter_mm)?;
        if sec.inner_diameter_mm >= sec.outer_diameter_mm {
            return Err(ConfigError::invalid(
                ks("inner_diameter_mm"),
                sec.inner_diameter_mm,
                format!("must be < outer_diameter_mm ({})", sec.outer_diameter_mm),
            ));
        }
    }
    let last = list.len() - 1;
    if (list[last].to_mm - s.length_mm).abs() > tol {
        return Err(ConfigError::invalid(
            k(&format!("sections[{last}].to_mm")),
            list[last].to_mm,
            format!("the last section must end at the shaft's length_mm ({})", s.length_mm),
        ));
    }
    Ok(())
}

/// A 2×2 lateral matrix: finite, diagonal ≥ 0 (> 0 where `diag_positive`).
fn matrix(key: &str, m: &[[f64; 2]; 2], diag_positive: bool) -> R {
    for (i, row) in m.iter().enumerate() {
        for (j, v) in row.iter().enumerate() {
            let kk = format!("{key}[{i}][{j}]");
            finite(&kk, *v)?;
            if i == j {
                if diag_positive {
                    positive(&kk, *v)?;
                } else {
                    non_negative(&kk, *v)?;
                }
            }
        }
    }
    Ok(())
}

/// A linear support (main: lateral stiffness > 0 on both axes, else the shaft has no
/// static equilibrium; extra: ≥ 0).
fn linear_support(key: &str, l: &LinearSupport, main: bool) -> R {
    matrix(&format!("{key}.stiffness_n_per_m"), &l.stiffness_n_per_m, main)?;
    matrix(&format!("{key}.damping_n_s_per_m"), &l.damping_n_s_per_m, false)?;
    non_negative(&format!("{key}.axial_stiffness_n_per_m"), l.axial_stiffness_n_per_m)?;
    non_negative(
        &format!("{key}.tilting_stiffness_n_m_per_rad"),
        l.tilting_stiffness_n_m_per_rad,
    )
}

/// Supports, extra supports and lumped masses of one shaft.
fn supports(key: &str, s: &ShaftConfig, journal: Option<&JournalBearingConfig>) -> R {
    let k = |n: &str| format!("shafts.{key}.{n}");
    for (i, sup) in s.supports.iter().enumerate() {
        match sup {
            Support::Journal => {
                if journal.is_none() {
                    return Err(ConfigError::invalid(
                        format!("bearings.{key}"),
                        "missing",
                        format!("required: shafts.{key}.supports[{i}] is a journal bearing"),
                    ));
                }
            }
            Support::Linear(l) => linear_support(&k(&format!("supports[{i}]")), l, true)?,
        }
    }
    for (i, e) in s.extra_supports.iter().enumerate() {
        let ke = k(&format!("extra_supports[{i}]"));
        within(&format!("{ke}.position_mm"), e.position_mm, 0.0, s.length_mm, false)?;
        linear_support(&ke, &e.linear(), false)?;
    }
    for (i, m) in s.lumped_masses.iter().enumerate() {
        let km = k(&format!("lumped_masses[{i}]"));
        within(&format!("{km}.position_mm"), m.position_mm, 0.0, s.length_mm, false)?;
        non_negative(&format!("{km}.mass_kg"), m.mass_kg)?;
        non_negative(&format!("{km}.polar_inertia_kg_m2"), m.polar_inertia_kg_m2)?;
        non_negative(&format!("{km}.diametral_inertia_kg_m2"), m.diametral_inertia_kg_m2)?;
    }
    Ok(())
}

fn shaft(key: &str, s: &ShaftConfig) -> R {
    let k = |n: &str| format!("shafts.{key}.{n}");
    positive(&k("length_mm"), s.length_mm)?;
    cross_sections(key, s)?;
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

/// A journal bearing's data; its diameter within 25% of the outer diameter of the
/// shaft section at each journal position `at_mm` (a different diameter beyond that is
/// a wrong unit or a wrong shaft; within it a warning for stepped shafts, see
/// [`super::plausibility`]).
fn bearing(key: &str, b: &JournalBearingConfig, shaft: &ShaftConfig, at_mm: &[f64]) -> R {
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
    film_model(key, b)?;
    // A clearance ratio c/R beyond 1/100 is not a journal bearing any more.
    let ratio = b.radial_clearance_um * 1e-3 / (0.5 * b.diameter_mm);
    if ratio > 0.01 {
        return Err(ConfigError::invalid(
            k("radial_clearance_um"),
            b.radial_clearance_um,
            format!("clearance ratio c/R = {ratio:.4} must be ≤ 0.01"),
        ));
    }
    for &x in at_mm {
        let od = shaft.section_at(x).outer_diameter_mm;
        if (b.diameter_mm - od).abs() > 0.25 * od {
            return Err(ConfigError::invalid(
                k("diameter_mm"),
                b.diameter_mm,
                format!("journal diameter must be within 25% of the shaft's outer diameter at the bearing ({od} mm at {x} mm)"),
            ));
        }
    }
    Ok(())
}

/// The film model and its grid: a grid only with `jfo_2d`, within
/// [8, 720] × [3, 201] nodes.
fn film_model(key: &str, b: &JournalBearingConfig) -> R {
    use super::bearings::{FilmModel, MAX_FILM_GRID};
    let Some(g) = b.film_grid else { return Ok(()) };
    let k = |n: &str| format!("bearings.{key}.film_grid.{n}");
    if b.model != FilmModel::Jfo2d {
        return Err(ConfigError::invalid(
            format!("bearings.{key}.film_grid"),
            format!("{} × {}", g.circumferential, g.axial),
            format!(
                "only the jfo_2d film has a grid (bearings.{key}.model is {}, whose grid is fixed at 72 nodes)",
                b.model.key()
            ),
        ));
    }
    let check = |name: &str, v: usize, lo: usize, hi: usize| {
        if (lo..=hi).contains(&v) {
            Ok(())
        } else {
            Err(ConfigError::invalid(k(name), v, format!("must lie in [{lo}, {hi}]")))
        }
    };
    check("circumferential", g.circumferential, 8, MAX_FILM_GRID.circumferential)?;
    check("axial", g.axial, 3, MAX_FILM_GRID.axial)
}

impl RigConfig {
    /// Checks every value against its physical rule; the first broken rule is returned.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.validate_gears()?;
        self.validate_material()?;
        self.validate_shafts()?;
        self.validate_lubricant()?;
        self.validate_operating()?;
        self.validate_simulation()?;
        super::plausibility::check_physical(self)
    }

    /// The `gears` section: module, angles, centre distance, each gear, misalignment, slices, the pair's geometric feasibility and the gauges.
    fn validate_gears(&self) -> R {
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
        Ok(())
    }

    /// The `material` section.
    fn validate_material(&self) -> R {
        let m = &self.material;
        positive("material.young_modulus_mpa", m.young_modulus_mpa)?;
        within("material.poisson_ratio", m.poisson_ratio, 0.0, 0.5, true)?;
        positive("material.density_kg_m3", m.density_kg_m3)?;
        Ok(())
    }

    /// The `shafts` section: spacing, elements, supports, bearing positions, and each journal bearing at them.
    fn validate_shafts(&self) -> R {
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
        for (i, (key, sh)) in [("pinion", &s.pinion), ("gear", &s.gear)].into_iter().enumerate() {
            supports(key, sh, self.bearings.of(i))?;
        }
        // Main supports: the journal length apart; a pair of linear supports needs only
        // distinct positions.
        let bearing_lengths: [f64; 2] = std::array::from_fn(|i| {
            if [&s.pinion, &s.gear][i].has_journal() {
                self.bearings.of(i).map_or(0.0, |b| b.length_mm)
            } else {
                0.0
            }
        });
        for (i, (key, sh)) in [("pinion", &s.pinion), ("gear", &s.gear)].into_iter().enumerate() {
            shaft(key, sh)?;
            if let Some(p) = sh.bearing_positions_mm {
                // Explicit positions: on the shaft, increasing, the bearings apart.
                let k = format!("shafts.{key}.bearing_positions_mm");
                for (j, x) in p.iter().enumerate() {
                    within(&format!("{k}[{j}]"), *x, 0.0, sh.length_mm, false)?;
                }
                if p[1] - p[0] < bearing_lengths[i] || p[1] <= p[0] {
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
        for (i, (key, sh)) in [("pinion", &s.pinion), ("gear", &s.gear)].into_iter().enumerate() {
            if let Some(b) = self.bearings.of(i) {
                let pos = sh.bearing_positions(s.bearing_spacing_mm);
                let at: Vec<f64> = (0..2)
                    .filter(|&j| matches!(sh.supports[j], Support::Journal))
                    .map(|j| pos[j])
                    .collect();
                bearing(key, b, sh, &at)?;
            }
        }
        Ok(())
    }

    /// The `lubricant` section.
    fn validate_lubricant(&self) -> R {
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
        Ok(())
    }

    /// The `operating` section: torque, speed, unbalances.
    fn validate_operating(&self) -> R {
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
        Ok(())
    }

    /// The `simulation` section: periods, steps, Newton iterations, damping.
    fn validate_simulation(&self) -> R {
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
        Ok(())
    }

    /// Values inside their physical range but outside the typical one, and settings
    /// that make outputs null (see [`super::plausibility`]).
    pub fn plausibility_warnings(&self) -> Vec<String> {
        super::plausibility::warnings(self)
    }
}
