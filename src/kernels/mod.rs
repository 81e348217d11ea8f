//! The CPU/GPU contract, without wgpu: the `#[repr(C)]` buffer layouts shared with
//! the WGSL kernels in `shaders/`, and the f32 CPU twin of each kernel.
//!
//! Each twin reads like its shader (same helper names, same loop order, same index
//! arithmetic, the workgroup simulated thread by thread between barriers) and
//! consumes its buffers in `@binding` order, so both paths compute the same discrete
//! function on the same bytes. The twins are the reference of the GPU parity tests
//! (`tests/gpu.rs`); the f64 solvers (`bearing::reynolds`, `gear::mesh`) are the
//! reference of the twins.
//!
//! | kernel | shader | twin |
//! |---|---|---|
//! | Reynolds field + tangents | `shaders/reynolds.wgsl` | [`reynolds`] |
//! | mesh-slice contact + K_M/F_M reduction | `shaders/mesh_contact.wgsl` | [`mesh_contact`] |
//! | 2-D mass-conserving film (p–θ, red–black) | `shaders/film2d.wgsl` | [`film2d`] |

pub mod error;
pub mod film2d;
pub mod mesh_contact;
pub mod reynolds;

pub use error::KernelError;

/// WGSL source of the helpers shared by every kernel (`shaders/common.wgsl`).
pub const COMMON_WGSL: &str = include_str!("../../shaders/common.wgsl");
/// Full WGSL source of the Reynolds kernel (common helpers prepended).
pub const REYNOLDS_WGSL: &str = concat!(
    include_str!("../../shaders/common.wgsl"),
    include_str!("../../shaders/reynolds.wgsl")
);
/// Full WGSL source of the 2-D film kernel (common helpers prepended).
pub const FILM2D_WGSL: &str = concat!(
    include_str!("../../shaders/common.wgsl"),
    include_str!("../../shaders/film2d.wgsl")
);
/// Full WGSL source of the mesh-contact kernel (common helpers prepended).
pub const MESH_CONTACT_WGSL: &str = concat!(
    include_str!("../../shaders/common.wgsl"),
    include_str!("../../shaders/mesh_contact.wgsl")
);

/// Per-dispatch parameters of every kernel (a uniform with a dynamic offset, one
/// 256-byte record per dispatch of a split batch).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct DispatchParams {
    /// Index of the first item (field or case) of this dispatch.
    pub base: u32,
    /// Number of items in the whole batch (workgroups past it return at once).
    pub count: u32,
    /// Circumferential nodes N of every field (Reynolds kernel; 0 for the mesh kernel).
    pub nodes: u32,
    /// Reserved (0).
    pub reserved: u32,
}

/// Stride of the dispatch-parameter records (bytes): wgpu's dynamic-offset alignment.
pub const PARAMS_STRIDE: u64 = 256;

const _: () = assert!(std::mem::size_of::<DispatchParams>() == 16);

use film2d::{FilmOut, FilmQuery, FilmSlot};
use mesh_contact::{MeshCase, MeshOut, MeshSlice, SliceOut};
use reynolds::{ReynoldsOut, ReynoldsQuery, ReynoldsSlot};

/// The inputs and outputs of one Newton iteration of a batch: all fields (Reynolds
/// and 2-D film), all mesh cases. Buffers are kept and reused across iterations.
#[derive(Debug, Clone, Default)]
pub struct KernelBatch {
    /// Fields to solve (at most one per slot).
    pub queries: Vec<ReynoldsQuery>,
    /// Mesh cases (per iteration: state, slice and gap ranges).
    pub cases: Vec<MeshCase>,
    /// The static part of all cases' slices, case after case (per step).
    pub slices: Vec<MeshSlice>,
    /// The gaps of the queried cases' slices (µm, per iteration), at each case's
    /// `gap_first`.
    pub gaps: Vec<f32>,
    /// `slices` are those of the executor's previous run (same contents, same
    /// length): an executor that keeps them on a device need not upload them again.
    /// The default (false) uploads them.
    pub slices_resident: bool,
    /// One per query.
    pub reynolds_out: Vec<ReynoldsOut>,
    /// 2-D film fields to solve: the first [`KernelBatch::film_first`] store their
    /// slot's warm field (at most one per film slot), the rest are the perturbed
    /// fields of tangents ([`film2d::FILM_NO_STORE`]), solved after them.
    pub film_queries: Vec<FilmQuery>,
    /// Film queries of the first (storing) dispatch.
    pub film_first: usize,
    /// One per film query.
    pub film_out: Vec<FilmOut>,
    /// One per case.
    pub mesh_out: Vec<MeshOut>,
    /// One per slice of the `slices` buffer, written (and read back) only for the
    /// cases with [`mesh_contact::SLICE_OUTPUTS`]; empty when no case asks.
    pub slice_out: Vec<SliceOut>,
}

