//! The batch interface between the time integrator and the kernels that evaluate
//! the nonlinear forces of all cases at once: journal-bearing fields (with the
//! perturbed fields the Jacobian needs) and mesh-slice contacts.
//!
//! The integrator advances a batch of cases in lockstep; at each Newton iteration
//! it issues ONE [`Backend::bearings`] call for all bearings of all cases and ONE
//! [`Backend::mesh_contact`] call for all cases' slices. [`CpuBackend`] evaluates
//! them on all cores (rayon) with the f64 reference solvers; [`BatchBackend`]
//! evaluates them with the f32 batch kernels of [`crate::kernels`], on the GPU
//! ([`GpuBackend`]) or with their CPU twins ([`TwinBackend`]), both kernels in one
//! submission per Newton iteration ([`Backend::evaluate`]).

pub mod factory;
pub mod mesh_pack;
pub mod reynolds_pack;

pub use crate::batch::{BearingAnswer, BearingQuery, MeshAnswer, MeshQuery};
pub use factory::{build as build_backend, BackendChoice};

use crate::bearing::{Bearing, BearingError, ReynoldsSolver, DEFAULT_NODES};
use crate::gear::{Mat12, MeshModel, Vec12};
use crate::gpu::KernelExecutor;
use crate::kernels::{mesh_contact as mesh_kernel, KernelBatch};
use mesh_pack as mesh_kernel_pack;
use rayon::prelude::*;
use reynolds_pack as reynolds_kernel;

