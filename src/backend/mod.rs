//! The batch interface between the time integrator and the kernels that evaluate
//! the nonlinear forces of all cases at once: journal-bearing fields (with the
//! perturbed fields the Jacobian needs) and mesh-slice contacts.
//!
//! The integrator advances a batch of cases in lockstep; at each Newton iteration
//! it issues ONE [`Backend::bearings`] call for all bearings of all cases and ONE
//! [`Backend::mesh_contact`] call for all cases' slices. [`CpuBackend`] evaluates
//! them on all cores (rayon) with the f64 reference solvers; [`BatchBackend`]
//! evaluates them with the f32 batch kernels of [`crate::kernels`], on the GPU
//! ([`GpuBackend`]) or with their CPU twins ([`TwinBackend`]), every kernel in one
//! submission per Newton iteration ([`Backend::evaluate`]): the Reynolds fields, the
//! 2-D film fields of the bearings on `jfo_2d` with their tangents' perturbed fields,
//! and the mesh contacts.

pub mod factory;
pub mod faults;
pub mod film_batch;
pub mod film_pack;
pub mod mesh_pack;
pub mod reynolds_pack;

pub use crate::batch::{BearingAnswer, BearingQuery, MeshAnswer, MeshQuery};
pub use crate::gpu::hardware_available;
pub use factory::{build as build_backend, build_explained as build_backend_explained, BackendChoice};

mod batch_backend;
mod batch_evaluate;
mod cpu;
mod simulated;

pub use batch_backend::{BatchBackend, GpuBackend, HostTimings, TwinBackend};
pub use cpu::CpuBackend;
pub use simulated::{host_hidden_fraction, SimulatedDevice, SimulatedSubmission, SimulatedTimings};

use crate::bearing::{Bearing, BearingError};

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
    /// Declares the mesh slices of a time step: until the next call, every mesh query
    /// of [`Backend::evaluate`] or [`Backend::mesh_contact`] whose `slices` is one of
    /// these (same slice, same address and length, contents unchanged) may be
    /// evaluated from a copy the backend made here (the GPU backend uploads the static
    /// part of the slices once per step and, per Newton iteration, only the states and
    /// the gaps). The x of `queries` are not used. The caller must call it again (or
    /// with `&[]`, which forgets them) before it changes any declared slice in place.
    /// Answers are bit-identical to those without the call. Default: nothing (every
    /// call carries its slices).
    fn mesh_step(&mut self, queries: &[MeshQuery<'_>]) {
        let _ = queries;
    }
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
    /// Why the last call failed as a whole — the backend itself (a lost device, a
    /// submission or read-back that failed), not one query's answer; `None` when it
    /// answered. After such a call every answer of it is void (bearings
    /// [`BearingError::Backend`], meshes NaN), and the caller gives the backend up
    /// rather than retry on it (a lost device stays lost; a time-out would cost as much
    /// again). Default: never (the CPU backend).
    fn failure(&self) -> Option<String> {
        None
    }
    /// A second backend of the same kind for the other half of a lockstep batch that
    /// [`crate::dynamics::run_batch`] runs on two threads (the host integrating one half
    /// while the device evaluates the other's Newton iteration): on the same device
    /// where there is one, with its own slots (none declared) and warm fields, so that
    /// each case's answers are those it gets in the whole batch on this backend, bit for
    /// bit. `None` (the default): the batch runs as one lockstep on this backend.
    fn split(&self) -> Option<Box<dyn Backend>> {
        None
    }
    /// The most cases of rig `cfg` that one lockstep batch on this backend holds (a
    /// device's buffer limits: the warm fields of the 2-D film, 13 KiB a bearing, are
    /// what binds first); [`crate::dynamics::run_batch`] runs a larger batch as several
    /// in turn. `None` (the default): no limit.
    fn max_cases(&self, cfg: &crate::config::RigConfig) -> Option<usize> {
        let _ = cfg;
        None
    }
}
