//! Rhode–Li generalised short-bearing solver of Reynolds' equation (f64 reference).
//!
//! # The equation and its Galerkin projection
//!
//! Reynolds' equation for an incompressible isoviscous film between a fixed bearing
//! and a journal of radius R turning at ω (rad/s, signed), with x = Rθ, z ∈ [−L/2, L/2]:
//!
//! (1/R²) ∂/∂θ(h³ ∂p/∂θ) + ∂/∂z(h³ ∂p/∂z) = 6μω ∂h/∂θ + 12μ ∂h/∂t.            (1)
//!
//! Rhode & Li (1980) take a parabolic axial profile that vanishes at the (ambient)
//! edges, p(θ, z) = p_c(θ)·w(z), w = 1 − 4z²/L². Multiplying (1) by the same weight w
//! and integrating over the length (Galerkin), with
//!
//! ∫w dz = 2L/3,  ∫w² dz = 8L/15,  ∫w·w'' dz = −(8/L²)·(2L/3) = −16/(3L),
//!
//! and dividing by L gives the one-dimensional equation of DESIGN.md §1.3:
//!
//! (8/15)(1/R²) d/dθ(h³ dp_c/dθ) − (16/3) h³ p_c / L² = (2/3)(6μω ∂h/∂θ + 12μ ∂h/∂t).   (2)
//!
//! (Integrating (1) over z without the weight gives 2/3, 8 and 1 instead and loses
//! 4–10 % of the load at L/D = 1.) As L/D → 0 the second term dominates and (2) gives
//! p_c = −(3/2)μ L² ḣ_eff / h³, exactly Ocvirk's short-bearing mid-plane pressure; as
//! L/D → ∞ it gives 5/4 of the long-bearing pressure on a profile whose mean is 2/3,
//! i.e. 5/6 of the long-bearing load (the approximation is meant for L/D ≤ 1).
//!
//! # Non-dimensional form (what the kernel sees)
//!
//! With H = h/c, Ḣ = (∂h/∂t)/c (1/s) and the rate-scaled pressure P = p_c c²/(6μR²)
//! (1/s), (2) becomes, with β = (16/3)(R/L)²,
//!
//! (8/15) d/dθ(H³ dP/dθ) − β H³ P = (2/3)(ω dH/dθ + 2Ḣ).                        (3)
//!
//! P does not depend on μ except through the groove value P_s = p_s c²/(6μR²); all
//! numbers are O(ω), which is what an f32 GPU twin needs (divide by a rate scale).
//!
//! # Discretisation
//!
//! A uniform periodic grid θ_i = θ_g + iΔθ, i = 0…N−1, node 0 at the groove centre.
//! Nodes within half the groove width of θ_g (at least node 0) are held at P_s. The
//! others (a contiguous chain i = g+1 … N−g−1) carry the conservative scheme
//!
//! k[H³_{i+½}(P_{i+1} − P_i) − H³_{i−½}(P_i − P_{i−1})] − βH_i³P_i
//!     = (2/3)[ω (H_{i+½} − H_{i−½})/Δθ + 2Ḣ_i],   k = 8/(15Δθ²),
//!
//! H at nodes and mid-nodes evaluated exactly (film.rs). Written d_iP_i − a_iP_{i−1} −
//! b_iP_{i+1} = r_i with a, b > 0 and d = a + b + βH³ > a + b, the matrix is a
//! strictly diagonally dominant tridiagonal M-matrix.
//!
//! # Cavitation (Reynolds' conditions) and the two solvers
//!
//! Christopherson's projection p ← max(p, 0) (gauge; cavitation at ambient) makes the
//! discrete problem the linear complementarity problem
//!
//! P ≥ 0,  AP − r ≥ 0,  Pᵀ(AP − r) = 0,
//!
//! whose unique solution satisfies p = 0 and, in the limit Δθ → 0, ∂p/∂θ = 0 at film
//! rupture. Two solvers give this same solution:
//! - [`Method::ProjectedSor`]: Gauss–Seidel/SOR sweeps with the projection after each
//!   node update (the paper's method, Christopherson 1941), warm-started from the
//!   previous field;
//! - [`Method::ActiveSet`] (default): a primal–dual active-set method (Hintermüller,
//!   Ito & Kunisch 2002, equivalent to a semismooth Newton method), each step one
//!   Thomas solve of the tridiagonal system with the cavitated rows replaced by
//!   P_i = 0; for an M-matrix it converges monotonically in finitely many steps and
//!   ends at the exact LCP solution (round-off). Warm start = the previous active set,
//!   so a Newton iteration of the dynamics typically costs one or two Thomas solves
//!   (1.02 per warm field on average in the paper case's stepping, counted 2026-12-21).
//!
//! The solve works in buffers sized at construction: no allocation, fixed loop
//! bounds, the same index arithmetic a WGSL kernel will use.

