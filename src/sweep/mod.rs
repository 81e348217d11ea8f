//! Sweeps: a JSON spec of axes over any numeric config key, expanded into cases,
//! run in batches with results streamed (one JSON line per case, fsynced per batch)
//! so that a killed sweep resumes, sharded for cluster schedulers, merged, exported
//! to CSV and Parquet and drawn as design-space maps.
//!
//! - [`spec`]: the spec and its checks ([`Sweep`]);
//! - [`cases`]: expansion, case ids, `path = value` onto a config;
//! - [`runner`]: the result directory (manifest, `results.jsonl`), batches, resume;
//! - [`shard`]: `--shard i/n`, Slurm array variables, merging shard directories;
//! - [`records`]: streaming reads of `results.jsonl`, each line checked against the spec;
//! - [`faults`]: injected faults for the fault tests (a panicking case, a lost device);
//! - [`export`]: CSV from the JSON lines;
//! - [`parquet`]: Parquet from the JSON lines (case inputs, flattened outputs, list columns);
//! - [`maps`]: heat maps over two axes and line plots over one;
//! - [`progress`]: progress bar on a terminal, plain lines otherwise;
//! - [`summary`]: counts of ok/failed cases, null outputs and warnings (manifest, final line).

mod backend_choice;
pub mod cases;
mod error;
pub mod export;
pub mod faults;
pub mod json_path;
pub mod maps;
pub mod merge;
pub mod parquet;
pub mod progress;
pub mod records;
pub mod result_dir;
pub mod runner;
pub mod shard;
pub mod spec;
pub mod summary;

pub use backend_choice::{
    make_backend_explained, make_backend_for_rig, make_backend_for_rig_logged, make_backend_logged,
};
pub use cases::Case;
pub use error::{SpecKind, SweepError};
pub use runner::{make_backend, BackendChoice, Manifest, RunSummary, SweepRunner};
pub use shard::Shard;
pub use spec::{Sweep, SweepSpec};
