//! GPU batch kernels: parity and whole-run checks (issue 6).
//!
//! Contract pinned here:
//! - the f32 CPU twin of each kernel solves the same discrete problem as the f64
//!   reference (`bearing::ReynoldsSolver` with the active-set method,
//!   `MeshModel::contact_matrices`) on random, well-posed inputs, within the f32
//!   tolerances named below;
//! - the WGSL kernels on the GPU (lavapipe in CI) give the twin's outputs, every
//!   element written (output buffers poisoned with NaN first), for batches of 1,
//!   of non-multiples of the workgroup size and split over several dispatches;
//! - a batch of 64 short cases run with the GPU backend gives the dynamic
//!   coefficients of the f64 CPU backend within 1e-3 and the same failure set.
//!
//! A GPU test FAILS when no adapter is found, unless `GEARSWEEP_ALLOW_NO_GPU=1`
//! (then it prints that it skipped). Seeds are fresh each run (printed);
//! `GEARSWEEP_SEED` replays one. Comparisons collect every mismatch and print the
//! count and the worst few before failing.

#![expect(
    clippy::needless_range_loop,
    reason = "fields, queries and outputs are parallel arrays indexed by field"
)]

use gearsweep::backend::{mesh_pack as mp, reynolds_pack as rp};
use gearsweep::backend::{Backend, BearingQuery, CpuBackend, GpuBackend, MeshQuery, TwinBackend};
use gearsweep::bearing::{Bearing, Method, ReynoldsSolver, DEFAULT_NODES};
use gearsweep::gear::{MeshModel, Slice, Vec12};
use gearsweep::gpu::KernelExecutor;
use gearsweep::kernels::mesh_contact::{self as mk, MeshCase, MeshSlice};
use gearsweep::kernels::reynolds::{self as rk, ReynoldsQuery, ReynoldsSlot};
use gearsweep::kernels::{KernelBatch, TwinKernels};
use std::f64::consts::PI;

#[path = "common/gpu_adapter.rs"]
mod gpu_adapter;
use gpu_adapter::gpu;

// ---------------------------------------------------------------- tolerances
/// Twin vs f64 reference, force: |ΔF| ≤ tol·|F| + 1e-6·F_scale. The f32 PCR solve of
/// a tridiagonal M-matrix with condition ~4k/β ≈ 10²–10³ loses ~3 digits of f32's 7.
const TWIN_FORCE_RTOL: f64 = 2e-4;
/// Twin tangent Jacobian vs f64 central differences (h = 1e-6 c), of ‖K‖.
const TWIN_JACOBIAN_RTOL: f64 = 2e-3;
/// Twin vs f64: peak pressure, friction torque, side flow, inlet flow (relative).
const TWIN_INTEGRALS_RTOL: f64 = 5e-4;
/// GPU vs twin: the same arithmetic in the same order, up to FMA contraction and the
/// device's cos/sin (a few ulp): relative to the largest element of the quantity.
const GPU_RTOL: f64 = 1e-4;
/// Mesh twin vs f64, relative to the largest entry of K_M (F_M).
const MESH_TWIN_RTOL: f64 = 1e-5;

// ---------------------------------------------------------------- helpers
struct Rng(u64);
impl Rng {
    fn new(label: &str) -> Self {
        let seed = std::env::var("GEARSWEEP_SEED")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or_else(|| {
                std::time::SystemTime::now()
                    .duration_since(std::time::UNIX_EPOCH)
                    .map(|d| d.as_nanos() as u64)
                    .unwrap_or(1)
            });
        eprintln!("{label}: seed {seed} (GEARSWEEP_SEED={seed} replays it)");
        Rng(seed)
    }
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * (self.next() >> 11) as f64 / (1u64 << 53) as f64
    }
    fn sign(&mut self) -> f64 {
        if self.next() & 1 == 0 {
            1.0
        } else {
            -1.0
        }
    }
}

/// Collects mismatches; `finish` prints the count and the worst five and fails.
struct Mismatches {
    what: &'static str,
    list: Vec<(f64, String)>,
    checked: usize,
    worst: f64,
}
impl Mismatches {
    fn new(what: &'static str) -> Self {
        Mismatches {
            what,
            list: Vec::new(),
            checked: 0,
            worst: 0.0,
        }
    }
    /// Records |a − b| / scale against `tol`.
    fn check(&mut self, a: f64, b: f64, scale: f64, tol: f64, label: impl FnOnce() -> String) {
        self.checked += 1;
        let e = if a.is_finite() && b.is_finite() {
            (a - b).abs() / scale.max(f64::MIN_POSITIVE)
        } else {
            f64::INFINITY
        };
        self.worst = self.worst.max(e);
        if e > tol {
            self.list
                .push((e, format!("{}: {a:e} vs {b:e} (err {e:.3e}, tol {tol:.1e})", label())));
        }
    }
    fn finish(mut self) {
        eprintln!(
            "{}: {} comparisons, worst relative error {:.3e}, {} over tolerance",
            self.what,
            self.checked,
            self.worst,
            self.list.len()
        );
        if !self.list.is_empty() {
            self.list.sort_by(|a, b| b.0.total_cmp(&a.0));
            for (_, m) in self.list.iter().take(5) {
                eprintln!("  {m}");
            }
            panic!("{}: {} mismatches", self.what, self.list.len());
        }
    }
}

/// A random plain bearing: D 40–120 mm, L/D 0.3–1, c/R 1–3 ‰, groove anywhere, 0–40°.
fn random_bearing(rng: &mut Rng, i: usize) -> Bearing {
    let d = rng.uniform(0.04, 0.12);
    let l = d * rng.uniform(0.3, 1.0);
    // Every fifth bearing: large clearance, high supply: a full film (with the state below).
    let c = 0.5 * d * if i % 5 == 0 { 3e-3 } else { rng.uniform(1e-3, 3e-3) };
    let ga = rng.uniform(0.0, 2.0 * PI);
    let gw = if i % 3 == 0 {
        0.0
    } else {
        rng.uniform(0.0, 40f64.to_radians())
    };
    let ps = if i % 5 == 0 {
        5e5
    } else if i % 4 == 0 {
        0.0
    } else {
        rng.uniform(0.0, 3e5)
    };
    Bearing::new(format!("random {i}"), d, l, c, ga, gw, ps).expect("valid bearing")
}

