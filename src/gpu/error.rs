//! Errors of the wgpu executor. Every variant carries what was asked and found.

use thiserror::Error;

/// Why the GPU backend could not start or run a batch.
#[derive(Debug, Error)]
pub enum GpuError {
    /// No adapter fits the request (name filter, or hardware-only for `auto`).
    #[error("no GPU adapter fits{}: adapters found: {}", wanted.as_ref().map(|w| format!(" `{w}`")).unwrap_or_default(), if found.is_empty() { "none (is a Vulkan driver installed? for the software adapter: apt-get install mesa-vulkan-drivers)".to_string() } else { found.join("; ") })]
    NoAdapter {
        /// Requested adapter name (substring), if any.
        wanted: Option<String>,
        /// Adapters found, as "name (type, backend, driver)".
        found: Vec<String>,
    },
    /// The adapter lacks compute shaders (downlevel).
    #[error("adapter `{adapter}` has no compute shaders")]
    NoComputeShaders {
        /// Adapter name.
        adapter: String,
    },
    /// `request_device` failed.
    #[error("adapter `{adapter}`: cannot open a device: {message}")]
    RequestDevice {
        /// Adapter name.
        adapter: String,
        /// wgpu's message.
        message: String,
    },
    /// A kernel's pipeline could not be created (shader rejected by the driver).
    #[error("kernel `{kernel}`: pipeline creation failed: {message}")]
    Pipeline {
        /// Kernel name.
        kernel: &'static str,
        /// wgpu's message.
        message: String,
    },
    /// A buffer of the batch exceeds a device limit.
    #[error("batch too large for the device: {what} needs {needed} bytes, limit {limit} bytes")]
    BatchTooLarge {
        /// Which buffer.
        what: &'static str,
        /// Bytes needed.
        needed: u64,
        /// The device limit (bytes).
        limit: u64,
    },
    /// The batch breaks a rule of the kernels themselves (grid, slots).
    #[error(transparent)]
    Kernel(#[from] crate::kernels::KernelError),
    /// Read-back failed (buffer mapping, device lost, poll error).
    #[error("read-back of `{what}` failed: {message}")]
    Readback {
        /// Which buffer.
        what: &'static str,
        /// wgpu's message.
        message: String,
    },
    /// The device did not finish a submission within the timeout (hung or lost).
    #[error("the GPU did not finish `{what}` within {seconds} s (device hung or lost)")]
    DeviceTimeout {
        /// Which read-back waited.
        what: &'static str,
        /// The timeout (s).
        seconds: f64,
    },
    /// The device reported an error outside a returned result (validation, out of
    /// memory, device lost), caught by the context's handler instead of a panic.
    #[error("the GPU device failed: {message}")]
    Device {
        /// wgpu's message.
        message: String,
    },
    /// A device timeout setting is not a number of seconds within the limit.
    #[error("{key} = {value}: the device timeout must be a number of seconds in (0, {limit}]")]
    TimeoutSetting {
        /// The flag or environment variable.
        key: String,
        /// The value given.
        value: String,
        /// The largest timeout accepted (s).
        limit: f64,
    },
}
