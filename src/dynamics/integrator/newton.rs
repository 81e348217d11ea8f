//! The Newton–Raphson iteration of a step on the 20 nonlinear DOFs: the backend's
//! queries, the residual r(y) = y − Eᵀ S⁻¹ b − G f(y), the Newton matrix
//! J = I − G ∂f/∂y and its solve, the convergence test, and when the bearing
//! Jacobians are refreshed (modified Newton across steps).

use super::case::CaseRun;
use super::newmark::{M20, V20};
use crate::batch::{BearingAnswer, BearingQuery, MeshAnswer};
use crate::bearing::BearingError;
use crate::dynamics::model::NONLINEAR_DOFS;
use crate::dynamics::DynamicsError;
use crate::gear::Vec12;

/// Convergence: scaled correction (m; rotations × 0.1 m) below this (0.1 nm against
/// deflections of tens of µm).
pub(super) const TOLERANCE: f64 = 1e-10;
/// Within a step, the bearings' Jacobians are recomputed every this many Newton
/// iterations after the last refresh.
pub(super) const JACOBIAN_REFRESH: usize = 3;

/// Modified Newton across steps: one refresh of the bearing Jacobians serves at most
/// this many steps (paper rigs, 100–700 rad/s: the second correction of a step stays
/// ≤ 1e-11 m with Jacobians never refreshed, against the 1e-10 m tolerance; 16 keeps
/// the tangents at ≈ 0.25–0.5 per step and the Jacobian within a mesh period's motion).
pub(super) const JACOBIAN_STEPS: usize = 16;
/// ... and a step whose contraction |dy_last|/|dy_first| exceeded this (a Jacobian
/// whose error contracts a correction less than 1000-fold), or that took more than
/// two Newton iterations, refreshes them at the next step.
pub(super) const JACOBIAN_CONTRACTION: f64 = 1e-3;

/// The Newton matrix J = I − G ∂f/∂y for ∂f/∂y block-diagonal over the nonlinear
/// DOFs (the 12 × 12 mesh block, then one 2 × 2 block per bearing): each column of
/// G ∂f/∂y sums only its block's rows, k ascending — the nonzero terms of the dense
/// product in the same order, ≈ 3 k instead of 8 k multiply-adds.
pub(super) fn newton_matrix(g: &M20, jf: &M20) -> M20 {
    const N: usize = NONLINEAR_DOFS;
    let mut j = M20::identity();
    let (gs, js) = (g.as_slice(), j.as_mut_slice());
    for c in 0..N {
        let rows = if c < 12 { 0..12 } else { (c & !1)..(c & !1) + 2 };
        let mut col = [0.0; N];
        for k in rows {
            let w = jf[(k, c)];
            for (p, gr) in col.iter_mut().zip(&gs[k * N..(k + 1) * N]) {
                *p += gr * w;
            }
        }
        for (jr, p) in js[c * N..(c + 1) * N].iter_mut().zip(&col) {
            *jr -= p;
        }
    }
    j
}

pub(super) fn scale_of(i: usize) -> f64 {
    // Rotations of the mesh nodes (indices 3–5 and 9–11) weighted by 0.1 m.
    if (3..6).contains(&i) || (9..12).contains(&i) {
        0.1
    } else {
        1.0
    }
}

impl CaseRun {
    /// Whether this Newton iteration asks the backend for the bearing Jacobians: at the
    /// first iteration of a step when they are due, then every JACOBIAN_REFRESH
    /// iterations after the last refresh of the step; an iteration beyond the second of
    /// a step still on an earlier step's Jacobians refreshes them.
    pub(super) fn wants_jacobian(&self) -> bool {
        let i = self.iterations;
        if self.jac_age == 0 {
            i > self.jac_iter && (i - self.jac_iter) % JACOBIAN_REFRESH == 0
        } else if i == 0 {
            self.jac_due
        } else {
            i >= 2
        }
    }

    /// After a converged step: whether the next step refreshes the bearing Jacobians
    /// (more than two iterations, or a contraction above JACOBIAN_CONTRACTION).
    pub(super) fn close_newton(&mut self) {
        // A step converged in one iteration (its first correction within the
        // tolerance) says nothing of the Jacobian's contraction.
        let ratio = self.last_size / self.first_size.max(f64::MIN_POSITIVE);
        if self.iterations > 2 || (self.iterations > 1 && ratio > JACOBIAN_CONTRACTION) {
            self.jac_due = true;
        }
    }

    /// Reynolds fields this case asks the backend for at each Newton iteration: one
    /// per journal bearing, none with linear bearings (`simulation.bearing_model:
    /// linear`: the springs are evaluated here) or on linear main supports.
    pub(super) fn fields(&self) -> usize {
        if self.linear_bearings.is_some() {
            0
        } else {
            self.model.journal_slots().count()
        }
    }