use super::film::{eccentricity_ratio, film, film_rate, min_film};
use super::{Bearing, BearingError};
use std::f64::consts::PI;

/// Default number of circumferential nodes. Chosen so that the force is within 1 % of
/// the grid-converged value for ε ≤ 0.9 at the paper's bearings (tests/bearing.rs,
/// `grid_convergence_of_the_force`).
pub const DEFAULT_NODES: usize = 72;

/// Field solver of the discrete linear complementarity problem.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Primal–dual active set with Thomas solves: exact, fast (default).
    ActiveSet,
    /// Projected Gauss–Seidel / SOR (Christopherson): the reference iteration.
    ProjectedSor {
        /// Over-relaxation factor in (0, 2); 1 is Gauss–Seidel.
        relaxation: f64,
        /// Stop when the largest change of a sweep is below `tolerance`·max P.
        tolerance: f64,
        /// Sweep cap (an error beyond it).
        max_sweeps: usize,
    },
}

impl Method {
    /// Projected SOR with relaxation 1.8, tolerance 1e-13, 1 000 000 sweeps at most.
    pub fn sor() -> Self {
        Method::ProjectedSor {
            relaxation: 1.8,
            tolerance: 1e-13,
            max_sweeps: 1_000_000,
        }
    }
}

/// Result of one field solve (all SI, global frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BearingSolution {
    /// Fluid-film force on the journal (N), global (x, y).
    pub force: [f64; 2],
    /// Eccentricity ratio ε = e/c.
    pub eccentricity_ratio: f64,
    /// Minimum film thickness c(1 − ε) (m).
    pub min_film_thickness: f64,
    /// Bearing angle of the minimum film (rad, from +x).
    pub min_film_angle: f64,
    /// Peak mid-plane pressure above ambient (Pa), at a grid node.
    pub max_pressure: f64,
    /// Bearing angle of the peak pressure (rad, from +x).
    pub max_pressure_angle: f64,
    /// Friction torque on the journal (N·m), signed like ω so that the friction power
    /// is `friction_torque · ω ≥ 0`: Petroff (Couette) shear over the whole
    /// circumference plus the pressure-gradient (Poiseuille) shear of the full film.
    pub friction_torque: f64,
    /// Friction power |T·ω| (W).
    pub friction_power: f64,
    /// Side-leakage flow out of both bearing edges (m³/s).
    pub side_flow: f64,
    /// Circumferential flow entering the film at the downstream edge of the groove (m³/s).
    pub inlet_flow: f64,
    /// Thomas solves (active set) or sweeps (SOR) spent.
    pub iterations: usize,
}

/// The fixed-grid field solver of one bearing, owning the warm-start field.
#[derive(Debug, Clone)]
pub struct ReynoldsSolver {
    bearing: Bearing,
    method: Method,
    n: usize,
    g: usize,
    dtheta: f64,
    beta: f64,
    cos_n: Vec<f64>,
    sin_n: Vec<f64>,
    cos_m: Vec<f64>,
    sin_m: Vec<f64>,
    h: Vec<f64>,
    hm: Vec<f64>,
    p: Vec<f64>,
    active: Vec<bool>,
    lo: Vec<f64>,
    di: Vec<f64>,
    up: Vec<f64>,
    rhs: Vec<f64>,
    cp: Vec<f64>,
    dp: Vec<f64>,
    /// Thomas pivots of the free rows of the last solve (d_k + l_k c'_{k−1}), reused by
    /// the tangent on the same cavitated set.
    den: Vec<f64>,
    /// Tangent right-hand sides and solutions, ∂P/∂(X, Y, Vx, Vy) per free node.
    tan: Vec<[f64; 4]>,
}

