//! Set-up shared across the cases of a sweep: the two dense eigenproblems of a case
//! (modal damping of the full model, fixed-interface modes of the Craig–Bampton
//! reduction, n ≈ 344 each) do not depend on the pinion speed — the speed enters the
//! linear model only through Ω₁G (added after the modal damping) and the modal
//! cut-off (which selects how many of the cached modes are kept) — so a speed sweep
//! solves them once per rig and torque.
//!
//! Each cache is keyed by the exact bits of everything its eigenproblem reads (the
//! matrices and the damping factor), not by a config: a hit returns the value the
//! same computation produced before, so results are bit-identical with and without
//! sharing. A 64-bit hash selects the candidate entry; the stored key is compared in
//! full. The caches are bounded (least recently used out), process-wide and
//! thread-safe (rayon builds the cases of a batch in parallel; two threads that miss
//! at once both compute, and the first insert wins).

use nalgebra::DMatrix;
use std::collections::VecDeque;
use std::hash::{Hash, Hasher};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};

/// Entries kept per cache: one entry is about 3 MB at n ≈ 344 (the key's two n × n
/// matrices and the value), so the two caches hold at most ≈ 25 MB.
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

/// The exact key of a computation: the shapes and bits of its inputs.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Key(Vec<u64>);

impl Key {
    /// Key of the matrices `mats` (shape and every entry's bits) and the scalars `scalars`.
    pub fn new(mats: &[&DMatrix<f64>], scalars: &[f64]) -> Self {
        let len: usize = mats.iter().map(|m| m.len() + 2).sum::<usize>() + scalars.len();
        let mut v = Vec::with_capacity(len);
        for m in mats {
            v.push(m.nrows() as u64);
            v.push(m.ncols() as u64);
            v.extend(m.iter().map(|x| x.to_bits()));
        }
        v.extend(scalars.iter().map(|x| x.to_bits()));
        Key(v)
    }

    fn hash64(&self) -> u64 {
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.hash(&mut h);
        h.finish()
    }
}

struct Entry<V> {
    hash: u64,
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
        let hash = key.hash64();
        if let Some(v) = self.lookup(hash, &key) {
            return Ok(v);
        }
        let value = Arc::new(compute()?);
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(i) = entries.iter().position(|e| e.hash == hash && e.key == key) {
            return Ok(entries[i].value.clone());
        }
        if entries.len() >= CAPACITY {
            entries.pop_back();
        }
        entries.push_front(Entry {
            hash,
            key,
            value: value.clone(),
        });
        Ok(value)
    }

    fn lookup(&self, hash: u64, key: &Key) -> Option<Arc<V>> {
        let mut entries = self.entries.lock().unwrap_or_else(|e| e.into_inner());
        let i = entries.iter().position(|e| e.hash == hash && &e.key == key)?;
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
