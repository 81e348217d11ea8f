//! The 2-D mass-conserving film kernel (issue 29): its f32 CPU twin against the f64
//! solver of src/bearing/film2d (the same discrete problem, solved by banded LU
//! partitions there and by red–black relaxation here), and the WGSL kernel on the GPU
//! (lavapipe in CI) against the twin.

#[path = "common/jfo.rs"]
mod jfo;

use gearsweep::backend::film_pack::{force_of, query_of, slot_of};
use gearsweep::bearing::{Bearing, FilmForce, MassConservingFilm};
use gearsweep::gpu::{AdapterChoice, FilmKernel, GpuContext};
use gearsweep::kernels::film2d::{film2d_twin, FilmOut, FilmQuery, FilmSlot, FILM_NO_STORE, FILM_OK, MAX_FILM_NODES};

const OMEGA: f64 = 550.0; // rad/s, the paper's pinion speed
const MU: f64 = 0.025; // Pa·s

/// The paper's pinion bearing (D 70, L 50 mm, c 75 µm, 30° groove at 1 bar) with the
/// groove at +y, opposite a load along −y.
fn paper_bearing() -> Bearing {
    Bearing::new(
        "B1",
        0.070,
        0.050,
        75e-6,
        std::f64::consts::FRAC_PI_2,
        30f64.to_radians(),
        1e5,
    )
    .unwrap()
}

/// Journal states across the operating range: ε 0.2–0.85 at the attitude angles a
/// plain bearing takes there (load along −y), with a squeeze velocity of 10⁻³ c·ω.
fn states() -> Vec<([f64; 2], [f64; 2])> {
    let c = paper_bearing().clearance;
    [(0.2, 70.0), (0.3, 69.0), (0.5, 55.0), (0.7, 40.0), (0.85, 30.0)]
        .into_iter()
        .map(|(eps, att): (f64, f64)| {
            let a = (att - 90.0).to_radians();
            (
                [eps * c * a.cos(), eps * c * a.sin()],
                [1e-3 * c * OMEGA, -0.5e-3 * c * OMEGA],
            )
        })
        .collect()
}

/// Cold fields: P̂ = 0, s = 1 in every slot.
fn cold(slots: usize) -> Vec<f32> {
    let mut f = vec![0.0f32; 2 * MAX_FILM_NODES * slots];
    for x in f.chunks_mut(2 * MAX_FILM_NODES) {
        x[MAX_FILM_NODES..].iter_mut().for_each(|v| *v = 1.0);
    }
    f
}

/// The queries of `states()`, one slot each, and their rate scales.
fn queries(b: &Bearing) -> (Vec<FilmQuery>, Vec<f64>) {
    states()
        .into_iter()
        .enumerate()
        .map(|(i, (pos, vel))| query_of(b, i as u32, pos, vel, OMEGA, MU))
        .unzip()
}

