//! Rig configuration: serde types (every key carries its unit in its name),
//! loading with key paths in errors, physical validation, and the involute pair
//! geometry (ISO 21771) that the validation and the mesh physics share.
//!
//! A config describes one single-stage rig: the gear pair, the two shafts,
//! the four journal bearings, the lubricant, the operating point and the
//! simulation settings. `configs/paper-spur.json` and
//! `configs/paper-helical.json` are the paper's test rig.

mod bearings;
mod error;
mod gear_pair;
pub mod involute;
mod load;
pub mod plausibility;
mod shafts;
mod simulation;
mod types;
mod validate;

pub use bearings::*;
pub use error::ConfigError;
pub use gear_pair::*;
pub use load::{builtin, from_json_str, load, BuiltinRig};
pub use shafts::*;
pub use simulation::*;
pub use types::*;
