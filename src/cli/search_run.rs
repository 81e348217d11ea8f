//! The arguments that `gearsweep optimize` and `gearsweep calibrate` share: both run a
//! search into a resumable result folder on a backend, with progress and figures.

use anyhow::Result;
use gearsweep::sweep::progress::ProgressMode;
use gearsweep::sweep::BackendChoice;
use std::path::PathBuf;
use std::time::Duration;

/// Result folder, resume, backend, progress and figures of a search run. The command
/// that flattens it sets the help of `--out` and `--resume` to its own words (its
/// default folder, what it continues) with `mut_arg`.
#[derive(Debug, clap::Args)]
pub struct SearchRunArgs {
    /// Result folder (default gearsweep-out/COMMAND/NAME).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Continue the search in --out (candidates already in candidates.jsonl are not rerun).
    #[arg(long)]
    pub resume: bool,
    /// Backend of the dynamic runs: cpu, gpu or auto.
    #[arg(long, default_value = "auto")]
    pub backend: String,
    /// Longest wait for one GPU submission (s, default 120, at most 86400): a hung
    /// or lost device fails the batch and the CPU takes over.
    #[arg(long)]
    pub device_timeout_s: Option<f64>,
    /// No progress output.
    #[arg(long)]
    pub quiet: bool,
    /// Seconds between plain progress lines when stderr is not a terminal.
    #[arg(long, default_value_t = 10.0)]
    pub progress_interval_s: f64,
    /// No figures.
    #[arg(long)]
    pub no_plots: bool,
}

impl SearchRunArgs {
    /// The backend named by `--backend` (and `--device-timeout-s` checked and applied).
    pub fn backend_choice(&self) -> Result<BackendChoice> {
        super::backend::apply_device_timeout(self.device_timeout_s)?;
        Ok(self.backend.parse()?)
    }

    /// Progress: nothing with `--quiet`, else a bar on a terminal or a plain line every
    /// `--progress-interval-s` seconds.
    pub fn progress_mode(&self) -> ProgressMode {
        if self.quiet {
            ProgressMode::Quiet
        } else {
            ProgressMode::Auto {
                interval: Duration::from_secs_f64(self.progress_interval_s.max(0.0)),
            }
        }
    }
}
