//! The 2-D mass-conserving film kernel: the p–θ (JFO) field of
//! `bearing::film2d` in f32, one workgroup per field with the field in workgroup
//! memory, and its CPU twin.
//!
//! # What the kernel solves
//!
//! The cell balances (3) of `bearing::film2d` on the same grid (N circumferential
//! nodes from the groove centre, M axial nodes with both edges, the groove nodes
//! 0…g and N−g…N−1 of every interior row held at the supply value P̂_s with s = 1, the
//! edges at ambient), for an aligned journal with the quasi-static squeeze (σ = 2Ḣ,
//! τ = 0): the same Poiseuille coefficients (H³ at the θ-faces over Δθ², at the axial
//! faces over ΔZ²), the same upwind Couette fluxes. Instead of the f64 solver's
//! partitions of banded LU solves it relaxes the complementarity problem node by
//! node (projected red–black Gauss–Seidel, the Elrod–Adams / p–θ iteration of
//! Giacopini et al. 2010 and Ausas et al. 2009, the method GPU Reynolds solvers use):
//! each node first takes the pressure its balance gives with s = 1, over-relaxed by
//! `sor`; where that is not positive the node is cavitated (P = 0) and takes the film
//! content its balance gives with P = 0, clamped to [0, 1]. The two colours of the
//! checkerboard are independent (every neighbour of a node, the upwind one included,
//! has the other colour), so the result does not depend on the threads' order. A
//! sweep is both colours; the loop stops when no node's P̂ or s changed by more than
//! `tol` in a sweep (a workgroup-wide maximum; the P̂ changes relative to the field's
//! peak, at least 1) or after `max_sweeps`.
//!
//! Inputs are rate-scaled as the Reynolds kernel's: the host divides ω, V = v/c and
//! P_s by s = max(|ω|, 2(|V_x| + |V_y|), P_s) (1/s), so the kernel's numbers are O(1).
//!
//! # Warm start
//!
//! Each slot keeps its last field (P̂, then s; [`MAX_FILM_NODES`] values each) in a
//! storage buffer; a fresh slot holds P̂ = 0, s = 1 (the f64 solver's cold start).
//! A warm start from the last Newton iteration needs few sweeps. A query with
//! [`FILM_NO_STORE`] starts from its slot's field and leaves it unchanged: the host
//! solves a tangent's perturbed fields in a second dispatch, after their base field
//! (the slot holds at most one query of the first dispatch, any number of the second).
//!
//! # Workgroup layout (both paths)
//!
//! [`FILM_WORKGROUP`] threads; the field (P̂ and s, 2 × [`MAX_FILM_NODES`] f32) and
//! the film at the nodes and θ-faces ([`MAX_FILM_THETA`] each) in workgroup memory,
//! about 15 KiB (under WebGPU's 16 KiB default). Thread t updates the film nodes
//! q = t, t + T, … of the current colour (q over the interior rows, θ-major).

/// Threads per workgroup of the film kernel.
pub const FILM_WORKGROUP: usize = 64;
/// Most nodes N·M of one field (workgroup memory: 2 f32 per node).
pub const MAX_FILM_NODES: usize = 1664;
/// Most circumferential nodes N.
pub const MAX_FILM_THETA: usize = 128;
/// `FilmOut::status`: converged.
pub const FILM_OK: u32 = 0;
/// `FilmOut::status`: still changing after `max_sweeps`.
pub const FILM_NOT_CONVERGED: u32 = 1;
/// `FilmOut::status`: the film touches the bearing (H ≤ 0 at a node).
pub const FILM_TOUCHES: u32 = 2;

/// Per-slot constants of one bearing's film.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FilmSlot {
    /// Bearing angle of node 0, the groove centre (rad, from +x).
    pub groove_angle: f32,
    /// Axial node spacing ΔZ = (L/R)/(M − 1).
    pub dz: f32,
    /// Circumferential nodes N.
    pub nodes: u32,
    /// Axial nodes M (both edges included).
    pub axial: u32,
    /// Groove half-width in nodes g.
    pub groove: u32,
    /// Most sweeps of one solve.
    pub max_sweeps: u32,
    /// Largest change of P̂ or s in a sweep that counts as converged.
    pub tol: f32,
    /// Over-relaxation of the pressurised nodes' P̂ (1 ≤ sor < 2).
    pub sor: f32,
}

