//! The closing of a converged step: the Newmark update of X, V, A from the Newton
//! solution, and the step count and output recording.

use super::case::CaseRun;
use super::newmark::gemv_acc;

impl CaseRun {
    /// Closes a converged step of size dt: X, V, A updates and outputs.
    pub(super) fn finish(&mut self, level: u32, record: bool) {
        let clock = crate::dynamics::stage_clock::time(crate::dynamics::stage_clock::Stage::Close);
        let st = if level == 0 {
            &self.stepper
        } else {
            &self.halved[level as usize - 1]
        };
        let (dt, a0, a1) = (st.dt, st.a0, st.a1);
        // f at the final y, linearised from the last evaluation.
        let f = self.f + self.jf * self.last_dy;
        self.f_conv = f;
        // X_{n+1} = S⁻¹b + Φ f (rhs holds S⁻¹b).
        // In place, with the same operations in the same order as
        // A = (X₁ − X) a0 − V (4/dt) − A and V = (X₁ − X) a1 − V (no allocation per step).
        let x1 = &mut self.scratch;
        x1.copy_from(&self.rhs);
        gemv_acc(x1.as_mut_slice(), st.phi.as_slice(), f.as_slice());
        let c_v = 4.0 / dt;
        for i in 0..x1.len() {
            let d = x1[i] - self.x[i];
            self.a[i] = d * a0 - self.v[i] * c_v - self.a[i];
            self.v[i] = d * a1 - self.v[i];
        }
        std::mem::swap(&mut self.x, &mut self.scratch);
        self.time += dt;
        drop(clock);
        if record {
            self.close_step(self.iterations);
        }
    }

    /// Counts a completed time step that took `iterations` Newton iterations and
    /// records its outputs when it lies in the output window.
    pub(super) fn close_step(&mut self, iterations: usize) {
        self.step += 1;
        self.acc.newton_total += iterations;
        self.acc.newton_max = self.acc.newton_max.max(iterations);
        self.acc.steps += 1;
        if self.step > self.window_start {
            self.record();
        }
    }
}
