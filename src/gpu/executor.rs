//! Pipelines, persistent buffers and the per-iteration submission.

use super::KernelExecutor;
use super::{GpuContext, GpuError};
use crate::kernels::mesh_contact::{MeshOut, SliceOut};
use crate::kernels::reynolds::{ReynoldsOut, ReynoldsSlot};
use crate::kernels::{error as kernel_error, DispatchParams, KernelBatch, PARAMS_STRIDE};
use std::time::Instant;

/// Accumulated wall time per stage (s) and counts, for the bench breakdown.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StageTimings {
    /// `write_buffer` of the inputs (the packing is host time of the backend,
    /// [`crate::backend::HostTimings`]).
    pub upload_s: f64,
    /// Encoding, submission and waiting for the GPU (both kernels).
    pub dispatch_s: f64,
    /// Copying the mapped outputs back.
    pub readback_s: f64,
    /// Submissions (one per Newton iteration).
    pub submissions: u64,
    /// Compute dispatches (several per kernel when a batch is split).
    pub dispatches: u64,
    /// Bytes written to the device (`write_buffer` of the dispatch records, queries,
    /// mesh cases, gaps and, when not resident, the static mesh slices).
    pub upload_bytes: u64,
    /// Of which the static mesh slices ([`crate::kernels::KernelBatch::slices`]).
    pub slice_upload_bytes: u64,
    /// Bytes mapped and copied back (Reynolds, mesh and, when asked, slice outputs).
    pub readback_bytes: u64,
}

/// A storage buffer that grows (×2) and is reused.
#[derive(Debug)]
struct Grow {
    buf: wgpu::Buffer,
    cap: u64,
    usage: wgpu::BufferUsages,
    label: &'static str,
}

