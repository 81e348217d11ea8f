//! Reynolds kernel: the Rhode–Li discrete LCP of `bearing::reynolds` in f32, one
//! workgroup per field, and its CPU twin.
//!
//! # What the kernel solves
//!
//! The non-dimensional problem (3) of `bearing::reynolds` on the same periodic grid
//! (node 0 at the groove centre, groove nodes fixed at P_s, free chain i = g+1 …
//! N−g−1, the same conservative three-point rows) and the same LCP
//! P ≥ 0, AP − r ≥ 0, Pᵀ(AP − r) = 0, solved by the same primal–dual active-set
//! method as [`crate::bearing::Method::ActiveSet`]; the only difference is the
//! tridiagonal solve of each active-set step: parallel cyclic reduction (PCR) across
//! the [`REYNOLDS_WORKGROUP`] threads of the workgroup instead of Thomas' serial
//! sweep. The flip test (λ_i < −τ on cavitated rows, P_i < −τ/d_i on the others,
//! τ = [`ACTIVE_SET_TOLERANCE`]·max|r|) is the kernel's convergence test: the loop
//! stops when no row flips (a workgroup-wide count).
//!
//! Inputs are rate-scaled: the host divides ω, V = v/c and P_s by a rate scale
//! s = max(|ω|, 2(|V_x| + |V_y|), P_s) (1/s), so every number the kernel sees is
//! O(1) and the field is P̂ = P/s.
//!
//! # Warm start
//!
//! Each bearing slot keeps its last field on the device (`fields`, N values per
//! slot). The initial active set of a solve is {free nodes with P_prev ≤ 0}; a
//! fresh slot holds 1.0 everywhere (no cavitated node, as the f64 solver's reset).
//!
//! # Jacobian: tangent fields instead of perturbed fields
//!
//! With `flags & JACOBIAN`, the kernel also returns ∂F/∂(X, Y, V̂x, V̂y) as the exact
//! directional derivatives of the LCP solution on its converged active set: four
//! more right-hand sides A_F dP = ∂r/∂q − (∂A/∂q)P (cavitated rows dP = 0), solved
//! together in one more PCR. Forward differences of an f32 field would lose half
//! the digits; the tangent is what the f64 backend's differences approximate, to
//! O(perturbation) away from a change of the active set.
//!
//! # Workgroup layout (both paths)
//!
//! 128 threads. Thread t owns node t (film H_t, mid-node film H_{t+½}, the cos/sin
//! tables, the field P_t, all in workgroup memory) and row kk = t of the free chain
//! (its coefficients a, d, b, r and its active flag in registers). Workgroup memory
//! also holds the PCR arrays (l, d, u, four right-hand sides) and the reduction
//! arrays: about 10 KiB.

#![expect(
    clippy::needless_range_loop,
    reason = "the twin indexes its arrays exactly as the shader's threads do"
)]

use super::DispatchParams;
use std::f32::consts::PI;

/// Threads per workgroup of the Reynolds kernel (= the PCR size, a power of 2).
pub const REYNOLDS_WORKGROUP: usize = 128;
/// Most circumferential nodes the kernel supports (one node per thread).
pub const MAX_NODES: usize = REYNOLDS_WORKGROUP;
/// Relative round-off guard of the active-set flip tests in f32 (of max |r|).
pub const ACTIVE_SET_TOLERANCE: f32 = 1e-6;
/// `ReynoldsQuery::flags` bit: also solve the four tangent fields.
pub const JACOBIAN: u32 = 1;
/// `ReynoldsOut::status`: converged.
pub const STATUS_OK: u32 = 0;
/// `ReynoldsOut::status`: the active set still changed after N − 2g + 4 steps.
pub const STATUS_NOT_CONVERGED: u32 = 1;

/// Per-bearing-slot constants (uploaded once per batch).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ReynoldsSlot {
    /// Bearing angle of the groove centre, node 0 (rad, from +x).
    pub groove_angle: f32,
    /// β = (16/3)(R/L)² (dimensionless).
    pub beta: f32,
    /// Groove half-width in nodes g (nodes 0…g and N−g…N−1 are held at P_s).
    pub groove: u32,
    /// Reserved (0).
    pub reserved: u32,
}