/// ∂F/∂x (N/m) and ∂F/∂v (N·s/m) of one bearing, `[i][j]` = ∂F_i/∂q_j.
pub type ForceTangent = ([[f64; 2]; 2], [[f64; 2]; 2]);

impl ReynoldsSolver {
    /// A solver for `bearing` on `nodes` circumferential nodes (≥ 8; the groove takes
    /// ⌊w/(2Δθ)⌋ nodes on each side of node 0 and must leave at least 3 free nodes).
    pub fn new(bearing: Bearing, nodes: usize, method: Method) -> Result<Self, BearingError> {
        if nodes < 8 {
            return Err(crate::config::ConfigError::invalid("nodes", nodes, "must be ≥ 8").into());
        }
        let dtheta = 2.0 * PI / nodes as f64;
        let g = (0.5 * bearing.groove_width / dtheta + 1e-9).floor() as usize;
        if nodes < 2 * g + 4 {
            return Err(crate::config::ConfigError::invalid(
                "groove_width_deg",
                bearing.groove_width.to_degrees(),
                format!("leaves fewer than 3 film nodes on a {nodes}-node grid"),
            )
            .into());
        }
        let m = nodes - 2 * g - 1;
        let ang = |i: f64| bearing.groove_angle + i * dtheta;
        let cos_n = (0..nodes).map(|i| ang(i as f64).cos()).collect();
        let sin_n = (0..nodes).map(|i| ang(i as f64).sin()).collect();
        let cos_m = (0..nodes).map(|i| ang(i as f64 + 0.5).cos()).collect();
        let sin_m = (0..nodes).map(|i| ang(i as f64 + 0.5).sin()).collect();
        let r_over_l = bearing.radius / bearing.length;
        Ok(ReynoldsSolver {
            beta: 16.0 / 3.0 * r_over_l * r_over_l,
            bearing,
            method,
            n: nodes,
            g,
            dtheta,
            cos_n,
            sin_n,
            cos_m,
            sin_m,
            h: vec![1.0; nodes],
            hm: vec![1.0; nodes],
            p: vec![0.0; nodes],
            active: vec![false; m],
            lo: vec![0.0; m],
            di: vec![0.0; m],
            up: vec![0.0; m],
            rhs: vec![0.0; m],
            cp: vec![0.0; m],
            dp: vec![0.0; m],
            den: vec![1.0; m],
            tan: vec![[0.0; 4]; m],
        })
    }

    /// A solver on [`DEFAULT_NODES`] nodes with the active-set method.
    pub fn with_defaults(bearing: Bearing) -> Result<Self, BearingError> {
        ReynoldsSolver::new(bearing, DEFAULT_NODES, Method::ActiveSet)
    }

    /// The bearing solved.
    pub fn bearing(&self) -> &Bearing {
        &self.bearing
    }

    /// Number of circumferential nodes N.
    pub fn nodes(&self) -> usize {
        self.n
    }

    /// Grid step Δθ (rad).
    pub fn dtheta(&self) -> f64 {
        self.dtheta
    }

    /// Bearing angle of node `i` (rad, from +x).
    pub fn node_angle(&self, i: usize) -> f64 {
        self.bearing.groove_angle + i as f64 * self.dtheta
    }

    /// Switches the field solver (keeps the warm-start field).
    pub fn set_method(&mut self, method: Method) {
        self.method = method;
    }

    /// The last field, rate-scaled: P_i = p_c(θ_i)·c²/(6μR²) (1/s); multiply by
    /// [`ReynoldsSolver::pressure_scale`] for Pa.
    pub fn field(&self) -> &[f64] {
        &self.p
    }

    /// 6μR²/c² (Pa·s): converts the rate-scaled field to pressure (Pa) for viscosity μ (Pa·s).
    pub fn pressure_scale(&self, mu: f64) -> f64 {
        let b = &self.bearing;
        6.0 * mu * b.radius * b.radius / (b.clearance * b.clearance)
    }

    /// Forgets the warm start (zero field, no cavitated node).
    pub fn reset(&mut self) {
        self.p.iter_mut().for_each(|v| *v = 0.0);
        self.active.iter_mut().for_each(|v| *v = false);
    }

    fn finite(&self, quantity: &'static str, value: f64) -> Result<(), BearingError> {
        if value.is_finite() {
            Ok(())
        } else {
            Err(BearingError::NonFinite {
                bearing: self.bearing.name.clone(),
                quantity,
                value,
            })
        }
    }