/// A random state: ε 0–0.9 (some full films: small ε, high supply), both signs of ω
/// and of the velocity, squeeze up to 0.3 of c|ω|.
fn random_query(rng: &mut Rng, b: &Bearing, i: usize, jacobian: bool) -> BearingQuery {
    let eps = if i % 5 == 0 {
        rng.uniform(0.0, 0.15)
    } else {
        rng.uniform(0.05, 0.9)
    };
    let ang = rng.uniform(0.0, 2.0 * PI);
    let full = i % 5 == 0;
    let omega = rng.sign()
        * if full {
            rng.uniform(50.0, 150.0)
        } else {
            rng.uniform(50.0, 700.0)
        };
    let c = b.clearance;
    let vmag = rng.uniform(0.0, if full { 0.02 } else { 0.3 }) * c * omega.abs();
    let vang = rng.uniform(0.0, 2.0 * PI);
    BearingQuery {
        pos: [eps * c * ang.cos(), eps * c * ang.sin()],
        vel: [vmag * vang.cos(), vmag * vang.sin()],
        omega,
        mu: if full { 0.005 } else { rng.uniform(0.005, 0.05) },
        jacobian,
    }
}

struct Fields {
    bearings: Vec<Bearing>,
    slots: Vec<ReynoldsSlot>,
    queries: Vec<BearingQuery>,
    kq: Vec<ReynoldsQuery>,
    rates: Vec<f64>,
}

fn random_fields(rng: &mut Rng, n: usize) -> Fields {
    let bearings: Vec<Bearing> = (0..n).map(|i| random_bearing(rng, i)).collect();
    let slots = bearings
        .iter()
        .map(|b| rp::slot_of(b, DEFAULT_NODES).expect("slot"))
        .collect();
    let queries: Vec<BearingQuery> = bearings
        .iter()
        .enumerate()
        .map(|(i, b)| random_query(rng, b, i, i % 2 == 0))
        .collect();
    let (kq, rates) = bearings
        .iter()
        .zip(&queries)
        .enumerate()
        .map(|(i, (b, q))| rp::prepare(b, i as u32, q).expect("well-posed"))
        .unzip();
    Fields {
        bearings,
        slots,
        queries,
        kq,
        rates,
    }
}

fn run_exec(exec: &mut dyn KernelExecutor, f: &Fields, passes: usize) -> Vec<Vec<rk::ReynoldsOut>> {
    exec.set_slots(DEFAULT_NODES as u32, &f.slots).expect("slots");
    let mut out = Vec::new();
    let mut b = KernelBatch {
        queries: f.kq.clone(),
        ..Default::default()
    };
    for _ in 0..passes {
        exec.run(&mut b).expect("run");
        out.push(b.reynolds_out.clone());
    }
    out
}

