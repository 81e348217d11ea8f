//! What stops a calibration: its spec, base config, backend and runs (the sweep
//! layer's errors, each spec error naming the calibration spec), its result directory
//! and candidates log (the search layer's), and the writing of its report.

use std::path::Path;
use thiserror::Error;

/// Why a calibration cannot be read, run, resumed or reported. The errors of the
/// layers below keep their own text (every input error names its key and value).
#[derive(Debug, Error)]
pub enum CalibrateError {
    /// The spec (read by the sweep layer's shared spec readers), its base config, the
    /// backend or a run of its cases.
    #[error(transparent)]
    Sweep(#[from] crate::sweep::SweepError),
    /// The result directory or the candidates log.
    #[error(transparent)]
    Search(#[from] crate::search::SearchError),
    /// A file of the result directory could not be written or read back.
    #[error(transparent)]
    Dir(#[from] crate::result_dir::DirError),
    /// The plan held no candidate, so there is no best one.
    #[error("{dir}: no candidate was evaluated")]
    NothingEvaluated {
        /// The result directory.
        dir: String,
    },
    /// A figure of the report could not be drawn.
    #[error("{dir}: figure: {message}")]
    Figure {
        /// The result directory.
        dir: String,
        /// What the plotting said.
        message: String,
    },
}

impl CalibrateError {
    /// The error of writing or reading file `path` of the result.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        CalibrateError::Dir(crate::result_dir::DirError::io(path, source))
    }
}
