//! The bearings on the 2-D mass-conserving film (`bearings.*.model: jfo_2d`) in a
//! Newton iteration of the batch-kernel backend: each query's field in the film
//! kernel's first dispatch (it stores the slot's warm field), and where the query asks
//! for the Jacobian its eight perturbed fields (±Δ in x, y, ẋ, ẏ) in the second, each
//! started from the field the first left; the SI force and its central-difference
//! tangent from their integrals.

use super::film_pack::{force_of, pressure_scale, query_of, FilmOut, FILM_NO_STORE, FILM_OK};
use super::{BearingAnswer, BearingQuery};
use crate::bearing::film::min_film;
use crate::bearing::{Bearing, BearingError};
use crate::config::{FilmModel, RigConfig, Support};
use crate::kernels::film2d::{FilmQuery, FILM_TOUCHES, MAX_FILM_NODES};
use crate::kernels::KernelBatch;

/// Step of the kernel's central-difference tangent, of the clearance (and of c·|ω| for
/// the velocity): ten times the f64 film's 10⁻⁴, since an f32 field converged to
/// 10⁻⁶ of its peak resolves the force to ≈ 10⁻⁵ of itself; the truncation error,
/// O(Δ²) of the force's curvature, stays ≈ 10⁻⁶ of it.
pub const TANGENT_STEP: f64 = 1e-3;

/// Device bytes of one film slot's warm field (P̂ and s at [`MAX_FILM_NODES`] nodes,
/// f32): the buffer a batch of many `jfo_2d` cases fills first.
pub const FILM_FIELD_BYTES: u64 = (2 * MAX_FILM_NODES * 4) as u64;

/// The journal bearings of a case of `cfg` on the 2-D film.
pub fn film_bearings(cfg: &RigConfig) -> usize {
    [
        (&cfg.bearings.pinion, &cfg.shafts.pinion),
        (&cfg.bearings.gear, &cfg.shafts.gear),
    ]
    .iter()
    .filter(|(b, _)| b.as_ref().is_some_and(|b| b.model == FilmModel::Jfo2d))
    .map(|(_, s)| s.supports.iter().filter(|s| matches!(s, Support::Journal)).count())
    .sum()
}

/// The most cases of `cfg` whose film fields fit one binding of `limit` bytes (at
/// least 1; `None` without `jfo_2d` bearings).
pub fn max_film_cases(cfg: &RigConfig, limit: u64) -> Option<usize> {
    let n = film_bearings(cfg) as u64;
    (n > 0).then(|| (limit / (n * FILM_FIELD_BYTES)).clamp(1, usize::MAX as u64) as usize)
}

/// One 2-D film query of a call: where its fields are in the kernel batch.
#[derive(Debug, Clone, Copy)]
pub(super) struct FilmCall {
    /// Index of the query in the call.
    query: usize,
    /// Its field among the storing ones.
    base: usize,
    /// Its first perturbed field among the perturbed ones (with the Jacobian).
    perturbed: Option<usize>,
    /// Rate scale of the base field (1/s).
    scale: f64,
}

/// The film-side state of a batch-kernel backend.
#[derive(Debug, Clone, Default)]
pub(super) struct FilmBatch {
    /// Per bearing slot, its film slot (`u32::MAX`: a Rhode–Li bearing).
    slot: Vec<u32>,
    /// Whether any bearing of the batch is on the 2-D film (set with `slot`, so a
    /// batch without one pays one test per Newton iteration).
    any: bool,
    /// The film queries of the current call.
    calls: Vec<FilmCall>,
    /// The perturbed fields of the current call and their rate scales (appended to
    /// the kernel batch after the storing fields).
    perturbed: Vec<FilmQuery>,
    scales: Vec<f64>,
}

impl FilmBatch {
    /// Declares the film slot of each bearing slot (`u32::MAX`: a Rhode–Li bearing).
    pub(super) fn set_slots(&mut self, slot: Vec<u32>) {
        self.any = slot.iter().any(|&s| s != u32::MAX);
        self.slot = slot;
    }
}

/// The signed perturbations of the tangent: (position or velocity, axis, sign).
const PERTURBATIONS: [(usize, usize, f64); 8] = [
    (0, 0, 1.0),
    (0, 0, -1.0),
    (0, 1, 1.0),
    (0, 1, -1.0),
    (1, 0, 1.0),
    (1, 0, -1.0),
    (1, 1, 1.0),
    (1, 1, -1.0),
];

/// The steps (m, m/s) of the tangent of bearing `b` at speed `omega`.
fn steps(b: &Bearing, omega: f64) -> [f64; 2] {
    let dx = TANGENT_STEP * b.clearance;
    [dx, dx * omega.abs().max(1.0)]
}