/// One field to solve (rate-scaled, non-dimensional).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ReynoldsQuery {
    /// Journal centre X = x/c.
    pub x: f32,
    /// Journal centre Y = y/c.
    pub y: f32,
    /// V̂x = ẋ/(c·s).
    pub vx: f32,
    /// V̂y = ẏ/(c·s).
    pub vy: f32,
    /// ω̂ = ω/s (signed).
    pub omega: f32,
    /// Groove value P̂_s = p_s c²/(6μR² s).
    pub ps: f32,
    /// Bearing slot (index into the slots and the warm fields).
    pub slot: u32,
    /// Bit flags ([`JACOBIAN`]).
    pub flags: u32,
}

/// Result of one field (rate-scaled sums; the host turns them into SI).
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ReynoldsOut {
    /// Σ (P̂_i − P̂_s)(cos θ_i, sin θ_i) over all nodes (= Σ P̂_i (cos, sin): the
    /// uniform part integrates to zero on the periodic grid).
    pub force: [f32; 2],
    /// Σ ∂P̂_i/∂q (cos θ_i, sin θ_i) for q = X, Y, V̂x, V̂y (pairs; zero without JACOBIAN).
    pub dforce: [f32; 8],
    /// max_i P̂_i.
    pub pmax: f32,
    /// First node of the maximum.
    pub imax: u32,
    /// Σ H_i³ P̂_i (side flow).
    pub side: f32,
    /// Σ H_{i+½}(P̂_{i+1} − P̂_i) (Poiseuille friction).
    pub grad: f32,
    /// ω̂H/2 − H³P̂'/3 at the mid-node past the groove, downstream (signed as ω).
    pub inlet: f32,
    /// Active-set steps (PCR solves of the field; the tangent solve not counted).
    pub iterations: u32,
    /// [`STATUS_OK`] or [`STATUS_NOT_CONVERGED`].
    pub status: u32,
    /// Rows that flipped in the last step (0 when converged).
    pub flips: u32,
}

const _: () = assert!(std::mem::size_of::<ReynoldsSlot>() == 16);
const _: () = assert!(std::mem::size_of::<ReynoldsQuery>() == 32);
const _: () = assert!(std::mem::size_of::<ReynoldsOut>() == 72);

const W: usize = REYNOLDS_WORKGROUP;

/// Workgroup memory of one field (the twin's model of the shader's `var<workgroup>`).
struct Shared {
    h: [f32; W],
    hm: [f32; W],
    cn: [f32; W],
    sn: [f32; W],
    cm: [f32; W],
    sm: [f32; W],
    p: [f32; W],
    l: [f32; W],
    d: [f32; W],
    u: [f32; W],
    r: [[f32; W]; 4],
    red4: [[f32; 4]; W],
    redmax: [f32; W],
    redidx: [u32; W],
}

impl Shared {
    fn new() -> Box<Self> {
        Box::new(Shared {
            h: [0.0; W],
            hm: [0.0; W],
            cn: [0.0; W],
            sn: [0.0; W],
            cm: [0.0; W],
            sm: [0.0; W],
            p: [0.0; W],
            l: [0.0; W],
            d: [0.0; W],
            u: [0.0; W],
            r: [[0.0; W]; 4],
            red4: [[0.0; 4]; W],
            redmax: [0.0; W],
            redidx: [0; W],
        })
    }
}

