//! What stops an optimisation: its spec, base config, backend and runs (the sweep
//! layer's errors, each spec error naming the optimisation spec), its result directory
//! and candidates log (the search layer's), and the writing of its report.

use std::path::Path;
use thiserror::Error;

/// Why an optimisation cannot be read, run, resumed or reported. The errors of the
/// layers below keep their own text (every input error names its key and value).
#[derive(Debug, Error)]
pub enum OptimizeError {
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
    /// A figure of the report could not be drawn.
    #[error("{dir}: figures: {message}")]
    Figure {
        /// The result directory.
        dir: String,
        /// What the plotting said.
        message: String,
    },
}

impl OptimizeError {
    /// The error of writing or reading file `path` of the result.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        OptimizeError::Dir(crate::result_dir::DirError::io(path, source))
    }
}
