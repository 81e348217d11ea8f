//! How many cases fit one submission on a device: the bytes one case takes in each
//! device buffer of a Newton iteration's submission (from the kernels' record
//! layouts) against the device's limits on one buffer and one storage binding.

use crate::kernels::mesh_contact::{MeshCase, MeshOut, MeshSlice, SliceOut};
use crate::kernels::reynolds::{ReynoldsOut, ReynoldsQuery, ReynoldsSlot};

/// Bytes one case takes in each device buffer (name, bytes), for a case of
/// `bearings` journal bearings on a grid of `nodes` nodes and one mesh of `slices`
/// contact slices: per bearing its slot, warm field (f32 per node), query and output
/// record; per case its mesh case record and output; per slice its record, its gap
/// (f32) and, when `slice_outputs`, its output. The staging buffers copy the outputs
/// and are bounded by the buffer limit only, so they need no row of their own.
pub fn per_case_bytes(bearings: usize, nodes: usize, slices: usize, slice_outputs: bool) -> Vec<(&'static str, u64)> {
    let size = |n: usize, each: usize| (n * each) as u64;
    let mut v = vec![
        ("reynolds slots", size(bearings, std::mem::size_of::<ReynoldsSlot>())),
        ("reynolds warm fields", size(bearings * nodes, 4)),
        ("reynolds queries", size(bearings, std::mem::size_of::<ReynoldsQuery>())),
        ("reynolds outputs", size(bearings, std::mem::size_of::<ReynoldsOut>())),
        ("mesh cases", size(1, std::mem::size_of::<MeshCase>())),
        ("mesh slices", size(slices, std::mem::size_of::<MeshSlice>())),
        ("mesh gaps", size(slices, 4)),
        ("mesh outputs", size(1, std::mem::size_of::<MeshOut>())),
    ];
    if slice_outputs {
        v.push(("slice outputs", size(slices, std::mem::size_of::<SliceOut>())));
    }
    v
}

/// The bytes one storage buffer may hold on a device with `limits`: the smaller of
/// `max_storage_buffer_binding_size` and `max_buffer_size`.
pub fn buffer_limit(limits: &wgpu::Limits) -> u64 {
    limits.max_storage_buffer_binding_size.min(limits.max_buffer_size)
}

/// The most cases one submission holds: the largest n with n × bytes ≤ `limit` (bytes)
/// for every buffer of `per_case` ([`per_case_bytes`]); buffers of 0 bytes bound nothing.
pub fn max_cases_per_submission(limit: u64, per_case: &[(&'static str, u64)]) -> u64 {
    per_case
        .iter()
        .filter(|(_, b)| *b > 0)
        .map(|(_, b)| limit / b)
        .min()
        .unwrap_or(u64::MAX)
}