// ---------------------------------------------------------------- Reynolds
#[test]
fn reynolds_twin_matches_f64_reference() {
    let mut rng = Rng::new("reynolds_twin_matches_f64_reference");
    let n = 400;
    let f = random_fields(&mut rng, n);
    let mut twin = TwinKernels::new();
    let outs = run_exec(&mut twin, &f, 1).remove(0);
    let twin_fields = twin.fields().expect("fields");
    let mut mf = Mismatches::new("twin vs f64: force");
    let mut mj = Mismatches::new("twin vs f64: Jacobian");
    let mut mi = Mismatches::new("twin vs f64: peak pressure, friction, flows");
    let (mut cav, mut full, mut skipped) = (0, 0, 0);
    for i in 0..n {
        let (b, q) = (&f.bearings[i], &f.queries[i]);
        let mut s = ReynoldsSolver::new(b.clone(), DEFAULT_NODES, Method::ActiveSet).expect("solver");
        let r = s.force(q.pos, q.vel, q.omega, q.mu).expect("f64 solve");
        if s.field().contains(&0.0) {
            cav += 1;
        } else {
            full += 1;
        }
        let t = rp::solution(b, &f.slots[i], DEFAULT_NODES, q, f.rates[i], &outs[i]).expect("twin solve");
        // Scale of the force: the peak pressure over the projected area.
        let fscale = r.force[0].hypot(r.force[1]) + 1e-6 * r.max_pressure * b.radius * b.length;
        for k in 0..2 {
            mf.check(t.force[k], r.force[k], fscale, TWIN_FORCE_RTOL, || {
                format!("field {i} F{k}")
            });
        }
        let pscale = r.max_pressure.abs().max(b.supply_pressure);
        mi.check(t.max_pressure, r.max_pressure, pscale, TWIN_INTEGRALS_RTOL, || {
            format!("field {i} p_max")
        });
        mi.check(
            t.friction_torque,
            r.friction_torque,
            r.friction_torque.abs(),
            TWIN_INTEGRALS_RTOL,
            || format!("field {i} torque"),
        );
        mi.check(
            t.side_flow,
            r.side_flow,
            r.side_flow.abs() + r.inlet_flow.abs(),
            TWIN_INTEGRALS_RTOL,
            || format!("field {i} side flow"),
        );
        mi.check(
            t.inlet_flow,
            r.inlet_flow,
            r.side_flow.abs() + r.inlet_flow.abs(),
            TWIN_INTEGRALS_RTOL,
            || format!("field {i} inlet flow"),
        );
        if q.jacobian {
            let a = rp::answer(b, DEFAULT_NODES, q, f.rates[i], &outs[i]).expect("twin");
            // Central differences of the f64 solver (fresh solvers: no warm start).
            let c = b.clearance;
            let hx = 1e-6 * c;
            let hv = 1e-6 * c * q.omega.abs();
            // The cavitated set of the base state: the LCP solution is only piecewise
            // smooth, so a field whose set changes inside ±h has no derivative to compare
            // (the tangent is one-sided there); it is skipped and counted.
            let pattern = |s: &ReynoldsSolver| s.field().iter().map(|&p| p == 0.0).collect::<Vec<bool>>();
            let base = pattern(&s);
            let kinked = std::cell::Cell::new(false);
            let fd = |p: [f64; 2], v: [f64; 2]| {
                let mut s = ReynoldsSolver::new(b.clone(), DEFAULT_NODES, Method::ActiveSet).expect("solver");
                let f = s.force(p, v, q.omega, q.mu).expect("f64").force;
                if pattern(&s) != base {
                    kinked.set(true);
                }
                f
            };
            let mut kx = [[0.0; 2]; 2];
            let mut cv = [[0.0; 2]; 2];
            for j in 0..2 {
                let (mut pp, mut pm, mut vp, mut vm) = (q.pos, q.pos, q.vel, q.vel);
                pp[j] += hx;
                pm[j] -= hx;
                vp[j] += hv;
                vm[j] -= hv;
                let (fp, fm) = (fd(pp, q.vel), fd(pm, q.vel));
                let (gp, gm) = (fd(q.pos, vp), fd(q.pos, vm));
                for k in 0..2 {
                    kx[k][j] = (fp[k] - fm[k]) / (2.0 * hx);
                    cv[k][j] = (gp[k] - gm[k]) / (2.0 * hv);
                }
            }
            // A node at the edge of cavitation (P within round-off of 0) may be cavitated
            // in f32 and not in f64: the two tangents then belong to different active sets.
            let twin_pattern: Vec<bool> = twin_fields[i * DEFAULT_NODES..(i + 1) * DEFAULT_NODES]
                .iter()
                .map(|&p| p == 0.0)
                .collect();
            if twin_pattern != base {
                kinked.set(true);
            }
            if kinked.get() {
                skipped += 1;
                continue;
            }
            let kn = kx.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
            let cn = cv.iter().flatten().map(|v| v * v).sum::<f64>().sqrt();
            for k in 0..2 {
                for j in 0..2 {
                    mj.check(a.dfdx[k][j], kx[k][j], kn, TWIN_JACOBIAN_RTOL, || {
                        format!("field {i} K[{k}][{j}]")
                    });
                    mj.check(a.dfdv[k][j], cv[k][j], cn, TWIN_JACOBIAN_RTOL, || {
                        format!("field {i} C[{k}][{j}]")
                    });
                }
            }
        }
    }
    eprintln!("{cav} cavitating and {full} full films; {skipped} Jacobians skipped (cavitated set changes within ±h or differs in f32)");
    assert!(cav > n / 4 && full > 5, "the random set must hold both kinds of film");
    assert!(skipped < n / 20, "{skipped} kinked fields: too many for a random set");
    mf.finish();
    mi.finish();
    mj.finish();
}

/// Warm start: a second solve of a nearby state from the stored field gives the
/// fresh solve's answer in fewer active-set steps.
#[test]
fn reynolds_twin_warm_start() {
    let mut rng = Rng::new("reynolds_twin_warm_start");
    let f = random_fields(&mut rng, 64);
    let mut twin = TwinKernels::new();
    let outs = run_exec(&mut twin, &f, 2);
    let (cold, warm): (u32, u32) = (
        outs[0].iter().map(|o| o.iterations).sum(),
        outs[1].iter().map(|o| o.iterations).sum(),
    );
    let mut m = Mismatches::new("warm vs cold solve");
    for i in 0..f.kq.len() {
        let s = (outs[0][i].force[0] as f64)
            .hypot(outs[0][i].force[1] as f64)
            .max(1e-30);
        for k in 0..2 {
            m.check(outs[1][i].force[k] as f64, outs[0][i].force[k] as f64, s, 1e-5, || {
                format!("field {i}")
            });
        }
    }
    m.finish();
    eprintln!("active-set steps: cold {cold}, warm {warm}");
    assert!(warm < cold, "warm start must save steps ({warm} vs {cold})");
    assert_eq!(
        warm,
        f.kq.len() as u32,
        "the same state re-solved from its own field takes one step"
    );
}

fn compare_outs(m: &mut Mismatches, gpu: &[rk::ReynoldsOut], twin: &[rk::ReynoldsOut]) {
    assert_eq!(gpu.len(), twin.len());
    let fmax = twin
        .iter()
        .map(|o| o.force[0].abs().max(o.force[1].abs()))
        .fold(0.0f32, f32::max) as f64;
    for (i, (g, t)) in gpu.iter().zip(twin).enumerate() {
        let fs = (t.force[0].abs().max(t.force[1].abs()) as f64).max(1e-3 * fmax);
        for k in 0..2 {
            m.check(g.force[k] as f64, t.force[k] as f64, fs, GPU_RTOL, || {
                format!("field {i} force[{k}]")
            });
        }
        let ds = t.dforce.iter().map(|v| v.abs()).fold(0.0f32, f32::max).max(1e-30) as f64;
        for k in 0..8 {
            m.check(g.dforce[k] as f64, t.dforce[k] as f64, ds, GPU_RTOL, || {
                format!("field {i} dforce[{k}]")
            });
        }
        m.check(g.pmax as f64, t.pmax as f64, t.pmax.abs() as f64, GPU_RTOL, || {
            format!("field {i} pmax")
        });
        m.check(
            g.side as f64,
            t.side as f64,
            t.side.abs() as f64 + 1e-3 * fs,
            GPU_RTOL,
            || format!("field {i} side"),
        );
        m.check(
            g.grad as f64,
            t.grad as f64,
            t.grad.abs() as f64 + 1e-3 * fs,
            GPU_RTOL,
            || format!("field {i} grad"),
        );
        m.check(
            g.inlet as f64,
            t.inlet as f64,
            t.inlet.abs() as f64 + 1e-3,
            GPU_RTOL,
            || format!("field {i} inlet"),
        );
        m.check(g.iterations as f64, t.iterations as f64, 1.0, 0.5, || {
            format!("field {i} iterations")
        });
        m.check(g.status as f64, t.status as f64, 1.0, 0.5, || {
            format!("field {i} status")
        });
    }
}

