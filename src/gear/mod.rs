//! The gear pair: ISO 21771 geometry, generated tooth profiles, the slice stiffness
//! (Weber–Banaschek cantilever, Sainsot foundation, Weber contact, the bodies' twist in
//! series), the thin-slice mesh element with tooth modifications and errors,
//! unilateral contact and root stresses.

pub mod analysis;
pub mod contact_set;
/// The pair's ISO 21771 geometry, computed in the config layer (its validation needs it).
pub use crate::config::involute as geometry;
pub mod iso6336;
pub mod mesh;
pub mod report;
pub mod root_stress;
pub mod stiffness;
pub mod terms;
pub mod tooth;

pub use analysis::{quasi_static_analysis, QuasiStaticAnalysis};
pub use contact_set::{slice_signature, ContactSet};
pub use geometry::{GearGeometry, GearPairGeometry};
pub use mesh::{averaged_stiffness_matrix, Mat12, MeshModel, Slice, Vec12};
pub use report::{geometry_report, profile_points_report, GeometryReport, PairProfilesReport};
pub use terms::{mesh_terms, MeshTerms};

use crate::config::ConfigError;
use thiserror::Error;

/// Default number of slices across the common face width (defined with the config's
/// default of `gears.mesh.slices`).
pub use crate::config::DEFAULT_SLICES;

/// Failures of the gear layer: a config the gear model cannot be built from, or the
/// mesh model failing at run time. [`crate::Error`] takes the config errors up as its
/// own `Config` variant (the same text, the same Python exception).
#[derive(Debug, Error)]
pub enum GearError {
    /// The config is invalid for the gear model (its geometry, slices, profiles…).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The contact set kept changing.
    #[error(
        "mesh contact did not stabilise after {iterations} iterations at roll position {position:.4} mesh periods"
    )]
    ContactNotStabilised {
        /// Iterations done.
        iterations: usize,
        /// Mesh position (mesh periods).
        position: f64,
    },
    /// No slice carries load although a torque is applied.
    #[error("no tooth in contact at roll position {position:.4} mesh periods under {torque_n_m} N·m")]
    NoContact {
        /// Mesh position (mesh periods).
        position: f64,
        /// Applied torque (N·m).
        torque_n_m: f64,
    },
}
