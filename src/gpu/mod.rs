//! The wgpu executor of the batch kernels (`shaders/*.wgsl`): context (adapter
//! choice, limits), pipelines created once, persistent buffers grown on demand and
//! reused across steps, one command encoder and one submission per Newton
//! iteration (both kernels), read-back with `map_async` + poll, batches beyond the
//! dispatch limit split into several dispatches (a dynamic-offset uniform gives each
//! its first item). The buffer layouts and CPU twins live in [`crate::kernels`]; [`KernelExecutor`]
//! is what the batch backend drives, implemented here by the device and the twins.

mod buffers;
mod capacity;
mod context;
mod error;
mod executor;
mod executor_trait;
mod film2d;
mod pipeline;
mod recording;

pub use buffers::{device_timeout, parse_device_timeout, DEVICE_TIMEOUT, MAX_DEVICE_TIMEOUT_S, TIMEOUT_ENV};
pub use capacity::{buffer_limit, max_cases_per_submission, per_case_bytes};
pub use context::{adapters, auto_probe, hardware_available, AdapterChoice, GpuContext};
pub use error::GpuError;
pub use executor::{GpuKernels, StageTimings};
pub use executor_trait::KernelExecutor;
pub use film2d::FilmKernel;