#[test]
fn reynolds_gpu_matches_twin() {
    let Some(mut g) = gpu("reynolds_gpu_matches_twin") else {
        return;
    };
    g.set_poison(true);
    let mut rng = Rng::new("reynolds_gpu_matches_twin");
    let mut m = Mismatches::new("reynolds: gpu vs twin");
    // Batch of 1, non-multiples of anything, and split over several dispatches.
    for (n, split) in [(1usize, None), (3, None), (127, None), (515, None), (50, Some(7u32))] {
        let f = random_fields(&mut rng, n);
        match split {
            Some(k) => g.set_max_workgroups_per_dispatch(k),
            None => g.set_max_workgroups_per_dispatch(u32::MAX),
        }
        let before = g.timings.dispatches;
        let go = run_exec(&mut g, &f, 2);
        if let Some(k) = split {
            assert_eq!(
                g.timings.dispatches - before,
                2 * (n as u64).div_ceil(k as u64),
                "split dispatches"
            );
        }
        let mut twin = TwinKernels::new();
        let to = run_exec(&mut twin, &f, 2);
        compare_outs(&mut m, &go[0], &to[0]);
        compare_outs(&mut m, &go[1], &to[1]);
        // Warm fields kept on the device = the twin's.
        let (gf, tf) = (g.fields().expect("fields"), twin.fields().expect("fields"));
        let pmax = tf.iter().cloned().fold(0.0f32, f32::max) as f64;
        for (k, (a, b)) in gf.iter().zip(&tf).enumerate() {
            m.check(*a as f64, *b as f64, pmax, GPU_RTOL, || format!("warm field value {k}"));
        }
    }
    m.finish();
}

// ---------------------------------------------------------------- mesh
/// Random cases: 0–200 slices each (realistic V: unit normal, lever arms ≤ 0.15 m),
/// k 2e7–4e8 N/m, g 0–30 µm, X of ±20 µm and ±100 µrad; slices within 1e-3 µm of
/// δ = 0 are re-drawn (their state is a tie between f32 and f64).
fn random_mesh(rng: &mut Rng, cases: usize) -> Vec<(Vec<Slice>, Vec12)> {
    (0..cases)
        .map(|c| {
            let mut x = Vec12::from_fn(|i, _| {
                if i % 6 < 3 {
                    rng.uniform(-20e-6, 20e-6)
                } else {
                    rng.uniform(-1e-4, 1e-4)
                }
            });
            // As in a real mesh, the lever arms about the axes (V₅, V₁₁: the base radii)
            // are the same for every slice; every other case also winds both gears up
            // by up to 0.2 rad (a rigid rotation: V₅θ₁ + V₁₁θ₂ ≈ 0), so that V·X is the
            // difference of two ~20 mm terms, as in a run.
            let (v5, v11) = (rng.uniform(0.03, 0.15), -rng.uniform(0.03, 0.15));
            if c % 2 == 0 {
                x[5] = rng.uniform(-0.2, 0.2);
                x[11] = -x[5] * v5 / v11 + rng.uniform(-1e-4, 1e-4);
            }
            let n = if c % 7 == 0 { 0 } else { (rng.next() % 200) as usize };
            let mut s = Vec::with_capacity(n);
            while s.len() < n {
                let v = Vec12::from_fn(|i, _| match i {
                    5 => v5,
                    11 => v11,
                    _ if i % 6 < 3 => rng.uniform(-1.0, 1.0),
                    _ => rng.uniform(-0.15, 0.15),
                });
                let sl = Slice {
                    pair: 0,
                    index: s.len(),
                    z: 0.0,
                    s: 0.0,
                    stiffness: rng.uniform(2e7, 4e8),
                    gap: rng.uniform(0.0, 30e-6),
                    v,
                };
                if (sl.v.dot(&x) - sl.gap).abs() > 1e-9 {
                    s.push(sl);
                }
            }
            (s, x)
        })
        .collect()
}

/// Packs random cases; their states are put on the kernel's grid first (as the
/// backend evaluates a case at X̄, `mp::reference_state`), so that the f64 reference
/// sees the same state.
/// (The per-slice outputs are asked for: these tests check them too.)
fn pack(m: &mut [(Vec<Slice>, Vec12)]) -> (Vec<MeshCase>, Vec<MeshSlice>, Vec<f32>) {
    for (_, x) in m.iter_mut() {
        *x = mp::reference_state(x);
    }
    let q: Vec<MeshQuery<'_>> = m.iter().map(|(s, x)| MeshQuery { slices: s, x: *x }).collect();
    let (mut c, mut s, mut g, mut r) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    mp::pack(&q, mk::SLICE_OUTPUTS, &mut c, &mut s, &mut g, &mut r);
    (c, s, g)
}

