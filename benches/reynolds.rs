//! Throughput of the Rhode–Li field solve and of a cold static equilibrium (issue 4):
//! targets ≤ 5 µs per warm-started solve at the default grid and ≤ 200 µs per cold
//! equilibrium, one core; and (issue 29) the same warm solve and tangent of the 2-D
//! mass-conserving film (`MassConservingFilm`, JFO p–θ, default 72 × 21 grid), the
//! cost that decides what the 2-D model would cost per case-step.
//! `GEARSWEEP_BENCH_QUICK=1` shrinks the run to a smoke test.

use criterion::{criterion_group, criterion_main, Criterion};
use gearsweep::bearing::{
    static_equilibrium, Bearing, EquilibriumOptions, Journal, MassConservingFilm, Method, ReynoldsSolver, Squeeze,
    DEFAULT_FILM_GRID, DEFAULT_NODES,
};
use std::hint::black_box;
use std::time::Duration;

fn pinion_bearing() -> Bearing {
    gearsweep::samples::paper_pinion_bearing()
}

fn bench(c: &mut Criterion) {
    let quick = std::env::var_os("GEARSWEEP_BENCH_QUICK").is_some();
    let mut g = c.benchmark_group("reynolds");
    if quick {
        g.warm_up_time(Duration::from_millis(100))
            .measurement_time(Duration::from_millis(300))
            .sample_size(10);
    }
    let cl = 75e-6;
    let (omega, mu) = (550.0, 0.025);
    // Warm-started solve: the journal moves by 1e-4 c between calls, as between Newton
    // iterations of the dynamics, with a squeeze velocity.
    let mut s = ReynoldsSolver::new(pinion_bearing(), DEFAULT_NODES, Method::ActiveSet).unwrap();
    let base = [0.12 * cl, -0.30 * cl];
    let mut k = 0u64;
    g.bench_function(format!("warm_solve_N{DEFAULT_NODES}"), |b| {
        b.iter(|| {
            k += 1;
            let d = if k % 2 == 0 { 1e-4 * cl } else { -1e-4 * cl };
            let pos = [base[0] + d, base[1] - d];
            black_box(s.force(black_box(pos), [1e-4, -2e-4], omega, mu).unwrap())
        })
    });
    // Analytic tangent on the converged cavitated set (what a bearing Jacobian costs on
    // the CPU backend), after the same warm solve.
    g.bench_function(format!("warm_solve_and_tangent_N{DEFAULT_NODES}"), |b| {
        b.iter(|| {
            k += 1;
            let d = if k % 2 == 0 { 1e-4 * cl } else { -1e-4 * cl };
            let pos = [base[0] + d, base[1] - d];
            black_box(s.force(black_box(pos), [1e-4, -2e-4], omega, mu).unwrap());
            black_box(s.tangent(omega, mu).unwrap())
        })
    });
    // The 2-D mass-conserving film at the same journal states (warm: its partition and
    // field carried from the previous call).
    let mut f2 = MassConservingFilm::with_defaults(pinion_bearing()).unwrap();
    let (nt, nz) = DEFAULT_FILM_GRID;
    let journal = |k: u64| {
        let d = if k % 2 == 0 { 1e-4 * cl } else { -1e-4 * cl };
        Journal {
            pos: [base[0] + d, base[1] - d],
            tilt: [0.0; 2],
            vel: [1e-4, -2e-4],
        }
    };
    g.bench_function(format!("jfo2d_warm_solve_{nt}x{nz}"), |b| {
        b.iter(|| {
            k += 1;
            black_box(
                f2.solve(black_box(&journal(k)), omega, mu, Squeeze::QuasiStatic)
                    .unwrap(),
            )
        })
    });
    g.bench_function(format!("jfo2d_warm_solve_and_tangent_{nt}x{nz}"), |b| {
        b.iter(|| {
            k += 1;
            let j = journal(k);
            black_box(f2.solve(black_box(&j), omega, mu, Squeeze::QuasiStatic).unwrap());
            black_box(f2.tangent(&j, omega, mu).unwrap())
        })
    });
    let opts = EquilibriumOptions::default();
    g.bench_function(format!("cold_equilibrium_N{DEFAULT_NODES}"), |b| {
        b.iter(|| {
            let mut s = ReynoldsSolver::new(pinion_bearing(), DEFAULT_NODES, Method::ActiveSet).unwrap();
            black_box(static_equilibrium(&mut s, [0.0, -2610.0], omega, mu, &opts, None).unwrap())
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
