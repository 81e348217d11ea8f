//! Step-halving recovery: a step whose lockstep Newton iteration failed is retried as
//! 2, 4, 8 substeps before the case fails; the cases of a batch whose steps failed
//! together are retried together ([`recover_together`]), sharing their backend calls.

use super::case::CaseRun;
use super::newmark::Stepper;
use super::newton::scale_of;
use crate::backend::Backend;
use crate::batch::{BearingAnswer, BearingQuery, MeshAnswer, MeshQuery};
use crate::bearing::BearingError;
use crate::dynamics::model::NONLINEAR_DOFS;
use crate::dynamics::DynamicsError;
use nalgebra::DVector;

/// Step halvings allowed before a case fails.
pub(super) const MAX_HALVINGS: u32 = 3;

impl CaseRun {
    /// The error of a step that no halving recovered: the last failure, else Newton's
    /// divergence with the largest scaled correction of the last iteration.
    fn diverged(&mut self) -> DynamicsError {
        self.failed.take().unwrap_or(DynamicsError::NewtonDiverged {
            step: self.step,
            time_s: self.time,
            residual: (0..NONLINEAR_DOFS)
                .map(|i| self.last_dy[i].abs() * scale_of(i))
                .fold(0.0, f64::max),
        })
    }
}

/// The state a step starts from: X, V, A and the time (s).
type StepStart = (DVector<f64>, DVector<f64>, DVector<f64>, f64);

/// One case's place in a [`recover_together`]: its Newton iterations so far (the
/// failed lockstep attempt's included), the state its step started from, whether its
/// current level's substeps all converged, and its outcome once it has one.
struct Pending {
    iterations: usize,
    start: Option<StepStart>,
    ok: bool,
    outcome: Option<Result<(), DynamicsError>>,
}

/// Retries the current step of each of `cases` (started at its state x, v, a, time,
/// which `finish` has not touched) as 2, 4, 8 substeps of dt/2, dt/4, dt/8, then
/// counts it as one completed step. Per case the levels, substeps and Newton
/// iterations are those of its recovery alone, in the same order, so its numbers do
/// not depend on which cases recover beside it; only the backend calls are shared —
/// one call per Newton iteration for every case still iterating at that level and
/// substep. A backend that fails as a whole ([`Backend::failure`]) ends the recovery of
/// all at once.
/// `slot0[k]` is case k's first bearing slot; `spent[k]` the iterations of its failed
/// lockstep attempt. Returns each case's outcome; `Err(BackendFailed)` for all when
/// the backend failed as a whole.
pub(super) fn recover_together(
    cases: &mut [&mut CaseRun],
    slot0: &[usize],
    spent: &[usize],
    backend: &mut dyn Backend,
) -> Vec<Result<(), DynamicsError>> {
    let mut p: Vec<Pending> = spent
        .iter()
        .map(|&s| Pending {
            iterations: s,
            start: None,
            ok: false,
            outcome: None,
        })
        .collect();
    for level in 1..=MAX_HALVINGS {
        for (c, q) in cases.iter_mut().zip(p.iter_mut()).filter(|(_, q)| q.outcome.is_none()) {
            while c.halved.len() < level as usize {
                let dt = c.stepper.dt / 2f64.powi(c.halved.len() as i32 + 1);
                match Stepper::new(&c.sys, dt) {
                    Ok(s) => c.halved.push(s),
                    Err(e) => {
                        q.outcome = Some(Err(e));
                        break;
                    }
                }
            }
            if q.outcome.is_none() {
                q.start = Some((c.x.clone(), c.v.clone(), c.a.clone(), c.time));
                q.ok = true;
            }
        }
        for _ in 0..1usize << level {
            let group: Vec<usize> = (0..cases.len())
                .filter(|&k| p[k].outcome.is_none() && p[k].ok)
                .collect();
            if group.is_empty() {
                break;
            }
            for &k in &group {
                cases[k].prepare(level);
                cases[k].failed = None;
            }
            if let Some((name, message)) = iterate_group(cases, &group, slot0, level, backend) {
                return cases
                    .iter()
                    .map(|_| {
                        Err(DynamicsError::BackendFailed {
                            backend: name.clone(),
                            message: message.clone(),
                        })
                    })
                    .collect();
            }
            for &k in &group {
                let c = &mut *cases[k];
                p[k].iterations += c.iterations;
                if c.failed.as_ref().is_some_and(DynamicsError::is_infrastructure) {
                    // The backend failed this case's fields, not its step: no smaller
                    // step helps.
                    p[k].outcome = c.failed.take().map(Err);
                } else if !c.converged || c.failed.is_some() {
                    p[k].ok = false;
                } else {
                    c.finish(level, false);
                }
            }
        }
        for (c, q) in cases.iter_mut().zip(p.iter_mut()).filter(|(_, q)| q.outcome.is_none()) {
            if q.ok {
                c.failed = None;
                c.jac_due = true;
                c.acc.halvings += level as usize;
                c.close_step(q.iterations);
                q.outcome = Some(Ok(()));
            } else if let Some((x, v, a, t)) = q.start.take() {
                (c.x, c.v, c.a, c.time) = (x, v, a, t);
            }
        }
    }
    cases
        .iter_mut()
        .zip(p)
        .map(|(c, q)| q.outcome.unwrap_or_else(|| Err(c.diverged())))
        .collect()
}

/// The Newton iterations of the cases `group` of a [`recover_together`] at `level`,
/// one backend call per iteration for all that still iterate; `Some((backend,
/// message))` when the backend failed as a whole.
fn iterate_group(
    cases: &mut [&mut CaseRun],
    group: &[usize],
    slot0: &[usize],
    level: u32,
    backend: &mut dyn Backend,
) -> Option<(String, String)> {
    loop {
        let live: Vec<usize> = group
            .iter()
            .copied()
            .filter(|&k| {
                let c = &cases[k];
                !c.converged && c.failed.is_none() && c.iterations < c.max_newton
            })
            .collect();
        if live.is_empty() {
            return None;
        }
        let mut q: Vec<BearingQuery> = Vec::new();
        let mut slots: Vec<usize> = Vec::new();
        let mut counts = Vec::with_capacity(live.len());
        for &k in &live {
            let q0 = q.len();
            q.extend(cases[k].bearing_queries(level));
            slots.extend(slot0[k]..slot0[k] + q.len() - q0);
            counts.push(q.len() - q0);
        }
        let mut out: Vec<Result<BearingAnswer, BearingError>> =
            q.iter().map(|_| Ok(BearingAnswer::default())).collect();
        let mesh_q: Vec<MeshQuery<'_>> = live
            .iter()
            .map(|&k| MeshQuery {
                slices: &cases[k].slices,
                x: cases[k].mesh_x(),
            })
            .collect();
        let mut mesh = vec![MeshAnswer::default(); live.len()];
        backend.evaluate(&slots, &q, &mut out, &mesh_q, &mut mesh);
        drop(mesh_q);
        if let Some(message) = backend.failure() {
            return Some((backend.name(), message));
        }
        let mut rest = out.as_mut_slice();
        for ((&k, n), m) in live.iter().zip(counts).zip(&mesh) {
            let (head, tail) = rest.split_at_mut(n);
            cases[k].newton(level, head, m);
            cases[k].note_pressures(head);
            rest = tail;
        }
    }
}