    /// Solves the field for the journal centre at `pos` (m) moving at `vel` (m/s),
    /// journal speed `omega` (rad/s, signed) and viscosity `mu` (Pa·s), and integrates
    /// force, flows and friction. ε ≥ 1 is [`BearingError::JournalTouchesBearing`].
    pub fn force(
        &mut self,
        pos: [f64; 2],
        vel: [f64; 2],
        omega: f64,
        mu: f64,
    ) -> Result<BearingSolution, BearingError> {
        self.finite("journal position x (m)", pos[0])?;
        self.finite("journal position y (m)", pos[1])?;
        self.finite("journal velocity x (m/s)", vel[0])?;
        self.finite("journal velocity y (m/s)", vel[1])?;
        self.finite("journal speed (rad/s)", omega)?;
        self.finite("viscosity (Pa·s)", mu)?;
        if mu <= 0.0 {
            return Err(crate::config::ConfigError::invalid("viscosity_pa_s", mu, "must be > 0").into());
        }
        let c = self.bearing.clearance;
        let (x, y) = (pos[0] / c, pos[1] / c);
        let eps = eccentricity_ratio(x, y);
        if eps >= 1.0 {
            return Err(BearingError::JournalTouchesBearing {
                bearing: self.bearing.name.clone(),
                eccentricity: eps,
            });
        }
        let scale = self.pressure_scale(mu);
        let ps = self.bearing.supply_pressure / scale;
        let iterations = self.solve_field(x, y, vel[0] / c, vel[1] / c, omega, ps)?;
        Ok(self.integrate(pos, omega, mu, iterations))
    }

    /// Solves the non-dimensional problem (3) in place: journal at (X, Y) = pos/c,
    /// (Vx, Vy) = vel/c (1/s), ω (rad/s), groove value P_s (1/s). Returns the iterations.
    /// The caller guarantees √(X² + Y²) < 1. No allocation.
    pub fn solve_field(
        &mut self,
        x: f64,
        y: f64,
        vx: f64,
        vy: f64,
        omega: f64,
        ps: f64,
    ) -> Result<usize, BearingError> {
        let (n, g) = (self.n, self.g);
        let m = self.di.len();
        let dt = self.dtheta;
        let k8 = 8.0 / (15.0 * dt * dt);
        // Slices of known length (no bounds checks in the loops); same arithmetic.
        for (((h, hm), (&cn, &sn)), (&cm, &sm)) in self.h[..n]
            .iter_mut()
            .zip(&mut self.hm[..n])
            .zip(self.cos_n[..n].iter().zip(&self.sin_n[..n]))
            .zip(self.cos_m[..n].iter().zip(&self.sin_m[..n]))
        {
            *h = film(cn, sn, x, y);
            *hm = film(cm, sm, x, y);
        }
        let beta = self.beta;
        let hm_w = &self.hm[g..g + m + 1];
        let h_w = &self.h[g + 1..g + 1 + m];
        let cos_w = &self.cos_n[g + 1..g + 1 + m];
        let sin_w = &self.sin_n[g + 1..g + 1 + m];
        let (lo, up, di, rhs) = (
            &mut self.lo[..m],
            &mut self.up[..m],
            &mut self.di[..m],
            &mut self.rhs[..m],
        );
        // k·H³ of a mid-node is the right coefficient of one row and the left one of the
        // next: one cube per mid-node (the same product, so the same value).
        let mut a = k8 * hm_w[0] * hm_w[0] * hm_w[0];
        for kk in 0..m {
            let hl = hm_w[kk];
            let hr = hm_w[kk + 1];
            let hi = h_w[kk];
            let b = k8 * hr * hr * hr;
            lo[kk] = a;
            up[kk] = b;
            di[kk] = a + b + beta * hi * hi * hi;
            let hdot = film_rate(cos_w[kk], sin_w[kk], vx, vy);
            rhs[kk] = -(2.0 / 3.0) * (omega * (hr - hl) / dt + 2.0 * hdot);
            a = b;
        }
        self.rhs[0] += self.lo[0] * ps;
        self.rhs[m - 1] += self.up[m - 1] * ps;
        self.p[..=g].fill(ps);
        self.p[n - g..].fill(ps);
        match self.method {
            Method::ActiveSet => self.active_set(),
            Method::ProjectedSor {
                relaxation,
                tolerance,
                max_sweeps,
            } => self.projected_sor(relaxation, tolerance, max_sweeps),
        }
    }

