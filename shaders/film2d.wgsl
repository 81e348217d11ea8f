// film2d.wgsl: the 2-D mass-conserving (p–θ, JFO) film of one journal bearing per
// workgroup, projected red–black Gauss–Seidel with the field in workgroup memory.
// The CPU twin is src/kernels/film2d.rs (same names, same loops, same reductions);
// layouts mirror its #[repr(C)] structs.

const FILM_WORKGROUP: u32 = 64u;
const MAX_FILM_NODES: u32 = 1664u;
const MAX_FILM_THETA: u32 = 128u;
const FILM_OK: u32 = 0u;
const FILM_NOT_CONVERGED: u32 = 1u;
const FILM_TOUCHES: u32 = 2u;
const FILM_NO_STORE: u32 = 1u;

struct FilmSlot {
    groove_angle: f32,
    dz: f32,
    nodes: u32,
    axial: u32,
    groove: u32,
    max_sweeps: u32,
    tol: f32,
    sor: f32,
}

struct FilmQuery {
    ex: f32,
    ey: f32,
    vx: f32,
    vy: f32,
    omega: f32,
    supply: f32,
    slot: u32,
    flags: u32,
}

struct FilmOut {
    fx: f32,
    fy: f32,
    p_max: f32,
    k_max: u32,
    cavitated: u32,
    sweeps: u32,
    status: u32,
    change: f32,
}

@group(0) @binding(0) var<uniform> params: DispatchParams;
@group(0) @binding(1) var<storage, read> slots: array<FilmSlot>;
@group(0) @binding(2) var<storage, read> queries: array<FilmQuery>;
@group(0) @binding(3) var<storage, read_write> fields: array<f32>;
@group(0) @binding(4) var<storage, read_write> outs: array<FilmOut>;

var<workgroup> sp: array<f32, MAX_FILM_NODES>;
var<workgroup> ss: array<f32, MAX_FILM_NODES>;
var<workgroup> sh_h: array<f32, MAX_FILM_THETA>;
var<workgroup> sh_hf: array<f32, MAX_FILM_THETA>;
var<workgroup> sh_hdot: array<f32, MAX_FILM_THETA>;
var<workgroup> red: array<f32, FILM_WORKGROUP>;
var<workgroup> red2: array<f32, FILM_WORKGROUP>;
var<workgroup> red_k: array<u32, FILM_WORKGROUP>;
var<workgroup> wg_flag: f32;

// One film node's update (colour already checked): new P̂ and s, and the change.
struct Relaxed {
    p: f32,
    s: f32,
    change: f32,
}

fn relax(sl: FilmSlot, q: FilmQuery, i: u32, j: u32) -> Relaxed {
    let n = sl.nodes;
    let m = sl.axial;
    let iw = (i + n - 1u) % n;
    let ie = (i + 1u) % n;
    let k = i * m + j;
    let dth = 2.0 * PI / f32(n);
    let it2 = 1.0 / (dth * dth);
    let iz2 = 1.0 / (sl.dz * sl.dz);
    let he = sh_hf[i];
    let hw = sh_hf[iw];
    let hn = sh_h[i];
    let ae = he * he * he * it2;
    let aw = hw * hw * hw * it2;
    let az = hn * hn * hn * iz2;
    let diag = ae + aw + 2.0 * az;
    let nb = ae * sp[ie * m + j] + aw * sp[iw * m + j] + az * (sp[k + 1u] + sp[k - 1u]);
    let wd = q.omega / dth;
    var own: f32;
    var inflow: f32;
    if (q.omega >= 0.0) {
        own = wd * he;
        inflow = wd * hw * ss[iw * m + j];
    } else {
        own = -wd * hw;
        inflow = -wd * he * ss[ie * m + j];
    }
    let sig = 2.0 * sh_hdot[i];
    let p_old = sp[k];
    let s_old = ss[k];
    let p_trial = (nb + inflow - own - sig) / diag;
    let p_new = max(p_old + sl.sor * (p_trial - p_old), 0.0);
    var s_new: f32 = 1.0;
    if (!(p_new > 0.0)) {
        let d = own + sig;
        if (d > 1e-20) {
            s_new = clamp((nb + inflow) / d, 0.0, 1.0);
        } else {
            s_new = s_old;
        }
    }
    let change = max(abs(p_new - p_old), abs(s_new - s_old));
    return Relaxed(p_new, s_new, change);
}

fn tree_sum(t: u32) {
    var stride = FILM_WORKGROUP / 2u;
    loop {
        if (stride == 0u) { break; }
        if (t < stride) {
            red[t] = red[t] + red[t + stride];
            red2[t] = red2[t] + red2[t + stride];
        }
        workgroupBarrier();
        stride = stride / 2u;
    }
}

fn tree_max(t: u32) {
    var stride = FILM_WORKGROUP / 2u;
    loop {
        if (stride == 0u) { break; }
        if (t < stride) {
            red[t] = max(red[t], red[t + stride]);
            red2[t] = max(red2[t], red2[t + stride]);
        }
        workgroupBarrier();
        stride = stride / 2u;
    }
}

