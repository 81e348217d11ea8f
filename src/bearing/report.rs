//! One plain journal bearing on its own (`gearsweep bearing --json`): thermal and
//! static equilibrium under a load, or the inverse problem at a given eccentricity
//! ratio, with film, friction, flow and the linear K and C (the JSON keys are a contract).

use super::{
    at_eccentricity, linear_coefficients, static_equilibrium, thermal_equilibrium, thermal_loop, Bearing, BearingError,
    Equilibrium, EquilibriumOptions, Lubricant, Method, ReynoldsSolver, ThermalOptions, DEFAULT_NODES,
};
use crate::config::ConfigError;
use serde::Serialize;

/// The question asked of one bearing; units in the names. [`BearingQuery::new`] holds
/// the defaults of `gearsweep bearing`.
#[derive(Debug, Clone, PartialEq)]
pub struct BearingQuery {
    /// Bore diameter D (mm).
    pub diameter_mm: f64,
    /// Bearing length L (mm).
    pub length_mm: f64,
    /// Radial clearance c (µm).
    pub clearance_um: f64,
    /// Journal speed ω (rad/s, + counter-clockwise seen from +z).
    pub speed_rad_s: f64,
    /// Steady load on the journal (N); `None` with `eccentricity`.
    pub load_n: Option<f64>,
    /// Direction of the load (degrees from +x towards +y; −90 = down).
    pub load_angle_deg: f64,
    /// Inverse problem: the eccentricity ratio ε in (0, 1).
    pub eccentricity: Option<f64>,
    /// Constant viscosity (Pa·s): isoviscous, no thermal model.
    pub viscosity_pa_s: Option<f64>,
    /// Lubricant grade `iso-vg-32` … `iso-vg-320` (thermal model).
    pub lubricant: String,
    /// Oil supply temperature (°C).
    pub supply_temp_c: f64,
    /// Share of the friction power carried away by the oil (0…1).
    pub heat_to_oil: f64,
    /// Angular width of the axial groove (degrees), centred opposite the load.
    pub groove_width_deg: f64,
    /// Supply pressure in the groove above ambient (bar).
    pub supply_pressure_bar: f64,
    /// Circumferential grid nodes.
    pub nodes: usize,
}

impl BearingQuery {
    /// A bearing D × L with clearance c at speed ω and the defaults of `gearsweep bearing`
    /// (load down, ISO VG 100 at the paper's 318 K supply, 80 % of the heat to the oil,
    /// 30° groove at 1 bar); set `load_n` or `eccentricity`.
    pub fn new(diameter_mm: f64, length_mm: f64, clearance_um: f64, speed_rad_s: f64) -> Self {
        BearingQuery {
            diameter_mm,
            length_mm,
            clearance_um,
            speed_rad_s,
            load_n: None,
            load_angle_deg: -90.0,
            eccentricity: None,
            viscosity_pa_s: None,
            lubricant: "iso-vg-100".into(),
            supply_temp_c: 44.85,
            heat_to_oil: 0.8,
            groove_width_deg: 30.0,
            supply_pressure_bar: 1.0,
            nodes: DEFAULT_NODES,
        }
    }
}

/// The bearing's operating point and coefficients.
#[derive(Debug, Clone, Serialize)]
pub struct BearingReport {
    pub eccentricity_ratio: f64,
    pub attitude_angle_deg: f64,
    pub sommerfeld_number: f64,
    pub load_n: f64,
    pub min_film_thickness_um: f64,
    pub max_pressure_mpa: f64,
    pub friction_torque_n_m: f64,
    pub friction_power_w: f64,
    pub side_flow_l_per_min: f64,
    pub stiffness_n_per_m: [[f64; 2]; 2],
    pub damping_n_s_per_m: [[f64; 2]; 2],
    pub temperature_c: Option<f64>,
    pub viscosity_pa_s: f64,
    pub iterations: usize,
    /// Geometry outside the usual design range (also printed by the CLI).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub warnings: Vec<String>,
}

