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
    /// Two queries of one batch name the same slot: they would race on its warm field
    /// (one workgroup per query, each reading and writing the slot's field).
    #[error("queries {first} and {query} both name bearing slot {slot}: a slot may be queried once per submission")]
    DuplicateSlot {
        /// The later query.
        query: usize,
        /// The earlier query of the same slot.
        first: usize,
        /// Slot named twice.
        slot: u32,
    },
    /// A 2-D film query is in the wrong dispatch: the first holds the fields that
    /// store their slot's warm field, the second the perturbed ones that do not.
    #[error(
        "film query {query} {}: the first {first} queries store their slot's field, the rest must not",
        if *stores { "stores its field" } else { "does not store its field" }
    )]
    FilmOrder {
        /// Query index.
        query: usize,
        /// Queries of the first dispatch.
        first: usize,
        /// Whether it stores.
        stores: bool,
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

/// Checks that every query of a batch names one of `slots` declared slots, and no slot
/// twice. `marks` is the executor's scratch (one entry per slot, all 0 between calls:
/// the entries this call sets are cleared before it returns), so the check allocates
/// only when the slots grow.
pub fn check_slots(
    queries: &[super::reynolds::ReynoldsQuery],
    slots: usize,
    marks: &mut Vec<u32>,
) -> Result<(), KernelError> {
    declared(queries.len(), |i| queries[i].slot, slots)?;
    distinct(queries.len(), |i| queries[i].slot, slots, marks)
}

/// Checks a 2-D film batch ([`super::film2d`]): every query names one of `slots`
/// declared slots; the first `first` queries store their fields, each slot at most
/// once among them; the rest carry [`super::film2d::FILM_NO_STORE`] (any number per
/// slot: they only read its field).
pub fn check_film(
    queries: &[super::film2d::FilmQuery],
    first: usize,
    slots: usize,
    marks: &mut Vec<u32>,
) -> Result<(), KernelError> {
    use super::film2d::FILM_NO_STORE;
    declared(queries.len(), |i| queries[i].slot, slots)?;
    let stores = |q: &super::film2d::FilmQuery| q.flags & FILM_NO_STORE == 0;
    if let Some(i) = queries.iter().enumerate().position(|(i, q)| stores(q) != (i < first)) {
        return Err(KernelError::FilmOrder {
            query: i,
            first,
            stores: stores(&queries[i]),
        });
    }
    distinct(first.min(queries.len()), |i| queries[i].slot, slots, marks)
}

/// The first of `n` queries (query i naming slot `slot(i)`) whose slot is not one of
/// `slots` declared ones, as [`KernelError::BadSlot`].
fn declared(n: usize, slot: impl Fn(usize) -> u32, slots: usize) -> Result<(), KernelError> {
    match (0..n).find(|&i| slot(i) as usize >= slots) {
        Some(i) => Err(KernelError::BadSlot {
            query: i,
            slot: slot(i),
            slots,
        }),
        None => Ok(()),
    }
}

/// The first of `n` queries (query i naming slot `slot(i)` < `slots`) whose slot an
/// earlier one named, as [`KernelError::DuplicateSlot`]; `marks` as in [`check_slots`].
fn distinct(n: usize, slot: impl Fn(usize) -> u32, slots: usize, marks: &mut Vec<u32>) -> Result<(), KernelError> {
    if marks.len() < slots {
        marks.resize(slots, 0);
    }
    // marks[slot] = 1 + the query that named it in this call.
    let mut duplicate = None;
    let mut marked = n;
    for i in 0..n {
        let m = &mut marks[slot(i) as usize];
        if *m != 0 {
            duplicate = Some(KernelError::DuplicateSlot {
                query: i,
                first: *m as usize - 1,
                slot: slot(i),
            });
            marked = i;
            break;
        }
        *m = i as u32 + 1;
    }
    for i in 0..marked {
        marks[slot(i) as usize] = 0;
    }
    duplicate.map_or(Ok(()), Err)
}
