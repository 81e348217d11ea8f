//! The 2-D mass-conserving (JFO) film of a plain journal bearing, p–θ formulation
//! (issue 29): the f64 reference solver.
//!
//! # The equation
//!
//! With the film content s ∈ [0, 1] (the share of the gap filled with liquid: 1 in the
//! full film, < 1 in the cavitated zone, where p is the cavity pressure — ambient, as
//! in the Rhode–Li model), Reynolds' equation with the Jakobsson–Floberg–Olsson
//! conditions reads, for a fixed bearing and a journal of radius R turning at ω (rad/s,
//! signed), x = Rθ,
//!
//! (1/R²)∂/∂θ(h³ ∂p/∂θ) + ∂/∂z(h³ ∂p/∂z) = 6μω ∂(s h)/∂θ + 12μ ∂(s h)/∂t,
//! p ≥ 0,  1 − s ≥ 0,  p·(1 − s) = 0                                              (1)
//!
//! (Elrod & Adams 1974; the p–θ complementarity form of Giacopini et al. 2010, J.
//! Tribol. 132:041702, and Ausas et al. 2009, J. Tribol. 131:031702). In the full film
//! s = 1 and (1) is Reynolds' equation; in the cavitated zone p = 0 and (1) carries the
//! liquid along with the mean Couette velocity, so that the film ruptures and reforms
//! where the mass balance says. Reynolds' condition (∂p/∂n = 0 at rupture, the
//! Rhode–Li model's) loses or creates liquid at reformation.
//!
//! With H = h/c, Z = z/R and the rate-scaled pressure P = p c²/(6μR²) (1/s, as in
//! [`super::reynolds`]), (1) becomes
//!
//! ∂/∂θ(H³ ∂P/∂θ) + ∂/∂Z(H³ ∂P/∂Z) = ω ∂(sH)/∂θ + 2 ∂(sH)/∂t.                  (2)
//!
//! # Discretisation (finite volumes on the unwrapped film)
//!
//! Nodes θ_i = θ_g + iΔθ (i = 0…N−1, periodic, node 0 at the groove centre) and Z_j =
//! −L/(2R) + jΔZ (j = 0…M−1; rows 0 and M−1 are the edges, at ambient). The groove
//! nodes (within half the groove width of θ_g, at least node 0) are a supply region at
//! P_s with s = 1 over every interior row (a groove over the whole length, as the
//! Rhode–Li model's feeding line). Every other interior node carries the balance of
//! its cell, divided by ΔθΔZ:
//!
//! Σ_nb a_nb (P − P_nb) + (F_e − F_w)/Δθ + σ s − τ = 0,
//! a_e = H³_{i+½}/Δθ²,  a_n = H³_{j+½}/ΔZ²,  F_e = ω H_{i+½} s_upwind,             (3)
//!
//! H at nodes and faces evaluated exactly, the Couette flux taken from the upstream
//! node (the cavitated zone is governed by a transport equation), and the squeeze term
//! σs − τ either quasi-static, 2Ḣs (the content follows the film as if the motion had
//! lasted: steady operation and the linearised coefficients), or transient, 2(Hs −
//! H⁰s⁰)/Δt (implicit Euler from the last committed step, [`MassConservingFilm::commit`]).
//! The fluxes of (3) telescope, so the discrete problem conserves liquid exactly: what
//! leaves the groove leaves the edges or is stored in the film
//! ([`FilmSolution::inlet_flow`] = side flow + stored flow, to round-off).
//!
//! # The solver
//!
//! Each film node is pressurised (s = 1, P unknown) or cavitated (P = 0, s unknown).
//! For a given partition (3) is linear: one banded LU solve (θ-major ordering, half
//! bandwidth M − 2, ≈ N·M³ multiply-adds). The partition is updated as a primal–dual
//! active set (a semismooth Newton method on min(P, 1 − s) = 0; Hintermüller, Ito &
//! Kunisch 2002 — the method [`super::reynolds`] uses for Reynolds' condition): a
//! pressurised node with P < 0 cavitates, a cavitated node with s > 1 fills. It stops
//! when no node changes; the field then satisfies (3) to round-off and the
//! complementarity conditions exactly. Warm start: the last partition (3–8 partitions
//! cold on the default grid, tests/film2d.rs).

mod banded;
mod integrals;
mod partition;
mod tangent;

use super::{Bearing, BearingError};
use banded::Band;
use std::f64::consts::PI;

/// Default circumferential × axial nodes (axial including both edges): within 1 % of
/// the twice- and four-times-refined grids' load for ε ≤ 0.9 at L/D = 1
/// (tests/film2d.rs, `default_grid_is_converged`).
pub const DEFAULT_FILM_GRID: (usize, usize) = (
    crate::config::DEFAULT_FILM_GRID.circumferential,
    crate::config::DEFAULT_FILM_GRID.axial,
);

