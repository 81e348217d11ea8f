//! The multi-core CPU backend: the f64 reference Reynolds solvers (analytic tangent,
//! else forward differences for the Jacobian), the 2-D mass-conserving film of the
//! bearings that ask for it (`bearings.*.model: jfo_2d`, its tangent by central
//! differences) and the mesh contact by contact line.

use super::{Backend, BearingAnswer, BearingQuery, MeshAnswer, MeshQuery};
use crate::bearing::{
    Bearing, BearingError, BearingSolution, FilmForce, Journal, MassConservingFilm, ReynoldsSolver, DEFAULT_NODES,
};
use crate::config::FilmModel;
use crate::gear::MeshModel;
use rayon::prelude::*;

/// A bearing slot of the film model its bearing asks for. The Rhode–Li variant
/// holds its fields inline (no indirection on the hot path); a batch has a handful of
/// slots, so the larger variant costs nothing that matters.
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
enum Slot {
    /// The Rhode–Li solver owning the warm field and a scratch solver for
    /// forward-difference Jacobians where the analytic tangent is not available (so
    /// they never disturb the warm start).
    RhodeLi {
        base: ReynoldsSolver,
        scratch: ReynoldsSolver,
    },
    /// The 2-D mass-conserving film, warm-started from its last partition (its
    /// central-difference tangent leaves the warm start at the queried journal).
    Jfo2d(MassConservingFilm),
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
    match slot {
        Slot::RhodeLi { base, scratch } => evaluate_rhode_li(base, scratch, q),
        Slot::Jfo2d(film) => evaluate_jfo_2d(film, q),
    }
}

/// The answer of a solved field without its Jacobian (zero until the tangent fills it).
fn answer(s: &BearingSolution) -> BearingAnswer {
    BearingAnswer {
        force: s.force,
        eccentricity_ratio: s.eccentricity_ratio,
        min_film_thickness: s.min_film_thickness,
        max_pressure: s.max_pressure,
        iterations: s.iterations,
        ..Default::default()
    }
}

/// One query on the 2-D mass-conserving film: the quasi-static field at the journal's
/// position and velocity (the squeeze term from the velocity), and with `jacobian` its
/// central-difference tangent (eight more fields).
fn evaluate_jfo_2d(film: &mut MassConservingFilm, q: &BearingQuery) -> Result<BearingAnswer, BearingError> {
    let mut a = answer(&FilmForce::force(film, q.pos, q.vel, q.omega, q.mu)?);
    if q.jacobian {
        let j = Journal {
            pos: q.pos,
            tilt: [0.0; 2],
            vel: q.vel,
        };
        let (dfdx, dfdv) = film.tangent(&j, q.omega, q.mu)?;
        a.dfdx = dfdx;
        a.dfdv = dfdv;
    }
    Ok(a)
}

/// One query on the Rhode–Li solver: its analytic tangent on the field's cavitated
/// set, else forward differences on the scratch solver.
fn evaluate_rhode_li(
    base: &mut ReynoldsSolver,
    scratch: &mut ReynoldsSolver,
    q: &BearingQuery,
) -> Result<BearingAnswer, BearingError> {
    let s = base.force(q.pos, q.vel, q.omega, q.mu)?;
    let mut a = answer(&s);
    if q.jacobian {
        if let Some((dfdx, dfdv)) = base.tangent(q.omega, q.mu) {
            a.dfdx = dfdx;
            a.dfdv = dfdv;
            return Ok(a);
        }
        let c = base.bearing().clearance;
        let hx = PERTURBATION * c;
        let hv = PERTURBATION * c * q.omega.abs().max(1.0);
        for j in 0..2 {
            let mut p = q.pos;
            p[j] += hx;
            let sp = scratch.force(p, q.vel, q.omega, q.mu)?;
            let mut v = q.vel;
            v[j] += hv;
            let sv = scratch.force(q.pos, v, q.omega, q.mu)?;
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
            .map(|b| match b.model {
                FilmModel::RhodeLi => {
                    let base = ReynoldsSolver::new(b.clone(), self.nodes, crate::bearing::Method::ActiveSet)?;
                    Ok(Slot::RhodeLi {
                        scratch: base.clone(),
                        base,
                    })
                }
                FilmModel::Jfo2d => Ok(Slot::Jfo2d(MassConservingFilm::new(
                    b.clone(),
                    b.film_grid.circumferential,
                    b.film_grid.axial,
                )?)),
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
            let (stiffness, force, set) = MeshModel::contact_matrices_and_set(q.slices, &q.x);
            *o = MeshAnswer {
                stiffness,
                force,
                active: set.count,
                active_set: set.signature,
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