/// Parity of the twin with the f64 solver: on the same grid (72 × 21) and the same
/// discrete balances, the f32 red–black relaxation stopped at a sweep change of 10⁻⁶
/// (of the field's peak, at least 1) gives the f64 partition solution's force within
/// 2·10⁻⁴ (measured: ≤ 4·10⁻⁵ over ε 0.2–0.85) and converges (status OK) cold and
/// warm, the warm start taking fewer sweeps than the cold one.
#[test]
fn the_twin_solves_the_f64_films_discrete_problem() {
    let b = paper_bearing();
    let slot = slot_of(&b, 72, 21).unwrap();
    let (qs, scales) = queries(&b);
    let slots = vec![slot; qs.len()];
    let mut fields = cold(qs.len());
    let mut out = vec![FilmOut::default(); qs.len()];
    film2d_twin(&slots, &qs, &mut fields, &mut out);
    let mut bad = Vec::new();
    for (i, (pos, vel)) in states().into_iter().enumerate() {
        let mut film = MassConservingFilm::new(b.clone(), 72, 21).unwrap();
        let r = FilmForce::force(&mut film, pos, vel, OMEGA, MU).unwrap();
        let f = force_of(&out[i], &b, 72, MU, scales[i]);
        let err = (f[0] - r.force[0]).hypot(f[1] - r.force[1]) / r.force[0].hypot(r.force[1]);
        eprintln!(
            "state {i}: f64 {:?} N, twin {f:?} N, rel {err:.1e}, {} sweeps cold",
            r.force, out[i].sweeps
        );
        if err > 2e-4 || out[i].status != FILM_OK {
            bad.push(format!("state {i}: rel {err:e}, status {}", out[i].status));
        }
    }
    // Warm: the journal moved by 10⁻⁴ c, each slot from its own field.
    let cold_sweeps: Vec<u32> = out.iter().map(|o| o.sweeps).collect();
    let moved: Vec<FilmQuery> = qs.iter().map(|q| FilmQuery { ex: q.ex + 1e-4, ..*q }).collect();
    film2d_twin(&slots, &moved, &mut fields, &mut out);
    for (i, o) in out.iter().enumerate() {
        if o.status != FILM_OK || o.sweeps >= cold_sweeps[i] {
            bad.push(format!(
                "state {i} warm: status {}, {} sweeps (cold {})",
                o.status, o.sweeps, cold_sweeps[i]
            ));
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
}

/// The WGSL kernel on the GPU against its twin on the same bytes, cold, warm, and warm
/// with a tangent's perturbed fields (two per slot, ±10⁻³ in X, solved in the second
/// dispatch from the field the first left, [`FILM_NO_STORE`]); then once more warm, so
/// a perturbed field that had overwritten its slot's field would show: forces within 10⁻⁴ (relative: the two paths differ by f32 rounding of cos/sin and
/// by FMA contraction, which can change the sweep the stop test fires at, each sweep
/// moving the force by < 10⁻⁵), peak pressure within 10⁻⁴, the same status, sweeps
/// within 10 %. Skips only with GEARSWEEP_ALLOW_NO_GPU=1 and no adapter.
#[test]
fn the_gpu_kernel_matches_its_twin() {
    let Some(ctx) = context() else {
        return;
    };
    let mut k = FilmKernel::new(ctx).unwrap();
    let b = paper_bearing();
    let slot: FilmSlot = slot_of(&b, 72, 21).unwrap();
    let (qs, _) = queries(&b);
    let slots = vec![slot; qs.len()];
    k.set_slots(&slots).unwrap();
    let mut fields = cold(qs.len());
    let mut twin = vec![FilmOut::default(); qs.len()];
    let mut bad = Vec::new();
    for (pass, dx) in [("cold", 0.0), ("warm", 1e-4), ("perturbed", 2e-4), ("after", 3e-4)] {
        let mut q: Vec<FilmQuery> = qs.iter().map(|q| FilmQuery { ex: q.ex + dx, ..*q }).collect();
        if pass == "perturbed" {
            for i in 0..qs.len() {
                for h in [1e-3, -1e-3] {
                    q.push(FilmQuery {
                        ex: q[i].ex + h,
                        flags: FILM_NO_STORE,
                        ..q[i]
                    });
                }
            }
        }
        twin.resize(q.len(), FilmOut::default());
        film2d_twin(&slots, &q, &mut fields, &mut twin);
        let gpu = k.solve_split(&q, qs.len()).unwrap();
        for (i, (g, t)) in gpu.iter().zip(&twin).enumerate() {
            let rel = (g.fx - t.fx).hypot(g.fy - t.fy) / t.fx.hypot(t.fy);
            let dp = (g.p_max - t.p_max).abs() / t.p_max;
            let ds = (g.sweeps as f32 - t.sweeps as f32).abs() / t.sweeps as f32;
            eprintln!(
                "{pass} {i}: gpu {} sweeps, twin {}, force rel {rel:.1e}",
                g.sweeps, t.sweeps
            );
            if rel > 1e-4 || dp > 1e-4 || g.status != t.status || ds > 0.1 {
                bad.push(format!(
                    "{pass} {i}: rel {rel:e}, peak {dp:e}, status {}/{}, sweeps {}/{}",
                    g.status, t.status, g.sweeps, t.sweeps
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
}

/// A GPU context on any adapter (lavapipe in CI); `None` (the test skips) only with
/// GEARSWEEP_ALLOW_NO_GPU=1 and no adapter.
fn context() -> Option<GpuContext> {
    match GpuContext::new(&AdapterChoice::any()) {
        Ok(c) => Some(c),
        Err(e) if std::env::var("GEARSWEEP_ALLOW_NO_GPU").as_deref() == Ok("1") => {
            eprintln!("SKIPPED (no GPU adapter): {e}");
            None
        }
        Err(e) => panic!("no GPU adapter: {e} (install mesa-vulkan-drivers or set GEARSWEEP_ALLOW_NO_GPU=1)"),
    }
}

/// `jfo_2d` cases on the GPU backend (lavapipe in CI): the film kernel in the batch
/// backend's submission, with the Reynolds-free bearings' tangents as perturbed fields,
/// in two pipeline halves on sibling executors (the default where the backend splits).
/// Two cases (300 and 550 rad/s) complete, with the dynamic coefficients, DTE rms and
/// eccentricities of the twin backend within 10⁻³ relative (tests/gpu.rs's whole-run
/// tolerance for the Rhode–Li kernel; the two paths differ by f32 rounding of cos/sin and
/// FMA contraction, which the fields above show at ≤ 6·10⁻⁶ of the force).
#[test]
fn jfo_2d_cases_run_on_the_gpu_backend() {
    use gearsweep::backend::{Backend, GpuBackend, TwinBackend};
    let Some(ctx) = context() else {
        return;
    };
    let mut gpu = GpuBackend::with_executor(gearsweep::gpu::GpuKernels::new(ctx).unwrap());
    assert!(gpu.split().is_some(), "the GPU backend splits (two halves)");
    let specs = jfo::cases(&[300.0, 550.0]);
    let g = gearsweep::dynamics::run_batch(&specs, &mut gpu, &Default::default());
    let t = gearsweep::dynamics::run_batch(&specs, &mut TwinBackend::new(), &Default::default());
    let mut bad = Vec::new();
    for (i, ((a, _), (b, _))) in g.iter().zip(&t).enumerate() {
        assert_eq!((a.status.as_str(), b.status.as_str()), ("ok", "ok"), "case {i}");
        let mut pairs: Vec<(String, f64, f64)> = a
            .dynamic_coefficient
            .iter()
            .zip(&b.dynamic_coefficient)
            .enumerate()
            .map(|(k, (x, y))| (format!("gauge {k}"), *x, *y))
            .collect();
        pairs.push(("DTE rms".into(), a.dte_rms_um, b.dte_rms_um));
        for (k, (x, y)) in a.bearings.iter().zip(&b.bearings).enumerate() {
            pairs.push((format!("bearing {k} ε"), x.eccentricity_ratio, y.eccentricity_ratio));
        }
        for (what, x, y) in pairs {
            if (x - y).abs() > 1e-3 * y.abs() {
                bad.push(format!("case {i} {what}: gpu {x} vs twin {y}"));
            }
        }
        eprintln!(
            "case {i}: gpu {:?} / twin {:?}",
            a.dynamic_coefficient, b.dynamic_coefficient
        );
    }
    assert!(bad.is_empty(), "{bad:#?}");
}

/// A film batch must list its storing fields first, each slot once among them, then
/// its perturbed fields ([`FILM_NO_STORE`], any number per slot): an executor refuses
/// any other order, a repeated storing slot and an undeclared slot, naming the query.
#[test]
fn a_film_batch_out_of_order_is_refused() {
    use gearsweep::kernels::{KernelBatch, TwinKernels};
    let b = paper_bearing();
    let slot = slot_of(&b, 72, 21).unwrap();
    let mut t = TwinKernels::new();
    t.set_film_slots(&[slot, slot]);
    let (qs, _) = queries(&b);
    let base = |s: u32| FilmQuery { slot: s, ..qs[0] };
    let perturbed = |s: u32| FilmQuery {
        flags: FILM_NO_STORE,
        ..base(s)
    };
    let run = |t: &mut TwinKernels, q: Vec<FilmQuery>, first: usize| {
        let mut batch = KernelBatch {
            film_queries: q,
            film_first: first,
            ..Default::default()
        };
        t.run(&mut batch)
            .map(|_| batch.film_out.len())
            .map_err(|e| e.to_string())
    };
    assert_eq!(
        run(&mut t, vec![base(0), base(1), perturbed(0), perturbed(0)], 2),
        Ok(4)
    );
    let e = run(&mut t, vec![base(0), perturbed(1), base(1)], 2).unwrap_err();
    assert!(e.contains("film query 1") && e.contains("does not store"), "{e}");
    let e = run(&mut t, vec![base(0), base(0)], 2).unwrap_err();
    assert!(e.contains("queries 0 and 1") && e.contains("slot 0"), "{e}");
    let e = run(&mut t, vec![base(0), perturbed(2)], 1).unwrap_err();
    assert!(e.contains("slot 2") && e.contains("2 slots"), "{e}");
}