    /// The Reynolds queries of the journal bearings (slot order; a linear support sends
    /// none, and linear bearings send none: [`CaseRun::fields`]).
    pub(super) fn bearing_queries(&self, level: u32) -> impl Iterator<Item = BearingQuery> + '_ {
        let st = if level == 0 {
            &self.stepper
        } else {
            &self.halved[level as usize - 1]
        };
        self.model.journal_slots().take(self.fields()).map(move |b| {
            let (ix, iy) = (12 + 2 * b, 13 + 2 * b);
            let vel = |i: usize| st.a1 * (self.y[i] - self.y_prev[i]) - self.v[i];
            BearingQuery {
                pos: [self.datum_b[2 * b] + self.y[ix], self.datum_b[2 * b + 1] + self.y[iy]],
                vel: [vel(ix), vel(iy)],
                omega: self.model.bearing_speeds[b],
                mu: self.stat.viscosities[b],
                // Modified Newton on the bearings, across steps (`wants_jacobian`); the
                // mesh block is exact.
                jacobian: self.wants_jacobian(),
            }
        })
    }

    pub(super) fn mesh_x(&self) -> Vec12 {
        Vec12::from_fn(|i, _| self.y[i])
    }

    /// One Newton update from the backend's answers (`bearings`: those of the journal
    /// slots, in slot order, [`CaseRun::fields`] of them; with linear bearings none, the
    /// springs' answers computed here).
    pub(super) fn newton(
        &mut self,
        level: u32,
        bearings: &mut [Result<BearingAnswer, BearingError>],
        mesh: &MeshAnswer,
    ) {
        let _clock = crate::dynamics::stage_clock::time(crate::dynamics::stage_clock::Stage::Newton);
        let mut springs;
        let bearings = match self.linear_bearings {
            Some(k) => {
                springs = self.spring_answers(k);
                &mut springs[..self.model.journal_slots().count()]
            }
            None => bearings,
        };
        let st = if level == 0 {
            &self.stepper
        } else {
            &self.halved[level as usize - 1]
        };
        let mut f = V20::zeros();
        let mut jf = M20::zeros();
        let ym = self.mesh_x();
        let fm = mesh.force - mesh.stiffness * ym;
        for i in 0..12 {
            f[i] = fm[i];
            for j in 0..12 {
                jf[(i, j)] = -mesh.stiffness[(i, j)];
            }
        }
        let refresh = self.wants_jacobian();
        for (k, b) in self.model.journal_slots().enumerate() {
            if bearings[k].is_err() {
                let e = std::mem::replace(&mut bearings[k], Ok(BearingAnswer::default()));
                self.failed = e.err().map(DynamicsError::Bearing);
                return;
            }
            let ans = bearings[k].as_ref().expect("checked");
            if refresh || self.linear_bearings.is_some() {
                self.bearing_jac[b] = (ans.dfdx, ans.dfdv);
            }
            let (dfdx, dfdv) = self.bearing_jac[b];
            for i in 0..2 {
                f[12 + 2 * b + i] = ans.force[i];
                for j in 0..2 {
                    jf[(12 + 2 * b + i, 12 + 2 * b + j)] = dfdx[i][j] + st.a1 * dfdv[i][j];
                }
            }
        }
        if refresh && self.linear_bearings.is_none() {
            self.jac_age = 0;
            self.jac_iter = self.iterations;
            self.jac_due = false;
        }
        let r = self.y - self.y_lin - st.g * f;
        // J = I − G ∂f/∂y and its LU are reused when ∂f/∂y is bit-equal to the previous
        // iteration's of this step (same mesh contact set, bearing Jacobians not
        // refreshed: the usual second iteration), so the step is exactly the same.
        // (Compared as slices: nalgebra's matrix `==` walks its element iterator.)
        let reuse = self.iterations > 0 && self.jac_level == level && self.jf.as_slice() == jf.as_slice();
        if !reuse {
            self.newton_lu.factor(newton_matrix(&st.g, &jf).as_slice());
            self.jac_level = level;
        }
        let dy = match self.solve_newton(&(-r)) {
            Some(d) => d,
            None => {
                self.failed = Some(DynamicsError::Singular);
                return;
            }
        };
        self.f = f;
        self.jf = jf;
        self.last_dy = dy;
        self.y += dy;
        self.iterations += 1;
        let size = (0..NONLINEAR_DOFS)
            .map(|i| dy[i].abs() * scale_of(i))
            .fold(0.0, f64::max);
        if !size.is_finite() {
            self.failed = Some(DynamicsError::NonFinite { step: self.step });
            return;
        }
        if self.iterations == 1 {
            self.first_size = size;
        }
        self.last_size = size;
        // Converged only on a confirmed contact set: the same slices in compression as
        // at the previous iteration (not merely as many).
        let set = Some((mesh.active, mesh.active_set));
        let stable = set == self.active_prev;
        self.active_prev = set;
        if size < TOLERANCE && stable {
            self.converged = true;
            self.close_newton();
        }
    }

    /// The answers of linear bearings of stiffness `k` (N/m) at the current iterate, in
    /// journal-slot order (the first as many as the case has journal bearings): springs
    /// about the static journal positions, carrying the static loads.
    fn spring_answers(&self, k: f64) -> [Result<BearingAnswer, BearingError>; 4] {
        let mut out: [Result<BearingAnswer, BearingError>; 4] = std::array::from_fn(|_| Ok(BearingAnswer::default()));
        for (b, ans) in self.model.journal_slots().zip(out.iter_mut()) {
            let p0 = self.stat.journals[b];
            let f0 = self.stat.bearing_forces[b];
            let pos = [
                self.datum_b[2 * b] + self.y[12 + 2 * b],
                self.datum_b[2 * b + 1] + self.y[13 + 2 * b],
            ];
            *ans = Ok(BearingAnswer {
                force: [f0[0] - k * (pos[0] - p0[0]), f0[1] - k * (pos[1] - p0[1])],
                dfdx: [[-k, 0.0], [0.0, -k]],
                ..Default::default()
            });
        }
        out
    }

    /// J⁻¹ b with the last factorised Newton matrix; None when it is singular.
    pub(super) fn solve_newton(&self, b: &V20) -> Option<V20> {
        let mut x: [f64; NONLINEAR_DOFS] = std::array::from_fn(|i| b[i]);
        self.newton_lu.solve(&mut x).then(|| V20::from_column_slice(&x))
    }
}