/// Parallel cyclic reduction of the rows in `s` with `nrhs` right-hand sides: after
/// log2(W) steps every row is decoupled and x_t = r_t/d_t. Each step reads the old
/// arrays (barrier) then writes the new ones (barrier), as the shader.
fn pcr(s: &mut Shared, nrhs: usize) {
    let mut stride = 1usize;
    while stride < W {
        let mut nl = [0.0f32; W];
        let mut nd = [0.0f32; W];
        let mut nu = [0.0f32; W];
        let mut nr = [[0.0f32; W]; 4];
        for t in 0..W {
            let lm = t >= stride;
            let rp = t + stride < W;
            let mut al = 0.0f32;
            let mut ga = 0.0f32;
            let mut dd = s.d[t];
            let mut ll = 0.0f32;
            let mut uu = 0.0f32;
            if lm {
                al = -s.l[t] / s.d[t - stride];
                ll = al * s.l[t - stride];
                dd += al * s.u[t - stride];
            }
            if rp {
                ga = -s.u[t] / s.d[t + stride];
                uu = ga * s.u[t + stride];
                dd += ga * s.l[t + stride];
            }
            for k in 0..nrhs {
                let mut rr = s.r[k][t];
                if lm {
                    rr += al * s.r[k][t - stride];
                }
                if rp {
                    rr += ga * s.r[k][t + stride];
                }
                nr[k][t] = rr;
            }
            nl[t] = ll;
            nd[t] = dd;
            nu[t] = uu;
        }
        s.l = nl;
        s.d = nd;
        s.u = nu;
        s.r[..nrhs].copy_from_slice(&nr[..nrhs]);
        stride *= 2;
    }
}

/// Tree sum of `red4` (stride W/2 … 1), as the shader; the total lands in slot 0.
fn reduce4(s: &mut Shared) -> [f32; 4] {
    let mut stride = W / 2;
    while stride > 0 {
        for t in 0..stride {
            for c in 0..4 {
                s.red4[t][c] += s.red4[t + stride][c];
            }
        }
        stride /= 2;
    }
    s.red4[0]
}

/// Tree max of `redmax` with the smallest index on ties (stride W/2 … 1).
fn reduce_max(s: &mut Shared) -> (f32, u32) {
    let mut stride = W / 2;
    while stride > 0 {
        for t in 0..stride {
            let (v1, i1) = (s.redmax[t], s.redidx[t]);
            let (v2, i2) = (s.redmax[t + stride], s.redidx[t + stride]);
            if v2 > v1 || (v2 == v1 && i2 < i1) {
                s.redmax[t] = v2;
                s.redidx[t] = i2;
            }
        }
        stride /= 2;
    }
    (s.redmax[0], s.redidx[0])
}

/// The CPU twin of `reynolds.wgsl`: solves `queries[base .. base + W·groups)` ∩
/// `[0, count)` of one dispatch (`params`), reading and updating the warm fields
/// (`fields`, `params.nodes` values per slot) and writing `out` (one per query).
/// Call it with `base = 0` and `count = queries.len()` for a whole batch.
pub fn reynolds(
    params: &DispatchParams,
    slots: &[ReynoldsSlot],
    queries: &[ReynoldsQuery],
    fields: &mut [f32],
    out: &mut [ReynoldsOut],
) {
    let mut s = Shared::new();
    for q in params.base as usize..params.count as usize {
        reynolds_workgroup(params, slots, queries, fields, out, q, &mut s);
    }
}

