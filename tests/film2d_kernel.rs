//! The 2-D mass-conserving film kernel (issue 29): its f32 CPU twin against the f64
//! solver of src/bearing/film2d (the same discrete problem, solved by banded LU
//! partitions there and by red–black relaxation here), and the WGSL kernel on the GPU
//! (lavapipe in CI) against the twin.

use gearsweep::backend::film_pack::{force_of, query_of, slot_of};
use gearsweep::bearing::{Bearing, FilmForce, MassConservingFilm};
use gearsweep::gpu::{AdapterChoice, FilmKernel, GpuContext};
use gearsweep::kernels::film2d::{film2d_twin, FilmOut, FilmQuery, FilmSlot, FILM_OK, MAX_FILM_NODES};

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

/// The WGSL kernel on the GPU against its twin on the same bytes, cold and warm:
/// forces within 10⁻⁴ (relative: the two paths differ by f32 rounding of cos/sin and
/// by FMA contraction, which can change the sweep the stop test fires at, each sweep
/// moving the force by < 10⁻⁵), peak pressure within 10⁻⁴, the same status, sweeps
/// within 10 %. Skips only with GEARSWEEP_ALLOW_NO_GPU=1 and no adapter.
#[test]
fn the_gpu_kernel_matches_its_twin() {
    let ctx = match GpuContext::new(&AdapterChoice::any()) {
        Ok(c) => c,
        Err(e) if std::env::var("GEARSWEEP_ALLOW_NO_GPU").as_deref() == Ok("1") => {
            eprintln!("SKIPPED (no GPU adapter): {e}");
            return;
        }
        Err(e) => panic!("no GPU adapter: {e} (install mesa-vulkan-drivers or set GEARSWEEP_ALLOW_NO_GPU=1)"),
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
    for pass in ["cold", "warm"] {
        let q: Vec<FilmQuery> = qs
            .iter()
            .map(|q| FilmQuery {
                ex: q.ex + if pass == "warm" { 1e-4 } else { 0.0 },
                ..*q
            })
            .collect();
        film2d_twin(&slots, &q, &mut fields, &mut twin);
        let gpu = k.solve(&q).unwrap();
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
