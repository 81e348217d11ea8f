//! Faults injected on purpose, for the fault tests (tests/faults.rs) that run the real
//! binary: set `GEARSWEEP_INJECT_FAULTS` to a comma-separated list of
//!
//! - `panic=CASE_ID`: the batch holding that case panics inside the guarded run
//!   (as a bug in the solver would), so the runner's panic path is exercised;
//! - `device-lost-after=N`: `--backend gpu|auto` get a batch backend whose kernel
//!   executor (the CPU twins behind the [`KernelExecutor`] interface) fails every
//!   submission from the N-th on with a device-lost read-back error, as a GPU that
//!   disappears mid-sweep does;
//! - `twin`: `--backend gpu|auto` get the batch backend on the kernels' CPU twins
//!   (no loss), so that a test runs a lockstep batch without a GPU.
//!
//! Unset (always, outside the tests), nothing changes. The hook lives in the backend
//! (the one layer that knows the kernel executor); the sweep runner reads it here.

use super::{Backend, BatchBackend};
use crate::gpu::GpuError;
use crate::gpu::KernelExecutor;
use crate::kernels::reynolds::ReynoldsSlot;
use crate::kernels::{KernelBatch, TwinKernels};

/// The environment variable that holds the faults.
pub const ENV: &str = "GEARSWEEP_INJECT_FAULTS";

/// The faults asked for.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Faults {
    /// Case ids whose batch panics.
    pub panic_cases: Vec<String>,
    /// Executor submissions after which the device is lost.
    pub device_lost_after: Option<usize>,
    /// The batch backend on the CPU twins instead of the GPU.
    pub twin: bool,
}

impl Faults {
    /// The faults of the environment (none when unset; an unknown item is ignored
    /// with a warning, never an error: this is a test hook).
    pub fn from_env() -> Faults {
        std::env::var(ENV).map(|s| Faults::parse(&s)).unwrap_or_default()
    }

    /// Parses `panic=c0003,device-lost-after=5` (and `twin`).
    pub fn parse(s: &str) -> Faults {
        let mut f = Faults::default();
        for item in s.split(',').map(str::trim).filter(|i| !i.is_empty()) {
            match item.split_once('=') {
                Some(("panic", id)) => f.panic_cases.push(id.to_string()),
                Some(("device-lost-after", n)) if n.parse::<usize>().is_ok() => {
                    f.device_lost_after = n.parse().ok();
                }
                None if item == "twin" => f.twin = true,
                _ => eprintln!("warning: {ENV}: unknown fault `{item}` ignored"),
            }
        }
        f
    }

    /// Panics when `ids` holds a case that should panic.
    pub fn before_batch<'a>(&self, mut ids: impl Iterator<Item = &'a str>) {
        if let Some(id) = ids.find(|id| self.panic_cases.iter().any(|p| p == id)) {
            panic!("injected panic in case {id} ({ENV})");
        }
    }

    /// The batch backend asked for in place of the GPU's: the one that loses its
    /// device, else the twins' (`twin`); none when neither was asked for.
    pub fn lossy_backend(&self) -> Option<Box<dyn Backend>> {
        match self.device_lost_after {
            Some(n) => Some(Box::new(BatchBackend::with_executor(DeviceLoss {
                inner: TwinKernels::new(),
                submissions: 0,
                lost_after: n,
            }))),
            None if self.twin => Some(Box::new(crate::backend::TwinBackend::new())),
            None => None,
        }
    }
}

/// A kernel executor that runs `inner` and then loses its device: every submission
/// from the `lost_after`-th on fails (and so does every later call), as wgpu reports
/// a lost device.
#[derive(Debug, Clone)]
pub struct DeviceLoss<E> {
    /// The executor that works until the loss.
    pub inner: E,
    /// Submissions so far.
    pub submissions: usize,
    /// Submissions that succeed.
    pub lost_after: usize,
}

impl<E: KernelExecutor> DeviceLoss<E> {
    fn lost(&self) -> Result<(), GpuError> {
        if self.submissions >= self.lost_after {
            return Err(GpuError::Readback {
                what: "reynolds_out",
                message: format!("device lost (injected after {} submissions)", self.lost_after),
            });
        }
        Ok(())
    }
}

impl<E: KernelExecutor> KernelExecutor for DeviceLoss<E> {
    fn name(&self) -> String {
        format!(
            "gpu-test (twin kernels, device lost after {} submissions)",
            self.lost_after
        )
    }

    fn set_slots(&mut self, nodes: u32, slots: &[ReynoldsSlot]) -> Result<(), GpuError> {
        self.lost()?;
        self.inner.set_slots(nodes, slots)
    }

    fn set_film_slots(&mut self, slots: &[crate::kernels::film2d::FilmSlot]) -> Result<(), GpuError> {
        self.lost()?;
        self.inner.set_film_slots(slots)
    }

    fn fields(&mut self) -> Result<Vec<f32>, GpuError> {
        self.lost()?;
        self.inner.fields()
    }

    fn run(&mut self, batch: &mut KernelBatch) -> Result<(), GpuError> {
        self.lost()?;
        self.submissions += 1;
        self.inner.run(batch)
    }
}