    /// Primal–dual active-set iteration (see the module doc).
    fn active_set(&mut self) -> Result<usize, BearingError> {
        let m = self.di.len();
        // Round-off guard on the complementarity tests, relative to the data.
        let scale = self.rhs[..m].iter().fold(0.0f64, |s, r| s.max(r.abs()));
        let tiny = 1e-13 * scale.max(f64::MIN_POSITIVE);
        let max_it = m + 5;
        let mut flips = 0usize;
        for it in 1..=max_it {
            self.thomas();
            flips = self.update_active_set(tiny);
            if flips == 0 {
                return Ok(it);
            }
        }
        Err(BearingError::SolverNotConverged {
            bearing: self.bearing.name.clone(),
            method: "active set",
            iterations: max_it,
            change: flips as f64,
        })
    }

    /// One Thomas solve of the free rows d x_k − l x_{k−1} − u x_{k+1} = r with the
    /// cavitated rows x_k = 0 (forward elimination c'_k = −u_k/δ_k, d'_k = (r_k +
    /// l_k d'_{k−1})/δ_k with the pivot δ_k = d_k + l_k c'_{k−1}, kept in `den`; a
    /// cavitated row gives c' = −0, d' = 0 and breaks the chain), back substitution into
    /// the film nodes of `p`. The edge rows' couplings to the groove are in r. No
    /// allocation; c'_{m−1} is not used.
    fn thomas(&mut self) {
        let m = self.di.len();
        let off = self.g + 1;
        let (lo, di, up, rhs) = (&self.lo[..m], &self.di[..m], &self.up[..m], &self.rhs[..m]);
        let active = &self.active[..m];
        let (cp, dp, den) = (&mut self.cp[..m], &mut self.dp[..m], &mut self.den[..m]);
        let (mut c_prev, mut d_prev) = if active[0] {
            (-0.0, 0.0)
        } else {
            den[0] = di[0];
            (-up[0] / di[0], rhs[0] / di[0])
        };
        cp[0] = c_prev;
        dp[0] = d_prev;
        for kk in 1..m {
            if active[kk] {
                (c_prev, d_prev) = (-0.0, 0.0);
            } else {
                let l = lo[kk];
                let pivot = di[kk] + l * c_prev;
                c_prev = -up[kk] / pivot;
                d_prev = (rhs[kk] + l * d_prev) / pivot;
                den[kk] = pivot;
            }
            cp[kk] = c_prev;
            dp[kk] = d_prev;
        }
        let pw = &mut self.p[off..off + m];
        let mut next = dp[m - 1];
        pw[m - 1] = next;
        for kk in (0..m - 1).rev() {
            next = dp[kk] - cp[kk] * next;
            pw[kk] = next;
        }
    }

    /// The complementarity test of the field just solved: a cavitated row whose
    /// multiplier λ = −(l x_{k−1} + u x_{k+1} + r) is below −`tiny` is freed, a free
    /// row with x_k < −`tiny`/d_k is cavitated. Returns the number of rows switched.
    /// Clamps round-off negatives of the field to 0 on the way (each node once no
    /// later row reads it); a switch makes the next Thomas solve overwrite them.
    fn update_active_set(&mut self, tiny: f64) -> usize {
        let m = self.di.len();
        let off = self.g + 1;
        let (lo, di, up, rhs) = (&self.lo[..m], &self.di[..m], &self.up[..m], &self.rhs[..m]);
        let active = &mut self.active[..m];
        // pw[k + 1] is row k's node, pw[0] the groove node before the film.
        let pw = &mut self.p[off - 1..off + m];
        let mut flips = 0usize;
        let mut test = |kk: usize, left: f64, right: f64, x: f64| {
            if active[kk] {
                let lambda = -left - right - rhs[kk];
                if lambda < -tiny {
                    active[kk] = false;
                    flips += 1;
                }
            } else if x < -tiny / di[kk] {
                active[kk] = true;
                flips += 1;
            }
        };
        let clamp = |v: &mut f64| {
            if *v < 0.0 {
                *v = 0.0;
            }
        };
        // The edge rows have no coupling term to the groove (it is in r).
        test(0, 0.0, up[0] * pw[2], pw[1]);
        for kk in 1..m - 1 {
            test(kk, lo[kk] * pw[kk], up[kk] * pw[kk + 2], pw[kk + 1]);
            clamp(&mut pw[kk]);
        }
        test(m - 1, lo[m - 1] * pw[m - 1], 0.0, pw[m]);
        clamp(&mut pw[m - 1]);
        clamp(&mut pw[m]);
        flips
    }

