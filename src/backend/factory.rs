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
    build_explained(choice, adapter).map(|(b, _)| b)
}

/// [`build`], with a sentence saying which backend it chose and why: for `Auto` the
/// adapter (name, type, backend) and whether it was named or the best hardware one,
/// or why not the GPU (no adapter, only software adapters); else that it was asked for.
pub fn build_explained(choice: BackendChoice, adapter: Option<String>) -> Result<(Box<dyn Backend>, String), GpuError> {
    let any = AdapterChoice {
        name: adapter,
        allow_software: true,
    };
    Ok(match choice {
        BackendChoice::Cpu => (Box::new(CpuBackend::new()), "cpu, as asked".into()),
        BackendChoice::Gpu => {
            let b: Box<dyn Backend> = Box::new(GpuBackend::new(&any)?);
            let why = format!("{}, as asked", b.name());
            (b, why)
        }
        BackendChoice::Auto => match any.resolved_name() {
            Some(n) => {
                let b: Box<dyn Backend> = Box::new(GpuBackend::new(&any)?);
                let why = format!("auto chose {}: the adapter named `{n}`", b.name());
                (b, why)
            }
            None => match crate::gpu::auto_probe() {
                Ok(hw) => {
                    let b: Box<dyn Backend> = Box::new(GpuBackend::new(&AdapterChoice {
                        allow_software: false,
                        ..any
                    })?);
                    (b, format!("auto chose gpu: hardware adapter {hw}"))
                }
                Err(why) => (Box::new(CpuBackend::new()), format!("auto chose cpu: {why}")),
            },
        },
    })
}
