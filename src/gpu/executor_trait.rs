//! The interface the batch backend drives: the wgpu executor ([`super::GpuKernels`])
//! or the CPU twins ([`crate::kernels::TwinKernels`]).

use super::GpuError;
use crate::kernels::film2d::FilmSlot;
use crate::kernels::reynolds::ReynoldsSlot;
use crate::kernels::{KernelBatch, TwinKernels};

/// Runs the kernels of a batch.
pub trait KernelExecutor: Send {
    /// Name and adapter for logs and result records.
    fn name(&self) -> String;
    /// Declares the bearing slots on an `nodes`-node grid and resets their warm fields.
    fn set_slots(&mut self, nodes: u32, slots: &[ReynoldsSlot]) -> Result<(), GpuError>;
    /// Declares the 2-D film slots (their own numbering, [`KernelBatch::film_queries`])
    /// and resets their warm fields (cold).
    fn set_film_slots(&mut self, slots: &[FilmSlot]) -> Result<(), GpuError>;
    /// The warm fields (N per slot), for tests.
    fn fields(&mut self) -> Result<Vec<f32>, GpuError>;
    /// Evaluates the kernels on `batch` (one submission), filling its outputs.
    fn run(&mut self, batch: &mut KernelBatch) -> Result<(), GpuError>;
    /// Largest buffer one kernel binding may hold (bytes): a larger mesh batch is
    /// run in several submissions by [`crate::backend::BatchBackend`].
    fn max_binding_bytes(&self) -> u64 {
        u64::MAX
    }
    /// A second executor on the same device, for the other half of a lockstep batch
    /// run on two threads ([`crate::backend::Backend::split`]): its own buffers, warm
    /// fields and slots (none declared), the device, its queue, the compiled
    /// pipelines, the device timeout and the device's error record shared, so a
    /// device failure seen by one is seen by both. `None` (the default): no such
    /// executor, the batch runs as one.
    fn sibling(&self) -> Option<Self>
    where
        Self: Sized,
    {
        None
    }
}

impl KernelExecutor for TwinKernels {
    fn name(&self) -> String {
        TwinKernels::name(self)
    }

    fn set_slots(&mut self, nodes: u32, slots: &[ReynoldsSlot]) -> Result<(), GpuError> {
        Ok(TwinKernels::set_slots(self, nodes, slots)?)
    }

    fn set_film_slots(&mut self, slots: &[FilmSlot]) -> Result<(), GpuError> {
        TwinKernels::set_film_slots(self, slots);
        Ok(())
    }

    fn fields(&mut self) -> Result<Vec<f32>, GpuError> {
        Ok(TwinKernels::fields(self)?)
    }

    fn run(&mut self, batch: &mut KernelBatch) -> Result<(), GpuError> {
        Ok(TwinKernels::run(self, batch)?)
    }

    /// Fresh twins (no slots): each query's answer depends on its own slot's warm
    /// field alone, so the cases of a half get the answers they get in the whole batch.
    fn sibling(&self) -> Option<Self> {
        Some(TwinKernels::new())
    }
}
