//! Set-up shared across the cases of a sweep: the two dense eigenproblems of a case
//! (modal damping of the full model, fixed-interface modes of the Craig–Bampton
//! reduction, n ≈ 344 each) do not depend on the pinion speed — the speed enters the
//! linear model only through Ω₁G (added after the modal damping) and the modal
//! cut-off (which selects how many of the cached modes are kept) — so a speed sweep
//! solves them once per rig and torque.
//!
//! Each cache is keyed by a 128-bit digest of the bits of everything its eigenproblem
//! reads (the matrices and the damping factor), not by a config: a hit returns the
//! value the same computation produced before, so results are bit-identical with and
//! without sharing. The caches are bounded (least recently used out), process-wide and
//! thread-safe (rayon builds the cases of a batch in parallel; two threads that miss
//! at once both compute, and the first insert wins).

use nalgebra::DMatrix;
use std::collections::VecDeque;
use std::hash::Hasher;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// Entries kept per cache: one entry is one n × n matrix, ≈ 0.9 MB at n ≈ 344, so the
/// two caches hold at most ≈ 7 MB.
pub const CAPACITY: usize = 4;

static SHARING: AtomicBool = AtomicBool::new(true);

/// Turns sharing on or off for the whole process (on by default). Off, every case
/// solves its eigenproblems itself: for measurements and the identity test.
pub fn set_sharing(on: bool) {
    SHARING.store(on, Ordering::SeqCst);
}

/// Whether sharing is on.
pub fn sharing() -> bool {
    SHARING.load(Ordering::SeqCst)
}

/// The key of a computation: a 128-bit digest (two SipHash-1-3 streams with distinct
/// prefixes) of the shapes and bits of its inputs. Only the digest is stored (an entry
/// keeps no copy of its n × n inputs); two different inputs share a key with a
/// probability of about 2⁻¹²⁸ per pair.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Key([u64; 2]);

impl Key {
    /// Key of the matrices `mats` (shape and every entry's bits) and the scalars `scalars`.
    pub fn new(mats: &[&DMatrix<f64>], scalars: &[f64]) -> Self {
        let mut h = [0u64, 1].map(|seed| {
            let mut h = std::collections::hash_map::DefaultHasher::new();
            h.write_u64(0x6765_6172_7377_6565 ^ seed);
            h
        });
        for h in &mut h {
            for m in mats {
                h.write_usize(m.nrows());
                h.write_usize(m.ncols());
                m.iter().for_each(|x| h.write_u64(x.to_bits()));
            }
            scalars.iter().for_each(|x| h.write_u64(x.to_bits()));
        }
        Key(h.map(|h| h.finish()))
    }
}

struct Entry<V> {
    key: Key,
    value: Arc<V>,
}

/// A bounded, thread-safe map from exact [`Key`]s to shared values.
pub struct SetupCache<V> {
    entries: Mutex<VecDeque<Entry<V>>>,
}

impl<V> Default for SetupCache<V> {
    fn default() -> Self {
        SetupCache {
            entries: Mutex::new(VecDeque::new()),
        }
    }
}

impl<V> SetupCache<V> {
    /// The value for `key`: the cached one, or `compute()` (stored when it succeeds).
    /// With sharing off, `compute()` every time and nothing is stored.
    pub fn get_or_compute<E>(&self, key: Key, compute: impl FnOnce() -> Result<V, E>) -> Result<Arc<V>, E> {
        if !sharing() {
            return compute().map(Arc::new);
        }
        if let Some(v) = self.lookup(&key) {
            return Ok(v);
        }
        let value = Arc::new(compute()?);
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(i) = entries.iter().position(|e| e.key == key) {
            return Ok(entries[i].value.clone());
        }
        if entries.len() >= CAPACITY {
            entries.pop_back();
        }
        entries.push_front(Entry {
            key,
            value: value.clone(),
        });
        Ok(value)
    }

    fn lookup(&self, key: &Key) -> Option<Arc<V>> {
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        let i = entries.iter().position(|e| &e.key == key)?;
        let e = entries.remove(i)?;
        let v = e.value.clone();
        entries.push_front(e);
        Some(v)
    }

    /// Number of entries held.
    pub fn len(&self) -> usize {
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).len()
    }

    /// Whether the cache is empty.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Drops every entry.
    pub fn clear(&self) {
        self.entries.lock().unwrap_or_else(|e| e.into_inner()).clear();
    }
}

/// Modal damping matrices C of (M, K_S + K̄_M + K_C, ζ) (N·s/m entries).
pub fn modal_damping() -> &'static SetupCache<DMatrix<f64>> {
    static C: std::sync::OnceLock<SetupCache<DMatrix<f64>>> = std::sync::OnceLock::new();
    C.get_or_init(SetupCache::default)
}

/// Fixed-interface modes of (M_ii, K_ii) for the Craig–Bampton reduction.
pub fn interface_modes() -> &'static SetupCache<crate::shaft::Modes> {
    static C: std::sync::OnceLock<SetupCache<crate::shaft::Modes>> = std::sync::OnceLock::new();
    C.get_or_init(SetupCache::default)
}

/// Drops every shared set-up entry (both caches).
pub fn clear() {
    modal_damping().clear();
    interface_modes().clear();
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_tells_apart_shapes_and_bits() {
        let a = DMatrix::from_element(2, 3, 1.0);
        let b = DMatrix::from_element(3, 2, 1.0);
        assert_ne!(Key::new(&[&a], &[]), Key::new(&[&b], &[]));
        assert_ne!(Key::new(&[&a], &[0.0]), Key::new(&[&a], &[-0.0]));
        assert_eq!(Key::new(&[&a], &[0.5]), Key::new(&[&a.clone()], &[0.5]));
    }

    #[test]
    fn bounded_and_hits_return_the_stored_value() {
        let c: SetupCache<usize> = SetupCache::default();
        let mut calls = 0;
        for i in 0..(CAPACITY + 2) {
            let m = DMatrix::from_element(1, 1, i as f64);
            let v = c
                .get_or_compute::<()>(Key::new(&[&m], &[]), || {
                    calls += 1;
                    Ok(i)
                })
                .unwrap();
            assert_eq!(*v, i);
        }
        assert_eq!(c.len(), CAPACITY);
        let last = DMatrix::from_element(1, 1, (CAPACITY + 1) as f64);
        let v = c
            .get_or_compute::<()>(Key::new(&[&last], &[]), || Ok(usize::MAX))
            .unwrap();
        assert_eq!(*v, CAPACITY + 1);
        assert_eq!(calls, CAPACITY + 2);
    }
}