/// How the squeeze term ∂(sH)/∂t of (2) is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Squeeze {
    /// 2Ḣs from the journal's velocity: the content follows the film (steady
    /// operation, linearised coefficients).
    QuasiStatic,
    /// 2(Hs − H⁰s⁰)/Δt from the last committed field, Δt (s) > 0.
    Transient {
        /// Time step (s).
        dt: f64,
    },
}

/// Position, tilt and velocity of the journal centre in the bearing (SI, global frame).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Journal {
    /// Centre at the bearing's mid-plane (m), (x, y).
    pub pos: [f64; 2],
    /// Misalignment (rad): ∂x/∂z and ∂y/∂z of the journal axis.
    pub tilt: [f64; 2],
    /// Velocity of the centre (m/s), (ẋ, ẏ).
    pub vel: [f64; 2],
}

/// Integrated results of one field (SI, global frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FilmSolution {
    /// Film force on the journal (N), global (x, y).
    pub force: [f64; 2],
    /// Largest eccentricity ratio along the length (the mid-plane's when aligned).
    pub eccentricity_ratio: f64,
    /// Peak pressure above ambient (Pa).
    pub max_pressure: f64,
    /// Bearing angle of the peak (rad, from +x, in [0, 2π)).
    pub max_pressure_angle: f64,
    /// Share of the film nodes (groove excluded) that are cavitated (s < 1).
    pub cavitated_share: f64,
    /// Smallest film content s of the film nodes.
    pub min_content: f64,
    /// Flow leaving the groove into the film through both its sides (m³/s).
    pub inlet_flow: f64,
    /// Flow leaving the film through both edges, groove nodes excluded (m³/s).
    pub side_flow: f64,
    /// Flow leaving the groove region directly through both edges (m³/s).
    pub groove_leakage: f64,
    /// Rate of liquid stored in the film (m³/s): 0 when steady; Σ 2Ḣs (quasi-static) or
    /// Δ(sh)/Δt (transient). `inlet_flow = side_flow + stored_flow` to round-off.
    pub stored_flow: f64,
    /// Friction torque on the journal (N·m), signed like ω: the Couette shear of the
    /// liquid share s of the gap plus the Poiseuille shear.
    pub friction_torque: f64,
    /// Partitions (banded solves) spent.
    pub iterations: usize,
}

/// The 2-D mass-conserving field solver of one bearing on an N × M grid, owning the
/// warm start (the last partition) and the committed field of the last time step.
#[derive(Debug, Clone)]
pub struct MassConservingFilm {
    bearing: Bearing,
    n: usize,
    m: usize,
    g: usize,
    dth: f64,
    dz: f64,
    cos_n: Vec<f64>,
    sin_n: Vec<f64>,
    cos_f: Vec<f64>,
    sin_f: Vec<f64>,
    /// Z = z/R of the rows.
    zeta: Vec<f64>,
    /// H at nodes, (i, j) at i·M + j.
    h: Vec<f64>,
    /// H at θ-faces (i + ½, j), i·M + j.
    hf: Vec<f64>,
    /// H at axial faces (i, j + ½), i·(M − 1) + j.
    hz: Vec<f64>,
    /// Ḣ at nodes (1/s).
    hdot: Vec<f64>,
    /// Rate-scaled pressure P (1/s).
    p: Vec<f64>,
    /// Film content s.
    s: Vec<f64>,
    /// Pressurised (true) or cavitated, per node.
    pres: Vec<bool>,
    /// H and s of the committed step (transient squeeze).
    h0: Vec<f64>,
    s0: Vec<f64>,
    band: Band,
    a: Vec<f64>,
    rhs: Vec<f64>,
    /// Infinitely long: one row, no axial flow, integrals over the length L.
    long: bool,
    /// Integration width of each row (Z units): ΔZ, ΔZ/2 on the edges.
    wz: Vec<f64>,
    /// Whether an axial groove feeds the film (false: a periodic film fed through its
    /// edges only, the unknowns interleaved so that the wrap-around stays in the band).
    grooved: bool,
    /// Edge pressure above the cavity pressure (Pa); 0 for the bearing of the model.
    edge_pa: f64,
    /// The same, rate-scaled (1/s), set per solve.
    edge: f64,
}

