//! The one place that maps a backend choice (`--backend cpu|gpu|auto`, an adapter
//! name) to an implementation; the CLI, the sweep runner, the calibration and the
//! Python package all build their backend here.

use super::{Backend, CpuBackend, GpuBackend};
use crate::gpu::{AdapterChoice, GpuError};
use crate::kernels::film2d::{MAX_FILM_NODES, MAX_FILM_THETA};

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
    /// This choice for a rig whose bearings may need the CPU backend: the film kernel
    /// holds at most [`MAX_FILM_THETA`] circumferential and [`MAX_FILM_NODES`] nodes
    /// in all, so a rig with a `jfo_2d` bearing on a finer `film_grid` runs on the CPU
    /// (whose f64 film takes any grid the config accepts). `Auto` then becomes `Cpu`,
    /// with the sentence that says why (`Some`); `Gpu` is refused with the reason
    /// (`Err`); otherwise the choice is kept (`None`).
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
/// film on a grid beyond the film kernel's workgroup memory.
pub fn cpu_only_reason(cfg: &crate::config::RigConfig) -> Option<String> {
    use crate::config::FilmModel;
    let shafts = [
        ("pinion", &cfg.bearings.pinion, cfg.shafts.pinion.has_journal()),
        ("gear", &cfg.bearings.gear, cfg.shafts.gear.has_journal()),
    ];
    let beyond: Vec<String> = shafts
        .iter()
        .filter_map(|(k, b, journal)| {
            let b = b.as_ref().filter(|b| *journal && b.model == FilmModel::Jfo2d)?;
            let g = b.film_grid_or_default();
            let (n, m) = (g.circumferential, g.axial);
            (n > MAX_FILM_THETA || n * m > MAX_FILM_NODES).then(|| format!("bearings.{k}.film_grid = {n} × {m}"))
        })
        .collect();
    (!beyond.is_empty()).then(|| {
        format!(
            "{}: beyond the film kernel's {MAX_FILM_THETA} circumferential and {MAX_FILM_NODES} nodes in all \
             (GPU and CPU twin); the CPU backend's f64 film solves it",
            beyond.join(" and ")
        )
    })
}
