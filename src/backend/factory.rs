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

impl BackendChoice {
    /// This choice for a rig whose bearings may need the CPU backend: the batch
    /// kernels (GPU, CPU twin) solve the `rhode_li` film only, so a rig with a
    /// `jfo_2d` bearing runs on the CPU. `Auto` then becomes `Cpu`, with the sentence
    /// that says why (`Some`); `Gpu` is refused with the reason (`Err`); otherwise the
    /// choice is kept (`None`).
    pub fn for_rig(self, cfg: &crate::config::RigConfig) -> Result<(BackendChoice, Option<String>), String> {
        let Some(reason) = cpu_only_reason(cfg) else {
            return Ok((self, None));
        };
        match self {
            BackendChoice::Cpu => Ok((self, None)),
            BackendChoice::Auto => Ok((BackendChoice::Cpu, Some(format!("auto chose cpu: {reason}")))),
            BackendChoice::Gpu => Err(reason),
        }
    }
}

/// Why `cfg` needs the CPU backend, if it does: a journal bearing on the `jfo_2d`
/// film, which the batch kernels do not solve.
pub fn cpu_only_reason(cfg: &crate::config::RigConfig) -> Option<String> {
    use crate::config::FilmModel;
    let shafts = [
        ("pinion", &cfg.bearings.pinion, cfg.shafts.pinion.has_journal()),
        ("gear", &cfg.bearings.gear, cfg.shafts.gear.has_journal()),
    ];
    let jfo: Vec<String> = shafts
        .iter()
        .filter(|(_, b, journal)| *journal && b.as_ref().is_some_and(|b| b.model == FilmModel::Jfo2d))
        .map(|(k, _, _)| format!("bearings.{k}.model"))
        .collect();
    (!jfo.is_empty()).then(|| {
        format!(
            "{} = jfo_2d: the 2-D mass-conserving film is solved by the CPU backend only (the batch kernels solve rhode_li)",
            jfo.join(" and ")
        )
    })
}