#[test]
fn mesh_twin_matches_f64_reference() {
    let mut rng = Rng::new("mesh_twin_matches_f64_reference");
    let mut m = random_mesh(&mut rng, 300);
    let (cases, slices, gaps) = pack(&mut m);
    let mut b = KernelBatch {
        cases,
        slices,
        gaps,
        ..Default::default()
    };
    let mut twin = TwinKernels::new();
    twin.set_slots(DEFAULT_NODES as u32, &[]).expect("slots");
    twin.run(&mut b).expect("twin");
    let mut mm = Mismatches::new("mesh twin vs f64");
    let (mut open, mut closed) = (0, 0);
    for (c, (s, x)) in m.iter().enumerate() {
        let (k, f, n) = MeshModel::contact_matrices(s, x);
        let a = mp::answer(&b.mesh_out[c], x);
        // What the integrator uses: the net contact force F_M − K_M X (f64 on both sides).
        let (net, net_ref) = (a.force - a.stiffness * x, f - k * x);
        // Round-off scale of a sum of slice loads: f32 forms δ = V·x − g by cancelling
        // terms as large as max(|V·x|, g), so its error is relative to Σ k max(|V·x|, g)
        // over the compressed slices, not to the (possibly tiny) total load Σ k δ: a case
        // whose slices are all barely in contact otherwise fails on 1e-4 N (seed
        // 1797182741698408361: 3.7e-5 of a 3 N net force, 2e-6 of its Σ k |V·x|).
        let load: f64 = s
            .iter()
            .filter(|sl| sl.v.dot(x) - sl.gap > 0.0)
            .map(|sl| sl.stiffness * sl.v.dot(x).abs().max(sl.gap))
            .sum();
        let ns = net_ref.abs().max().max(load).max(1e-6);
        for i in 0..12 {
            mm.check(net[i], net_ref[i], ns, MESH_TWIN_RTOL, || {
                format!("case {c} net force[{i}]")
            });
        }
        assert_eq!(a.active, n, "case {c}: compressed slices");
        let want = s
            .iter()
            .enumerate()
            .filter(|(_, sl)| sl.v.dot(x) - sl.gap > 0.0)
            .fold(0u32, |h, (j, _)| h ^ gearsweep::gear::slice_signature(j as u32));
        assert_eq!(a.active_set, want, "case {c}: which slices are compressed");
        closed += n;
        open += s.len() - n;
        let ks = k.abs().max().max(1.0);
        // F_M comes back as K_M X − net: it carries K_M's f32 rounding times |K_M X|.
        let fs = f.abs().max().max((k * x).abs().max()).max(1e-6);
        for i in 0..12 {
            for j in 0..12 {
                mm.check(a.stiffness[(i, j)], k[(i, j)], ks, MESH_TWIN_RTOL, || {
                    format!("case {c} K[{i},{j}]")
                });
            }
            if x[5].abs() < 1e-3 {
                // F_M itself only at small rotations (at 0.2 rad, |K_M X| is ~10³ × the
                // net force; only the net force, checked above, enters the dynamics).
                mm.check(a.force[i], f[i], fs, MESH_TWIN_RTOL, || format!("case {c} F[{i}]"));
            }
        }
        for (j, sl) in s.iter().enumerate() {
            let d = sl.v.dot(x) - sl.gap;
            let o = b.slice_out[b.cases[c].first as usize + j];
            mm.check(o.delta as f64 * 1e-6, d, 30e-6, MESH_TWIN_RTOL, || {
                format!("case {c} slice {j} delta")
            });
            let load = if d > 0.0 { sl.stiffness * d } else { 0.0 };
            mm.check(o.load as f64, load, 4e8 * 30e-6, MESH_TWIN_RTOL, || {
                format!("case {c} slice {j} load")
            });
        }
    }
    eprintln!("{closed} slices in contact, {open} open");
    assert!(open > 100 && closed > 100);
    mm.finish();
}

#[test]
fn mesh_gpu_matches_twin() {
    let Some(mut g) = gpu("mesh_gpu_matches_twin") else {
        return;
    };
    g.set_poison(true);
    g.set_slots(DEFAULT_NODES as u32, &[]).expect("slots");
    let mut rng = Rng::new("mesh_gpu_matches_twin");
    let mut mm = Mismatches::new("mesh: gpu vs twin");
    let limit = g.context().limits.max_compute_workgroups_per_dimension as usize;
    // 1, non-multiples, split by a small cap, and one batch past the device's real
    // dispatch limit (cases of 0–2 slices to keep it quick on a software adapter).
    for (n, split) in [(1usize, None), (129, None), (300, Some(64u32)), (limit + 3, None)] {
        let mut m: Vec<(Vec<Slice>, Vec12)> = if n > 1000 {
            (0..n)
                .map(|c| {
                    let mut r = random_mesh(&mut rng, 1).remove(0);
                    r.0.truncate(c % 3);
                    r
                })
                .collect()
        } else {
            random_mesh(&mut rng, n)
        };
        g.set_max_workgroups_per_dispatch(split.unwrap_or(u32::MAX));
        let (cases, slices, gaps) = pack(&mut m);
        let mut bg = KernelBatch {
            cases: cases.clone(),
            slices: slices.clone(),
            gaps: gaps.clone(),
            ..Default::default()
        };
        let before = g.timings.dispatches;
        g.run(&mut bg).expect("gpu");
        let cap = split.map(|k| k as usize).unwrap_or(limit);
        assert_eq!(
            (g.timings.dispatches - before) as usize,
            n.div_ceil(cap),
            "dispatches for {n} cases"
        );
        assert_eq!(
            bg.slice_out.len(),
            bg.slices.len(),
            "slice outputs read back when asked"
        );
        let mut bt = KernelBatch {
            cases,
            slices,
            gaps,
            ..Default::default()
        };
        let mut twin = TwinKernels::new();
        twin.set_slots(DEFAULT_NODES as u32, &[]).expect("slots");
        twin.run(&mut bt).expect("twin");
        for (c, (a, b)) in bg.mesh_out.iter().zip(&bt.mesh_out).enumerate() {
            let ks = b.k.iter().map(|v| v.abs()).fold(1e-30f32, f32::max) as f64;
            let fs = b.fnet.iter().map(|v| v.abs()).fold(1e-30f32, f32::max) as f64;
            for t in 0..mk::UPPER {
                mm.check(a.k[t] as f64, b.k[t] as f64, ks, GPU_RTOL, || {
                    format!("case {c} k[{t}]")
                });
            }
            for t in 0..12 {
                mm.check(a.fnet[t] as f64, b.fnet[t] as f64, fs, GPU_RTOL, || {
                    format!("case {c} fnet[{t}]")
                });
            }
            mm.check(a.n_active as f64, b.n_active as f64, 1.0, 0.5, || {
                format!("case {c} active")
            });
            // The same slices in compression, not merely as many (issue 27 item 6).
            mm.check(a.active_set as f64, b.active_set as f64, 1.0, 0.5, || {
                format!("case {c} active set")
            });
        }
        for (j, (a, b)) in bg.slice_out.iter().zip(&bt.slice_out).enumerate() {
            mm.check(a.delta as f64, b.delta as f64, 30.0, GPU_RTOL, || {
                format!("slice {j} delta")
            });
            mm.check(a.load as f64, b.load as f64, 4e8 * 30e-6, GPU_RTOL, || {
                format!("slice {j} load")
            });
        }
    }
    mm.finish();
}