/// One field to solve (rate-scaled by s, 1/s).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FilmQuery {
    /// Journal centre X = x/c, Y = y/c.
    pub ex: f32,
    /// See `ex`.
    pub ey: f32,
    /// Centre velocity (ẋ/c)/s, (ẏ/c)/s.
    pub vx: f32,
    /// See `vx`.
    pub vy: f32,
    /// Journal speed ω/s (signed).
    pub omega: f32,
    /// Groove value P̂_s = p_s c²/(6μR²)/s.
    pub supply: f32,
    /// Bearing slot of the field (its constants and warm start).
    pub slot: u32,
    /// [`FILM_NO_STORE`] or 0.
    pub flags: u32,
}

/// `FilmQuery::flags`: solve from the slot's warm field but leave it as it is (the
/// perturbed fields of a tangent, solved after their base field in a later dispatch).
pub const FILM_NO_STORE: u32 = 1;

/// The integrals of one solved field (rate-scaled: Σ P̂ w_j cos θ_i, Σ P̂ w_j sin θ_i over
/// the nodes; the host multiplies by −6μR²/c² · s · R² Δθ for the force in N).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct FilmOut {
    /// Σ P̂ w cos θ.
    pub fx: f32,
    /// Σ P̂ w sin θ.
    pub fy: f32,
    /// Largest P̂.
    pub p_max: f32,
    /// Node k = i·M + j of the largest P̂.
    pub k_max: u32,
    /// Cavitated film nodes (P̂ = 0, s < 1).
    pub cavitated: u32,
    /// Sweeps spent.
    pub sweeps: u32,
    /// [`FILM_OK`], [`FILM_NOT_CONVERGED`] or [`FILM_TOUCHES`].
    pub status: u32,
    /// Largest change in the last sweep.
    pub change: f32,
}

/// Cold fields of `slots` slots (P̂ = 0, s = 1; 2 × [`MAX_FILM_NODES`] values each),
/// as a fresh slot starts on both paths.
pub fn cold_fields(slots: usize) -> Vec<f32> {
    let mut f = vec![0.0f32; 2 * MAX_FILM_NODES * slots];
    for x in f.chunks_mut(2 * MAX_FILM_NODES) {
        x[MAX_FILM_NODES..].iter_mut().for_each(|v| *v = 1.0);
    }
    f
}

/// The workgroup memory of one field (the twin's copy of the shader's `var<workgroup>`s).
struct Shared {
    p: Vec<f32>,
    s: Vec<f32>,
    h: Vec<f32>,
    hf: Vec<f32>,
    hdot: Vec<f32>,
    cos_n: Vec<f32>,
    sin_n: Vec<f32>,
    red: Vec<f32>,
    red2: Vec<f32>,
}

