//! The GPU executor for the tests that need an adapter (tests/gpu.rs, tests/gpu_host.rs).

use gearsweep::gpu::{AdapterChoice, GpuContext, GpuKernels};

/// The GPU executor, or None (and a printed skip) when GEARSWEEP_ALLOW_NO_GPU=1; without
/// that variable a missing adapter fails the test.
pub fn gpu(test: &str) -> Option<GpuKernels> {
    match GpuContext::new(&AdapterChoice::any()).and_then(GpuKernels::new) {
        Ok(k) => Some(k),
        Err(e) => {
            if std::env::var("GEARSWEEP_ALLOW_NO_GPU").as_deref() == Ok("1") {
                eprintln!("{test}: SKIPPED (no GPU adapter, GEARSWEEP_ALLOW_NO_GPU=1): {e}");
                None
            } else {
                panic!("{test}: no GPU adapter: {e}\n(install mesa-vulkan-drivers for lavapipe, or set GEARSWEEP_ALLOW_NO_GPU=1 to skip)");
            }
        }
    }
}