// ---------------------------------------------------------------- backends
/// The backend trait on the GPU gives the CPU twin backend's answers (SI), errors
/// included (a journal outside the clearance, a NaN input).
#[test]
fn gpu_backend_matches_twin_backend() {
    let Some(mut g) = gpu("gpu_backend_matches_twin_backend") else {
        return;
    };
    // Bindings capped at 200 slices: the 30 mesh cases below (0–200 slices each)
    // run in several submissions, as a batch beyond the device's binding limit (32
    // bearings: their warm fields, 32 × 72 × 4 B, fit under the cap too).
    g.set_max_binding_bytes(200 * std::mem::size_of::<MeshSlice>() as u64);
    let mut gb = GpuBackend::with_executor(g);
    let mut tb = TwinBackend::new();
    let mut rng = Rng::new("gpu_backend_matches_twin_backend");
    let bearings: Vec<Bearing> = (0..32).map(|i| random_bearing(&mut rng, i)).collect();
    gb.set_bearings(&bearings).expect("gpu slots");
    tb.set_bearings(&bearings).expect("twin slots");
    let slots: Vec<usize> = (0..32).rev().step_by(2).collect();
    let mut queries: Vec<BearingQuery> = slots
        .iter()
        .map(|&s| random_query(&mut rng, &bearings[s], s, true))
        .collect();
    queries[3].pos = [2.0 * bearings[slots[3]].clearance, 0.0];
    queries[5].vel[1] = f64::NAN;
    let mesh: Vec<(Vec<Slice>, Vec12)> = random_mesh(&mut rng, 30)
        .into_iter()
        .map(|(mut s, x)| {
            s.truncate(200);
            (s, x)
        })
        .collect();
    let mq: Vec<MeshQuery<'_>> = mesh.iter().map(|(s, x)| MeshQuery { slices: s, x: *x }).collect();
    let mut go: Vec<_> = (0..slots.len()).map(|_| Ok(Default::default())).collect();
    let mut to: Vec<_> = (0..slots.len()).map(|_| Ok(Default::default())).collect();
    let mut gm = vec![Default::default(); mq.len()];
    let mut tm = vec![Default::default(); mq.len()];
    let subs = gb.executor_mut().timings.submissions;
    gb.evaluate(&slots, &queries, &mut go, &mq, &mut gm);
    let subs = gb.executor_mut().timings.submissions - subs;
    assert!(gb.last_error().is_none(), "{:?}", gb.last_error());
    let total: usize = mesh.iter().map(|m| m.0.len()).sum();
    assert!(
        subs as usize >= total.div_ceil(200),
        "{subs} submissions for {total} slices"
    );
    tb.evaluate(&slots, &queries, &mut to, &mq, &mut tm);
    let mut m = Mismatches::new("gpu backend vs twin backend");
    for (i, (a, b)) in go.iter().zip(&to).enumerate() {
        match (a, b) {
            (Ok(a), Ok(b)) => {
                let s = b.force[0].hypot(b.force[1]);
                for k in 0..2 {
                    m.check(a.force[k], b.force[k], s, GPU_RTOL, || format!("query {i} force"));
                }
            }
            (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string()),
            _ => panic!("query {i}: gpu {a:?} vs twin {b:?}"),
        }
    }
    assert!(go[3].is_err() && go[5].is_err());
    for (a, b) in gm.iter().zip(&tm) {
        assert_eq!((a.active, a.active_set), (b.active, b.active_set));
        let s = b.stiffness.abs().max().max(1.0);
        m.check((a.stiffness - b.stiffness).abs().max(), 0.0, s, GPU_RTOL, || {
            "mesh K".into()
        });
    }
    m.finish();
}