/// The updates of film node q (interior rows, θ-major) in colour `colour`: the new
/// P̂ and s and the change; `None` when q has the other colour.
#[inline(always)]
fn relax(sh: &Shared, sl: &FilmSlot, q: &FilmQuery, node: usize, colour: usize) -> Option<(usize, f32, f32, f32)> {
    let (n, m, g) = (sl.nodes as usize, sl.axial as usize, sl.groove as usize);
    let rows = m - 2;
    let i = g + 1 + node / rows;
    let j = 1 + node % rows;
    if (i + j) % 2 != colour {
        return None;
    }
    let iw = (i + n - 1) % n;
    let ie = (i + 1) % n;
    let k = i * m + j;
    let dth = 2.0 * std::f32::consts::PI / n as f32;
    let it2 = 1.0 / (dth * dth);
    let iz2 = 1.0 / (sl.dz * sl.dz);
    let he = sh.hf[i];
    let hw = sh.hf[iw];
    let hn = sh.h[i];
    let ae = he * he * he * it2;
    let aw = hw * hw * hw * it2;
    let az = hn * hn * hn * iz2;
    let diag = ae + aw + 2.0 * az;
    let nb = ae * sh.p[ie * m + j] + aw * sh.p[iw * m + j] + az * (sh.p[k + 1] + sh.p[k - 1]);
    let wd = q.omega / dth;
    let (own, inflow) = if q.omega >= 0.0 {
        (wd * he, wd * hw * sh.s[iw * m + j])
    } else {
        (-wd * hw, -wd * he * sh.s[ie * m + j])
    };
    let sig = 2.0 * sh.hdot[i];
    let p_old = sh.p[k];
    let s_old = sh.s[k];
    let p_trial = (nb + inflow - own - sig) / diag;
    let p_new = (p_old + sl.sor * (p_trial - p_old)).max(0.0);
    let s_new = if p_new > 0.0 {
        1.0
    } else {
        let d = own + sig;
        if d > 1e-20 {
            ((nb + inflow) / d).clamp(0.0, 1.0)
        } else {
            s_old
        }
    };
    let change = (p_new - p_old).abs().max((s_new - s_old).abs());
    Some((k, p_new, s_new, change))
}

/// The CPU twin of `shaders/film2d.wgsl`: solves `queries[f]` on its slot's warm field
/// in `fields` (2 × [`MAX_FILM_NODES`] per slot: P̂ then s), writing `out[f]`.
pub fn film2d_twin(slots: &[FilmSlot], queries: &[FilmQuery], fields: &mut [f32], out: &mut [FilmOut]) {
    for (f, q) in queries.iter().enumerate() {
        out[f] = solve_field(&slots[q.slot as usize], q, fields, q.slot as usize);
    }
}