/// Evaluates the nonlinear forces of a batch.
pub trait Backend: Send {
    /// Name (and adapter) for logs and result records.
    fn name(&self) -> String;
    /// Declares the bearings of the batch, in slot order (case-major). Warm-start
    /// fields are kept per slot across calls.
    fn set_bearings(&mut self, bearings: &[Bearing]) -> Result<(), BearingError>;
    /// Evaluates `queries[i]` in slot `slots[i]`; `None` entries are skipped.
    fn bearings(&mut self, slots: &[usize], queries: &[BearingQuery], out: &mut [Result<BearingAnswer, BearingError>]);
    /// Evaluates every case's mesh contact.
    fn mesh_contact(&mut self, queries: &[MeshQuery<'_>], out: &mut [MeshAnswer]);
    /// One Newton iteration of the batch: [`Backend::bearings`] then
    /// [`Backend::mesh_contact`]. A batch backend overrides it to evaluate both in
    /// one submission.
    fn evaluate(
        &mut self,
        slots: &[usize],
        queries: &[BearingQuery],
        out: &mut [Result<BearingAnswer, BearingError>],
        mesh_queries: &[MeshQuery<'_>],
        mesh_out: &mut [MeshAnswer],
    ) {
        self.bearings(slots, queries, out);
        self.mesh_contact(mesh_queries, mesh_out);
    }
    /// A fresh backend of the same kind for ONE case that runs on its own thread,
    /// where the cases of a batch need not advance in lockstep; `None` (the default,
    /// the batch backends): the batch runs in lockstep on this backend, one call per
    /// Newton iteration. The CPU backend gives one: its warm starts are per slot and
    /// each query is answered from its own slot alone, so a case in a backend of its
    /// own gets the same answers, bit for bit, as in a shared one.
    fn for_one_case(&self) -> Option<Box<dyn Backend>> {
        None
    }
}

/// A bearing slot: the solver owning the warm field and a scratch solver for
/// forward-difference Jacobians where the analytic tangent is not available (so they
/// never disturb the warm start).
#[derive(Debug, Clone)]
struct Slot {
    base: ReynoldsSolver,
    scratch: ReynoldsSolver,
}

/// The multi-core CPU backend (f64 reference solvers).
#[derive(Debug, Default)]
pub struct CpuBackend {
    slots: Vec<Slot>,
    nodes: usize,
    /// Evaluate on the calling thread (a backend of one case, [`Backend::for_one_case`]:
    /// the parallelism is over the cases, and a nested fork-join per Newton iteration
    /// would only add its cost and let a waiting thread start another case).
    serial: bool,
}

impl CpuBackend {
    /// A CPU backend with the default Reynolds grid.
    pub fn new() -> Self {
        CpuBackend {
            slots: Vec::new(),
            nodes: DEFAULT_NODES,
            serial: false,
        }
    }
}

/// Relative perturbation of the journal position (of the clearance) and velocity
/// (of c·|ω|) for the forward-difference Jacobian.
const PERTURBATION: f64 = 1e-5;

fn evaluate(slot: &mut Slot, q: &BearingQuery) -> Result<BearingAnswer, BearingError> {
    let s = slot.base.force(q.pos, q.vel, q.omega, q.mu)?;
    let mut a = BearingAnswer {
        force: s.force,
        eccentricity_ratio: s.eccentricity_ratio,
        min_film_thickness: s.min_film_thickness,
        max_pressure: s.max_pressure,
        iterations: s.iterations,
        ..Default::default()
    };
    if q.jacobian {
        if let Some((dfdx, dfdv)) = slot.base.tangent(q.omega, q.mu) {
            a.dfdx = dfdx;
            a.dfdv = dfdv;
            return Ok(a);
        }
        let c = slot.base.bearing().clearance;
        let hx = PERTURBATION * c;
        let hv = PERTURBATION * c * q.omega.abs().max(1.0);
        for j in 0..2 {
            let mut p = q.pos;
            p[j] += hx;
            let sp = slot.scratch.force(p, q.vel, q.omega, q.mu)?;
            let mut v = q.vel;
            v[j] += hv;
            let sv = slot.scratch.force(q.pos, v, q.omega, q.mu)?;
            for i in 0..2 {
                a.dfdx[i][j] = (sp.force[i] - s.force[i]) / hx;
                a.dfdv[i][j] = (sv.force[i] - s.force[i]) / hv;
            }
            a.iterations += sp.iterations + sv.iterations;
        }
    }
    Ok(a)
}

impl Backend for CpuBackend {
    fn name(&self) -> String {
        format!("cpu ({} threads)", rayon::current_num_threads())
    }

    fn set_bearings(&mut self, bearings: &[Bearing]) -> Result<(), BearingError> {
        self.slots = bearings
            .iter()
            .map(|b| {
                let base = ReynoldsSolver::new(b.clone(), self.nodes, crate::bearing::Method::ActiveSet)?;
                Ok(Slot {
                    scratch: base.clone(),
                    base,
                })
            })
            .collect::<Result<_, BearingError>>()?;
        Ok(())
    }

    fn bearings(&mut self, slots: &[usize], queries: &[BearingQuery], out: &mut [Result<BearingAnswer, BearingError>]) {
        if self.serial {
            for (i, ((s, q), o)) in slots.iter().zip(queries).zip(out.iter_mut()).enumerate() {
                assert!(
                    !slots[..i].contains(s),
                    "each bearing slot queried at most once per call"
                );
                *o = evaluate(&mut self.slots[*s], q);
            }
            return;
        }
        // Slots are distinct, so each query gets exclusive access to its slot.
        let mut refs: Vec<Option<&mut Slot>> = self.slots.iter_mut().map(Some).collect();
        let mut work: Vec<(&mut Slot, &BearingQuery, &mut Result<BearingAnswer, BearingError>)> =
            Vec::with_capacity(slots.len());
        for ((s, q), o) in slots.iter().zip(queries).zip(out.iter_mut()) {
            let slot = refs[*s]
                .take()
                .expect("each bearing slot queried at most once per call");
            work.push((slot, q, o));
        }
        work.par_iter_mut().for_each(|(slot, q, o)| **o = evaluate(slot, q));
    }

    fn mesh_contact(&mut self, queries: &[MeshQuery<'_>], out: &mut [MeshAnswer]) {
        // By contact line (moments of the compressed slices), equal to the per-slice
        // sums up to rounding; the f32 kernels and their twin stay per slice.
        let contact = |q: &MeshQuery<'_>, o: &mut MeshAnswer| {
            let (stiffness, force, active) = MeshModel::contact_matrices_by_lines(q.slices, &q.x);
            *o = MeshAnswer {
                stiffness,
                force,
                active,
            };
        };
        if self.serial {
            queries.iter().zip(out.iter_mut()).for_each(|(q, o)| contact(q, o));
        } else {
            queries
                .par_iter()
                .zip(out.par_iter_mut())
                .for_each(|(q, o)| contact(q, o));
        }
    }

    fn for_one_case(&self) -> Option<Box<dyn Backend>> {
        Some(Box::new(CpuBackend {
            slots: Vec::new(),
            nodes: self.nodes,
            serial: true,
        }))
    }
}

/// The batch-kernel backend: f32 Reynolds and mesh-contact kernels run by an
/// executor (the GPU, or the CPU twins), SI conversion in f64 on the host.
#[derive(Debug)]
pub struct BatchBackend<E: KernelExecutor> {
    exec: E,
    bearings: Vec<Bearing>,
    nodes: usize,
    batch: KernelBatch,
    rates: Vec<f64>,
    index: Vec<usize>,
    last_error: Option<String>,
    reynolds_kept: Vec<crate::kernels::reynolds::ReynoldsOut>,
    refs: Vec<Vec12>,
    /// Per slot, the number of the last call that queried it (duplicate check).
    slot_call: Vec<u64>,
    /// Calls of [`Backend::evaluate`] so far.
    calls: u64,
}

/// The GPU backend.
pub type GpuBackend = BatchBackend<crate::gpu::GpuKernels>;
/// The CPU-twin backend (serial f32, the GPU's reference).
pub type TwinBackend = BatchBackend<crate::kernels::TwinKernels>;

impl<E: KernelExecutor> BatchBackend<E> {
    /// A backend on `exec` with the default Reynolds grid.
    pub fn with_executor(exec: E) -> Self {
        BatchBackend {
            exec,
            bearings: Vec::new(),
            nodes: DEFAULT_NODES,
            batch: KernelBatch::default(),
            rates: Vec::new(),
            index: Vec::new(),
            last_error: None,
            reynolds_kept: Vec::new(),
            refs: Vec::new(),
            slot_call: Vec::new(),
            calls: 0,
        }
    }

    /// The executor's error of the last call, if it failed (then every bearing
    /// answer of that call is [`BearingError::Backend`] and every mesh answer NaN).
    pub fn last_error(&self) -> Option<&str> {
        self.last_error.as_deref()
    }

    /// The executor (timers, poison and split settings).
    pub fn executor_mut(&mut self) -> &mut E {
        &mut self.exec
    }

    /// Runs the batch in one submission, or, when the mesh slices exceed the
    /// device's binding limit, the fields with the first group of cases and then
    /// the other groups, each group's slices within the limit.
    fn run_split(&mut self) -> Result<(), crate::gpu::GpuError> {
        let limit = self.exec.max_binding_bytes();
        let slice_bytes = std::mem::size_of::<mesh_kernel::MeshSlice>() as u64;
        if (self.batch.slices.len() as u64).saturating_mul(slice_bytes) <= limit {
            return self.exec.run(&mut self.batch);
        }
        let cases = std::mem::take(&mut self.batch.cases);
        let slices = std::mem::take(&mut self.batch.slices);
        let (mut mesh_out, mut slice_out) = (Vec::with_capacity(cases.len()), Vec::with_capacity(slices.len()));
        let mut start = 0;
        let mut first_group = true;
        while start < cases.len() || first_group {
            let mut end = start;
            let mut bytes = 0u64;
            while end < cases.len() && bytes + cases[end].count as u64 * slice_bytes <= limit {
                bytes += cases[end].count as u64 * slice_bytes;
                end += 1;
            }
            if end == start && start < cases.len() {
                return Err(crate::gpu::GpuError::BatchTooLarge {
                    what: "mesh slices of one case",
                    needed: cases[start].count as u64 * slice_bytes,
                    limit,
                });
            }
            let base = cases.get(start).map_or(0, |c| c.first);
            self.batch.cases = cases[start..end]
                .iter()
                .map(|c| mesh_kernel::MeshCase {
                    first: c.first - base,
                    ..*c
                })
                .collect();
            let (s0, s1) = (base as usize, base as usize + (bytes / slice_bytes) as usize);
            self.batch.slices = slices[s0..s1].to_vec();
            if !first_group {
                // Later groups carry no fields (the queries of the batch are solved once).
                self.batch.queries.clear();
            }
            self.exec.run(&mut self.batch)?;
            mesh_out.extend_from_slice(&self.batch.mesh_out);
            slice_out.extend_from_slice(&self.batch.slice_out);
            if first_group {
                self.reynolds_kept = std::mem::take(&mut self.batch.reynolds_out);
            }
            first_group = false;
            start = end;
        }
        self.batch.reynolds_out = std::mem::take(&mut self.reynolds_kept);
        self.batch.mesh_out = mesh_out;
        self.batch.slice_out = slice_out;
        self.batch.cases = cases;
        self.batch.slices = slices;
        Ok(())
    }

    fn fail_all(&self, slots: &[usize], out: &mut [Result<BearingAnswer, BearingError>], message: &str) {
        for (s, o) in slots.iter().zip(out.iter_mut()) {
            if o.is_ok() {
                *o = Err(BearingError::Backend {
                    bearing: self.bearings.get(*s).map(|b| b.name.clone()).unwrap_or_default(),
                    backend: self.exec.name(),
                    message: message.to_string(),
                });
            }
        }
    }
}

impl GpuBackend {
    /// Opens the adapter `choice` and builds the pipelines.
    pub fn new(choice: &crate::gpu::AdapterChoice) -> Result<Self, crate::gpu::GpuError> {
        let ctx = crate::gpu::GpuContext::new(choice)?;
        Ok(Self::with_executor(crate::gpu::GpuKernels::new(ctx)?))
    }
}

impl TwinBackend {
    /// The CPU-twin backend.
    pub fn new() -> Self {
        Self::with_executor(crate::kernels::TwinKernels::new())
    }
}

impl Default for TwinBackend {
    fn default() -> Self {
        Self::new()
    }
}

impl<E: KernelExecutor> Backend for BatchBackend<E> {
    fn name(&self) -> String {
        self.exec.name()
    }

    fn set_bearings(&mut self, bearings: &[Bearing]) -> Result<(), BearingError> {
        let slots = bearings
            .iter()
            .map(|b| reynolds_kernel::slot_of(b, self.nodes))
            .collect::<Result<Vec<_>, _>>()?;
        self.exec
            .set_slots(self.nodes as u32, &slots)
            .map_err(|e| BearingError::Backend {
                bearing: bearings.first().map(|b| b.name.clone()).unwrap_or_default(),
                backend: self.exec.name(),
                message: e.to_string(),
            })?;
        self.bearings = bearings.to_vec();
        Ok(())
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
        self.batch.queries.clear();
        self.rates.clear();
        self.index.clear();
        self.calls += 1;
        self.slot_call.resize(self.bearings.len(), 0);
        for (i, (s, q)) in slots.iter().zip(queries).enumerate() {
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
            match reynolds_kernel::prepare(b, *s as u32, q) {
                Ok((kq, rate)) => {
                    self.batch.queries.push(kq);
                    self.rates.push(rate);
                    self.index.push(i);
                }
                Err(e) => out[i] = Err(e),
            }
        }
        mesh_kernel_pack::pack(
            mesh_queries,
            &mut self.batch.cases,
            &mut self.batch.slices,
            &mut self.refs,
        );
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
                };
            }
            self.last_error = Some(msg);
            return;
        }
        for (k, &i) in self.index.iter().enumerate() {
            let b = &self.bearings[slots[i]];
            out[i] = reynolds_kernel::answer(b, self.nodes, &queries[i], self.rates[k], &self.batch.reynolds_out[k]);
        }
        for ((o, m), xr) in mesh_out.iter_mut().zip(&self.batch.mesh_out).zip(&self.refs) {
            *o = mesh_kernel_pack::answer(m, xr);
        }
    }
}