// ---------------------------------------------------------------- whole run
/// 64 short cases of the paper spur rig (16 speeds × 2 bearing spacings × 2 tip
/// reliefs), on the GPU backend and on the f64 CPU backend. Shortened to keep the
/// test near a minute on lavapipe with 2 cores: 3 mesh periods of 32 steps, the
/// last one as the output window, and the gauges moved to pinion tooth 2, which is
/// in mesh during that window (the rig's own gauge teeth would come into mesh only
/// after z₁ mesh periods, leaving every coefficient at 0 and the test vacuous).
#[test]
fn whole_run_gpu_matches_cpu() {
    let Some(g) = gpu("whole_run_gpu_matches_cpu") else {
        return;
    };
    let mut gb = GpuBackend::with_executor(g);
    let specs = whole_run_specs();
    let t0 = std::time::Instant::now();
    let gr = gearsweep::dynamics::run_batch(&specs, &mut gb, &Default::default());
    let tg = t0.elapsed().as_secs_f64();
    let t0 = std::time::Instant::now();
    let cr = gearsweep::dynamics::run_batch(&specs, &mut CpuBackend::new(), &Default::default());
    let tc = t0.elapsed().as_secs_f64();
    eprintln!(
        "whole run: {} cases, gpu backend {tg:.1} s, cpu backend {tc:.1} s",
        specs.len()
    );
    let mut m = Mismatches::new("whole run: dynamic coefficients (and DTE, eccentricities) gpu vs cpu");
    let mut failed = 0;
    for (i, ((a, _), (b, _))) in gr.iter().zip(&cr).enumerate() {
        assert_eq!(
            a.status == "ok",
            b.status == "ok",
            "case {i}: gpu `{}` vs cpu `{}`",
            a.status,
            b.status
        );
        if b.status != "ok" {
            failed += 1;
            continue;
        }
        for (k, (x, y)) in a.dynamic_coefficient.iter().zip(&b.dynamic_coefficient).enumerate() {
            assert!(*y > 0.1, "case {i} gauge {k}: coefficient {y} (gauge not loaded?)");
            m.check(*x, *y, y.abs(), 1e-3, || format!("case {i} gauge {k}"));
        }
        m.check(a.dte_rms_um, b.dte_rms_um, b.dte_rms_um.abs(), 1e-3, || {
            format!("case {i} DTE rms")
        });
        for (k, (x, y)) in a.bearings.iter().zip(&b.bearings).enumerate() {
            m.check(
                x.eccentricity_ratio,
                y.eccentricity_ratio,
                y.eccentricity_ratio,
                1e-3,
                || format!("case {i} bearing {k} eccentricity"),
            );
        }
    }
    eprintln!(
        "{failed} cases failed on both backends; case 0 coefficients gpu {:?} cpu {:?}",
        gr[0].0.dynamic_coefficient, cr[0].0.dynamic_coefficient
    );
    m.finish();
}

fn whole_run_specs() -> Vec<gearsweep::dynamics::CaseSpec> {
    use gearsweep::config::{builtin, BuiltinRig};
    let mut cfg = builtin(BuiltinRig::PaperSpur);
    cfg.simulation.mesh_periods = 3;
    cfg.simulation.output_periods = 1;
    cfg.simulation.steps_per_mesh_period = 32;
    for g in &mut cfg.gears.gauges {
        g.tooth = 2;
    }
    let torque = cfg.operating.torque_n_m;
    let mut specs = Vec::new();
    for relief in [0.0, 20.0] {
        let mut c = cfg.clone();
        c.gears.pinion.tip_relief.amplitude_um = relief;
        c.gears.gear.tip_relief.amplitude_um = relief;
        for spacing in [cfg.shafts.bearing_spacing_mm, 0.75 * cfg.shafts.bearing_spacing_mm] {
            for k in 0..16 {
                let w = 100.0 + 35.0 * k as f64;
                specs.push(gearsweep::dynamics::CaseSpec::new(&c, w, torque, spacing));
            }
        }
    }
    specs
}

#[test]
fn a_slot_queried_twice_in_one_submission_is_refused() {
    // Two queries of one slot in one submission would race on its warm field on a
    // device: the batch backends answer the second with an error naming the slot and
    // answer the others normally; the next call may query the slot again.
    let mut tb = TwinBackend::new();
    let mut rng = Rng::new("a_slot_queried_twice_in_one_submission_is_refused");
    let bearings: Vec<Bearing> = (0..3).map(|i| random_bearing(&mut rng, i)).collect();
    tb.set_bearings(&bearings).expect("twin slots");
    let slots = [0usize, 1, 0, 2];
    let queries: Vec<BearingQuery> = slots
        .iter()
        .map(|&s| random_query(&mut rng, &bearings[s], s, false))
        .collect();
    let mut out: Vec<_> = (0..slots.len()).map(|_| Ok(Default::default())).collect();
    tb.evaluate(&slots, &queries, &mut out, &[], &mut []);
    assert!(out[0].is_ok() && out[1].is_ok() && out[3].is_ok());
    let e = out[2].as_ref().expect_err("duplicate slot").to_string();
    assert!(e.contains("slot 0") && e.contains("twice"), "{e}");
    tb.evaluate(&slots[2..3], &queries[2..3], &mut out[..1], &[], &mut []);
    assert!(out[0].is_ok(), "a later call queries the slot again");
}

/// The executors themselves refuse a batch naming one slot twice (issue 27: the guard
/// lived only in `BatchBackend`, so an executor driven directly raced two queries on
/// one warm field): the twin and, where there is an adapter, the GPU executor; a later
/// batch naming each slot once runs (the check's scratch is cleared).
#[test]
fn executors_refuse_a_batch_naming_a_slot_twice() {
    let mut rng = Rng::new("executors_refuse_a_batch_naming_a_slot_twice");
    let f = random_fields(&mut rng, 3);
    let mut twice = f.kq.clone();
    twice.push(f.kq[1]);
    let mut execs: Vec<Box<dyn KernelExecutor>> = vec![Box::new(TwinKernels::new())];
    if let Some(g) = gpu("executors_refuse_a_batch_naming_a_slot_twice") {
        execs.push(Box::new(g));
    }
    for exec in &mut execs {
        exec.set_slots(DEFAULT_NODES as u32, &f.slots).expect("slots");
        let mut b = KernelBatch {
            queries: twice.clone(),
            ..Default::default()
        };
        let e = exec.run(&mut b).expect_err("slot 1 named twice").to_string();
        assert!(
            e.contains("queries 1 and 3") && e.contains("slot 1"),
            "{}: {e}",
            exec.name()
        );
        let mut b = KernelBatch {
            queries: f.kq.clone(),
            ..Default::default()
        };
        exec.run(&mut b).unwrap_or_else(|e| panic!("{}: {e}", exec.name()));
        assert_eq!(b.reynolds_out.len(), 3);
    }
}