/// The lubricant of a grade name `iso-vg-N`.
pub fn lubricant_by_name(name: &str) -> Result<Lubricant, ConfigError> {
    name.strip_prefix("iso-vg-")
        .and_then(|g| g.parse::<u32>().ok())
        .and_then(Lubricant::iso_vg)
        .ok_or_else(|| ConfigError::invalid("lubricant", name, "use iso-vg-32, -46, -68, -100, -150, -220 or -320"))
}

/// Solves the bearing of `q`: thermal and static equilibrium under `load_n` (or the
/// load carried at `eccentricity`), then K (N/m) and C (N·s/m) about it.
pub fn solve_bearing(q: &BearingQuery) -> Result<BearingReport, BearingError> {
    let load_angle = q.load_angle_deg.to_radians();
    let bearing = Bearing::new(
        "bearing",
        q.diameter_mm * 1e-3,
        q.length_mm * 1e-3,
        q.clearance_um * 1e-6,
        load_angle + std::f64::consts::PI,
        q.groove_width_deg.to_radians(),
        q.supply_pressure_bar * 1e5,
    )?;
    let warnings = bearing.warnings();
    if !(0.0..=1.0).contains(&q.heat_to_oil) {
        return Err(ConfigError::invalid("heat_to_oil", q.heat_to_oil, "must lie in [0, 1]").into());
    }
    let load = match (q.load_n, q.eccentricity) {
        (Some(w), None) if w.is_finite() && w > 0.0 => [w * load_angle.cos(), w * load_angle.sin()],
        (Some(w), None) => return Err(ConfigError::invalid("load_n", w, "must be > 0").into()),
        (None, Some(_)) => [f64::NAN; 2],
        _ => {
            return Err(ConfigError::invalid(
                "load_n",
                format!("{:?}", q.load_n),
                "give exactly one of load_n and eccentricity",
            )
            .into())
        }
    };
    let mut solver = ReynoldsSolver::new(bearing, q.nodes, Method::ActiveSet)?;
    let omega = q.speed_rad_s;
    let eq_opts = EquilibriumOptions::default();
    let solve = |s: &mut ReynoldsSolver, mu: f64| -> Result<Equilibrium, BearingError> {
        match q.eccentricity {
            None => static_equilibrium(s, load, omega, mu, &eq_opts, None),
            Some(e) => at_eccentricity(s, e, load_angle, omega, mu),
        }
    };
    let (eq, mu, temp, iterations) = if let Some(mu) = q.viscosity_pa_s {
        let e = solve(&mut solver, mu)?;
        let it = e.newton_iterations;
        (e, mu, None, it)
    } else {
        let lub = lubricant_by_name(&q.lubricant)?;
        let topts = ThermalOptions::default();
        let t = match q.eccentricity {
            None => thermal_equilibrium(&mut solver, &lub, q.supply_temp_c, q.heat_to_oil, load, omega, &topts)?,
            Some(_) => thermal_loop(&mut solver, &lub, q.supply_temp_c, q.heat_to_oil, &topts, solve)?,
        };
        (t.equilibrium, t.viscosity_pa_s, Some(t.temperature_c), t.iterations)
    };
    let k = linear_coefficients(&mut solver, eq.position, omega, mu)?;
    let s = eq.solution;
    Ok(BearingReport {
        eccentricity_ratio: eq.eccentricity_ratio,
        attitude_angle_deg: eq.attitude_angle.to_degrees(),
        sommerfeld_number: eq.sommerfeld_number,
        load_n: eq.load[0].hypot(eq.load[1]),
        min_film_thickness_um: s.min_film_thickness * 1e6,
        max_pressure_mpa: s.max_pressure * 1e-6,
        friction_torque_n_m: s.friction_torque,
        friction_power_w: s.friction_power,
        side_flow_l_per_min: s.side_flow * 6e4,
        stiffness_n_per_m: k.stiffness,
        damping_n_s_per_m: k.damping,
        temperature_c: temp,
        viscosity_pa_s: mu,
        iterations,
        warnings,
    })
}
