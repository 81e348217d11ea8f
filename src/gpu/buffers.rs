//! The device memory of the executor: storage buffers grown on demand and reused,
//! their usages, the device timeout ([`DEVICE_TIMEOUT`], or `--device-timeout-s` /
//! [`TIMEOUT_ENV`]) and the wait for a submission's read-back, bounded by it.

use super::{GpuContext, GpuError};

/// A storage buffer that grows (×2) and is reused.
#[derive(Debug)]
pub(super) struct Grow {
    pub(super) buf: wgpu::Buffer,
    pub(super) cap: u64,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl Grow {
    pub(super) fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        let cap = 256;
        Grow {
            buf: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: cap,
                usage,
                mapped_at_creation: false,
            }),
            cap,
            usage,
            label,
        }
    }

    /// Ensures `bytes` fit; returns true when the buffer was replaced.
    pub(super) fn reserve(&mut self, device: &wgpu::Device, bytes: u64, limit: u64) -> Result<bool, GpuError> {
        let bytes = bytes.max(4).next_multiple_of(4);
        if bytes > limit {
            return Err(GpuError::BatchTooLarge {
                what: self.label,
                needed: bytes,
                limit,
            });
        }
        if bytes <= self.cap {
            return Ok(false);
        }
        let cap = bytes.next_power_of_two().min(limit.max(bytes)).max(256);
        self.buf = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(self.label),
            size: cap,
            usage: self.usage,
            mapped_at_creation: false,
        });
        self.cap = cap;
        Ok(true)
    }
}

pub(super) const STORAGE: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE.union(wgpu::BufferUsages::COPY_DST);
pub(super) const OUTPUT: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE
    .union(wgpu::BufferUsages::COPY_DST)
    .union(wgpu::BufferUsages::COPY_SRC);
pub(super) const STAGING: wgpu::BufferUsages = wgpu::BufferUsages::MAP_READ.union(wgpu::BufferUsages::COPY_DST);

/// Longest wait for the device to finish a submission: a hung or lost device becomes a
/// [`GpuError::DeviceTimeout`] (the cases of the batch fail with it, the sweep goes on)
/// instead of hanging the process. Far above a real submission (milliseconds on a GPU;
/// the largest lavapipe batch measured, 65 536 cases on 2 CPU cores, took 21 s).
pub const DEVICE_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(120);

/// The environment variable that overrides [`DEVICE_TIMEOUT`] (seconds; the CLI's
/// `--device-timeout-s` sets it).
pub const TIMEOUT_ENV: &str = "GEARSWEEP_DEVICE_TIMEOUT_S";

/// Largest device timeout accepted (s): one day.
pub const MAX_DEVICE_TIMEOUT_S: f64 = 86_400.0;

/// Parses a device timeout in seconds, `key` naming where it came from (a flag or
/// [`TIMEOUT_ENV`]): a finite number in (0, [`MAX_DEVICE_TIMEOUT_S`]].
pub fn parse_device_timeout(key: &str, value: &str) -> Result<std::time::Duration, GpuError> {
    match value.trim().parse::<f64>() {
        Ok(s) if s.is_finite() && s > 0.0 && s <= MAX_DEVICE_TIMEOUT_S => Ok(std::time::Duration::from_secs_f64(s)),
        _ => Err(GpuError::TimeoutSetting {
            key: key.to_string(),
            value: value.to_string(),
            limit: MAX_DEVICE_TIMEOUT_S,
        }),
    }
}

/// The device timeout of a new context: [`TIMEOUT_ENV`] when set, else [`DEVICE_TIMEOUT`].
pub fn device_timeout() -> Result<std::time::Duration, GpuError> {
    match std::env::var(TIMEOUT_ENV) {
        Ok(v) if !v.trim().is_empty() => parse_device_timeout(TIMEOUT_ENV, &v),
        _ => Ok(DEVICE_TIMEOUT),
    }
}

/// Maps the first `bytes` of each staging buffer and waits (poll) until the submission
/// `index` (whose copies fill them) is done and all are ready, at most the context's
/// timeout — only that submission, not another thread's on the same queue; then returns
/// the error the device reported meanwhile, if any (validation, out of memory, device
/// lost: [`GpuContext::device_error`]).
pub(super) fn map_wait(
    ctx: &GpuContext,
    index: wgpu::SubmissionIndex,
    bufs: &[(&wgpu::Buffer, u64)],
    what: &'static str,
) -> Result<(), GpuError> {
    let (tx, rx) = std::sync::mpsc::channel();
    let mut pending = 0;
    for (b, bytes) in bufs {
        if *bytes == 0 {
            continue;
        }
        let tx = tx.clone();
        b.slice(0..*bytes).map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        pending += 1;
    }
    ctx.device
        .poll(wgpu::PollType::Wait {
            submission_index: Some(index),
            timeout: Some(ctx.timeout),
        })
        .map_err(|e| match e {
            wgpu::PollError::Timeout => GpuError::DeviceTimeout {
                what,
                seconds: ctx.timeout.as_secs_f64(),
            },
            e => GpuError::Readback {
                what,
                message: e.to_string(),
            },
        })?;
    if let Some(e) = ctx.device_error() {
        return Err(e);
    }
    for _ in 0..pending {
        match rx.recv() {
            Ok(Ok(())) => {}
            Ok(Err(e)) => {
                return Err(GpuError::Readback {
                    what,
                    message: e.to_string(),
                })
            }
            Err(e) => {
                return Err(GpuError::Readback {
                    what,
                    message: e.to_string(),
                })
            }
        }
    }
    ctx.device_error().map_or(Ok(()), Err)
}
