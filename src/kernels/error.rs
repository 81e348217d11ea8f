//! Errors of the batch kernels themselves (their CPU twins and the checks every
//! executor makes before a dispatch). [`crate::gpu::GpuError`] wraps them.

use thiserror::Error;

/// Why a kernel batch cannot be run, whatever runs it.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum KernelError {
    /// The grid is beyond the kernel (one node per thread).
    #[error("{nodes} circumferential nodes: the Reynolds kernel supports 8 to {max}")]
    Nodes {
        /// Nodes asked.
        nodes: usize,
        /// Most supported.
        max: usize,
    },
    /// A query names a slot that was not declared.
    #[error("query {query} names bearing slot {slot}, but only {slots} slots are declared")]
    BadSlot {
        /// Query index.
        query: usize,
        /// Slot named.
        slot: u32,
        /// Slots declared.
        slots: usize,
    },
}

/// Checks an `nodes`-node grid against the kernel's one-node-per-thread layout.
pub fn check_nodes(nodes: u32) -> Result<(), KernelError> {
    if (8..=super::reynolds::MAX_NODES as u32).contains(&nodes) {
        Ok(())
    } else {
        Err(KernelError::Nodes {
            nodes: nodes as usize,
            max: super::reynolds::MAX_NODES,
        })
    }
}

/// Checks that every query of a batch names one of `slots` declared slots.
pub fn check_slots(queries: &[super::reynolds::ReynoldsQuery], slots: usize) -> Result<(), KernelError> {
    match queries.iter().position(|q| q.slot as usize >= slots) {
        None => Ok(()),
        Some(i) => Err(KernelError::BadSlot {
            query: i,
            slot: queries[i].slot,
            slots,
        }),
    }
}
