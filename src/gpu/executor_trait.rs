//! The interface the batch backend drives: the wgpu executor ([`super::GpuKernels`])
//! or the CPU twins ([`crate::kernels::TwinKernels`]).

use super::GpuError;
use crate::kernels::reynolds::ReynoldsSlot;
use crate::kernels::{KernelBatch, TwinKernels};

/// Runs the kernels of a batch.
pub trait KernelExecutor: Send {
    /// Name and adapter for logs and result records.
    fn name(&self) -> String;
    /// Declares the bearing slots on an `nodes`-node grid and resets their warm fields.
    fn set_slots(&mut self, nodes: u32, slots: &[ReynoldsSlot]) -> Result<(), GpuError>;
    /// The warm fields (N per slot), for tests.
    fn fields(&mut self) -> Result<Vec<f32>, GpuError>;
    /// Evaluates both kernels on `batch` (one submission), filling its outputs.
    fn run(&mut self, batch: &mut KernelBatch) -> Result<(), GpuError>;
    /// Largest buffer one kernel binding may hold (bytes): a larger mesh batch is
    /// run in several submissions by [`crate::backend::BatchBackend`].
    fn max_binding_bytes(&self) -> u64 {
        u64::MAX
    }
}

impl KernelExecutor for TwinKernels {
    fn name(&self) -> String {
        TwinKernels::name(self)
    }

    fn set_slots(&mut self, nodes: u32, slots: &[ReynoldsSlot]) -> Result<(), GpuError> {
        Ok(TwinKernels::set_slots(self, nodes, slots)?)
    }

    fn fields(&mut self) -> Result<Vec<f32>, GpuError> {
        Ok(TwinKernels::fields(self)?)
    }

    fn run(&mut self, batch: &mut KernelBatch) -> Result<(), GpuError> {
        Ok(TwinKernels::run(self, batch)?)
    }
}
