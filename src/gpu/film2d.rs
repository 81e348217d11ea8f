//! The 2-D film kernel on the device (`shaders/film2d.wgsl`): one workgroup per field,
//! the slots' warm fields kept on the device between calls. The batch executor
//! ([`super::GpuKernels`]) records it in the same submission as the Reynolds and mesh
//! kernels ([`FilmKernel::upload`], [`FilmKernel::encode`], [`FilmKernel::read`]);
//! [`FilmKernel::solve`] runs it alone (the parity tests, `gearsweep bench --films`).
//!
//! A batch is two dispatches in two compute passes: first the fields that store their
//! slot's warm field (at most one per slot), then the perturbed fields of the tangents
//! ([`crate::kernels::film2d::FILM_NO_STORE`]), which start from the field the first
//! pass left, as the twin's serial order does.

use super::buffers::{map_wait, Grow, OUTPUT, STAGING, STORAGE};
use super::pipeline::{kernel, Kernel};
use super::{GpuContext, GpuError};
use crate::kernels::error::check_film;
use crate::kernels::film2d::{cold_fields, FilmOut, FilmQuery, FilmSlot};
use crate::kernels::{DispatchParams, FILM2D_WGSL, PARAMS_STRIDE};

/// The film kernel on one device, with its slots' fields resident.
#[derive(Debug)]
pub struct FilmKernel {
    ctx: GpuContext,
    kernel: Kernel,
    slots: Grow,
    queries: Grow,
    fields: Grow,
    outs: Grow,
    params: Grow,
    staging: Grow,
    n_slots: usize,
    group: Option<wgpu::BindGroup>,
    /// The dispatches of the uploaded batch: (first query, queries, record) per chunk.
    chunks: Vec<(u32, u32, u32, bool)>,
    /// Queries of the uploaded batch.
    nq: usize,
    marks: Vec<u32>,
}

impl FilmKernel {
    /// Compiles the kernel on `ctx`.
    pub fn new(ctx: GpuContext) -> Result<Self, GpuError> {
        let kernel = kernel(&ctx, "film2d", FILM2D_WGSL, &[true, true, false, false])?;
        Ok(Self::on(ctx, kernel))
    }

    /// The kernel `kernel` (compiled on `ctx`'s device) with empty buffers, no slots.
    pub(super) fn on(ctx: GpuContext, kernel: Kernel) -> Self {
        let d = &ctx.device;
        let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
        FilmKernel {
            slots: Grow::new(d, "film slots", STORAGE),
            queries: Grow::new(d, "film queries", STORAGE),
            fields: Grow::new(d, "film fields", OUTPUT),
            outs: Grow::new(d, "film outputs", OUTPUT),
            params: Grow::new(d, "film dispatch records", uniform),
            staging: Grow::new(d, "film staging", STAGING),
            kernel,
            ctx,
            n_slots: 0,
            group: None,
            chunks: Vec::new(),
            nq: 0,
            marks: Vec::new(),
        }
    }

    /// The same kernel on the same device, buffers of its own, no slots (a sibling
    /// executor's).
    pub(super) fn sibling(&self) -> Self {
        Self::on(self.ctx.clone(), self.kernel.clone())
    }

    /// The adapter's name.
    pub fn name(&self) -> String {
        format!("gpu ({})", self.ctx.info.name)
    }

    fn limit(&self) -> u64 {
        super::buffer_limit(&self.ctx.limits)
    }

    /// Declares the slots; every slot's field starts cold (P̂ = 0, s = 1).
    pub fn set_slots(&mut self, slots: &[FilmSlot]) -> Result<(), GpuError> {
        let limit = self.limit();
        let d = self.ctx.device.clone();
        let cold = cold_fields(slots.len());
        self.group = None;
        self.slots.reserve(&d, std::mem::size_of_val(slots) as u64, limit)?;
        self.fields.reserve(&d, (cold.len() * 4) as u64, limit)?;
        if !slots.is_empty() {
            self.ctx
                .queue
                .write_buffer(&self.slots.buf, 0, bytemuck::cast_slice(slots));
            self.ctx
                .queue
                .write_buffer(&self.fields.buf, 0, bytemuck::cast_slice(&cold));
        }
        self.n_slots = slots.len();
        Ok(())
    }

