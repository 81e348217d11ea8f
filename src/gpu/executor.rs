//! The engine that runs a [`Recording`]: the wgpu executor of both kernels, its
//! persistent buffers and the warm fields; per Newton iteration the buffers reserved,
//! the inputs uploaded, one encoder and one submission, and the read-back.

use super::buffers::{map_wait, Grow, OUTPUT, STAGING, STORAGE};
use super::film2d::FilmKernel;
use super::pipeline::{kernel, Kernel};
use super::recording::Recording;
use super::KernelExecutor;
use super::{GpuContext, GpuError};
use crate::kernels::film2d::FilmSlot;
use crate::kernels::reynolds::ReynoldsSlot;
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

/// The GPU executor: the kernels, their persistent buffers and the warm fields (the
/// 2-D film kernel compiled when a batch first declares film slots).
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
    /// Scratch of the duplicate-slot check ([`kernel_error::check_slots`]).
    slot_marks: Vec<u32>,
    /// The device's failure (timeout, lost, validation): every later call fails with
    /// it, as the buffers may be left mapped or pending.
    failed: Option<String>,
    /// The 2-D film kernel, its buffers and warm fields (from the first
    /// [`KernelExecutor::set_film_slots`] with slots).
    film: Option<FilmKernel>,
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
        Ok(Self::on(ctx, reynolds, mesh))
    }

    /// The executor of compiled kernels on `ctx`, with empty buffers and no slots.
    fn on(ctx: GpuContext, reynolds: Kernel, mesh: Kernel) -> Self {
        let d = &ctx.device;
        let max_groups = ctx.limits.max_compute_workgroups_per_dimension;
        GpuKernels {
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
            slot_marks: Vec::new(),
            failed: None,
            film: None,
            timings: StageTimings::default(),
        }
    }

    /// The context (adapter info, limits).
    pub fn context(&self) -> &GpuContext {
        &self.ctx
    }

    /// The most cases of `bearings` bearings (on `nodes` nodes) and one mesh of
    /// `slices` slices one submission holds on this device, without per-slice outputs
    /// (the dynamics' path; [`super::max_cases_per_submission`] at this executor's
    /// buffer limit).
    pub fn max_cases_per_submission(&self, bearings: usize, nodes: usize, slices: usize) -> u64 {
        let per_case = super::per_case_bytes(bearings, nodes, slices, false);
        super::max_cases_per_submission(self.limit(), &per_case)
    }

    /// Sets the longest wait for a submission (tests of the timeout; the CLI sets it
    /// for new contexts with `--device-timeout-s`).
    pub fn set_device_timeout(&mut self, timeout: std::time::Duration) {
        self.ctx.timeout = timeout;
    }

    /// Fails when an earlier call found the device failed; else runs `f`, and keeps
    /// its failure when it is the device's (not a batch refused by a limit or a rule).
    fn guarded<T>(&mut self, f: impl FnOnce(&mut Self) -> Result<T, GpuError>) -> Result<T, GpuError> {
        if let Some(m) = &self.failed {
            return Err(GpuError::Device {
                message: format!("unusable after an earlier failure: {m}"),
            });
        }
        let r = f(self);
        if let Err(e @ (GpuError::DeviceTimeout { .. } | GpuError::Readback { .. } | GpuError::Device { .. })) = &r {
            self.failed = Some(e.to_string());
        }
        r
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
        self.guarded(|s| s.set_slots_now(nodes, slots))
    }

    fn set_film_slots(&mut self, slots: &[FilmSlot]) -> Result<(), GpuError> {
        self.guarded(|s| {
            if s.film.is_none() {
                if slots.is_empty() {
                    return Ok(());
                }
                s.film = Some(FilmKernel::new(s.ctx.clone())?);
            }
            s.film.as_mut().expect("compiled").set_slots(slots)
        })
    }

    fn fields(&mut self) -> Result<Vec<f32>, GpuError> {
        self.guarded(Self::fields_now)
    }

    fn max_binding_bytes(&self) -> u64 {
        self.limit()
    }

    fn run(&mut self, b: &mut KernelBatch) -> Result<(), GpuError> {
        self.guarded(|s| s.run_now(b))
    }

    /// An executor on the same device and queue with the same compiled pipelines
    /// (no recompilation: a few 256-byte buffers), its own buffers and warm fields,
    /// this one's timeout, dispatch and binding caps, poison setting and failure.
    /// Each waits for its own submissions only, so two threads may submit in turn.
    fn sibling(&self) -> Option<Self> {
        let mut s = Self::on(self.ctx.clone(), self.reynolds.clone(), self.mesh.clone());
        s.max_groups = self.max_groups;
        s.poison = self.poison;
        s.binding_cap = self.binding_cap;
        s.failed = self.failed.clone();
        s.film = self.film.as_ref().map(FilmKernel::sibling);
        Some(s)
    }
}

