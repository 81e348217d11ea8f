//! Rig configuration: serde types (every key carries its unit in its name),
//! loading with key paths in errors, and physical validation.
//!
//! A config describes one single-stage rig: the gear pair, the two shafts,
//! the four journal bearings, the lubricant, the operating point and the
//! simulation settings. `configs/paper-spur.json` and
//! `configs/paper-helical.json` are the paper's test rig.

mod error;
mod load;
pub mod plausibility;
mod types;
mod validate;

pub use error::ConfigError;
pub use load::{builtin, from_json_str, load, BuiltinRig};
pub use types::*;