impl FilmBatch {
    /// Takes the 2-D film queries out of the call's valid ones (`index`, left with the
    /// Rhode–Li queries) into `batch`'s film queries; a query that fails the input
    /// checks gets its error. `bearings`: the backend's, in slot order.
    pub(super) fn prepare(
        &mut self,
        bearings: &[Bearing],
        index: &mut Vec<usize>,
        batch: &mut KernelBatch,
        call: (&[usize], &[BearingQuery]),
        out: &mut [Result<BearingAnswer, BearingError>],
    ) {
        let (slots, queries) = call;
        self.calls.clear();
        self.perturbed.clear();
        self.scales.clear();
        batch.film_queries.clear();
        if !self.any {
            batch.film_first = 0;
            return;
        }
        index.retain(|&i| {
            let fs = self.slot[slots[i]];
            if fs == u32::MAX {
                return true;
            }
            let (b, q) = (&bearings[slots[i]], &queries[i]);
            if let Err(e) = super::reynolds_pack::check(b, q) {
                out[i] = Err(e);
                return false;
            }
            let (base, scale) = query_of(b, fs, q.pos, q.vel, q.omega, q.mu);
            let perturbed = q.jacobian.then(|| {
                let at = self.perturbed.len();
                let h = steps(b, q.omega);
                for (kind, axis, sign) in PERTURBATIONS {
                    let (mut pos, mut vel) = (q.pos, q.vel);
                    let coord = if kind == 0 { &mut pos } else { &mut vel };
                    coord[axis] += sign * h[kind];
                    let (mut p, s) = query_of(b, fs, pos, vel, q.omega, q.mu);
                    p.flags = FILM_NO_STORE;
                    self.perturbed.push(p);
                    self.scales.push(s);
                }
                at
            });
            self.calls.push(FilmCall {
                query: i,
                base: batch.film_queries.len(),
                perturbed,
                scale,
            });
            batch.film_queries.push(base);
            false
        });
        batch.film_first = batch.film_queries.len();
        batch.film_queries.extend_from_slice(&self.perturbed);
    }

    /// The SI answers of the call's 2-D film queries from `batch`'s film outputs.
    pub(super) fn unpack(
        &self,
        bearings: &[Bearing],
        batch: &KernelBatch,
        call: (&[usize], &[BearingQuery]),
        out: &mut [Result<BearingAnswer, BearingError>],
    ) {
        let (slots, queries) = call;
        let (fo, first) = (&batch.film_out, batch.film_first);
        for c in &self.calls {
            let (b, q) = (&bearings[slots[c.query]], &queries[c.query]);
            out[c.query] = answer(b, q, c, &fo[c.base], |k| (&fo[first + k], self.scales[k]));
        }
    }
}

/// Why a field's output is not an answer.
fn status(b: &Bearing, q: &BearingQuery, o: &FilmOut) -> Result<(), BearingError> {
    match o.status {
        FILM_OK if o.fx.is_finite() && o.fy.is_finite() && o.p_max.is_finite() => Ok(()),
        FILM_TOUCHES => Err(BearingError::JournalTouchesBearing {
            bearing: b.name.clone(),
            eccentricity: q.pos[0].hypot(q.pos[1]) / b.clearance,
        }),
        _ => Err(BearingError::SolverNotConverged {
            bearing: b.name.clone(),
            method: "p–θ red–black relaxation (f32 film kernel)",
            iterations: o.sweeps as usize,
            change: o.change as f64,
        }),
    }
}

/// The SI answer of call `c` on bearing `b`: force (N), ε, h_min (m), peak pressure
/// (Pa), sweeps; with the Jacobian ∂F/∂x (N/m) and ∂F/∂v (N·s/m) by central
/// differences of the perturbed fields (`perturbed(k)`: the k-th perturbed output of
/// the call's batch and its rate scale).
fn answer<'a>(
    b: &Bearing,
    q: &BearingQuery,
    c: &FilmCall,
    o: &FilmOut,
    perturbed: impl Fn(usize) -> (&'a FilmOut, f64),
) -> Result<BearingAnswer, BearingError> {
    status(b, q, o)?;
    let n = b.film_grid.circumferential;
    let mut a = BearingAnswer {
        force: force_of(o, b, n, q.mu, c.scale),
        eccentricity_ratio: (q.pos[0].hypot(q.pos[1]) / b.clearance).min(1.0 - 1e-300),
        min_film_thickness: min_film(q.pos, b.clearance).0,
        max_pressure: o.p_max as f64 * pressure_scale(b, q.mu) * c.scale,
        iterations: o.sweeps as usize,
        ..Default::default()
    };
    if let Some(at) = c.perturbed {
        let h = steps(b, q.omega);
        for (pair, chunk) in PERTURBATIONS.chunks(2).enumerate() {
            let (kind, axis) = (chunk[0].0, chunk[0].1);
            let (plus, sp) = perturbed(at + 2 * pair);
            let (minus, sm) = perturbed(at + 2 * pair + 1);
            status(b, q, plus)?;
            status(b, q, minus)?;
            let (fp, fm) = (force_of(plus, b, n, q.mu, sp), force_of(minus, b, n, q.mu, sm));
            let d = if kind == 0 { &mut a.dfdx } else { &mut a.dfdv };
            for i in 0..2 {
                d[i][axis] = (fp[i] - fm[i]) / (2.0 * h[kind]);
            }
            a.iterations += (plus.sweeps + minus.sweeps) as usize;
        }
    }
    Ok(a)
}
