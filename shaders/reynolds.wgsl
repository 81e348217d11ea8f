// reynolds.wgsl: the Rhode-Li discrete LCP of bearing::reynolds in f32, one
// workgroup per field; CPU twin: src/kernels/reynolds.rs (same phases, same loop
// order, same index arithmetic). Primal-dual cavitated set, each step a parallel
// cyclic reduction (PCR) over the 128 threads; the flip count is the convergence
// test; optional four tangent right-hand sides for the Jacobian.

struct ReynoldsSlot {
    groove_angle: f32,  // rad, node 0
    beta: f32,          // (16/3)(R/L)^2
    groove: u32,        // groove half-width in nodes g
    reserved: u32,
}

struct ReynoldsQuery {
    x: f32, y: f32,     // journal centre / c
    vx: f32, vy: f32,   // velocity / (c s)
    omega: f32,         // omega / s
    ps: f32,            // groove value / s
    slot: u32,
    flags: u32,         // bit 0: tangents
}

struct ReynoldsOut {
    force: array<f32, 2>,
    dforce: array<f32, 8>,
    pmax: f32,
    imax: u32,
    side: f32,
    grad: f32,
    inlet: f32,
    iterations: u32,
    status: u32,
    flips: u32,
}

const W: u32 = 128u;
const ACTIVE_SET_TOLERANCE: f32 = 1e-6;
const JACOBIAN: u32 = 1u;
const F32_MIN_POSITIVE: f32 = 1.17549435e-38;

@group(0) @binding(0) var<uniform> params: DispatchParams;
@group(0) @binding(1) var<storage, read> slots: array<ReynoldsSlot>;
@group(0) @binding(2) var<storage, read> queries: array<ReynoldsQuery>;
@group(0) @binding(3) var<storage, read_write> fields: array<f32>;
@group(0) @binding(4) var<storage, read_write> outs: array<ReynoldsOut>;

var<workgroup> h: array<f32, 128>;
var<workgroup> hm: array<f32, 128>;
var<workgroup> cn: array<f32, 128>;
var<workgroup> sn: array<f32, 128>;
var<workgroup> cm: array<f32, 128>;
var<workgroup> sm: array<f32, 128>;
var<workgroup> p: array<f32, 128>;
var<workgroup> pl: array<f32, 128>;
var<workgroup> pd: array<f32, 128>;
var<workgroup> pu: array<f32, 128>;
var<workgroup> pr: array<vec4<f32>, 128>;
var<workgroup> red4: array<vec4<f32>, 128>;
var<workgroup> redmax: array<f32, 128>;
var<workgroup> redidx: array<u32, 128>;
var<workgroup> flip_count: atomic<u32>;
var<workgroup> flips_seen: u32;

// Row t of the tridiagonal system on the non-cavitated nodes (−lo, di, −up), or an
// identity row for a cavitated node or a thread past the m unknowns.
fn load_row(t: u32, m: u32, free: bool, lo: f32, di: f32, up: f32) {
    if free {
        pl[t] = select(0.0, -lo, t > 0u);
        pd[t] = di;
        pu[t] = select(0.0, -up, t + 1u < m);
    } else {
        pl[t] = 0.0;
        pd[t] = 1.0;
        pu[t] = 0.0;
    }
}

// PCR over the rows in (pl, pd, pu, pr); nrhs right-hand sides (1 or 4) in pr.
fn pcr(t: u32, nrhs: u32) {
    for (var stride = 1u; stride < W; stride = stride * 2u) {
        let lm = t >= stride;
        let rp = t + stride < W;
        var al = 0.0;
        var ga = 0.0;
        var dd = pd[t];
        var ll = 0.0;
        var uu = 0.0;
        var rr = pr[t];
        if lm {
            let im = t - stride;
            al = -pl[t] / pd[im];
            ll = al * pl[im];
            dd += al * pu[im];
            if nrhs == 1u {
                rr.x += al * pr[im].x;
            } else {
                rr += al * pr[im];
            }
        }
        if rp {
            let ip = t + stride;
            ga = -pu[t] / pd[ip];
            uu = ga * pu[ip];
            dd += ga * pl[ip];
            if nrhs == 1u {
                rr.x += ga * pr[ip].x;
            } else {
                rr += ga * pr[ip];
            }
        }
        workgroupBarrier();
        pl[t] = ll;
        pd[t] = dd;
        pu[t] = uu;
        pr[t] = rr;
        workgroupBarrier();
    }
}

// Tree sum of red4 (stride W/2 ... 1); the total lands in red4[0].
fn reduce4(t: u32) {
    workgroupBarrier();
    for (var stride = W / 2u; stride > 0u; stride = stride / 2u) {
        if t < stride {
            red4[t] += red4[t + stride];
        }
        workgroupBarrier();
    }
}

