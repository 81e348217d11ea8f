//! The 2-D film kernel on the device (`shaders/film2d.wgsl`): one submission per
//! call, one workgroup per field, the slots' warm fields kept on the device between
//! calls. Standalone (not yet part of the batch backend's submission): the parity
//! tests and `gearsweep bench --films` drive it.

use super::buffers::{map_wait, Grow, OUTPUT, STAGING, STORAGE};
use super::pipeline::{kernel, Kernel};
use super::{GpuContext, GpuError};
use crate::kernels::film2d::{FilmOut, FilmQuery, FilmSlot, MAX_FILM_NODES};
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
}

impl FilmKernel {
    /// Compiles the kernel on `ctx`.
    pub fn new(ctx: GpuContext) -> Result<Self, GpuError> {
        let kernel = kernel(&ctx, "film2d", FILM2D_WGSL, &[true, true, false, false])?;
        let d = &ctx.device;
        let uniform = wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST;
        Ok(FilmKernel {
            slots: Grow::new(d, "film slots", STORAGE),
            queries: Grow::new(d, "film queries", STORAGE),
            fields: Grow::new(d, "film fields", OUTPUT),
            outs: Grow::new(d, "film outputs", OUTPUT),
            params: Grow::new(d, "film dispatch records", uniform),
            staging: Grow::new(d, "film staging", STAGING),
            kernel,
            ctx,
            n_slots: 0,
        })
    }

    /// The adapter's name.
    pub fn name(&self) -> String {
        format!("gpu ({})", self.ctx.info.name)
    }

    /// Declares the slots; every slot's field starts cold (P̂ = 0, s = 1).
    pub fn set_slots(&mut self, slots: &[FilmSlot]) -> Result<(), GpuError> {
        let limit = self.ctx.limits.max_storage_buffer_binding_size;
        let d = &self.ctx.device;
        self.slots.reserve(d, std::mem::size_of_val(slots) as u64, limit)?;
        self.ctx
            .queue
            .write_buffer(&self.slots.buf, 0, bytemuck::cast_slice(slots));
        let mut cold = vec![0.0f32; 2 * MAX_FILM_NODES * slots.len()];
        for f in cold.chunks_mut(2 * MAX_FILM_NODES) {
            f[MAX_FILM_NODES..].iter_mut().for_each(|v| *v = 1.0);
        }
        self.fields.reserve(d, (cold.len() * 4) as u64, limit)?;
        self.ctx
            .queue
            .write_buffer(&self.fields.buf, 0, bytemuck::cast_slice(&cold));
        self.n_slots = slots.len();
        Ok(())
    }

    /// Solves every query (each on its own slot, at most once per call) in one
    /// submission; returns the outputs in query order.
    pub fn solve(&mut self, queries: &[FilmQuery]) -> Result<Vec<FilmOut>, GpuError> {
        let nq = queries.len();
        if nq == 0 {
            return Ok(Vec::new());
        }
        let d = &self.ctx.device;
        let limit = self.ctx.limits.max_storage_buffer_binding_size;
        let max_groups = self.ctx.limits.max_compute_workgroups_per_dimension;
        let chunks = (nq as u32).div_ceil(max_groups);
        let mut rec = vec![0u8; (chunks as u64 * PARAMS_STRIDE) as usize];
        for c in 0..chunks {
            let p = DispatchParams {
                base: c * max_groups,
                count: nq as u32,
                nodes: 0,
                reserved: 0,
            };
            let at = (c as u64 * PARAMS_STRIDE) as usize;
            rec[at..at + 16].copy_from_slice(bytemuck::bytes_of(&p));
        }
        let out_bytes = (nq * std::mem::size_of::<FilmOut>()) as u64;
        self.queries.reserve(d, std::mem::size_of_val(queries) as u64, limit)?;
        self.outs.reserve(d, out_bytes, limit)?;
        self.params.reserve(d, rec.len() as u64, u64::MAX)?;
        self.staging.reserve(d, out_bytes, u64::MAX)?;
        self.ctx
            .queue
            .write_buffer(&self.queries.buf, 0, bytemuck::cast_slice(queries));
        self.ctx.queue.write_buffer(&self.params.buf, 0, &rec);
        fn entry(b: u32, buf: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
            wgpu::BindGroupEntry {
                binding: b,
                resource: buf.as_entire_binding(),
            }
        }
        let group = d.create_bind_group(&wgpu::BindGroupDescriptor {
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
        });
        let mut enc = d.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("film2d") });
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some(self.kernel.name),
                timestamp_writes: None,
            });
            pass.set_pipeline(&self.kernel.pipeline);
            for c in 0..chunks {
                pass.set_bind_group(0, &group, &[(c as u64 * PARAMS_STRIDE) as u32]);
                pass.dispatch_workgroups((nq as u32 - c * max_groups).min(max_groups), 1, 1);
            }
        }
        enc.copy_buffer_to_buffer(&self.outs.buf, 0, &self.staging.buf, 0, out_bytes);
        let submission = self.ctx.queue.submit(Some(enc.finish()));
        map_wait(&self.ctx, submission, &[(&self.staging.buf, out_bytes)], "film outputs")?;
        let out = {
            let view = self.staging.buf.slice(0..out_bytes).get_mapped_range();
            bytemuck::cast_slice::<u8, FilmOut>(&view).to_vec()
        };
        self.staging.buf.unmap();
        Ok(out)
    }
}
