//! Adapter choice and device creation.
//!
//! Choice: `--adapter NAME` (or env `GEARSWEEP_ADAPTER`, then wgpu's own
//! `WGPU_ADAPTER_NAME`) picks the first adapter whose name contains NAME
//! (case-insensitive), software adapters included. Without a name: the best of
//! discrete GPU > integrated GPU > virtual GPU > software (CPU) adapter, the last only
//! when software is allowed. The chosen adapter's `get_info()` is logged on stderr.

use super::GpuError;

/// How to choose the adapter.
#[derive(Debug, Clone, Default)]
pub struct AdapterChoice {
    /// Name substring (case-insensitive); `None` reads the environment.
    pub name: Option<String>,
    /// Accept a software (CPU) adapter such as lavapipe when no name is given.
    pub allow_software: bool,
}

impl AdapterChoice {
    /// Any adapter, software included (tests, `--backend gpu`).
    pub fn any() -> Self {
        AdapterChoice {
            name: None,
            allow_software: true,
        }
    }

    /// The name asked for: `name`, else `GEARSWEEP_ADAPTER`, else `WGPU_ADAPTER_NAME`.
    pub fn resolved_name(&self) -> Option<String> {
        self.name
            .clone()
            .or_else(|| std::env::var("GEARSWEEP_ADAPTER").ok())
            .or_else(|| std::env::var("WGPU_ADAPTER_NAME").ok())
            .filter(|s| !s.trim().is_empty())
    }
}

/// An open device and what it is. A clone shares the device, its queue and its error
/// record (wgpu handles and an `Arc`), with a timeout of its own.
#[derive(Debug, Clone)]
pub struct GpuContext {
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
    /// The adapter (name, type, backend, driver).
    pub info: wgpu::AdapterInfo,
    /// The limits granted.
    pub limits: wgpu::Limits,
    /// Longest wait for a submission ([`super::buffers::device_timeout`]).
    pub timeout: std::time::Duration,
    /// The first error the device reported outside a returned result (validation,
    /// out of memory, device lost), kept by the handlers installed at creation.
    errors: std::sync::Arc<std::sync::Mutex<Option<String>>>,
}

fn describe(i: &wgpu::AdapterInfo) -> String {
    format!(
        "{} ({:?}, {:?}, driver {} {})",
        i.name, i.device_type, i.backend, i.driver, i.driver_info
    )
}

/// Keeps the first of the device's errors.
fn record(errors: &std::sync::Mutex<Option<String>>, message: String) {
    let mut e = errors.lock().unwrap_or_else(|p| p.into_inner());
    e.get_or_insert(message);
}

fn rank(t: wgpu::DeviceType) -> u32 {
    match t {
        wgpu::DeviceType::DiscreteGpu => 0,
        wgpu::DeviceType::IntegratedGpu => 1,
        wgpu::DeviceType::VirtualGpu => 2,
        wgpu::DeviceType::Other => 3,
        wgpu::DeviceType::Cpu => 4,
    }
}

fn instance() -> wgpu::Instance {
    let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
    desc.backends = wgpu::Backends::VULKAN | wgpu::Backends::METAL | wgpu::Backends::DX12;
    wgpu::Instance::new(desc)
}

/// All adapters with compute shaders, as wgpu enumerates them.
pub fn adapters() -> Vec<wgpu::AdapterInfo> {
    let inst = instance();
    pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()))
        .into_iter()
        .filter(|a| {
            a.get_downlevel_capabilities()
                .flags
                .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
        })
        .map(|a| a.get_info())
        .collect()
}

/// True when a hardware (non-CPU) adapter with compute shaders exists: `auto` picks gpu.
pub fn hardware_available() -> bool {
    adapters().iter().any(|i| i.device_type != wgpu::DeviceType::Cpu)
}

