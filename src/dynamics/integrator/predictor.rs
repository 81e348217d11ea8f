//! The Newmark prediction of a step (S⁻¹b from the state, the unbalance forces, the
//! step's mesh slices) and the predictor of the Newton iteration's first iterate.

use super::case::CaseRun;
use super::newmark::{gemv_acc, V20};
use super::newton::JACOBIAN_STEPS;

impl CaseRun {
    /// Newmark prediction of a step of size `dt` from the current state: b, S⁻¹b, slices.
    pub(super) fn prepare(&mut self, level: u32) {
        let _clock = crate::dynamics::stage_clock::time(crate::dynamics::stage_clock::Stage::Predict);
        let st = if level == 0 {
            &self.stepper
        } else {
            &self.halved[level as usize - 1]
        };
        let (dt, a0, a1) = (st.dt, st.a0, st.a1);
        let t1 = self.time + dt;
        // S⁻¹b = S⁻¹F + S⁻¹M (a0 X + (4/dt) V + A) + S⁻¹C′ (a1 X + V), with
        // F = F_ext − K_C X_R (rhs holds S⁻¹b from here to `finish`).
        // One m × 2m product on w = [w_M; w_C]: the same sums in the same order as the
        // S⁻¹M product followed by the S⁻¹C′ one.
        let n = self.x.len();
        self.rhs.copy_from(&st.s_forces);
        let mut w_m = self.w.rows_mut(0, n);
        w_m.copy_from(&self.a);
        w_m.axpy(a0, &self.x, 1.0);
        w_m.axpy(4.0 / dt, &self.v, 1.0);
        let mut w_c = self.w.rows_mut(n, n);
        w_c.copy_from(&self.v);
        w_c.axpy(a1, &self.x, 1.0);
        gemv_acc(self.rhs.as_mut_slice(), st.s_lin.as_slice(), self.w.as_slice());
        // Mass unbalance: m e Ω² rotating with each gear body on mesh DOFs 0, 1 and
        // 6, 7 (the first reduced coordinates), so S⁻¹ of it is Φ's columns 0, 1, 6, 7.
        let op = &self.model.config.operating;
        for (off, me, w) in [
            (0usize, op.pinion_unbalance_kg_m, self.model.bearing_speeds[0]),
            (6, op.gear_unbalance_kg_m, self.model.bearing_speeds[2]),
        ] {
            if me > 0.0 {
                let (sn, cs) = (w * t1).sin_cos();
                self.rhs.axpy(me * w * w * cs, &st.phi.column(off), 1.0);
                self.rhs.axpy(me * w * w * sn, &st.phi.column(off + 1), 1.0);
            }
        }
        self.y_lin = V20::from_fn(|i, _| self.rhs[i]);
        self.y_prev = V20::from_fn(|i, _| self.x[i]);
        // Predictor: constant-velocity extrapolation of the nonlinear DOFs, then (same
        // step size as the last factorised Newton matrix) the response of the step to
        // f linearised at the last converged state (y_n, v_n) with its ∂f/∂y = J
        // (∂F/∂x + a₁∂F/∂v on the bearings) and ∂F/∂v = J_v: v(y) − v_n =
        // a₁(y − y_n) − 2v_n, so (I − G J)(y − y_n) = y_lin − y_n + G (f_n − 2 J_v v_n),
        // one solve with the factorisation at hand. Its first corrections are 3–30×
        // smaller than the extrapolation's (2.0 iterations per step either way, fewer
        // of 3: the first iteration's correction, 3–400× the tolerance at the median on
        // the paper rigs, is not within it, so a step still needs two fields).
        self.y = V20::from_fn(|i, _| self.x[i] + dt * self.v[i]);
        if !self.reference_newton && self.jac_level == level && self.step > 0 {
            let mut fl = self.f_conv;
            for (b, (_, dfdv)) in self.bearing_jac.iter().enumerate() {
                for (i, row) in dfdv.iter().enumerate() {
                    for (j, d) in row.iter().enumerate() {
                        fl[12 + 2 * b + i] -= 2.0 * d * self.v[12 + 2 * b + j];
                    }
                }
            }
            let rhs = self.y_lin - self.y_prev + st.g * fl;
            if let Some(d) = self.solve_newton(&rhs) {
                if d.iter().all(|v| v.is_finite()) {
                    self.y = self.y_prev + d;
                }
            }
        }
        let xi = t1 / self.model.mesh_period();
        self.model.mesh.slices_at_into(xi, &mut self.slices);
        if let Some(k_mean) = self.constant_mesh {
            let cb2 = self.model.mesh.geometry.base_helix_angle.cos().powi(2);
            let total: f64 = self.slices.iter().map(|s| s.stiffness * cb2).sum();
            if total > 0.0 {
                let scale = k_mean / total;
                self.slices.iter_mut().for_each(|s| s.stiffness *= scale);
            }
        }
        self.iterations = 0;
        self.converged = false;
        // The contact set of the last iteration carries over from the previous step
        // (level 0), so a step whose first correction is already within the tolerance
        // on the contact set the previous step ended on converges in one iteration
        // (19–29 % of the paper cases' steps, measured at 300 and 550 rad/s): the same
        // test as at any later iteration — the set at this iterate equals the set at
        // the previous linearisation. A halving level starts without one.
        if level > 0 {
            self.active_prev = None;
        }
        // Modified Newton across steps: the bearing Jacobians of an earlier step serve
        // this one unless they are due (see `close_newton`).
        if self.linear_bearings.is_none() {
            self.jac_age += 1;
        }
        if level > 0 || self.reference_newton || self.jac_age >= JACOBIAN_STEPS {
            self.jac_due = true;
        }
    }
}