@compute @workgroup_size(64)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) t: u32) {
    let f = params.base + wid.x;
    if (f >= params.count) {
        return;
    }
    let q = queries[f];
    let sl = slots[q.slot];
    let n = sl.nodes;
    let m = sl.axial;
    let g = sl.groove;
    let base = q.slot * 2u * MAX_FILM_NODES;
    let dth = 2.0 * PI / f32(n);
    // Load the warm field; the film at nodes and faces.
    for (var k = t; k < n * m; k = k + FILM_WORKGROUP) {
        sp[k] = fields[base + k];
        ss[k] = fields[base + MAX_FILM_NODES + k];
    }
    for (var i = t; i < n; i = i + FILM_WORKGROUP) {
        let th = sl.groove_angle + f32(i) * dth;
        let thf = th + 0.5 * dth;
        sh_h[i] = 1.0 - q.ex * cos(th) - q.ey * sin(th);
        sh_hf[i] = 1.0 - q.ex * cos(thf) - q.ey * sin(thf);
        sh_hdot[i] = -q.vx * cos(th) - q.vy * sin(th);
    }
    workgroupBarrier();
    // Known nodes: edges ambient, groove at the supply value; s = 1 there.
    for (var k = t; k < n * m; k = k + FILM_WORKGROUP) {
        let i = k / m;
        let j = k % m;
        if (j == 0u || j == m - 1u) {
            sp[k] = 0.0;
            ss[k] = 1.0;
        } else if (i <= g || i >= n - g) {
            sp[k] = q.supply;
            ss[k] = 1.0;
        }
    }
    var touch: f32 = 0.0;
    for (var i = t; i < n; i = i + FILM_WORKGROUP) {
        if (sh_h[i] <= 0.0 || sh_hf[i] <= 0.0) {
            touch = 1.0;
        }
    }
    red[t] = touch;
    red2[t] = 0.0;
    workgroupBarrier();
    tree_max(t);
    if (t == 0u) {
        wg_flag = red[0];
    }
    if (workgroupUniformLoad(&wg_flag) > 0.0) {
        if (t == 0u) {
            outs[f] = FilmOut(0.0, 0.0, 0.0, 0u, 0u, 0u, FILM_TOUCHES, 0.0);
        }
        return;
    }
    let rows = m - 2u;
    let films = (n - 2u * g - 1u) * rows;
    var sweeps: u32 = 0u;
    var change: f32 = 3.0e38;
    loop {
        if (sweeps >= sl.max_sweeps) { break; }
        sweeps = sweeps + 1u;
        var c: f32 = 0.0;
        var pm: f32 = 0.0;
        for (var colour = 0u; colour < 2u; colour = colour + 1u) {
            for (var node = t; node < films; node = node + FILM_WORKGROUP) {
                let i = g + 1u + node / rows;
                let j = 1u + node % rows;
                if ((i + j) % 2u == colour) {
                    let r = relax(sl, q, i, j);
                    sp[i * m + j] = r.p;
                    ss[i * m + j] = r.s;
                    c = max(c, r.change);
                    pm = max(pm, r.p);
                }
            }
            workgroupBarrier();
        }
        red[t] = c;
        red2[t] = pm;
        workgroupBarrier();
        tree_max(t);
        if (t == 0u) {
            wg_flag = red[0] / max(max(red2[0], q.supply), 1.0);
        }
        change = workgroupUniformLoad(&wg_flag);
        if (change <= sl.tol) { break; }
    }
    // Integrals: Σ P̂ w cos θ, Σ P̂ w sin θ (w: ΔZ, half at the edges), peak, cavitated.
    var fx: f32 = 0.0;
    var fy: f32 = 0.0;
    var pk: f32 = -3.0e38;
    var kk: u32 = 0u;
    var cav: u32 = 0u;
    for (var k = t; k < n * m; k = k + FILM_WORKGROUP) {
        let i = k / m;
        let j = k % m;
        var w = sl.dz;
        if (j == 0u || j == m - 1u) {
            w = 0.5 * sl.dz;
        }
        let p = sp[k];
        let th = sl.groove_angle + f32(i) * dth;
        fx = fx + w * p * cos(th);
        fy = fy + w * p * sin(th);
        if (p > pk) {
            pk = p;
            kk = k;
        }
        if (j > 0u && j < m - 1u && i > g && i < n - g && p <= 0.0 && ss[k] < 1.0) {
            cav = cav + 1u;
        }
        if ((q.flags & FILM_NO_STORE) == 0u) {
            fields[base + k] = sp[k];
            fields[base + MAX_FILM_NODES + k] = ss[k];
        }
    }
    // Peak and cavitated count: per-thread values through the reduction arrays.
    red[t] = fx;
    red2[t] = fy;
    workgroupBarrier();
    tree_sum(t);
    let sum_fx = red[0];
    let sum_fy = red2[0];
    workgroupBarrier();
    red[t] = pk;
    red_k[t] = kk;
    red2[t] = f32(cav);
    workgroupBarrier();
    var stride = FILM_WORKGROUP / 2u;
    loop {
        if (stride == 0u) { break; }
        if (t < stride) {
            let po = red[t + stride];
            let ko = red_k[t + stride];
            if (po > red[t] || (po == red[t] && ko < red_k[t])) {
                red[t] = po;
                red_k[t] = ko;
            }
            red2[t] = red2[t] + red2[t + stride];
        }
        workgroupBarrier();
        stride = stride / 2u;
    }
    if (t == 0u) {
        var status = FILM_NOT_CONVERGED;
        if (change <= sl.tol) {
            status = FILM_OK;
        }
        outs[f] = FilmOut(sum_fx, sum_fy, red[0], red_k[0], u32(red2[0]), sweeps, status, change);
    }
}
