//! Serde types of the journal bearings.

use serde::{Deserialize, Serialize};

/// The journal bearings: two identical ones per shaft, at ±bearing spacing from the gear
/// unless a shaft places them itself (`shafts.*.bearing_positions_mm`). A shaft's entry
/// is required when one of its supports is a journal bearing, else it may be left out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(deny_unknown_fields)]
pub struct BearingsConfig {
    /// Bearings 1 and 2, on the pinion shaft.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pinion: Option<JournalBearingConfig>,
    /// Bearings 3 and 4, on the gear shaft.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gear: Option<JournalBearingConfig>,
}

impl BearingsConfig {
    /// The journal data of shaft `i` (0 pinion, 1 gear), if given.
    pub fn of(&self, i: usize) -> Option<&JournalBearingConfig> {
        if i == 0 {
            self.pinion.as_ref()
        } else {
            self.gear.as_ref()
        }
    }

    /// The journal data of shaft `i` (0 pinion, 1 gear); validation guarantees it for a
    /// shaft with a journal bearing.
    pub fn journal(&self, i: usize) -> &JournalBearingConfig {
        self.of(i)
            .expect("validated config: a shaft with journal bearings has bearings.<shaft>")
    }

    /// Whether a journal bearing of either shaft uses the `jfo_2d` film.
    pub fn any_jfo_2d(&self) -> bool {
        [&self.pinion, &self.gear]
            .into_iter()
            .flatten()
            .any(|b| b.model == FilmModel::Jfo2d)
    }
}

impl JournalBearingConfig {
    /// The grid of the `jfo_2d` film: the given one, else [`DEFAULT_FILM_GRID`].
    pub fn film_grid_or_default(&self) -> FilmGrid {
        self.film_grid.unwrap_or(DEFAULT_FILM_GRID)
    }
}

/// A plain journal bearing with one axial oil groove.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct JournalBearingConfig {
    /// Bore diameter D (mm).
    pub diameter_mm: f64,
    /// Length L (mm).
    pub length_mm: f64,
    /// Radial clearance c (µm).
    pub radial_clearance_um: f64,
    /// Angular width of the axial oil groove (degrees).
    #[serde(default = "default_groove_width")]
    pub groove_width_deg: f64,
    /// Oil supply pressure in the groove, above ambient (bar).
    #[serde(default = "default_supply_pressure")]
    pub supply_pressure_bar: f64,
    /// Share of the friction power carried away by the oil (global thermal model).
    #[serde(default = "default_heat_to_oil")]
    pub heat_to_oil_fraction: f64,
    /// Smallest static minimum film thickness h_min = c(1 − ε) accepted (µm); below it
    /// the case fails ("film too thin"). Default: full-film lubrication, Λ = 3 on the
    /// combined roughness of a ground journal and a bored bush (3.36 µm,
    /// `bearing::film_limit`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_film_thickness_um: Option<f64>,
    /// Film model: `rhode_li` (default: the paper's finite-length Rhode–Li solution with
    /// Reynolds' cavitation condition) or `jfo_2d` (the 2-D mass-conserving film with the
    /// Jakobsson–Floberg–Olsson conditions, docs/bearing-2d.md; the CPU backend only).
    #[serde(default, skip_serializing_if = "FilmModel::is_default")]
    pub model: FilmModel,
    /// Grid of the `jfo_2d` film (circumferential × axial nodes, 72 × 21 by default);
    /// refused with the `rhode_li` model, whose grid is fixed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub film_grid: Option<FilmGrid>,
}

/// The film model of a journal bearing (`bearings.<shaft>.model`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum FilmModel {
    /// The paper's model: Rhode–Li finite-length solution (parabolic axial profile),
    /// Reynolds' cavitation condition, 72 circumferential nodes.
    #[default]
    RhodeLi,
    /// The 2-D mass-conserving film (θ × z finite volumes, JFO cavitation conditions,
    /// quasi-static squeeze from the journal velocity).
    #[serde(rename = "jfo_2d")]
    Jfo2d,
}

impl FilmModel {
    /// Whether this is the default (`rhode_li`), which the config does not write out.
    pub fn is_default(&self) -> bool {
        *self == FilmModel::RhodeLi
    }

    /// The name in the config (`rhode_li`, `jfo_2d`).
    pub fn key(&self) -> &'static str {
        match self {
            FilmModel::RhodeLi => "rhode_li",
            FilmModel::Jfo2d => "jfo_2d",
        }
    }
}

/// Nodes of the `jfo_2d` film grid.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct FilmGrid {
    /// Circumferential nodes (the groove included), in [8, 720].
    pub circumferential: usize,
    /// Axial nodes including both edges, in [3, 201].
    pub axial: usize,
}

/// The default `jfo_2d` grid: 72 × 21 nodes (within 1 % of the twice- and four-times
/// refined grids' load for ε ≤ 0.9 at L/D = 1, tests/film2d.rs).
pub const DEFAULT_FILM_GRID: FilmGrid = FilmGrid {
    circumferential: 72,
    axial: 21,
};

/// Largest circumferential × axial nodes a config may ask of the `jfo_2d` film: one
/// banded solve costs ≈ N·M³ multiply-adds, so 720 × 201 is ≈ 6·10⁹ per partition.
pub const MAX_FILM_GRID: FilmGrid = FilmGrid {
    circumferential: 720,
    axial: 201,
};

fn default_groove_width() -> f64 {
    30.0
}
fn default_supply_pressure() -> f64 {
    1.0
}
fn default_heat_to_oil() -> f64 {
    0.8
}
