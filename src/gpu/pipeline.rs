//! The compute pipelines of the batch kernels: each WGSL kernel compiled once with
//! its bind-group layout (a dynamic-offset uniform of dispatch records, then the
//! storage buffers).

use super::{GpuContext, GpuError};
use crate::kernels::DispatchParams;

/// One kernel: pipeline and bind-group layout (uniform + storage buffers); a clone
/// shares them (wgpu handles), as the sibling executors of one device do.
#[derive(Debug, Clone)]
pub(super) struct Kernel {
    pub(super) name: &'static str,
    pub(super) pipeline: wgpu::ComputePipeline,
    pub(super) layout: wgpu::BindGroupLayout,
}

/// Compiles `source` as the kernel `name` (entry point `main`): binding 0 the dispatch
/// records (uniform, dynamic offset), then one storage binding per entry of `read_only`
/// (true: read-only); a validation error becomes [`GpuError::Pipeline`].
pub(super) fn kernel(
    ctx: &GpuContext,
    name: &'static str,
    source: &str,
    read_only: &[bool],
) -> Result<Kernel, GpuError> {
    let device = &ctx.device;
    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(name),
        source: wgpu::ShaderSource::Wgsl(source.into()),
    });
    let mut entries = vec![wgpu::BindGroupLayoutEntry {
        binding: 0,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty: wgpu::BufferBindingType::Uniform,
            has_dynamic_offset: true,
            min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<DispatchParams>() as u64),
        },
        count: None,
    }];
    for (k, ro) in read_only.iter().enumerate() {
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: 1 + k as u32,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only: *ro },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        });
    }
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(name),
        entries: &entries,
    });
    let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(name),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some(name),
        layout: Some(&pl),
        module: &module,
        entry_point: Some("main"),
        compilation_options: Default::default(),
        cache: None,
    });
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(GpuError::Pipeline {
            kernel: name,
            message: e.to_string(),
        });
    }
    Ok(Kernel { name, pipeline, layout })
}