impl Grow {
    fn new(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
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
    fn reserve(&mut self, device: &wgpu::Device, bytes: u64, limit: u64) -> Result<bool, GpuError> {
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

/// One kernel: pipeline and bind-group layout (uniform + storage buffers).
#[derive(Debug)]
struct Kernel {
    name: &'static str,
    pipeline: wgpu::ComputePipeline,
    layout: wgpu::BindGroupLayout,
}

fn kernel(ctx: &GpuContext, name: &'static str, source: &str, read_only: &[bool]) -> Result<Kernel, GpuError> {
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

const STORAGE: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE.union(wgpu::BufferUsages::COPY_DST);
const OUTPUT: wgpu::BufferUsages = wgpu::BufferUsages::STORAGE
    .union(wgpu::BufferUsages::COPY_DST)
    .union(wgpu::BufferUsages::COPY_SRC);
const STAGING: wgpu::BufferUsages = wgpu::BufferUsages::MAP_READ.union(wgpu::BufferUsages::COPY_DST);

/// The GPU executor: both kernels, their persistent buffers and the warm fields.
#[derive(Debug)]
pub struct GpuKernels {
    ctx: GpuContext,
    reynolds: Kernel,
    mesh: Kernel,
    params: Grow,
    slots: Grow,
    fields: Grow,
    queries: Grow,
    r_out: Grow,
    r_stage: Grow,
    cases: Grow,
    slices: Grow,
    gaps: Grow,
    s_out: Grow,
    s_stage: Grow,
    m_out: Grow,
    m_stage: Grow,
    nodes: u32,
    n_slots: usize,
    max_groups: u32,
    poison: bool,
    r_bg: Option<wgpu::BindGroup>,
    m_bg: Option<wgpu::BindGroup>,
    binding_cap: Option<u64>,
    /// Number of static mesh slices the slice buffer holds from the last upload
    /// (`None` after the buffer was replaced).
    slices_on_device: Option<usize>,
    /// Stage timers since creation.
    pub timings: StageTimings,
}

impl GpuKernels {
    /// Creates both pipelines (once) and empty buffers on `ctx`.
    pub fn new(ctx: GpuContext) -> Result<Self, GpuError> {
        let reynolds = kernel(
            &ctx,
            "reynolds",
            crate::kernels::REYNOLDS_WGSL,
            &[true, true, false, false],
        )?;
        // cases, slices, slice outputs, mesh outputs, gaps.
        let mesh = kernel(
            &ctx,
            "mesh_contact",
            crate::kernels::MESH_CONTACT_WGSL,
            &[true, true, false, false, true],
        )?;
        let d = &ctx.device;
        let max_groups = ctx.limits.max_compute_workgroups_per_dimension;
        Ok(GpuKernels {
            params: Grow::new(
                d,
                "dispatch params",
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            ),
            slots: Grow::new(d, "reynolds slots", STORAGE),
            fields: Grow::new(d, "reynolds warm fields", OUTPUT),
            queries: Grow::new(d, "reynolds queries", STORAGE),
            r_out: Grow::new(d, "reynolds outputs", OUTPUT),
            r_stage: Grow::new(d, "reynolds staging", STAGING),
            cases: Grow::new(d, "mesh cases", STORAGE),
            slices: Grow::new(d, "mesh slices", STORAGE),
            gaps: Grow::new(d, "mesh gaps", STORAGE),
            s_out: Grow::new(d, "slice outputs", OUTPUT),
            s_stage: Grow::new(d, "slice staging", STAGING),
            m_out: Grow::new(d, "mesh outputs", OUTPUT),
            m_stage: Grow::new(d, "mesh staging", STAGING),
            reynolds,
            mesh,
            ctx,
            nodes: 0,
            n_slots: 0,
            max_groups,
            poison: false,
            r_bg: None,
            m_bg: None,
            binding_cap: None,
            slices_on_device: None,
            timings: StageTimings::default(),
        })
    }

    /// The context (adapter info, limits).
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// Caps the workgroups per dispatch below the device limit (tests of the split).
    pub fn set_max_workgroups_per_dispatch(&mut self, n: u32) {
        self.max_groups = n.clamp(1, self.ctx.limits.max_compute_workgroups_per_dimension);
    }

    /// Fills every output buffer with 0xFF bytes (NaN) before each dispatch, so a
    /// test sees any element a kernel failed to write.
    pub fn set_poison(&mut self, on: bool) {
        self.poison = on;
    }

    /// Caps the bytes of one binding below the device limit (tests of the split of
    /// a mesh batch over several submissions).
    pub fn set_max_binding_bytes(&mut self, bytes: u64) {
        self.binding_cap = Some(bytes.max(256));
    }

    fn limit(&self) -> u64 {
        let device = self
            .ctx
            .limits
            .max_storage_buffer_binding_size
            .min(self.ctx.limits.max_buffer_size);
        self.binding_cap.map_or(device, |c| c.min(device))
    }

    fn bind(&self, k: &Kernel, bufs: &[&wgpu::Buffer]) -> wgpu::BindGroup {
        let mut entries = vec![wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: &self.params.buf,
                offset: 0,
                size: wgpu::BufferSize::new(std::mem::size_of::<DispatchParams>() as u64),
            }),
        }];
        for (i, b) in bufs.iter().enumerate() {
            entries.push(wgpu::BindGroupEntry {
                binding: 1 + i as u32,
                resource: b.as_entire_binding(),
            });
        }
        self.ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(k.name),
            layout: &k.layout,
            entries: &entries,
        })
    }

    fn poison_buffer(&self, b: &Grow, bytes: u64) {
        if self.poison && bytes > 0 {
            self.ctx.queue.write_buffer(&b.buf, 0, &vec![0xFFu8; bytes as usize]);
        }
    }

    /// Records the split dispatches of `k` for `count` items, params from record `first_record`.
    fn encode(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        k: &Kernel,
        bg: &wgpu::BindGroup,
        count: u32,
        first_record: u32,
    ) -> u32 {
        pass.set_pipeline(&k.pipeline);
        let chunks = count.div_ceil(self.max_groups);
        for c in 0..chunks {
            let groups = (count - c * self.max_groups).min(self.max_groups);
            pass.set_bind_group(0, bg, &[((first_record + c) as u64 * PARAMS_STRIDE) as u32]);
            pass.dispatch_workgroups(groups, 1, 1);
        }
        chunks
    }

    fn read<T: bytemuck::Pod>(
        &self,
        stage: &Grow,
        n: usize,
        what: &'static str,
        out: &mut Vec<T>,
    ) -> Result<(), GpuError> {
        out.clear();
        if n == 0 {
            return Ok(());
        }
        let bytes = (n * std::mem::size_of::<T>()) as u64;
        let slice = stage.buf.slice(0..bytes);
        {
            let view = slice.get_mapped_range();
            out.extend_from_slice(bytemuck::cast_slice(&view));
        }
        stage.buf.unmap();
        debug_assert!(!what.is_empty());
        Ok(())
    }
}

impl KernelExecutor for GpuKernels {
    fn name(&self) -> String {
        format!("gpu ({})", self.ctx.adapter_label())
    }

    fn set_slots(&mut self, nodes: u32, slots: &[ReynoldsSlot]) -> Result<(), GpuError> {
        kernel_error::check_nodes(nodes)?;
        let limit = self.limit();
        let d = self.ctx.device.clone();
        self.slots.reserve(&d, std::mem::size_of_val(slots) as u64, limit)?;
        let fbytes = (slots.len() * nodes as usize * 4) as u64;
        self.fields.reserve(&d, fbytes, limit)?;
        self.ctx
            .queue
            .write_buffer(&self.slots.buf, 0, bytemuck::cast_slice(slots));
        let fresh = vec![1.0f32; slots.len() * nodes as usize];
        self.ctx
            .queue
            .write_buffer(&self.fields.buf, 0, bytemuck::cast_slice(&fresh));
        self.nodes = nodes;
        self.n_slots = slots.len();
        self.r_bg = None;
        Ok(())
    }