/// One workgroup (field `q`) of the twin, thread loops between barriers.
fn reynolds_workgroup(
    params: &DispatchParams,
    slots: &[ReynoldsSlot],
    queries: &[ReynoldsQuery],
    fields: &mut [f32],
    out: &mut [ReynoldsOut],
    q: usize,
    s: &mut Shared,
) {
    let nn = params.nodes as usize;
    let qq = queries[q];
    let sl = slots[qq.slot as usize];
    let g = sl.groove as usize;
    let m = nn - 2 * g - 1;
    let off = g + 1;
    let dt = 2.0 * PI / nn as f32;
    let k8 = 8.0 / (15.0 * dt * dt);
    let fbase = qq.slot as usize * nn;
    let jac = (qq.flags & JACOBIAN) != 0;

    // Phase 1: node geometry and the initial field (thread t = node t).
    for t in 0..W {
        if t < nn {
            let th = sl.groove_angle + t as f32 * dt;
            let thm = sl.groove_angle + (t as f32 + 0.5) * dt;
            s.cn[t] = th.cos();
            s.sn[t] = th.sin();
            s.cm[t] = thm.cos();
            s.sm[t] = thm.sin();
            s.h[t] = 1.0 - qq.x * s.cn[t] - qq.y * s.sn[t];
            s.hm[t] = 1.0 - qq.x * s.cm[t] - qq.y * s.sm[t];
            let pv = fields[fbase + t];
            s.p[t] = if t <= g || t >= nn - g { qq.ps } else { pv };
        }
    }
    // barrier
    // Phase 2: row coefficients (thread t = row kk = t, node i = off + t), registers.
    let mut lo = [0.0f32; W];
    let mut di = [1.0f32; W];
    let mut up = [0.0f32; W];
    let mut rhs = [0.0f32; W];
    let mut active = [false; W];
    for t in 0..W {
        if t < m {
            let i = off + t;
            let hl = s.hm[i - 1];
            let hr = s.hm[i];
            let hi = s.h[i];
            let a = k8 * hl * hl * hl;
            let b = k8 * hr * hr * hr;
            lo[t] = a;
            up[t] = b;
            di[t] = a + b + sl.beta * hi * hi * hi;
            let hdot = -qq.vx * s.cn[i] - qq.vy * s.sn[i];
            let mut r = -(2.0 / 3.0) * (qq.omega * (hr - hl) / dt + 2.0 * hdot);
            if t == 0 {
                r += a * qq.ps;
            }
            if t == m - 1 {
                r += b * qq.ps;
            }
            rhs[t] = r;
            active[t] = s.p[i] <= 0.0;
        }
        s.redmax[t] = if t < m { rhs[t].abs() } else { 0.0 };
        s.redidx[t] = t as u32;
    }
    let (scale, _) = reduce_max(s);
    let tiny = ACTIVE_SET_TOLERANCE * scale.max(f32::MIN_POSITIVE);

    // Phase 3: active-set steps, each one PCR solve.
    let max_it = (m + 5) as u32;
    let mut it = 0u32;
    let mut flips = 0u32;
    while it < max_it {
        it += 1;
        for t in 0..W {
            if t < m && !active[t] {
                s.l[t] = if t > 0 { -lo[t] } else { 0.0 };
                s.d[t] = di[t];
                s.u[t] = if t + 1 < m { -up[t] } else { 0.0 };
                s.r[0][t] = rhs[t];
            } else {
                s.l[t] = 0.0;
                s.d[t] = 1.0;
                s.u[t] = 0.0;
                s.r[0][t] = 0.0;
            }
        }
        pcr(s, 1);
        for t in 0..m {
            s.p[off + t] = s.r[0][t] / s.d[t];
        }
        // barrier, flip test
        flips = 0;
        for t in 0..m {
            let i = off + t;
            if active[t] {
                let left = if t > 0 { lo[t] * s.p[i - 1] } else { 0.0 };
                let right = if t + 1 < m { up[t] * s.p[i + 1] } else { 0.0 };
                let lambda = -left - right - rhs[t];
                if lambda < -tiny {
                    active[t] = false;
                    flips += 1;
                }
            } else if s.p[i] < -tiny / di[t] {
                active[t] = true;
                flips += 1;
            }
        }
        if flips == 0 {
            break;
        }
    }
    // A free node left below 0 within the flip guard is on the bound: clamped and
    // counted cavitated, so the tangent below belongs to the field it returns.
    for t in 0..m {
        if s.p[off + t] < 0.0 {
            s.p[off + t] = 0.0;
            active[t] = true;
        }
    }
    // barrier
    // Phase 4: tangent fields on the converged active set (four right-hand sides).
    if jac {
        for t in 0..W {
            if t < m && !active[t] {
                let i = off + t;
                s.l[t] = if t > 0 { -lo[t] } else { 0.0 };
                s.d[t] = di[t];
                s.u[t] = if t + 1 < m { -up[t] } else { 0.0 };
                let (hl, hr, hi) = (s.hm[i - 1], s.hm[i], s.h[i]);
                // Node i + 1 wraps to node 0 when the groove is a single node (g = 0).
                let ir = if i + 1 == nn { 0 } else { i + 1 };
                let (pl, pi, pr) = (s.p[i - 1], s.p[i], s.p[ir]);
                // ∂/∂X: H' = −cos; ∂/∂Y: H' = −sin.
                let ax = 3.0 * k8 * hl * hl * -s.cm[i - 1];
                let bx = 3.0 * k8 * hr * hr * -s.cm[i];
                let dx = ax + bx + 3.0 * sl.beta * hi * hi * -s.cn[i];
                let rx = -(2.0 / 3.0) * qq.omega * (s.cm[i - 1] - s.cm[i]) / dt;
                s.r[0][t] = rx - (dx * pi - ax * pl - bx * pr);
                let ay = 3.0 * k8 * hl * hl * -s.sm[i - 1];
                let by = 3.0 * k8 * hr * hr * -s.sm[i];
                let dy = ay + by + 3.0 * sl.beta * hi * hi * -s.sn[i];
                let ry = -(2.0 / 3.0) * qq.omega * (s.sm[i - 1] - s.sm[i]) / dt;
                s.r[1][t] = ry - (dy * pi - ay * pl - by * pr);
                s.r[2][t] = (4.0 / 3.0) * s.cn[i];
                s.r[3][t] = (4.0 / 3.0) * s.sn[i];
            } else {
                s.l[t] = 0.0;
                s.d[t] = 1.0;
                s.u[t] = 0.0;
                for k in 0..4 {
                    s.r[k][t] = 0.0;
                }
            }
        }
        pcr(s, 4);
    }

    // Phase 5: write the warm field and reduce the integrals (thread t = node t).
    for t in 0..W {
        if t < nn {
            fields[fbase + t] = s.p[t];
            let ip = if t + 1 == nn { 0 } else { t + 1 };
            let pt = s.p[t];
            let ht = s.h[t];
            // The force integrates P − P_s (Σ cos θ_i = Σ sin θ_i = 0 on the periodic
            // grid): a high supply pressure does not cost f32 digits by cancellation.
            let pf = pt - qq.ps;
            s.red4[t] = [pf * s.cn[t], pf * s.sn[t], ht * ht * ht * pt, s.hm[t] * (s.p[ip] - pt)];
            s.redmax[t] = pt;
        } else {
            s.red4[t] = [0.0; 4];
            s.redmax[t] = f32::MIN;
        }
        s.redidx[t] = t as u32;
    }
    let sums = reduce4(s);
    let (pmax, imax) = reduce_max(s);
    let mut dforce = [0.0f32; 8];
    if jac {
        for pass in 0..2 {
            for t in 0..W {
                let mut v = [0.0f32; 4];
                if t >= off && t < off + m {
                    let kk = t - off;
                    let da = s.r[2 * pass][kk] / s.d[kk];
                    let db = s.r[2 * pass + 1][kk] / s.d[kk];
                    v = [da * s.cn[t], da * s.sn[t], db * s.cn[t], db * s.sn[t]];
                }
                s.red4[t] = v;
            }
            let d4 = reduce4(s);
            dforce[4 * pass..4 * pass + 4].copy_from_slice(&d4);
        }
    }
    // Thread 0: inlet flow term and the record.
    let inlet = if qq.omega >= 0.0 {
        let j = g;
        let hh = s.hm[j];
        let dp = (s.p[j + 1] - s.p[j]) / dt;
        qq.omega * hh / 2.0 - hh * hh * hh * dp / 3.0
    } else {
        let j = nn - g - 1;
        let jp = if j + 1 == nn { 0 } else { j + 1 };
        let hh = s.hm[j];
        let dp = (s.p[jp] - s.p[j]) / dt;
        -(qq.omega * hh / 2.0 - hh * hh * hh * dp / 3.0)
    };
    out[q] = ReynoldsOut {
        force: [sums[0], sums[1]],
        dforce,
        pmax,
        imax,
        side: sums[2],
        grad: sums[3],
        inlet,
        iterations: it,
        status: if flips == 0 { STATUS_OK } else { STATUS_NOT_CONVERGED },
        flips,
    };
}