    /// Tangent of the force of the last [`ReynoldsSolver::force`] call (same `omega`,
    /// `mu`) with respect to the journal position and velocity, on its cavitated set
    /// held fixed: ∂F/∂x (N/m) and ∂F/∂v (N·s/m). With the free rows A(X, Y) P =
    /// r(X, Y, Vx, Vy) of the converged active set, ∂P/∂q = A⁻¹ (∂r/∂q − (∂A/∂q) P) for
    /// q = X, Y, Vx, Vy (cavitated nodes stay at 0): four right-hand sides eliminated on
    /// the factorisation of the force solve's last Thomas solve (its pivots and c', kept
    /// by the solver; that solve is on the converged set), ≈ 60 flops per free node,
    /// against four extra field solves of a forward difference. Exact where the
    /// cavitated set does not change under a small move (everywhere but on a
    /// measure-zero set of positions). Active-set method only (`None` with projected
    /// SOR, whose cavitated set is not kept). Valid after a force or field solve of this
    /// solver, as the field it differentiates. No allocation.
    pub fn tangent(&mut self, omega: f64, mu: f64) -> Option<ForceTangent> {
        if self.method != Method::ActiveSet {
            return None;
        }
        let m = self.di.len();
        let off = self.g + 1;
        let dt = self.dtheta;
        let k8 = 8.0 / (15.0 * dt * dt);
        let ps = self.bearing.supply_pressure / self.pressure_scale(mu);
        let beta = self.beta;
        // Row kk's left mid-node, node and right mid-node are kk, kk + 1 and kk + 1 of
        // these windows (node i = off + kk); pw[kk + 1] is its field value.
        let (hm_w, cm_w, sm_w) = (
            &self.hm[off - 1..off + m],
            &self.cos_m[off - 1..off + m],
            &self.sin_m[off - 1..off + m],
        );
        let (h_w, cn_w, sn_w) = (
            &self.h[off..off + m],
            &self.cos_n[off..off + m],
            &self.sin_n[off..off + m],
        );
        let pw = &self.p[off - 1..off + m];
        let (lo, cp, den, active) = (&self.lo[..m], &self.cp[..m], &self.den[..m], &self.active[..m]);
        let tan = &mut self.tan[..m];
        // ∂r/∂q − (∂A/∂q) P of each free row, q = X, Y, Vx, Vy, eliminated forward on the
        // factorisation of the last force solve (its pivots and c', same cavitated set);
        // cavitated rows stay 0. H = 1 − X cos θ − Y sin θ: ∂H/∂X = −cos θ, ∂H/∂Y = −sin θ,
        // so ∂(k H³)/∂q at a mid-node is 3k H² ∂H/∂q, the right term of one row and the
        // left one of the next. The edge rows' groove coupling enters as da·P_s or db·P_s.
        let (k3, b3, w) = (3.0 * k8, 3.0 * beta, -(2.0 / 3.0) * omega);
        let mid = |j: usize| {
            let t = k3 * hm_w[j] * hm_w[j];
            (-cm_w[j], -sm_w[j], t * -cm_w[j], t * -sm_w[j])
        };
        let mut left = mid(0);
        let mut prev = [0.0f64; 4];
        for kk in 0..m {
            let right = mid(kk + 1);
            let (dhl_x, dhl_y, da_x, da_y) = left;
            let (dhr_x, dhr_y, db_x, db_y) = right;
            left = right;
            if active[kk] {
                prev = [0.0; 4];
                tan[kk] = prev;
                continue;
            }
            let hi = h_w[kk];
            let (dhi_x, dhi_y) = (-cn_w[kk], -sn_w[kk]);
            let ti = b3 * hi * hi;
            let (pl, pc) = (if kk > 0 { pw[kk] } else { 0.0 }, pw[kk + 1]);
            let pr = if kk + 1 < m { pw[kk + 2] } else { 0.0 };
            let r_q = |da: f64, db: f64, dhl: f64, dhr: f64, dhi: f64| {
                let dd = da + db + ti * dhi;
                let mut dr = w * (dhr - dhl) / dt;
                if kk == 0 {
                    dr += da * ps;
                }
                if kk + 1 == m {
                    dr += db * ps;
                }
                dr - (dd * pc - da * pl - db * pr)
            };
            // Ḣ = −Vx cos θ − Vy sin θ enters the right-hand side as −(4/3)Ḣ.
            let r = [
                r_q(da_x, db_x, dhl_x, dhr_x, dhi_x),
                r_q(da_y, db_y, dhl_y, dhr_y, dhi_y),
                -(4.0 / 3.0) * dhi_x,
                -(4.0 / 3.0) * dhi_y,
            ];
            let pivot = den[kk];
            prev = if kk == 0 {
                r.map(|v| v / pivot)
            } else {
                let l = lo[kk];
                [
                    (r[0] + l * prev[0]) / pivot,
                    (r[1] + l * prev[1]) / pivot,
                    (r[2] + l * prev[2]) / pivot,
                    (r[3] + l * prev[3]) / pivot,
                ]
            };
            tan[kk] = prev;
        }
        for kk in (0..m - 1).rev() {
            let next = tan[kk + 1];
            let c = cp[kk];
            for (t, nx) in tan[kk].iter_mut().zip(next) {
                *t -= c * nx;
            }
        }
        let mut sum = [[0.0; 4]; 2];
        for ((t, &cs), &sn) in tan.iter().zip(cn_w).zip(sn_w) {
            for (q, v) in t.iter().enumerate() {
                sum[0][q] += v * cs;
                sum[1][q] += v * sn;
            }
        }
        // F = fscale Σ P_i (cos θ_i, sin θ_i) with X = x/c, Vx = ẋ/c.
        let b = &self.bearing;
        let fscale = -(2.0 * b.length / 3.0) * b.radius * self.pressure_scale(mu) * dt / b.clearance;
        let dfdx = std::array::from_fn(|i| std::array::from_fn(|j| fscale * sum[i][j]));
        let dfdv = std::array::from_fn(|i| std::array::from_fn(|j| fscale * sum[i][2 + j]));
        Some((dfdx, dfdv))
    }