/// What `auto` finds: `Ok` with the best hardware adapter with compute shaders
/// ("name (type, backend)"), else `Err` with why there is none ("no GPU adapter
/// found", or the software adapters found and that they do not count).
pub fn auto_probe() -> Result<String, String> {
    let all = adapters();
    let short = |i: &wgpu::AdapterInfo| format!("{} ({:?}, {:?})", i.name, i.device_type, i.backend);
    match all
        .iter()
        .filter(|i| i.device_type != wgpu::DeviceType::Cpu)
        .min_by_key(|i| rank(i.device_type))
    {
        Some(i) => Ok(short(i)),
        None if all.is_empty() => Err("no GPU adapter found".into()),
        None => Err(format!(
            "only software adapters found ({}), which auto does not count",
            all.iter().map(short).collect::<Vec<_>>().join("; ")
        )),
    }
}

impl GpuContext {
    /// Chooses an adapter and opens a device on it.
    pub fn new(choice: &AdapterChoice) -> Result<Self, GpuError> {
        let inst = instance();
        let all = pollster::block_on(inst.enumerate_adapters(wgpu::Backends::all()));
        let found: Vec<String> = all.iter().map(|a| describe(&a.get_info())).collect();
        let name = choice.resolved_name();
        let mut candidates: Vec<wgpu::Adapter> = all
            .into_iter()
            .filter(|a| match &name {
                Some(n) => a.get_info().name.to_lowercase().contains(&n.to_lowercase()),
                None => choice.allow_software || a.get_info().device_type != wgpu::DeviceType::Cpu,
            })
            .collect();
        candidates.sort_by_key(|a| rank(a.get_info().device_type));
        let adapter = candidates.into_iter().next().ok_or_else(|| GpuError::NoAdapter {
            wanted: name
                .clone()
                .or_else(|| (!choice.allow_software).then(|| "hardware adapter".to_string())),
            found,
        })?;
        let info = adapter.get_info();
        if !adapter
            .get_downlevel_capabilities()
            .flags
            .contains(wgpu::DownlevelFlags::COMPUTE_SHADERS)
        {
            return Err(GpuError::NoComputeShaders { adapter: info.name });
        }
        let have = adapter.limits();
        let mut limits = wgpu::Limits::downlevel_defaults();
        limits.max_storage_buffer_binding_size = have.max_storage_buffer_binding_size;
        limits.max_buffer_size = have.max_buffer_size;
        limits.max_compute_workgroups_per_dimension = have.max_compute_workgroups_per_dimension;
        // The mesh kernel binds 5 storage buffers (cases, slices, slice outputs, mesh
        // outputs, gaps): one more than the downlevel default of 4. An adapter with
        // fewer fails here with wgpu's message naming the limit.
        limits.max_storage_buffers_per_shader_stage = limits.max_storage_buffers_per_shader_stage.max(5);
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("gearsweep"),
            required_limits: limits.clone(),
            memory_hints: wgpu::MemoryHints::Performance,
            ..Default::default()
        }))
        .map_err(|e| GpuError::RequestDevice {
            adapter: info.name.clone(),
            message: e.to_string(),
        })?;
        let timeout = super::buffers::device_timeout()?;
        let errors = std::sync::Arc::new(std::sync::Mutex::new(None));
        // Errors wgpu does not return (a validation or out-of-memory error of a
        // submission, a lost device) panic by default; kept here, they become the
        // GpuError of the next read-back.
        let keep = errors.clone();
        device.on_uncaptured_error(std::sync::Arc::new(move |e: wgpu::Error| {
            record(&keep, e.to_string());
        }));
        let keep = errors.clone();
        device.set_device_lost_callback(move |reason, message| {
            record(&keep, format!("device lost ({reason:?}): {message}"));
        });
        eprintln!("gearsweep gpu: adapter {}", describe(&info));
        Ok(GpuContext {
            device,
            queue,
            info,
            limits,
            timeout,
            errors,
        })
    }

    /// The first error the device reported outside a returned result, if any.
    pub fn device_error(&self) -> Option<GpuError> {
        let e = self.errors.lock().unwrap_or_else(|p| p.into_inner());
        e.clone().map(|message| GpuError::Device { message })
    }

    /// "name (type)" for logs and result records.
    pub fn adapter_label(&self) -> String {
        let kind = if self.info.device_type == wgpu::DeviceType::Cpu {
            "software adapter"
        } else {
            "hardware adapter"
        };
        format!("{} ({kind}, {:?})", self.info.name, self.info.backend)
    }
}
