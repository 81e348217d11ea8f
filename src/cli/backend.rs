//! `--backend cpu|gpu|auto` and `--adapter NAME`, shared by `run`, `speed-sweep`
//! and `bench`.

use anyhow::{bail, Context, Result};
use gearsweep::backend::{build_backend, Backend, BackendChoice};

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
}

impl BackendArgs {
    /// Builds the backend through the library's one factory
    /// ([`gearsweep::backend::build_backend`]); prints the choice (and the adapter) on stderr.
    pub fn build(&self) -> Result<Box<dyn Backend>> {
        let choice: BackendChoice = match self.backend.as_str() {
            "cpu" => BackendChoice::Cpu,
            "gpu" => BackendChoice::Gpu,
            "auto" => BackendChoice::Auto,
            other => bail!("--backend {other}: expected cpu, gpu or auto"),
        };
        let b = build_backend(choice, self.adapter.clone()).with_context(|| format!("--backend {}", self.backend))?;
        if choice == BackendChoice::Auto && b.name().starts_with("cpu") {
            eprintln!("backend auto: no hardware GPU adapter, using cpu");
        }
        eprintln!("backend: {}", b.name());
        Ok(b)
    }
}
