//! Hydrodynamic plain journal bearings: film, Rhode–Li finite-length Reynolds solver
//! with Reynolds cavitation conditions and an axial oil groove, lubricant laws, global
//! thermal model, static equilibrium and linearised coefficients.
//!
//! Data flow: a [`Bearing`] (geometry, groove, supply pressure) owns nothing mutable;
//! a [`ReynoldsSolver`] owns the fixed grid and the warm-start field of one bearing and
//! answers [`ReynoldsSolver::force`] for a journal position/velocity (what the dynamics
//! calls at every Newton iteration); [`static_equilibrium`], [`linear_coefficients`]
//! and [`thermal_equilibrium`] are built on it.
//!
//! Conventions: global frame with z along the shaft, x along the line of centres,
//! y perpendicular (gravity −y); angles from +x towards +y; positions in m, velocities
//! in m/s, forces in N on the journal, speeds signed in rad/s (+ = counter-clockwise
//! seen from +z).

mod coefficients;
mod equilibrium;
mod error;
pub mod film;
pub mod film2d;
mod film_force;
pub mod film_limit;
mod lubricant;
pub mod report;
pub mod reynolds;
mod thermal;

pub use coefficients::{linear_coefficients, DynamicCoefficients};
pub use equilibrium::{
    at_eccentricity, attitude_angle, sommerfeld_number, static_equilibrium, Equilibrium, EquilibriumOptions,
};
pub use error::BearingError;
pub use film2d::{FilmSolution, Journal, MassConservingFilm, Squeeze, DEFAULT_FILM_GRID};
pub use film_force::FilmForce;
pub use lubricant::{Lubricant, OIL_EXPANSION_PER_K};
pub use reynolds::{BearingSolution, ForceTangent, Method, ReynoldsSolver, DEFAULT_NODES};
pub use thermal::{heat_balance, thermal_equilibrium, thermal_loop, HeatBalance, ThermalEquilibrium, ThermalOptions};

use crate::config::{ConfigError, FilmGrid, FilmModel, JournalBearingConfig, DEFAULT_FILM_GRID as DEFAULT_GRID};

/// Geometry and feeding of one plain journal bearing with a single axial groove.
#[derive(Debug, Clone, PartialEq)]
pub struct Bearing {
    /// Name used in errors and outputs (e.g. "bearing 1 (pinion)").
    pub name: String,
    /// Journal radius R = D/2 (m).
    pub radius: f64,
    /// Length L (m).
    pub length: f64,
    /// Radial clearance c (m).
    pub clearance: f64,
    /// Bearing angle of the groove centre (rad, from +x towards +y); put it opposite
    /// the load direction (load angle + π).
    pub groove_angle: f64,
    /// Angular width of the groove (rad); 0 gives a single feeding line (one node).
    pub groove_width: f64,
    /// Supply pressure in the groove above ambient (Pa).
    pub supply_pressure: f64,
    /// Film model that the dynamics and the static start solve (`rhode_li` unless the
    /// config says otherwise).
    pub model: FilmModel,
    /// Grid of the `jfo_2d` film (unused by `rhode_li`).
    pub film_grid: FilmGrid,
}