// ---------------------------------------------------------------- mesh slices per step
/// Runs `steps` (random cases) of `iters` Newton iterations each on `b`; the cases
/// state moves by a few nm/nrad per iteration and whose slices are re-drawn per step;
/// from the second iteration on only every other case is queried (as a lockstep batch
/// drops converged cases). With `pin`, each step starts with `mesh_step`. Returns
/// every answer.
fn mesh_iterations(
    b: &mut dyn Backend,
    pin: bool,
    steps: &[Vec<(Vec<Slice>, Vec12)>],
    iters: usize,
) -> Vec<gearsweep::backend::MeshAnswer> {
    let mut all = Vec::new();
    for step in steps {
        let mut m = step.clone();
        let step_q: Vec<MeshQuery<'_>> = m.iter().map(|(s, x)| MeshQuery { slices: s, x: *x }).collect();
        if pin {
            b.mesh_step(&step_q);
        }
        drop(step_q);
        for it in 0..iters {
            for (c, (_, x)) in m.iter_mut().enumerate() {
                x[0] += 3e-9 * (c % 5) as f64;
                x[5] += 2e-8 * it as f64;
                x[11] -= 1.5e-8 * (c % 3) as f64;
            }
            let q: Vec<MeshQuery<'_>> = m
                .iter()
                .enumerate()
                .filter(|(c, _)| it == 0 || c % 2 == 1)
                .map(|(_, (s, x))| MeshQuery { slices: s, x: *x })
                .collect();
            let mut out = vec![Default::default(); q.len()];
            b.evaluate(&[], &[], &mut [], &q, &mut out);
            all.extend(out);
        }
    }
    if pin {
        b.mesh_step(&[]);
    }
    all
}

/// The step's slices uploaded once (`mesh_step`) and only states and gaps per Newton
/// iteration give bit-identical K_M, F_M and counts to uploading everything per
/// iteration: the kernel reads the same f32 values either way (the contract, no
/// tolerance), on the CPU twins and on the GPU (lavapipe in CI).
#[test]
fn mesh_slices_uploaded_once_per_step_give_identical_answers() {
    let mut rng = Rng::new("mesh_slices_uploaded_once_per_step_give_identical_answers");
    let steps: Vec<_> = (0..3).map(|_| random_mesh(&mut rng, 40)).collect();
    let mut t1 = TwinBackend::new();
    let mut t2 = TwinBackend::new();
    let a = mesh_iterations(&mut t1, false, &steps, 3);
    let b = mesh_iterations(&mut t2, true, &steps, 3);
    assert_eq!(a.len(), 3 * (40 + 20 + 20));
    assert!(a.iter().any(|m| m.active > 0) && a.iter().any(|m| m.active == 0));
    if let Some(i) = (0..a.len()).find(|&i| a[i] != b[i]) {
        panic!(
            "twin: pinned slices changed answer {i}: active {} vs {}, force {:?} vs {:?}",
            a[i].active,
            b[i].active,
            a[i].force.as_slice(),
            b[i].force.as_slice()
        );
    }
    let Some(g) = gpu("mesh_slices_uploaded_once_per_step_give_identical_answers") else {
        return;
    };
    let mut gb = GpuBackend::with_executor(g);
    let gp = mesh_iterations(&mut gb, true, &steps, 3);
    let up_pinned = gb.executor_mut().timings.slice_upload_bytes;
    let Some(g) = gpu("mesh_slices_uploaded_once_per_step_give_identical_answers") else {
        return;
    };
    let mut gb2 = GpuBackend::with_executor(g);
    let gu = mesh_iterations(&mut gb2, false, &steps, 3);
    let up_each = gb2.executor_mut().timings.slice_upload_bytes;
    assert!(gp == gu, "gpu: pinned slices changed an answer");
    // Once per step (3 uploads of 40 cases) instead of once per call (3 × (40 + 20 + 20)).
    assert!(
        up_pinned > 0 && 2 * up_each > 3 * up_pinned,
        "slice bytes uploaded: {up_pinned} pinned vs {up_each} per iteration"
    );
    // No per-slice outputs are read back unless asked.
    assert!(gb.batch().slice_out.is_empty());
}

/// Per-slice outputs come back only when asked (`set_slice_outputs`), and then match
/// the twin's; the per-case answers are the same with or without them.
#[test]
fn slice_outputs_only_when_asked() {
    let Some(g) = gpu("slice_outputs_only_when_asked") else {
        return;
    };
    let mut gb = GpuBackend::with_executor(g);
    let mut tb = TwinBackend::new();
    let mut rng = Rng::new("slice_outputs_only_when_asked");
    let m = random_mesh(&mut rng, 20);
    let q: Vec<MeshQuery<'_>> = m.iter().map(|(s, x)| MeshQuery { slices: s, x: *x }).collect();
    let total: usize = m.iter().map(|c| c.0.len()).sum();
    let mut off = vec![Default::default(); q.len()];
    let r0 = gb.executor_mut().timings.readback_bytes;
    gb.mesh_contact(&q, &mut off);
    let r_off = gb.executor_mut().timings.readback_bytes - r0;
    assert!(gb.batch().slice_out.is_empty());
    assert_eq!(r_off as usize, q.len() * std::mem::size_of::<mk::MeshOut>());
    gb.set_slice_outputs(true);
    tb.set_slice_outputs(true);
    let mut on = vec![Default::default(); q.len()];
    let mut tw = vec![Default::default(); q.len()];
    gb.mesh_contact(&q, &mut on);
    tb.mesh_contact(&q, &mut tw);
    assert!(off == on, "asking for slice outputs changed a per-case answer");
    assert_eq!(gb.batch().slice_out.len(), total);
    let mut mm = Mismatches::new("slice outputs: gpu vs twin");
    for (j, (a, b)) in gb.batch().slice_out.iter().zip(&tb.batch().slice_out).enumerate() {
        mm.check(a.delta as f64, b.delta as f64, 30.0, GPU_RTOL, || {
            format!("slice {j} delta")
        });
    }
    mm.finish();
}