    /// Projected Gauss–Seidel/SOR (Christopherson), warm-started from the stored field.
    fn projected_sor(&mut self, w: f64, tol: f64, max_sweeps: usize) -> Result<usize, BearingError> {
        let m = self.di.len();
        let off = self.g + 1;
        let mut change = f64::INFINITY;
        for sweep in 1..=max_sweeps {
            let mut dmax = 0.0f64;
            let mut pmax = 0.0f64;
            for kk in 0..m {
                let i = off + kk;
                let left = if kk > 0 { self.lo[kk] * self.p[i - 1] } else { 0.0 };
                let right = if kk + 1 < m { self.up[kk] * self.p[i + 1] } else { 0.0 };
                let gs = (self.rhs[kk] + left + right) / self.di[kk];
                let old = self.p[i];
                let new = (old + w * (gs - old)).max(0.0);
                dmax = dmax.max((new - old).abs());
                pmax = pmax.max(new);
                self.p[i] = new;
            }
            change = dmax / pmax.max(f64::MIN_POSITIVE);
            if dmax <= tol * pmax || pmax == 0.0 {
                return Ok(sweep);
            }
        }
        Err(BearingError::SolverNotConverged {
            bearing: self.bearing.name.clone(),
            method: "projected SOR",
            iterations: max_sweeps,
            change,
        })
    }

