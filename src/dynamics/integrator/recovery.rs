//! Step-halving recovery: a step whose lockstep Newton iteration failed is retried on
//! its case alone as 2, 4, 8 substeps before the case fails.

use super::case::CaseRun;
use super::newmark::Stepper;
use super::newton::scale_of;
use crate::backend::Backend;
use crate::batch::{BearingAnswer, BearingQuery, MeshAnswer, MeshQuery};
use crate::bearing::BearingError;
use crate::dynamics::model::NONLINEAR_DOFS;
use crate::dynamics::DynamicsError;

/// Step halvings allowed before a case fails.
pub(super) const MAX_HALVINGS: u32 = 3;

impl CaseRun {
    /// Retries the current step (started at the state x, v, a, time, which `finish`
    /// has not touched) as 2, 4, 8 substeps of dt/2, dt/4, dt/8 on this case alone
    /// (serial backend calls), then counts it as one completed step. `spent` is the
    /// Newton iterations the failed lockstep attempt took. A backend that fails as a
    /// whole ([`Backend::failure`]) ends the recovery at once with
    /// [`DynamicsError::BackendFailed`].
    pub(super) fn recover(
        &mut self,
        backend: &mut dyn Backend,
        slot0: usize,
        spent: usize,
    ) -> Result<(), DynamicsError> {
        let mut iterations = spent;
        for level in 1..=MAX_HALVINGS {
            while self.halved.len() < level as usize {
                let dt = self.stepper.dt / 2f64.powi(self.halved.len() as i32 + 1);
                self.halved.push(Stepper::new(&self.sys, dt)?);
            }
            let (x0, v0, a0, t0) = (self.x.clone(), self.v.clone(), self.a.clone(), self.time);
            let substeps = 1usize << level;
            let mut ok = true;
            for _ in 0..substeps {
                self.prepare(level);
                self.failed = None;
                while !self.converged && self.failed.is_none() && self.iterations < self.max_newton {
                    self.iterate_alone(backend, slot0, level);
                }
                iterations += self.iterations;
                if self.failed.as_ref().is_some_and(DynamicsError::is_infrastructure) {
                    // The backend failed, not the step: no smaller step helps.
                    return Err(self.failed.take().expect("checked"));
                }
                if !self.converged || self.failed.is_some() {
                    ok = false;
                    break;
                }
                self.finish(level, false);
            }
            if ok {
                self.failed = None;
                // The next full step starts from fresh bearing Jacobians.
                self.jac_due = true;
                self.acc.halvings += level as usize;
                self.close_step(iterations);
                return Ok(());
            }
            self.x = x0;
            self.v = v0;
            self.a = a0;
            self.time = t0;
        }
        Err(self.failed.take().unwrap_or(DynamicsError::NewtonDiverged {
            step: self.step,
            time_s: self.time,
            residual: (0..NONLINEAR_DOFS)
                .map(|i| self.last_dy[i].abs() * scale_of(i))
                .fold(0.0, f64::max),
        }))
    }

    /// One Newton iteration of this case alone; its journal bearings sit in the backend
    /// slots from `slot0` on.
    pub(super) fn iterate_alone(&mut self, backend: &mut dyn Backend, slot0: usize, level: u32) {
        let q: Vec<BearingQuery> = self.bearing_queries(level).collect();
        let slots: Vec<usize> = (slot0..slot0 + q.len()).collect();
        let mut out: Vec<Result<BearingAnswer, BearingError>> =
            q.iter().map(|_| Ok(BearingAnswer::default())).collect();
        let mut mesh = [MeshAnswer::default()];
        backend.evaluate(
            &slots,
            &q,
            &mut out,
            &[MeshQuery {
                slices: &self.slices,
                x: self.mesh_x(),
            }],
            &mut mesh,
        );
        if let Some(message) = backend.failure() {
            self.failed = Some(DynamicsError::BackendFailed {
                backend: backend.name(),
                message,
            });
            return;
        }
        self.newton(level, &mut out, &mesh[0]);
        self.note_pressures(&out);
    }
}