    fn fields(&mut self) -> Result<Vec<f32>, GpuError> {
        let n = self.n_slots * self.nodes as usize;
        let bytes = (n * 4) as u64;
        let d = self.ctx.device.clone();
        self.r_stage.reserve(&d, bytes, u64::MAX)?;
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("fields") });
        if bytes > 0 {
            enc.copy_buffer_to_buffer(&self.fields.buf, 0, &self.r_stage.buf, 0, bytes);
        }
        self.ctx.queue.submit([enc.finish()]);
        map_wait(&self.ctx, &[(&self.r_stage.buf, bytes)], "warm fields")?;
        let mut out = Vec::new();
        self.read(&self.r_stage, n, "warm fields", &mut out)?;
        Ok(out)
    }

    fn max_binding_bytes(&self) -> u64 {
        self.limit()
    }

    fn run(&mut self, b: &mut KernelBatch) -> Result<(), GpuError> {
        let t0 = Instant::now();
        let d = self.ctx.device.clone();
        let limit = self.limit();
        kernel_error::check_slots(&b.queries, self.n_slots)?;
        let nq = b.queries.len();
        let nc = b.cases.len();
        let ns = b.slices.len();
        let want_slices_out = b.wants_slice_outputs();
        let rq_bytes = std::mem::size_of_val(b.queries.as_slice()) as u64;
        let ro_bytes = (nq * std::mem::size_of::<ReynoldsOut>()) as u64;
        let mc_bytes = std::mem::size_of_val(b.cases.as_slice()) as u64;
        let ms_bytes = std::mem::size_of_val(b.slices.as_slice()) as u64;
        let mg_bytes = std::mem::size_of_val(b.gaps.as_slice()) as u64;
        // Per-slice outputs: device buffer and read-back only when a case asks.
        let so_bytes = if want_slices_out {
            (ns * std::mem::size_of::<SliceOut>()) as u64
        } else {
            0
        };
        let mo_bytes = (nc * std::mem::size_of::<MeshOut>()) as u64;
        let mut changed = false;
        changed |= self.queries.reserve(&d, rq_bytes, limit)?;
        changed |= self.r_out.reserve(&d, ro_bytes, limit)?;
        self.r_stage.reserve(
            &d,
            ro_bytes.max((self.n_slots * self.nodes as usize * 4) as u64),
            u64::MAX,
        )?;
        changed |= self.cases.reserve(&d, mc_bytes, limit)?;
        if self.slices.reserve(&d, ms_bytes, limit)? {
            changed = true;
            self.slices_on_device = None;
        }
        changed |= self.gaps.reserve(&d, mg_bytes, limit)?;
        changed |= self.s_out.reserve(&d, so_bytes, limit)?;
        changed |= self.m_out.reserve(&d, mo_bytes, limit)?;
        self.s_stage.reserve(&d, so_bytes, u64::MAX)?;
        self.m_stage.reserve(&d, mo_bytes, u64::MAX)?;
        let r_chunks = (nq as u32).div_ceil(self.max_groups);
        let m_chunks = (nc as u32).div_ceil(self.max_groups);
        changed |= self
            .params
            .reserve(&d, (r_chunks + m_chunks).max(1) as u64 * PARAMS_STRIDE, u64::MAX)?;
        if changed {
            self.r_bg = None;
            self.m_bg = None;
        }
        // Dispatch records: Reynolds chunks, then mesh chunks.
        let mut rec = vec![0u8; ((r_chunks + m_chunks) as u64 * PARAMS_STRIDE) as usize];
        for c in 0..r_chunks + m_chunks {
            let p = if c < r_chunks {
                DispatchParams {
                    base: c * self.max_groups,
                    count: nq as u32,
                    nodes: self.nodes,
                    reserved: 0,
                }
            } else {
                DispatchParams {
                    base: (c - r_chunks) * self.max_groups,
                    count: nc as u32,
                    nodes: 0,
                    reserved: 0,
                }
            };
            let at = (c as u64 * PARAMS_STRIDE) as usize;
            rec[at..at + 16].copy_from_slice(bytemuck::bytes_of(&p));
        }
        let q = self.ctx.queue.clone();
        let mut up = 0u64;
        if !rec.is_empty() {
            q.write_buffer(&self.params.buf, 0, &rec);
            up += rec.len() as u64;
        }
        if nq > 0 {
            q.write_buffer(&self.queries.buf, 0, bytemuck::cast_slice(&b.queries));
            up += rq_bytes;
            self.poison_buffer(&self.r_out, ro_bytes);
        }
        if nc > 0 {
            q.write_buffer(&self.cases.buf, 0, bytemuck::cast_slice(&b.cases));
            up += mc_bytes;
            // The static slices only when they changed (once per step).
            let resident = b.slices_resident && self.slices_on_device == Some(ns);
            if ns > 0 && !resident {
                q.write_buffer(&self.slices.buf, 0, bytemuck::cast_slice(&b.slices));
                up += ms_bytes;
                self.timings.slice_upload_bytes += ms_bytes;
            }
            self.slices_on_device = Some(ns);
            if mg_bytes > 0 {
                q.write_buffer(&self.gaps.buf, 0, bytemuck::cast_slice(&b.gaps));
                up += mg_bytes;
            }
            self.poison_buffer(&self.s_out, so_bytes);
            self.poison_buffer(&self.m_out, mo_bytes);
        }
        let t1 = Instant::now();
        // One encoder: both kernels, then the copies to staging.
        if self.r_bg.is_none() {
            self.r_bg = Some(self.bind(
                &self.reynolds,
                &[&self.slots.buf, &self.queries.buf, &self.fields.buf, &self.r_out.buf],
            ));
        }
        if self.m_bg.is_none() {
            self.m_bg = Some(self.bind(
                &self.mesh,
                &[
                    &self.cases.buf,
                    &self.slices.buf,
                    &self.s_out.buf,
                    &self.m_out.buf,
                    &self.gaps.buf,
                ],
            ));
        }
        let (r_bg, m_bg) = (self.r_bg.as_ref().expect("bound"), self.m_bg.as_ref().expect("bound"));
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("newton iteration"),
        });
        let mut dispatches = 0;
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("kernels"),
                timestamp_writes: None,
            });
            if nq > 0 {
                dispatches += self.encode(&mut pass, &self.reynolds, r_bg, nq as u32, 0);
            }
            if nc > 0 {
                dispatches += self.encode(&mut pass, &self.mesh, m_bg, nc as u32, r_chunks);
            }
        }
        if ro_bytes > 0 {
            enc.copy_buffer_to_buffer(&self.r_out.buf, 0, &self.r_stage.buf, 0, ro_bytes);
        }
        if mo_bytes > 0 {
            enc.copy_buffer_to_buffer(&self.m_out.buf, 0, &self.m_stage.buf, 0, mo_bytes);
        }
        if so_bytes > 0 {
            enc.copy_buffer_to_buffer(&self.s_out.buf, 0, &self.s_stage.buf, 0, so_bytes);
        }
        q.submit([enc.finish()]);
        map_wait(
            &self.ctx,
            &[
                (&self.r_stage.buf, ro_bytes),
                (&self.m_stage.buf, mo_bytes),
                (&self.s_stage.buf, so_bytes),
            ],
            "kernel outputs",
        )?;
        let t2 = Instant::now();
        self.read(&self.r_stage, nq, "reynolds outputs", &mut b.reynolds_out)?;
        self.read(&self.m_stage, nc, "mesh outputs", &mut b.mesh_out)?;
        let n_so = if want_slices_out { ns } else { 0 };
        self.read(&self.s_stage, n_so, "slice outputs", &mut b.slice_out)?;
        let t3 = Instant::now();
        self.timings.upload_s += (t1 - t0).as_secs_f64();
        self.timings.dispatch_s += (t2 - t1).as_secs_f64();
        self.timings.readback_s += (t3 - t2).as_secs_f64();
        self.timings.submissions += 1;
        self.timings.dispatches += dispatches as u64;
        self.timings.upload_bytes += up;
        self.timings.readback_bytes += ro_bytes + mo_bytes + so_bytes;
        Ok(())
    }
}

/// Longest wait for the device to finish a submission: a hung or lost device becomes a
/// [`GpuError::DeviceTimeout`] (the cases of the batch fail with it, the sweep goes on)
/// instead of hanging the process. Far above a real submission (milliseconds on a GPU;
/// the largest lavapipe batch measured, 65 536 cases on 2 CPU cores, took 21 s).
pub const DEVICE_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(120);

/// Maps the first `bytes` of each staging buffer and waits (poll) until all are ready,
/// at most [`DEVICE_TIMEOUT`].
fn map_wait(ctx: &GpuContext, bufs: &[(&wgpu::Buffer, u64)], what: &'static str) -> Result<(), GpuError> {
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
            submission_index: None,
            timeout: Some(DEVICE_TIMEOUT),
        })
        .map_err(|e| match e {
            wgpu::PollError::Timeout => GpuError::DeviceTimeout {
                what,
                seconds: DEVICE_TIMEOUT.as_secs_f64(),
            },
            e => GpuError::Readback {
                what,
                message: e.to_string(),
            },
        })?;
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
    Ok(())
}
