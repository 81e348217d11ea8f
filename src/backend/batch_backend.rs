//! The batch-kernel backend: its state (the executor, the kernel batch, the pinned
//! mesh slices, the host timings), its constructors on the GPU and on the CPU twins,
//! and the submission of a packed batch (split where the mesh slices exceed the
//! device's binding limit).

use super::{BearingAnswer, MeshQuery};
use crate::bearing::{Bearing, BearingError, DEFAULT_NODES};
use crate::gear::Vec12;
use crate::gpu::KernelExecutor;
use crate::kernels::{mesh_contact as mesh_kernel, KernelBatch};

/// The batch-kernel backend: f32 Reynolds and mesh-contact kernels run by an
/// executor (the GPU, or the CPU twins), SI conversion in f64 on the host.
#[derive(Debug)]
pub struct BatchBackend<E: KernelExecutor> {
    pub(super) exec: E,
    pub(super) bearings: Vec<Bearing>,
    pub(super) nodes: usize,
    pub(super) batch: KernelBatch,
    pub(super) rates: Vec<f64>,
    pub(super) index: Vec<usize>,
    pub(super) last_error: Option<String>,
    pub(super) reynolds_kept: Vec<crate::kernels::reynolds::ReynoldsOut>,
    pub(super) refs: Vec<Vec12>,
    /// Per slot, the number of the last call that queried it (duplicate check).
    pub(super) slot_call: Vec<u64>,
    /// Calls of [`Backend::evaluate`] so far.
    pub(super) calls: u64,
    /// The cases declared by [`Backend::mesh_step`]: (address, length, first slice in
    /// `batch.slices`) of each case's slices, in declaration order.
    pub(super) pinned: Vec<(usize, usize, u32)>,
    /// Per mesh query of a call, its first slice in `batch.slices` (pinned cases).
    pub(super) firsts: Vec<u32>,
    /// Per bearing query of a call, its index in `batch.queries` (or `u32::MAX`).
    pub(super) kpos: Vec<u32>,
    /// Errors of the parallel preparation of the bearing queries.
    pub(super) prep: Vec<Option<BearingError>>,
    /// `batch.slices` are on the executor from its last run (so not uploaded again).
    pub(super) resident: bool,
    /// Ask the kernel for the per-slice outputs (tests).
    pub(super) slice_outputs: bool,
    /// Host time of the packing and unpacking.
    pub(super) host: HostTimings,
    /// The bearings on the 2-D film: their film slots and the call's film queries.
    pub(super) film: super::film_batch::FilmBatch,
}

