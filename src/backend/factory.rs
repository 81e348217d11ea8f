//! The one place that maps a backend choice (`--backend cpu|gpu|auto`, an adapter
//! name) to an implementation; the CLI, the sweep runner, the calibration and the
//! Python package all build their backend here.

use super::{Backend, CpuBackend, GpuBackend};
use crate::gpu::{AdapterChoice, GpuError};

/// Which backend evaluates the nonlinear forces.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BackendChoice {
    /// The multi-core f64 CPU backend.
    Cpu,
    /// The GPU backend (fails when the build or the machine has none).
    Gpu,
    /// The GPU backend when there is one, else the CPU.
    Auto,
}

/// Builds the backend for `choice`. `adapter`: a GPU adapter name substring
/// (case-insensitive); `None` reads `GEARSWEEP_ADAPTER` (then `WGPU_ADAPTER_NAME`).
/// `Gpu` takes any adapter, software included; `Auto` a hardware adapter (or the
/// named one, software included) when there is one, else the CPU.
pub fn build(choice: BackendChoice, adapter: Option<String>) -> Result<Box<dyn Backend>, GpuError> {
    let any = AdapterChoice {
        name: adapter,
        allow_software: true,
    };
    Ok(match choice {
        BackendChoice::Cpu => Box::new(CpuBackend::new()),
        BackendChoice::Gpu => Box::new(GpuBackend::new(&any)?),
        BackendChoice::Auto => {
            let named = any.resolved_name().is_some();
            if named || crate::gpu::hardware_available() {
                Box::new(GpuBackend::new(&AdapterChoice {
                    allow_software: named,
                    ..any
                })?)
            } else {
                Box::new(CpuBackend::new())
            }
        }
    })
}