    /// Residual of the discrete complementarity problem for the stored field:
    /// (max |(AP − r)_i| over nodes with P_i > 0, min (AP − r)_i over nodes with P_i = 0,
    /// min P_i), all relative to max |r|. Zero, ≥ 0 (up to round-off) and ≥ 0 at a
    /// solution. Valid after a solve (the system of the last call is kept).
    pub fn complementarity_residual(&self) -> (f64, f64, f64) {
        let m = self.di.len();
        let off = self.g + 1;
        let scale = self
            .rhs
            .iter()
            .fold(0.0f64, |a, r| a.max(r.abs()))
            .max(f64::MIN_POSITIVE);
        let (mut res_pos, mut min_lambda, mut min_p) = (0.0f64, f64::INFINITY, f64::INFINITY);
        for kk in 0..m {
            let i = off + kk;
            let left = if kk > 0 { self.lo[kk] * self.p[i - 1] } else { 0.0 };
            let right = if kk + 1 < m { self.up[kk] * self.p[i + 1] } else { 0.0 };
            let lambda = self.di[kk] * self.p[i] - left - right - self.rhs[kk];
            if self.p[i] > 0.0 {
                res_pos = res_pos.max(lambda.abs());
            } else {
                min_lambda = min_lambda.min(lambda);
            }
            min_p = min_p.min(self.p[i]);
        }
        (res_pos / scale, min_lambda / scale, min_p)
    }

    /// Integrates force, peak pressure, friction and flows from the stored field.
    fn integrate(&self, pos: [f64; 2], omega: f64, mu: f64, iterations: usize) -> BearingSolution {
        let b = &self.bearing;
        let (r, l, c) = (b.radius, b.length, b.clearance);
        let n = self.n;
        let dt = self.dtheta;
        let scale = self.pressure_scale(mu);
        let (mut fx, mut fy, mut pmax, mut imax) = (0.0, 0.0, f64::NEG_INFINITY, 0usize);
        let (mut side, mut grad) = (0.0, 0.0);
        let (pf, hf, hmf) = (&self.p[..n], &self.h[..n], &self.hm[..n]);
        let (cs, sn) = (&self.cos_n[..n], &self.sin_n[..n]);
        // Node i and its successor (periodic: node 0 follows node N − 1).
        let mut node = |i: usize, p: f64, next: f64| {
            fx += p * cs[i];
            fy += p * sn[i];
            if p > pmax {
                pmax = p;
                imax = i;
            }
            let h = hf[i];
            side += h * h * h * p;
            grad += hmf[i] * (next - p);
        };
        for (i, pair) in pf.windows(2).enumerate() {
            node(i, pair[0], pair[1]);
        }
        node(n - 1, pf[n - 1], pf[0]);
        // F = −∫∫ p n dA = −(2L/3) R ∫ p_c (cos θ, sin θ) dθ.
        let fscale = -(2.0 * l / 3.0) * r * scale * dt;
        let eps = (pos[0].hypot(pos[1]) / c).min(1.0 - 1e-300);
        let (hmin, hang) = min_film(pos, c);
        // T = R² [μωRL ∫dθ/h + (L/(3R)) ∫ h p_c' dθ]; ∫dθ/h = 2π/(c√(1−ε²)).
        let couette = 2.0 * PI * mu * omega * r * r * r * l / (c * (1.0 - eps * eps).sqrt());
        let poiseuille = 2.0 * mu * l * r * r * r / c * grad;
        let torque = couette + poiseuille;
        // Side flow Q = 2∫ h³ p_c/(3μL) R dθ = 4R³c/L ∫H³P dθ.
        let side_flow = 4.0 * r * r * r * c / l * side * dt;
        // Circumferential flow at the groove's downstream edge, per Galerkin:
        // q = LRc[ωH/2 − H³ P'/3] at the mid-node just past the groove.
        let inlet_flow = if omega >= 0.0 {
            let j = self.g;
            let h = self.hm[j];
            let dp = (self.p[j + 1] - self.p[j]) / dt;
            l * r * c * (omega * h / 2.0 - h * h * h * dp / 3.0)
        } else {
            let j = n - self.g - 1;
            let h = self.hm[j];
            let jp = if j + 1 == n { 0 } else { j + 1 };
            let dp = (self.p[jp] - self.p[j]) / dt;
            -l * r * c * (omega * h / 2.0 - h * h * h * dp / 3.0)
        };
        BearingSolution {
            force: [fscale * fx, fscale * fy],
            eccentricity_ratio: eps,
            min_film_thickness: hmin,
            min_film_angle: hang,
            max_pressure: pmax * scale,
            max_pressure_angle: self.node_angle(imax).rem_euclid(2.0 * PI),
            friction_torque: torque,
            friction_power: (torque * omega).abs(),
            side_flow,
            inlet_flow,
            iterations,
        }
    }
}