impl GpuKernels {
    fn set_slots_now(&mut self, nodes: u32, slots: &[ReynoldsSlot]) -> Result<(), GpuError> {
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

    fn fields_now(&mut self) -> Result<Vec<f32>, GpuError> {
        let n = self.n_slots * self.nodes as usize;
        let bytes = (n * 4) as u64;
        let d = self.ctx.device.clone();
        self.r_stage.reserve(&d, bytes, u64::MAX)?;
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("fields") });
        if bytes > 0 {
            enc.copy_buffer_to_buffer(&self.fields.buf, 0, &self.r_stage.buf, 0, bytes);
        }
        let index = self.ctx.queue.submit([enc.finish()]);
        map_wait(&self.ctx, index, &[(&self.r_stage.buf, bytes)], "warm fields")?;
        let mut out = Vec::new();
        self.read(&self.r_stage, n, "warm fields", &mut out)?;
        Ok(out)
    }

    fn run_now(&mut self, b: &mut KernelBatch) -> Result<(), GpuError> {
        let t0 = Instant::now();
        kernel_error::check_slots(&b.queries, self.n_slots, &mut self.slot_marks)?;
        let r = Recording::of(b, self.nodes, self.max_groups);
        self.reserve(&r)?;
        let mut up = self.upload(&r, b);
        let max_groups = self.max_groups;
        match self.film.as_mut() {
            Some(f) => up += f.upload(&b.film_queries, b.film_first, max_groups)?,
            None => kernel_error::check_film(&b.film_queries, b.film_first, 0, &mut self.slot_marks)?,
        }
        let t1 = Instant::now();
        let dispatches = self.submit(&r)?;
        let t2 = Instant::now();
        self.read(&self.r_stage, r.nq, "reynolds outputs", &mut b.reynolds_out)?;
        self.read(&self.m_stage, r.nc, "mesh outputs", &mut b.mesh_out)?;
        let n_so = if r.want_slices_out { r.ns } else { 0 };
        self.read(&self.s_stage, n_so, "slice outputs", &mut b.slice_out)?;
        b.film_out.clear();
        if let Some(f) = &self.film {
            f.read(&mut b.film_out);
            self.timings.readback_bytes += f.staged().1;
        }
        let t3 = Instant::now();
        self.timings.upload_s += (t1 - t0).as_secs_f64();
        self.timings.dispatch_s += (t2 - t1).as_secs_f64();
        self.timings.readback_s += (t3 - t2).as_secs_f64();
        self.timings.submissions += 1;
        self.timings.dispatches += dispatches as u64;
        self.timings.upload_bytes += up;
        self.timings.readback_bytes += r.readback_bytes();
        Ok(())
    }
}

impl GpuKernels {
    /// Grows the buffers to the recording's sizes; a replaced buffer drops the bind
    /// groups (and the resident slices when it is the slice buffer).
    fn reserve(&mut self, r: &Recording) -> Result<(), GpuError> {
        let d = self.ctx.device.clone();
        let limit = self.limit();
        let mut changed = false;
        changed |= self.queries.reserve(&d, r.rq_bytes, limit)?;
        changed |= self.r_out.reserve(&d, r.ro_bytes, limit)?;
        self.r_stage.reserve(
            &d,
            r.ro_bytes.max((self.n_slots * self.nodes as usize * 4) as u64),
            u64::MAX,
        )?;
        changed |= self.cases.reserve(&d, r.mc_bytes, limit)?;
        if self.slices.reserve(&d, r.ms_bytes, limit)? {
            changed = true;
            self.slices_on_device = None;
        }
        changed |= self.gaps.reserve(&d, r.mg_bytes, limit)?;
        changed |= self.s_out.reserve(&d, r.so_bytes, limit)?;
        changed |= self.m_out.reserve(&d, r.mo_bytes, limit)?;
        self.s_stage.reserve(&d, r.so_bytes, u64::MAX)?;
        self.m_stage.reserve(&d, r.mo_bytes, u64::MAX)?;
        changed |= self.params.reserve(&d, r.params_bytes(), u64::MAX)?;
        if changed {
            self.r_bg = None;
            self.m_bg = None;
        }
        Ok(())
    }