// Tree max of redmax, smallest index on ties; result in slot 0.
fn reduce_max(t: u32) {
    workgroupBarrier();
    for (var stride = W / 2u; stride > 0u; stride = stride / 2u) {
        if t < stride {
            let v1 = redmax[t];
            let i1 = redidx[t];
            let v2 = redmax[t + stride];
            let i2 = redidx[t + stride];
            if v2 > v1 || (v2 == v1 && i2 < i1) {
                redmax[t] = v2;
                redidx[t] = i2;
            }
        }
        workgroupBarrier();
    }
}

@compute @workgroup_size(128)
fn main(@builtin(workgroup_id) wid: vec3<u32>, @builtin(local_invocation_index) t: u32) {
    let q = params.base + wid.x;
    if q >= params.count {
        return;
    }
    let nn = params.nodes;
    let qq = queries[q];
    let sl = slots[qq.slot];
    let g = sl.groove;
    let m = nn - 2u * g - 1u;
    let off = g + 1u;
    let dt = 2.0 * PI / f32(nn);
    let k8 = 8.0 / (15.0 * dt * dt);
    let fbase = qq.slot * nn;
    let jac = (qq.flags & JACOBIAN) != 0u;

    // Phase 1: node geometry and the initial field (thread t = node t).
    if t < nn {
        let th = sl.groove_angle + f32(t) * dt;
        let thm = sl.groove_angle + (f32(t) + 0.5) * dt;
        cn[t] = cos(th);
        sn[t] = sin(th);
        cm[t] = cos(thm);
        sm[t] = sin(thm);
        h[t] = 1.0 - qq.x * cn[t] - qq.y * sn[t];
        hm[t] = 1.0 - qq.x * cm[t] - qq.y * sm[t];
        let pv = fields[fbase + t];
        if t <= g || t >= nn - g {
            p[t] = qq.ps;
        } else {
            p[t] = pv;
        }
    }
    workgroupBarrier();
    // Phase 2: row coefficients (thread t = row kk = t, node off + t), registers.
    var lo = 0.0;
    var di = 1.0;
    var up = 0.0;
    var rhs = 0.0;
    var cavitated = false;
    if t < m {
        let i = off + t;
        let hl = hm[i - 1u];
        let hr = hm[i];
        let hi = h[i];
        let a = k8 * hl * hl * hl;
        let b = k8 * hr * hr * hr;
        lo = a;
        up = b;
        di = a + b + sl.beta * hi * hi * hi;
        let hdot = -qq.vx * cn[i] - qq.vy * sn[i];
        var r = -(2.0 / 3.0) * (qq.omega * (hr - hl) / dt + 2.0 * hdot);
        if t == 0u {
            r += a * qq.ps;
        }
        if t == m - 1u {
            r += b * qq.ps;
        }
        rhs = r;
        cavitated = p[i] <= 0.0;
        redmax[t] = abs(rhs);
    } else {
        redmax[t] = 0.0;
    }
    redidx[t] = t;
    reduce_max(t);
    let scale = redmax[0];
    let tiny = ACTIVE_SET_TOLERANCE * max(scale, F32_MIN_POSITIVE);

    // Phase 3: cavitated-set steps, each one PCR solve; stop when no row flips.
    let max_it = m + 5u;
    var it = 0u;
    var flips = 0u;
    loop {
        if it >= max_it {
            break;
        }
        it += 1u;
        let free = t < m && !cavitated;
        load_row(t, m, free, lo, di, up);
        pr[t] = select(vec4<f32>(0.0), vec4<f32>(rhs, 0.0, 0.0, 0.0), free);
        workgroupBarrier();
        pcr(t, 1u);
        if t < m {
            p[off + t] = pr[t].x / pd[t];
        }
        if t == 0u {
            atomicStore(&flip_count, 0u);
        }
        workgroupBarrier();
        if t < m {
            let i = off + t;
            if cavitated {
                let left = select(0.0, lo * p[i - 1u], t > 0u);
                let right = select(0.0, up * p[i + 1u], t + 1u < m);
                let lambda = -left - right - rhs;
                if lambda < -tiny {
                    cavitated = false;
                    atomicAdd(&flip_count, 1u);
                }
            } else if p[i] < -tiny / di {
                cavitated = true;
                atomicAdd(&flip_count, 1u);
            }
        }
        workgroupBarrier();
        if t == 0u {
            flips_seen = atomicLoad(&flip_count);
        }
        flips = workgroupUniformLoad(&flips_seen);
        if flips == 0u {
            break;
        }
    }
    // A free node left below 0 within the flip guard is on the bound: clamped and
    // counted cavitated, so the tangent below belongs to the field it returns.
    if t < m {
        if p[off + t] < 0.0 {
            p[off + t] = 0.0;
            cavitated = true;
        }
    }
    workgroupBarrier();

    // Phase 4: tangent fields on the converged cavitated set.
    if jac {
        let free = t < m && !cavitated;
        load_row(t, m, free, lo, di, up);
        pr[t] = vec4<f32>(0.0);
        if free {
            let i = off + t;
            let hl = hm[i - 1u];
            let hr = hm[i];
            let hi = h[i];
            let p_l = p[i - 1u];
            let p_i = p[i];
            var ir = i + 1u;  // wraps to node 0 when the groove is one node (g = 0)
            if ir == nn {
                ir = 0u;
            }
            let p_r = p[ir];
            let ax = 3.0 * k8 * hl * hl * -cm[i - 1u];
            let bx = 3.0 * k8 * hr * hr * -cm[i];
            let dx = ax + bx + 3.0 * sl.beta * hi * hi * -cn[i];
            let rx = -(2.0 / 3.0) * qq.omega * (cm[i - 1u] - cm[i]) / dt;
            let ay = 3.0 * k8 * hl * hl * -sm[i - 1u];
            let by = 3.0 * k8 * hr * hr * -sm[i];
            let dy = ay + by + 3.0 * sl.beta * hi * hi * -sn[i];
            let ry = -(2.0 / 3.0) * qq.omega * (sm[i - 1u] - sm[i]) / dt;
            pr[t] = vec4<f32>(
                rx - (dx * p_i - ax * p_l - bx * p_r),
                ry - (dy * p_i - ay * p_l - by * p_r),
                (4.0 / 3.0) * cn[i],
                (4.0 / 3.0) * sn[i],
            );
        }
        workgroupBarrier();
        pcr(t, 4u);
    }

    // Phase 5: write the warm field and reduce the integrals (thread t = node t).
    if t < nn {
        fields[fbase + t] = p[t];
        var ip = t + 1u;
        if ip == nn {
            ip = 0u;
        }
        let pt = p[t];
        let ht = h[t];
        // The force integrates P - P_s (the uniform part sums to zero): no cancellation.
        let pf = pt - qq.ps;
        red4[t] = vec4<f32>(pf * cn[t], pf * sn[t], ht * ht * ht * pt, hm[t] * (p[ip] - pt));
        redmax[t] = pt;
    } else {
        red4[t] = vec4<f32>(0.0);
        redmax[t] = -3.40282347e38;
    }
    redidx[t] = t;
    reduce4(t);
    let sums = red4[0];
    reduce_max(t);
    let pmax = redmax[0];
    let imax = redidx[0];
    var dxy = vec4<f32>(0.0);
    var dv = vec4<f32>(0.0);
    if jac {
        workgroupBarrier();
        for (var half = 0u; half < 2u; half = half + 1u) {
            var v = vec4<f32>(0.0);
            if t >= off && t < off + m {
                let kk = t - off;
                var da = pr[kk].x / pd[kk];
                var db = pr[kk].y / pd[kk];
                if half == 1u {
                    da = pr[kk].z / pd[kk];
                    db = pr[kk].w / pd[kk];
                }
                v = vec4<f32>(da * cn[t], da * sn[t], db * cn[t], db * sn[t]);
            }
            red4[t] = v;
            reduce4(t);
            if half == 0u {
                dxy = red4[0];
            } else {
                dv = red4[0];
            }
            workgroupBarrier();
        }
    }
    // Thread 0: inlet flow term and the record.
    if t == 0u {
        var inlet = 0.0;
        if qq.omega >= 0.0 {
            let j = g;
            let hh = hm[j];
            let dp = (p[j + 1u] - p[j]) / dt;
            inlet = qq.omega * hh / 2.0 - hh * hh * hh * dp / 3.0;
        } else {
            let j = nn - g - 1u;
            var jp = j + 1u;
            if jp == nn {
                jp = 0u;
            }
            let hh = hm[j];
            let dp = (p[jp] - p[j]) / dt;
            inlet = -(qq.omega * hh / 2.0 - hh * hh * hh * dp / 3.0);
        }
        var o: ReynoldsOut;
        o.force[0] = sums.x;
        o.force[1] = sums.y;
        o.dforce[0] = dxy.x;
        o.dforce[1] = dxy.y;
        o.dforce[2] = dxy.z;
        o.dforce[3] = dxy.w;
        o.dforce[4] = dv.x;
        o.dforce[5] = dv.y;
        o.dforce[6] = dv.z;
        o.dforce[7] = dv.w;
        o.pmax = pmax;
        o.imax = imax;
        o.side = sums.z;
        o.grad = sums.w;
        o.inlet = inlet;
        o.iterations = it;
        o.status = select(0u, 1u, flips != 0u);
        o.flips = flips;
        outs[q] = o;
    }
}