impl KernelBatch {
    /// Whether any case asks for per-slice outputs.
    pub fn wants_slice_outputs(&self) -> bool {
        self.cases.iter().any(|c| c.flags & mesh_contact::SLICE_OUTPUTS != 0)
    }
}

/// The CPU twins as an executor (serial, f32): the reference of the GPU parity tests.
#[derive(Debug, Clone, Default)]
pub struct TwinKernels {
    nodes: u32,
    slots: Vec<ReynoldsSlot>,
    fields: Vec<f32>,
    /// Scratch of the duplicate-slot check ([`error::check_slots`]).
    marks: Vec<u32>,
    film_slots: Vec<FilmSlot>,
    film_fields: Vec<f32>,
}

impl TwinKernels {
    /// An executor without slots.
    pub fn new() -> Self {
        Self::default()
    }
}

impl TwinKernels {
    /// Name for logs and result records.
    pub fn name(&self) -> String {
        "cpu twin (f32)".to_string()
    }

    /// Declares the bearing slots on an `nodes`-node grid and resets their warm fields.
    pub fn set_slots(&mut self, nodes: u32, slots: &[ReynoldsSlot]) -> Result<(), KernelError> {
        error::check_nodes(nodes)?;
        self.nodes = nodes;
        self.slots = slots.to_vec();
        self.fields = vec![1.0; slots.len() * nodes as usize];
        Ok(())
    }

    /// Declares the 2-D film slots and resets their warm fields (cold).
    pub fn set_film_slots(&mut self, slots: &[FilmSlot]) {
        self.film_slots = slots.to_vec();
        self.film_fields = film2d::cold_fields(slots.len());
    }

    /// The warm fields (N per slot); never fails (the signature of the executors').
    pub fn fields(&self) -> Result<Vec<f32>, KernelError> {
        Ok(self.fields.clone())
    }

    /// Evaluates both twins on `b`, filling its outputs.
    pub fn run(&mut self, b: &mut KernelBatch) -> Result<(), KernelError> {
        error::check_slots(&b.queries, self.slots.len(), &mut self.marks)?;
        error::check_film(&b.film_queries, b.film_first, self.film_slots.len(), &mut self.marks)?;
        b.film_out.clear();
        b.film_out.resize(b.film_queries.len(), FilmOut::default());
        // Serial, so the perturbed fields (after the storing ones) start from the
        // fields those left, as the device's second dispatch does.
        film2d::film2d_twin(
            &self.film_slots,
            &b.film_queries,
            &mut self.film_fields,
            &mut b.film_out,
        );
        b.reynolds_out.clear();
        b.reynolds_out.resize(b.queries.len(), ReynoldsOut::default());
        let p = DispatchParams {
            base: 0,
            count: b.queries.len() as u32,
            nodes: self.nodes,
            reserved: 0,
        };
        reynolds::reynolds(&p, &self.slots, &b.queries, &mut self.fields, &mut b.reynolds_out);
        b.mesh_out.clear();
        b.mesh_out.resize(b.cases.len(), MeshOut::default());
        b.slice_out.clear();
        if b.wants_slice_outputs() {
            b.slice_out.resize(b.slices.len(), SliceOut::default());
        }
        let p = DispatchParams {
            base: 0,
            count: b.cases.len() as u32,
            nodes: 0,
            reserved: 0,
        };
        mesh_contact::mesh_contact(&p, &b.cases, &b.slices, &b.gaps, &mut b.slice_out, &mut b.mesh_out);
        Ok(())
    }
}