    /// Writes the dispatch records and the inputs of `b` (the static slices only when
    /// they changed), poisoning the outputs when asked; returns the bytes written.
    fn upload(&mut self, r: &Recording, b: &KernelBatch) -> u64 {
        let q = self.ctx.queue.clone();
        let mut up = 0u64;
        if !r.records.is_empty() {
            q.write_buffer(&self.params.buf, 0, &r.records);
            up += r.records.len() as u64;
        }
        if r.nq > 0 {
            q.write_buffer(&self.queries.buf, 0, bytemuck::cast_slice(&b.queries));
            up += r.rq_bytes;
            self.poison_buffer(&self.r_out, r.ro_bytes);
        }
        if r.nc > 0 {
            q.write_buffer(&self.cases.buf, 0, bytemuck::cast_slice(&b.cases));
            up += r.mc_bytes;
            // The static slices only when they changed (once per step).
            let resident = b.slices_resident && self.slices_on_device == Some(r.ns);
            if r.ns > 0 && !resident {
                q.write_buffer(&self.slices.buf, 0, bytemuck::cast_slice(&b.slices));
                up += r.ms_bytes;
                self.timings.slice_upload_bytes += r.ms_bytes;
            }
            self.slices_on_device = Some(r.ns);
            if r.mg_bytes > 0 {
                q.write_buffer(&self.gaps.buf, 0, bytemuck::cast_slice(&b.gaps));
                up += r.mg_bytes;
            }
            self.poison_buffer(&self.s_out, r.so_bytes);
            self.poison_buffer(&self.m_out, r.mo_bytes);
        }
        up
    }

    /// One encoder: both kernels' dispatches, then the copies to staging; one
    /// submission, and the wait for its read-back. Returns the dispatches.
    fn submit(&mut self, r: &Recording) -> Result<u32, GpuError> {
        let d = self.ctx.device.clone();
        let q = self.ctx.queue.clone();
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
            if r.nq > 0 {
                dispatches += self.encode(&mut pass, &self.reynolds, r_bg, r.nq as u32, 0);
            }
            if r.nc > 0 {
                dispatches += self.encode(&mut pass, &self.mesh, m_bg, r.nc as u32, r.r_chunks);
            }
        }
        if r.ro_bytes > 0 {
            enc.copy_buffer_to_buffer(&self.r_out.buf, 0, &self.r_stage.buf, 0, r.ro_bytes);
        }
        if r.mo_bytes > 0 {
            enc.copy_buffer_to_buffer(&self.m_out.buf, 0, &self.m_stage.buf, 0, r.mo_bytes);
        }
        if r.so_bytes > 0 {
            enc.copy_buffer_to_buffer(&self.s_out.buf, 0, &self.s_stage.buf, 0, r.so_bytes);
        }
        // The 2-D film fields (their own passes and buffers) in the same submission.
        if let Some(f) = self.film.as_mut() {
            dispatches += f.encode(&mut enc);
        }
        let index = q.submit([enc.finish()]);
        let film_staged = self.film.as_ref().map_or((&self.r_stage.buf, 0), |f| f.staged());
        map_wait(
            &self.ctx,
            index,
            &[
                (&self.r_stage.buf, r.ro_bytes),
                (&self.m_stage.buf, r.mo_bytes),
                (&self.s_stage.buf, r.so_bytes),
                film_staged,
            ],
            "kernel outputs",
        )?;
        Ok(dispatches)
    }
}