fn solve_field(sl: &FilmSlot, q: &FilmQuery, fields: &mut [f32], slot: usize) -> FilmOut {
    const T: usize = FILM_WORKGROUP;
    let (n, m, g) = (sl.nodes as usize, sl.axial as usize, sl.groove as usize);
    let base = slot * 2 * MAX_FILM_NODES;
    let dth = 2.0 * std::f32::consts::PI / n as f32;
    let mut sh = Shared {
        p: vec![0.0; MAX_FILM_NODES],
        s: vec![0.0; MAX_FILM_NODES],
        h: vec![0.0; MAX_FILM_THETA],
        hf: vec![0.0; MAX_FILM_THETA],
        hdot: vec![0.0; MAX_FILM_THETA],
        cos_n: vec![0.0; MAX_FILM_THETA],
        sin_n: vec![0.0; MAX_FILM_THETA],
        red: vec![0.0; T],
        red2: vec![0.0; T],
    };
    // Load the warm field; the film at nodes and faces.
    for t in 0..T {
        let mut k = t;
        while k < n * m {
            sh.p[k] = fields[base + k];
            sh.s[k] = fields[base + MAX_FILM_NODES + k];
            k += T;
        }
        let mut i = t;
        while i < n {
            let th = sl.groove_angle + i as f32 * dth;
            let thf = th + 0.5 * dth;
            sh.cos_n[i] = th.cos();
            sh.sin_n[i] = th.sin();
            sh.h[i] = 1.0 - q.ex * th.cos() - q.ey * th.sin();
            sh.hf[i] = 1.0 - q.ex * thf.cos() - q.ey * thf.sin();
            sh.hdot[i] = -q.vx * th.cos() - q.vy * th.sin();
            i += T;
        }
    }
    // Known nodes: edges ambient, groove at the supply value; s = 1 there. A film
    // touching the bearing anywhere is refused (thread-wise flags, then reduced).
    for t in 0..T {
        let mut k = t;
        let mut touch = 0.0f32;
        while k < n * m {
            let (i, j) = (k / m, k % m);
            if j == 0 || j == m - 1 {
                sh.p[k] = 0.0;
                sh.s[k] = 1.0;
            } else if i <= g || i >= n - g {
                sh.p[k] = q.supply;
                sh.s[k] = 1.0;
            }
            k += T;
        }
        let mut i = t;
        while i < n {
            if sh.h[i] <= 0.0 || sh.hf[i] <= 0.0 {
                touch = 1.0;
            }
            i += T;
        }
        sh.red[t] = touch;
    }
    let touches = sh.red.iter().any(|&x| x > 0.0);
    let mut out = FilmOut::default();
    if touches {
        out.status = FILM_TOUCHES;
        return out;
    }
    let films = (n - 2 * g - 1) * (m - 2);
    let mut sweeps = 0u32;
    let mut change = f32::INFINITY;
    while sweeps < sl.max_sweeps {
        sweeps += 1;
        for t in 0..T {
            sh.red[t] = 0.0;
            sh.red2[t] = 0.0;
        }
        for colour in 0..2 {
            for t in 0..T {
                let mut node = t;
                let (mut c, mut pm) = (sh.red[t], sh.red2[t]);
                while node < films {
                    if let Some((k, p, s, d)) = relax(&sh, sl, q, node, colour) {
                        sh.p[k] = p;
                        sh.s[k] = s;
                        c = c.max(d);
                        pm = pm.max(p);
                    }
                    node += T;
                }
                sh.red[t] = c;
                sh.red2[t] = pm;
            }
        }
        // The change relative to the field's scale (its peak, at least the supply
        // value and 1): f32 resolves P̂ to ≈ 10⁻⁷ of its size.
        let scale = tree_max(&mut sh.red2).max(q.supply).max(1.0);
        change = tree_max(&mut sh.red) / scale;
        if change <= sl.tol {
            break;
        }
    }
    // Integrals: Σ P̂ w cos θ, Σ P̂ w sin θ (w: ΔZ, half at the edges), peak, cavitated.
    let mut peak = vec![(f32::NEG_INFINITY, 0u32); T];
    let mut cav = vec![0u32; T];
    for t in 0..T {
        let (mut fx, mut fy) = (0.0f32, 0.0f32);
        let mut k = t;
        while k < n * m {
            let (i, j) = (k / m, k % m);
            let w = if j == 0 || j == m - 1 { 0.5 * sl.dz } else { sl.dz };
            let p = sh.p[k];
            fx += w * p * sh.cos_n[i];
            fy += w * p * sh.sin_n[i];
            if p > peak[t].0 {
                peak[t] = (p, k as u32);
            }
            if j > 0 && j < m - 1 && i > g && i < n - g && p <= 0.0 && sh.s[k] < 1.0 {
                cav[t] += 1;
            }
            if q.flags & FILM_NO_STORE == 0 {
                fields[base + k] = sh.p[k];
                fields[base + MAX_FILM_NODES + k] = sh.s[k];
            }
            k += T;
        }
        sh.red[t] = fx;
        sh.red2[t] = fy;
    }
    out.fx = tree_sum(&mut sh.red);
    out.fy = tree_sum(&mut sh.red2);
    let (mut pm, mut km) = peak[0];
    for &(p, k) in &peak[1..] {
        if p > pm || (p == pm && k < km) {
            pm = p;
            km = k;
        }
    }
    out.p_max = pm;
    out.k_max = km;
    out.cavitated = cav.iter().sum();
    out.sweeps = sweeps;
    out.change = change;
    out.status = if change <= sl.tol { FILM_OK } else { FILM_NOT_CONVERGED };
    out
}

/// The shader's tree reduction (stride T/2, T/4, … 1) of a sum; returns element 0.
fn tree_sum(a: &mut [f32]) -> f32 {
    let mut stride = a.len() / 2;
    while stride > 0 {
        for t in 0..stride {
            a[t] += a[t + stride];
        }
        stride /= 2;
    }
    a[0]
}

/// The same tree reduction of a maximum.
fn tree_max(a: &mut [f32]) -> f32 {
    let mut stride = a.len() / 2;
    while stride > 0 {
        for t in 0..stride {
            a[t] = a[t].max(a[t + stride]);
        }
        stride /= 2;
    }
    a[0]
}