impl Bearing {
    /// Builds a bearing; sizes in SI units (m, rad, Pa). Zero, negative or non-finite
    /// sizes, a groove wider than 180° or a negative supply pressure are config errors
    /// (keys named as in the rig config, with their config units).
    pub fn new(
        name: impl Into<String>,
        diameter: f64,
        length: f64,
        clearance: f64,
        groove_angle: f64,
        groove_width: f64,
        supply_pressure: f64,
    ) -> Result<Self, BearingError> {
        let name = name.into();
        let pos = |k: &str, v: f64, shown: f64| -> Result<(), BearingError> {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ConfigError::invalid(k, shown, format!("must be > 0 (bearing `{name}`)")).into())
            }
        };
        pos("diameter_mm", diameter, diameter * 1e3)?;
        pos("length_mm", length, length * 1e3)?;
        pos("radial_clearance_um", clearance, clearance * 1e6)?;
        if !(groove_width.is_finite() && (0.0..=std::f64::consts::PI).contains(&groove_width)) {
            return Err(ConfigError::invalid(
                "groove_width_deg",
                groove_width.to_degrees(),
                format!("must lie in [0, 180] (bearing `{name}`)"),
            )
            .into());
        }
        if !(supply_pressure.is_finite() && supply_pressure >= 0.0) {
            return Err(ConfigError::invalid(
                "supply_pressure_bar",
                supply_pressure * 1e-5,
                format!("must be ≥ 0 (bearing `{name}`)"),
            )
            .into());
        }
        if !groove_angle.is_finite() {
            return Err(ConfigError::invalid(
                "groove angle (deg)",
                groove_angle,
                format!("must be finite (bearing `{name}`)"),
            )
            .into());
        }
        if clearance / (0.5 * diameter) > 0.01 {
            return Err(ConfigError::invalid(
                "radial_clearance_um",
                clearance * 1e6,
                format!(
                    "with diameter_mm = {} the clearance ratio c/R = {:.4} must be ≤ 0.01 (bearing `{name}`)",
                    diameter * 1e3,
                    clearance / (0.5 * diameter)
                ),
            )
            .into());
        }
        Ok(Bearing {
            name,
            radius: 0.5 * diameter,
            length,
            clearance,
            groove_angle,
            groove_width,
            supply_pressure,
            model: FilmModel::RhodeLi,
            film_grid: DEFAULT_GRID,
        })
    }

    /// From a rig config entry, with the groove centred at `groove_angle` (rad).
    pub fn from_config(
        name: impl Into<String>,
        c: &JournalBearingConfig,
        groove_angle: f64,
    ) -> Result<Self, BearingError> {
        let b = Bearing::new(
            name,
            c.diameter_mm * 1e-3,
            c.length_mm * 1e-3,
            c.radial_clearance_um * 1e-6,
            groove_angle,
            c.groove_width_deg.to_radians(),
            c.supply_pressure_bar * 1e5,
        )?;
        Ok(b.with_model(c.model, c.film_grid_or_default()))
    }

    /// The same bearing solved by the film `model` on `grid` (the grid is used by
    /// `jfo_2d` only).
    pub fn with_model(mut self, model: FilmModel, grid: FilmGrid) -> Self {
        self.model = model;
        self.film_grid = grid;
        self
    }

    /// A solver of this bearing's film model, cold: the Rhode–Li solver on
    /// [`DEFAULT_NODES`] nodes (active set), or the 2-D mass-conserving film on its grid.
    pub fn film_solver(&self) -> Result<Box<dyn FilmForce + Send>, BearingError> {
        Ok(match self.model {
            FilmModel::RhodeLi => Box::new(ReynoldsSolver::new(self.clone(), DEFAULT_NODES, Method::ActiveSet)?),
            FilmModel::Jfo2d => Box::new(MassConservingFilm::new(
                self.clone(),
                self.film_grid.circumferential,
                self.film_grid.axial,
            )?),
        })
    }

    /// Length-to-diameter ratio L/D.
    pub fn length_to_diameter(&self) -> f64 {
        self.length / (2.0 * self.radius)
    }

    /// Warnings about the model's validity: L/D > 1, where the Rhode–Li parabolic
    /// axial profile degrades (its long-bearing limit is 5/6 of the true load).
    pub fn warnings(&self) -> Vec<String> {
        let mut w = Vec::new();
        let ld = self.length_to_diameter();
        if ld > 1.0 {
            w.push(format!(
                "bearing `{}`: L/D = {ld:.3} > 1: the Rhode–Li (parabolic axial pressure) approximation degrades \
                 (load under-predicted, tending to 5/6 of the long-bearing value)",
                self.name
            ));
        }
        w
    }
}
