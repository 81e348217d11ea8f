//! One Newton iteration of a batch on the batch-kernel backend ([`Backend::evaluate`]):
//! the slots checked, the bearing queries packed to f32 (in parallel), the mesh states
//! and gaps packed (the static slices too unless pinned by [`Backend::mesh_step`]),
//! one submission, and the answers unpacked to SI.

use super::batch_backend::BatchBackend;
use super::film_pack;
use super::mesh_pack as mesh_kernel_pack;
use super::reynolds_pack as reynolds_kernel;
use super::{Backend, BearingAnswer, BearingQuery, MeshAnswer, MeshQuery};
use crate::bearing::{Bearing, BearingError};
use crate::gear::{Mat12, Vec12};
use crate::gpu::KernelExecutor;
use crate::kernels::mesh_contact as mesh_kernel;
use rayon::prelude::*;

impl<E: KernelExecutor + 'static> Backend for BatchBackend<E> {
    fn name(&self) -> String {
        self.exec.name()
    }

    /// A backend on the executor's sibling ([`KernelExecutor::sibling`]: the same
    /// device, buffers of its own), with this one's grid and per-slice-output setting.
    fn split(&self) -> Option<Box<dyn Backend>> {
        let mut b = BatchBackend::with_executor(self.exec.sibling()?);
        b.nodes = self.nodes;
        b.slice_outputs = self.slice_outputs;
        Some(Box::new(b))
    }

    fn failure(&self) -> Option<String> {
        self.last_error.clone()
    }

    /// The cases whose 2-D film fields fit one of the executor's bindings.
    fn max_cases(&self, cfg: &crate::config::RigConfig) -> Option<usize> {
        super::film_batch::max_film_cases(cfg, self.exec.max_binding_bytes())
    }

    /// Declares a Reynolds slot per bearing (numbered as the bearings; a placeholder
    /// for a bearing on the 2-D film, never queried) and a film slot per bearing on the
    /// 2-D film, on its own grid.
    fn set_bearings(&mut self, bearings: &[Bearing]) -> Result<(), BearingError> {
        let mut slots = Vec::with_capacity(bearings.len());
        let mut film_slots = Vec::new();
        let mut film_of = Vec::with_capacity(bearings.len());
        for b in bearings {
            if b.model == crate::config::FilmModel::Jfo2d {
                let g = &b.film_grid;
                film_of.push(film_slots.len() as u32);
                film_slots.push(film_pack::slot_of(b, g.circumferential, g.axial)?);
                slots.push(Default::default());
            } else {
                film_of.push(u32::MAX);
                slots.push(reynolds_kernel::slot_of(b, self.nodes)?);
            }
        }
        let name = self.exec.name();
        let backend_error = |e: crate::gpu::GpuError| BearingError::Backend {
            bearing: bearings.first().map(|b| b.name.clone()).unwrap_or_default(),
            backend: name.clone(),
            message: e.to_string(),
        };
        self.exec.set_slots(self.nodes as u32, &slots).map_err(backend_error)?;
        self.exec.set_film_slots(&film_slots).map_err(backend_error)?;
        self.film.set_slots(film_of);
        self.bearings = bearings.to_vec();
        self.pinned.clear();
        self.resident = false;
        Ok(())
    }

    fn mesh_step(&mut self, queries: &[MeshQuery<'_>]) {
        let t0 = std::time::Instant::now();
        self.pinned.clear();
        self.resident = false;
        let limit = self.exec.max_binding_bytes();
        let slice_bytes = std::mem::size_of::<mesh_kernel::MeshSlice>() as u64;
        let total: usize = queries.iter().map(|q| q.slices.len()).sum();
        if queries.is_empty() || total as u64 * slice_bytes > limit {
            // Nothing to keep, or beyond one binding: every call packs its slices.
            return;
        }
        mesh_kernel_pack::pack_slices(queries, &mut self.batch.slices);
        let mut first = 0u32;
        for q in queries {
            self.pinned.push((q.slices.as_ptr() as usize, q.slices.len(), first));
            first += q.slices.len() as u32;
        }
        self.host.pack_slices_s += t0.elapsed().as_secs_f64();
        self.host.mesh_steps += 1;
    }

    fn bearings(&mut self, slots: &[usize], queries: &[BearingQuery], out: &mut [Result<BearingAnswer, BearingError>]) {
        self.evaluate(slots, queries, out, &[], &mut []);
    }

    fn mesh_contact(&mut self, queries: &[MeshQuery<'_>], out: &mut [MeshAnswer]) {
        self.evaluate(&[], &[], &mut [], queries, out);
    }

    fn evaluate(
        &mut self,
        slots: &[usize],
        queries: &[BearingQuery],
        out: &mut [Result<BearingAnswer, BearingError>],
        mesh_queries: &[MeshQuery<'_>],
        mesh_out: &mut [MeshAnswer],
    ) {
        let t0 = std::time::Instant::now();
        self.check_slots(slots, out);
        self.film
            .prepare(&self.bearings, &mut self.index, &mut self.batch, (slots, queries), out);
        self.prepare_queries(slots, queries, out);
        self.pack_mesh(mesh_queries);
        self.host.pack_s += t0.elapsed().as_secs_f64();
        self.last_error = None;
        if let Err(e) = self.run_split() {
            let msg = e.to_string();
            self.fail_all(slots, out, &msg);
            // The mesh has no error channel: NaN answers make the case's Newton fail.
            for o in mesh_out.iter_mut() {
                *o = MeshAnswer {
                    stiffness: Mat12::from_element(f64::NAN),
                    force: Vec12::from_element(f64::NAN),
                    active: 0,
                    active_set: 0,
                };
            }
            self.last_error = Some(msg);
            return;
        }
        let t2 = std::time::Instant::now();
        self.unpack(slots, queries, out, mesh_out);
        self.host.unpack_s += t2.elapsed().as_secs_f64();
    }
}

impl<E: KernelExecutor> BatchBackend<E> {
    /// The serial pass of a call: each query's slot declared and distinct within the
    /// call (else its answer is [`BearingError::Backend`]); the valid ones listed in
    /// `index`, `kpos` reset.
    fn check_slots(&mut self, slots: &[usize], out: &mut [Result<BearingAnswer, BearingError>]) {
        self.calls += 1;
        self.slot_call.resize(self.bearings.len(), 0);
        // Serial pass: declared and distinct slots; then the queries in parallel.
        self.index.clear();
        self.kpos.clear();
        self.kpos.resize(slots.len(), u32::MAX);
        for (i, s) in slots.iter().enumerate() {
            let Some(b) = self.bearings.get(*s) else {
                out[i] = Err(BearingError::Backend {
                    bearing: format!("slot {s}"),
                    backend: self.exec.name(),
                    message: format!("bearing slot {s} not declared ({} slots)", self.bearings.len()),
                });
                continue;
            };
            if self.slot_call[*s] == self.calls {
                // Two queries of one slot would race on its warm field on the device.
                out[i] = Err(BearingError::Backend {
                    bearing: b.name.clone(),
                    backend: self.exec.name(),
                    message: format!("bearing slot {s} queried twice in one submission"),
                });
                continue;
            }
            self.slot_call[*s] = self.calls;
            self.index.push(i);
        }
    }

    /// The listed bearing queries in f32 (`batch.queries`, in parallel over a large
    /// batch) with their rates; a query that cannot be prepared gets its error and is
    /// compacted away (`kpos[i]`: its index in `batch.queries`).
    fn prepare_queries(
        &mut self,
        slots: &[usize],
        queries: &[BearingQuery],
        out: &mut [Result<BearingAnswer, BearingError>],
    ) {
        let n = self.index.len();
        self.batch.queries.clear();
        self.batch.queries.resize(n, Default::default());
        self.rates.clear();
        self.rates.resize(n, 0.0);
        self.prep.clear();
        self.prep.resize_with(n, || None);
        {
            let (bearings, index) = (&self.bearings, &self.index);
            let prep_one = |k: usize,
                            kq: &mut crate::kernels::reynolds::ReynoldsQuery,
                            rate: &mut f64,
                            e: &mut Option<BearingError>| {
                let i = index[k];
                match reynolds_kernel::prepare(&bearings[slots[i]], slots[i] as u32, &queries[i]) {
                    Ok((q, r)) => (*kq, *rate) = (q, r),
                    Err(err) => *e = Some(err),
                }
            };
            let work = self
                .batch
                .queries
                .iter_mut()
                .zip(self.rates.iter_mut())
                .zip(self.prep.iter_mut());
            if n < 4 * mesh_kernel_pack::PARALLEL_CASES {
                work.enumerate().for_each(|(k, ((q, r), e))| prep_one(k, q, r, e));
            } else {
                self.batch
                    .queries
                    .par_iter_mut()
                    .zip(self.rates.par_iter_mut())
                    .zip(self.prep.par_iter_mut())
                    .enumerate()
                    .with_min_len(mesh_kernel_pack::PARALLEL_CASES)
                    .for_each(|(k, ((q, r), e))| prep_one(k, q, r, e));
            }
        }
        // Compact the failed ones away (rare: non-finite or touching journals).
        let mut kept = 0;
        for k in 0..n {
            let i = self.index[k];
            if let Some(e) = self.prep[k].take() {
                out[i] = Err(e);
                continue;
            }
            self.batch.queries[kept] = self.batch.queries[k];
            self.rates[kept] = self.rates[k];
            self.index[kept] = i;
            self.kpos[i] = kept as u32;
            kept += 1;
        }
        self.batch.queries.truncate(kept);
        self.rates.truncate(kept);
        self.index.truncate(kept);
    }

    /// The mesh queries packed: the states and gaps, and the static slices unless
    /// pinned by [`Backend::mesh_step`].
    fn pack_mesh(&mut self, mesh_queries: &[MeshQuery<'_>]) {
        // Mesh: the states and gaps, and the static slices unless pinned by mesh_step.
        let flags = self.mesh_flags();
        if self.match_pinned(mesh_queries) {
            mesh_kernel_pack::pack_states(
                mesh_queries,
                &self.firsts,
                flags,
                &mut self.batch.cases,
                &mut self.batch.gaps,
                &mut self.refs,
            );
        } else {
            let t = std::time::Instant::now();
            self.pinned.clear();
            self.resident = false;
            mesh_kernel_pack::pack(
                mesh_queries,
                flags,
                &mut self.batch.cases,
                &mut self.batch.slices,
                &mut self.batch.gaps,
                &mut self.refs,
            );
            self.host.pack_slices_s += t.elapsed().as_secs_f64();
        }
    }

    /// The answers of a run in SI: the bearings' (in parallel over a large batch) and
    /// the meshes'.
    fn unpack(
        &self,
        slots: &[usize],
        queries: &[BearingQuery],
        out: &mut [Result<BearingAnswer, BearingError>],
        mesh_out: &mut [MeshAnswer],
    ) {
        {
            let (bearings, kpos, rates, ro) = (&self.bearings, &self.kpos, &self.rates, &self.batch.reynolds_out);
            let nodes = self.nodes;
            let unpack = |i: usize, o: &mut Result<BearingAnswer, BearingError>| {
                let k = kpos[i];
                if k != u32::MAX {
                    let k = k as usize;
                    *o = reynolds_kernel::answer(&bearings[slots[i]], nodes, &queries[i], rates[k], &ro[k]);
                }
            };
            if out.len() < 4 * mesh_kernel_pack::PARALLEL_CASES {
                out.iter_mut().enumerate().for_each(|(i, o)| unpack(i, o));
            } else {
                out.par_iter_mut()
                    .enumerate()
                    .with_min_len(mesh_kernel_pack::PARALLEL_CASES)
                    .for_each(|(i, o)| unpack(i, o));
            }
        }
        self.film.unpack(&self.bearings, &self.batch, (slots, queries), out);
        mesh_kernel_pack::answers(&self.batch.mesh_out, &self.refs, mesh_out);
    }
}
