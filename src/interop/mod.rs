//! Exchange with other gearbox tools: REXS (`.rexsj` JSON, `.rexs` XML) models in
//! and out. See `docs/rexs.md`.

pub mod rexs;

use crate::config::{ConfigError, RigConfig};
use std::path::Path;

/// Why a config file could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ReadConfigError {
    /// A JSON config that cannot be read, parsed or validated.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// A REXS model that cannot be imported.
    #[error("cannot import {path}")]
    Rexs {
        /// The file.
        path: String,
        /// Why.
        #[source]
        source: Box<rexs::RexsError>,
    },
}

/// Reads a rig config file: JSON, or a REXS model (`.rexsj`/`.rexs`) imported strictly
/// (unsupported components refuse the file). Returns the validated config and the
/// import's notes (empty for JSON).
pub fn read_config(path: &Path) -> Result<(RigConfig, Vec<String>), ReadConfigError> {
    if rexs::is_rexs_path(path) {
        let imp = rexs::read_file(path, &rexs::ImportOptions::default()).map_err(|source| ReadConfigError::Rexs {
            path: path.display().to_string(),
            source: Box::new(source),
        })?;
        Ok((imp.config, imp.notes))
    } else {
        Ok((crate::config::load(path)?, Vec::new()))
    }
}