impl MassConservingFilm {
    /// A solver for `bearing` on `n_theta` circumferential nodes (≥ 8, the groove
    /// leaving at least 3 film nodes) and `n_axial` axial nodes including both edges
    /// (≥ 3). Cold start: the whole film pressurised, s = 1. Grid errors name the keys
    /// `film_grid.circumferential` / `film_grid.axial`.
    pub fn new(bearing: Bearing, n_theta: usize, n_axial: usize) -> Result<Self, BearingError> {
        use crate::config::ConfigError;
        if n_theta < 8 {
            return Err(ConfigError::invalid("film_grid.circumferential", n_theta, "must be ≥ 8").into());
        }
        if n_axial < 3 {
            return Err(ConfigError::invalid("film_grid.axial", n_axial, "must be ≥ 3 (two edges and one row)").into());
        }
        let dth = 2.0 * PI / n_theta as f64;
        let g = (0.5 * bearing.groove_width / dth + 1e-9).floor() as usize;
        if n_theta < 2 * g + 4 {
            return Err(ConfigError::invalid(
                "groove_width_deg",
                bearing.groove_width.to_degrees(),
                format!("leaves fewer than 3 film nodes on a {n_theta}-node grid"),
            )
            .into());
        }
        let (n, m) = (n_theta, n_axial);
        let half = bearing.length / (2.0 * bearing.radius);
        let dz = 2.0 * half / (m - 1) as f64;
        let ang = |i: f64| bearing.groove_angle + i * dth;
        let band = Band {
            n: (n - 2 * g - 1) * (m - 2),
            b: m - 2,
        };
        Ok(MassConservingFilm {
            n,
            m,
            g,
            dth,
            dz,
            cos_n: (0..n).map(|i| ang(i as f64).cos()).collect(),
            sin_n: (0..n).map(|i| ang(i as f64).sin()).collect(),
            cos_f: (0..n).map(|i| ang(i as f64 + 0.5).cos()).collect(),
            sin_f: (0..n).map(|i| ang(i as f64 + 0.5).sin()).collect(),
            zeta: (0..m).map(|j| -half + j as f64 * dz).collect(),
            h: vec![1.0; n * m],
            hf: vec![1.0; n * m],
            hz: vec![1.0; n * (m - 1)],
            hdot: vec![0.0; n * m],
            p: vec![0.0; n * m],
            s: vec![1.0; n * m],
            pres: vec![true; n * m],
            h0: vec![1.0; n * m],
            s0: vec![1.0; n * m],
            a: vec![0.0; band.len()],
            rhs: vec![0.0; band.n],
            band,
            bearing,
            long: false,
            grooved: true,
            edge_pa: 0.0,
            edge: 0.0,
            wz: (0..m)
                .map(|j| if j == 0 || j == m - 1 { 0.5 * dz } else { dz })
                .collect(),
        })
    }

    /// The infinitely long bearing (no axial flow, the field the same over the length)
    /// on `n_theta` nodes: one row, forces and flows over the bearing's length L. The
    /// long-bearing limit and the 1-D benchmarks (a slider of length 2πR closed by
    /// the groove, tests/film2d.rs) use it.
    pub fn infinitely_long(bearing: Bearing, n_theta: usize) -> Result<Self, BearingError> {
        let width = bearing.length / bearing.radius;
        let mut f = Self::new(bearing, n_theta, 3)?;
        f.long = true;
        f.wz = vec![0.0, width, 0.0];
        Ok(f)
    }

    /// A solver on [`DEFAULT_FILM_GRID`].
    pub fn with_defaults(bearing: Bearing) -> Result<Self, BearingError> {
        Self::new(bearing, DEFAULT_FILM_GRID.0, DEFAULT_FILM_GRID.1)
    }

    /// The bearing solved.
    pub fn bearing(&self) -> &Bearing {
        &self.bearing
    }

    /// Circumferential and axial node counts (N, M).
    pub fn grid(&self) -> (usize, usize) {
        (self.n, self.m)
    }

    /// Rate-scaled pressure P = p c²/(6μR²) (1/s) at node (i, j), index i·M + j.
    pub fn pressure_field(&self) -> &[f64] {
        &self.p
    }

    /// Film content s at node (i, j), index i·M + j.
    pub fn content_field(&self) -> &[f64] {
        &self.s
    }

    /// Bearing angle of node i (rad, from +x, not wrapped).
    pub fn node_angle(&self, i: usize) -> f64 {
        self.bearing.groove_angle + i as f64 * self.dth
    }

    /// Axial coordinate of row j (m, 0 at the mid-plane).
    pub fn node_z(&self, j: usize) -> f64 {
        self.zeta[j] * self.bearing.radius
    }

    /// 6μR²/c² (Pa·s): converts P (1/s) to pressure (Pa) for viscosity μ (Pa·s).
    pub fn pressure_scale(&self, mu: f64) -> f64 {
        let b = &self.bearing;
        6.0 * mu * b.radius * b.radius / (b.clearance * b.clearance)
    }

    /// Takes the present field as the committed step of [`Squeeze::Transient`].
    pub fn commit(&mut self) {
        self.h0.copy_from_slice(&self.h);
        self.s0.copy_from_slice(&self.s);
    }

