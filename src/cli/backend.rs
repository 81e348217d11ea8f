//! `--backend cpu|gpu|auto` and `--adapter NAME`, shared by `run`, `speed-sweep`
//! and `bench`.

use anyhow::{bail, Context, Result};
use gearsweep::backend::{build_backend_explained, Backend, BackendChoice};

/// Backend selection arguments.
#[derive(Debug, Clone, clap::Args)]
pub struct BackendArgs {
    /// Backend: cpu (f64, all cores), gpu (wgpu; any adapter, software included) or
    /// auto (gpu when a hardware adapter exists, else cpu).
    #[arg(long, default_value = "cpu")]
    pub backend: String,
    /// GPU adapter whose name contains NAME (case-insensitive); env GEARSWEEP_ADAPTER.
    #[arg(long)]
    pub adapter: Option<String>,
    /// Longest wait for one GPU submission (s, default 120, at most 86400): a hung
    /// or lost device fails the batch with "did not finish" and the CPU takes over;
    /// env GEARSWEEP_DEVICE_TIMEOUT_S.
    #[arg(long)]
    pub device_timeout_s: Option<f64>,
}

/// Checks `--device-timeout-s` (a number of seconds in (0, 86400]) and passes it to
/// the GPU contexts the run opens (env `GEARSWEEP_DEVICE_TIMEOUT_S`, read at their
/// creation); set before any thread starts work.
pub fn apply_device_timeout(seconds: Option<f64>) -> Result<()> {
    if let Some(s) = seconds {
        gearsweep::gpu::parse_device_timeout("--device-timeout-s", &s.to_string())?;
        std::env::set_var(gearsweep::gpu::TIMEOUT_ENV, s.to_string());
    }
    Ok(())
}

impl BackendArgs {
    /// Builds the backend through the library's one factory
    /// ([`gearsweep::backend::build_backend_explained`]); prints the choice (and the
    /// adapter; for `auto` why) on stderr. Returns the backend and the factory's
    /// sentence saying which it chose and why.
    ///
    /// A rig with a `jfo_2d` bearing runs on the CPU (`auto` says so; `gpu` is refused,
    /// naming the key).
    pub fn build_for_rig(&self, cfg: &gearsweep::config::RigConfig) -> Result<(Box<dyn Backend>, String)> {
        apply_device_timeout(self.device_timeout_s)?;
        let asked: BackendChoice = match self.backend.as_str() {
            "cpu" => BackendChoice::Cpu,
            "gpu" => BackendChoice::Gpu,
            "auto" => BackendChoice::Auto,
            other => bail!("--backend {other}: expected cpu, gpu or auto"),
        };
        let (choice, film_why) = asked
            .for_rig(cfg)
            .map_err(|reason| anyhow::anyhow!("--backend {}: {reason}", self.backend))?;
        let (b, why) = build_backend_explained(choice, self.adapter.clone())
            .with_context(|| format!("--backend {}", self.backend))?;
        let why = film_why.unwrap_or(why);
        if asked == BackendChoice::Auto {
            eprintln!("backend {why}");
        }
        eprintln!("backend: {}", b.name());
        Ok((b, why))
    }
}