    /// Checks `queries` (the first `first` store their fields, the rest are perturbed,
    /// [`check_film`]) and writes them and their dispatch records to the device, at
    /// most `max_groups` workgroups per dispatch. Returns the bytes written.
    pub(super) fn upload(&mut self, queries: &[FilmQuery], first: usize, max_groups: u32) -> Result<u64, GpuError> {
        check_film(queries, first, self.n_slots, &mut self.marks)?;
        self.nq = queries.len();
        self.chunks.clear();
        if queries.is_empty() {
            return Ok(0);
        }
        let mut rec = Vec::new();
        for (lo, hi, second) in [(0, first, false), (first, queries.len(), true)] {
            let mut at = lo;
            while at < hi {
                let groups = ((hi - at) as u32).min(max_groups);
                let p = DispatchParams {
                    base: at as u32,
                    count: hi as u32,
                    nodes: 0,
                    reserved: 0,
                };
                self.chunks.push((at as u32, groups, self.chunks.len() as u32, second));
                rec.extend_from_slice(bytemuck::bytes_of(&p));
                rec.resize(self.chunks.len() * PARAMS_STRIDE as usize, 0);
                at += groups as usize;
            }
        }
        let d = self.ctx.device.clone();
        let limit = self.limit();
        let out_bytes = self.out_bytes();
        let mut changed = self.queries.reserve(&d, std::mem::size_of_val(queries) as u64, limit)?;
        changed |= self.outs.reserve(&d, out_bytes, limit)?;
        changed |= self.params.reserve(&d, rec.len() as u64, u64::MAX)?;
        self.staging.reserve(&d, out_bytes, u64::MAX)?;
        if changed {
            self.group = None;
        }
        let q = &self.ctx.queue;
        q.write_buffer(&self.queries.buf, 0, bytemuck::cast_slice(queries));
        q.write_buffer(&self.params.buf, 0, &rec);
        Ok((std::mem::size_of_val(queries) + rec.len()) as u64)
    }

    fn out_bytes(&self) -> u64 {
        (self.nq * std::mem::size_of::<FilmOut>()) as u64
    }

    /// Records the uploaded batch on `enc`: the storing fields' pass, the perturbed
    /// fields' pass, the copy of the outputs to staging. Returns the dispatches.
    pub(super) fn encode(&mut self, enc: &mut wgpu::CommandEncoder) -> u32 {
        if self.nq == 0 {
            return 0;
        }
        if self.group.is_none() {
            self.group = Some(self.bind());
        }
        let group = self.group.as_ref().expect("bound");
        for second in [false, true] {
            if !self.chunks.iter().any(|c| c.3 == second) {
                continue;
            }
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(if second { "film2d perturbed" } else { "film2d" }),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.kernel.pipeline);
            for &(_, groups, record, _) in self.chunks.iter().filter(|c| c.3 == second) {
                pass.set_bind_group(0, group, &[(record as u64 * PARAMS_STRIDE) as u32]);
                pass.dispatch_workgroups(groups, 1, 1);
            }
        }
        let bytes = self.out_bytes();
        enc.copy_buffer_to_buffer(&self.outs.buf, 0, &self.staging.buf, 0, bytes);
        self.chunks.len() as u32
    }

    /// The staging buffer and the bytes the encoded batch copies to it (for the wait).
    pub(super) fn staged(&self) -> (&wgpu::Buffer, u64) {
        (&self.staging.buf, self.out_bytes())
    }

    /// The outputs of the batch, after the wait for its submission.
    pub(super) fn read(&self, out: &mut Vec<FilmOut>) {
        out.clear();
        let bytes = self.out_bytes();
        if bytes == 0 {
            return;
        }
        {
            let view = self.staging.buf.slice(0..bytes).get_mapped_range();
            out.extend_from_slice(bytemuck::cast_slice(&view));
        }
        self.staging.buf.unmap();
    }

    fn bind(&self) -> wgpu::BindGroup {
        fn entry(b: u32, buf: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
            wgpu::BindGroupEntry {
                binding: b,
                resource: buf.as_entire_binding(),
            }
        }
        self.ctx.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("film2d"),
            layout: &self.kernel.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: &self.params.buf,
                        offset: 0,
                        size: wgpu::BufferSize::new(std::mem::size_of::<DispatchParams>() as u64),
                    }),
                },
                entry(1, &self.slots.buf),
                entry(2, &self.queries.buf),
                entry(3, &self.fields.buf),
                entry(4, &self.outs.buf),
            ],
        })
    }

    /// Solves `queries` alone in one submission (the first `first` storing their
    /// slot's field, each slot at most once among them; the rest perturbed, from the
    /// field the first left); returns the outputs in query order.
    pub fn solve_split(&mut self, queries: &[FilmQuery], first: usize) -> Result<Vec<FilmOut>, GpuError> {
        let max_groups = self.ctx.limits.max_compute_workgroups_per_dimension;
        self.upload(queries, first, max_groups)?;
        let mut out = Vec::new();
        if queries.is_empty() {
            return Ok(out);
        }
        let mut enc = self
            .ctx
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("film2d") });
        self.encode(&mut enc);
        let submission = self.ctx.queue.submit(Some(enc.finish()));
        map_wait(&self.ctx, submission, &[self.staged()], "film outputs")?;
        self.read(&mut out);
        Ok(out)
    }

    /// Solves every query (each on its own slot, at most once per call) in one
    /// submission; returns the outputs in query order.
    pub fn solve(&mut self, queries: &[FilmQuery]) -> Result<Vec<FilmOut>, GpuError> {
        self.solve_split(queries, queries.len())
    }
}