    /// Forgets the warm start and the committed step (full film, s = 1, P = 0).
    pub fn reset(&mut self) {
        self.p.iter_mut().for_each(|v| *v = 0.0);
        self.s.iter_mut().for_each(|v| *v = 1.0);
        self.pres.iter_mut().for_each(|v| *v = true);
        self.h0.iter_mut().for_each(|v| *v = 1.0);
        self.s0.iter_mut().for_each(|v| *v = 1.0);
    }

    /// A bearing without an axial groove, the film periodic in θ and fed only through
    /// its edges, held at `edge_pa` (Pa) above the cavity pressure (a circumferential
    /// feed at the ends, or a submerged bearing). The bearing's groove and supply
    /// pressure are not used. Unknowns are ordered 0, N−1, 1, N−2, … so that the
    /// periodic neighbours stay within a band of 2(M − 2): the solve costs 4× the
    /// grooved one. A circular whirl orbit is steady in the whirling frame of such a
    /// bearing (tests/film2d.rs).
    pub fn without_groove(
        bearing: Bearing,
        n_theta: usize,
        n_axial: usize,
        edge_pa: f64,
    ) -> Result<Self, BearingError> {
        if !(edge_pa.is_finite() && edge_pa >= 0.0) {
            return Err(crate::config::ConfigError::invalid("edge pressure (Pa)", edge_pa, "must be ≥ 0").into());
        }
        let ungrooved = Bearing {
            groove_width: 0.0,
            ..bearing
        };
        let mut f = Self::new(ungrooved, n_theta, n_axial)?;
        f.grooved = false;
        f.g = 0;
        f.edge_pa = edge_pa;
        f.band = Band {
            n: n_theta * (n_axial - 2),
            b: 2 * (n_axial - 2),
        };
        f.a = vec![0.0; f.band.len()];
        f.rhs = vec![0.0; f.band.n];
        Ok(f)
    }

    /// Whether circumferential node i lies in the groove.
    #[inline(always)]
    fn is_groove(&self, i: usize) -> bool {
        self.grooved && (i <= self.g || i >= self.n - self.g)
    }

    /// Whether circumferential node `i` (0 at the groove centre) lies in the groove's
    /// supply region.
    pub fn in_groove(&self, i: usize) -> bool {
        self.is_groove(i)
    }

    /// Circumferential indices of the film (non-groove) nodes.
    #[inline(always)]
    fn film_nodes(&self) -> std::ops::Range<usize> {
        if self.grooved {
            self.g + 1..self.n - self.g
        } else {
            0..self.n
        }
    }

    /// Solves the field for `journal`, speed `omega` (rad/s, signed), viscosity `mu`
    /// (Pa·s) and the bearing's supply pressure, with the squeeze term per `squeeze`,
    /// and integrates force, flows and friction. ε ≥ 1 anywhere along the length is
    /// [`BearingError::JournalTouchesBearing`].
    pub fn solve(
        &mut self,
        journal: &Journal,
        omega: f64,
        mu: f64,
        squeeze: Squeeze,
    ) -> Result<FilmSolution, BearingError> {
        let finite = [
            ("journal position x (m)", journal.pos[0]),
            ("journal position y (m)", journal.pos[1]),
            ("journal tilt x (rad)", journal.tilt[0]),
            ("journal tilt y (rad)", journal.tilt[1]),
            ("journal velocity x (m/s)", journal.vel[0]),
            ("journal velocity y (m/s)", journal.vel[1]),
            ("journal speed (rad/s)", omega),
            ("viscosity (Pa·s)", mu),
        ];
        for (quantity, value) in finite {
            if !value.is_finite() {
                return Err(BearingError::NonFinite {
                    bearing: self.bearing.name.clone(),
                    quantity,
                    value,
                });
            }
        }
        if mu <= 0.0 {
            return Err(crate::config::ConfigError::invalid("viscosity_pa_s", mu, "must be > 0").into());
        }
        if let Squeeze::Transient { dt } = squeeze {
            if !(dt > 0.0 && dt.is_finite()) {
                return Err(crate::config::ConfigError::invalid("time step (s)", dt, "must be > 0").into());
            }
        }
        let eps = self.film(journal);
        if eps >= 1.0 {
            return Err(BearingError::JournalTouchesBearing {
                bearing: self.bearing.name.clone(),
                eccentricity: eps,
            });
        }
        let ps = self.bearing.supply_pressure / self.pressure_scale(mu);
        self.edge = self.edge_pa / self.pressure_scale(mu);
        let iterations = self.settle(omega, ps, squeeze)?;
        let mut sol = self.integrate(omega, mu, squeeze, iterations);
        sol.eccentricity_ratio = eps;
        Ok(sol)
    }
}