/// Host (CPU) time of a batch backend since its creation (s): the SI ⇄ f32 packing
/// of the queries before the executor's upload and the unpacking of the answers after
/// its read-back, i.e. the CPU share of a Newton iteration behind the device.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HostTimings {
    /// Packing of the bearing queries and the mesh states and gaps (per iteration).
    pub pack_s: f64,
    /// Packing of the static mesh slices ([`Backend::mesh_step`], or per iteration
    /// without it).
    pub pack_slices_s: f64,
    /// Unpacking of the bearing and mesh answers.
    pub unpack_s: f64,
    /// Calls of [`Backend::mesh_step`].
    pub mesh_steps: u64,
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
            pinned: Vec::new(),
            firsts: Vec::new(),
            kpos: Vec::new(),
            prep: Vec::new(),
            resident: false,
            slice_outputs: false,
            host: HostTimings::default(),
            film: Default::default(),
        }
    }

    /// Asks the mesh kernel for the per-slice outputs δ and load
    /// ([`crate::kernels::KernelBatch::slice_out`], for tests; off by default: the
    /// dynamics needs only K_M and F_M, and their read-back is 8 bytes per slice).
    pub fn set_slice_outputs(&mut self, on: bool) {
        self.slice_outputs = on;
    }

    /// The kernel batch of the last call (inputs and outputs; tests).
    pub fn batch(&self) -> &KernelBatch {
        &self.batch
    }

    /// Host time of packing and unpacking so far.
    pub fn host_timings(&self) -> HostTimings {
        self.host
    }

    pub(super) fn mesh_flags(&self) -> u32 {
        if self.slice_outputs {
            mesh_kernel::SLICE_OUTPUTS
        } else {
            0
        }
    }

    /// Finds each query's case among the pinned ones (in order, as a lockstep batch
    /// lists a subset of its cases), filling `firsts`; false when one is not pinned.
    pub(super) fn match_pinned(&mut self, queries: &[MeshQuery<'_>]) -> bool {
        self.firsts.clear();
        if self.pinned.is_empty() {
            return queries.is_empty();
        }
        let mut k = 0;
        for q in queries {
            let key = (q.slices.as_ptr() as usize, q.slices.len());
            while k < self.pinned.len() && (self.pinned[k].0, self.pinned[k].1) != key {
                k += 1;
            }
            if k == self.pinned.len() {
                self.firsts.clear();
                return false;
            }
            self.firsts.push(self.pinned[k].2);
            k += 1;
        }
        true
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

    /// The executor (timers).
    pub fn executor(&self) -> &E {
        &self.exec
    }

    /// Runs the batch in one submission, or, when the mesh slices exceed the
    /// device's binding limit, the fields with the first group of cases and then
    /// the other groups, each group's slices within the limit.
    pub(super) fn run_split(&mut self) -> Result<(), crate::gpu::GpuError> {
        let limit = self.exec.max_binding_bytes();
        let slice_bytes = std::mem::size_of::<mesh_kernel::MeshSlice>() as u64;
        if (self.batch.slices.len() as u64).saturating_mul(slice_bytes) <= limit {
            self.batch.slices_resident = self.resident;
            self.resident = false;
            self.exec.run(&mut self.batch)?;
            self.resident = true;
            return Ok(());
        }
        if !self.firsts.is_empty() {
            // Pinned slices and a subset of cases: split the full packing instead.
            let queries = self.batch.cases.len();
            debug_assert_eq!(queries, self.firsts.len());
            return Err(crate::gpu::GpuError::BatchTooLarge {
                what: "pinned mesh slices (call mesh_step(&[]) for batches beyond the binding limit)",
                needed: self.batch.slices.len() as u64 * slice_bytes,
                limit,
            });
        }
        let cases = std::mem::take(&mut self.batch.cases);
        let slices = std::mem::take(&mut self.batch.slices);
        let gaps = std::mem::take(&mut self.batch.gaps);
        // The device keeps the last group's slices only.
        self.resident = false;
        let (mut mesh_out, mut slice_out) = (Vec::with_capacity(cases.len()), Vec::with_capacity(slices.len()));
        let mut start = 0;
        let mut first_group = true;
        let (mut film_queries, mut film_kept) = (Vec::new(), Vec::new());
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
            // A group: its cases' slices and gaps, renumbered from 0 (a split batch is
            // packed in full, case i's slices and gaps at the same offset).
            let base = cases.get(start).map_or(0, |c| c.first);
            self.batch.cases = cases[start..end]
                .iter()
                .map(|c| mesh_kernel::MeshCase {
                    first: c.first - base,
                    gap_first: c.gap_first - base,
                    ..*c
                })
                .collect();
            let (s0, s1) = (base as usize, base as usize + (bytes / slice_bytes) as usize);
            self.batch.slices = slices[s0..s1].to_vec();
            self.batch.gaps = gaps[s0..s1].to_vec();
            self.batch.slices_resident = false;
            if !first_group {
                // Later groups carry no fields (the queries of the batch are solved once).
                self.batch.queries.clear();
                film_queries = std::mem::take(&mut self.batch.film_queries);
            }
            self.exec.run(&mut self.batch)?;
            mesh_out.extend_from_slice(&self.batch.mesh_out);
            slice_out.extend_from_slice(&self.batch.slice_out);
            if first_group {
                self.reynolds_kept = std::mem::take(&mut self.batch.reynolds_out);
                film_kept = std::mem::take(&mut self.batch.film_out);
            }
            first_group = false;
            start = end;
        }
        self.batch.reynolds_out = std::mem::take(&mut self.reynolds_kept);
        if !film_queries.is_empty() {
            self.batch.film_queries = film_queries;
        }
        self.batch.film_out = film_kept;
        self.batch.mesh_out = mesh_out;
        self.batch.slice_out = slice_out;
        self.batch.cases = cases;
        self.batch.slices = slices;
        self.batch.gaps = gaps;
        Ok(())
    }

    pub(super) fn fail_all(&self, slots: &[usize], out: &mut [Result<BearingAnswer, BearingError>], message: &str) {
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
