//! Throughput of the Rhode–Li field solve and of a cold static equilibrium (issue 4):
//! targets ≤ 5 µs per warm-started solve at the default grid and ≤ 200 µs per cold
//! equilibrium, one core. `GEARSWEEP_BENCH_QUICK=1` shrinks the run to a smoke test.

use criterion::{criterion_group, criterion_main, Criterion};
use gearsweep::bearing::{static_equilibrium, Bearing, EquilibriumOptions, Method, ReynoldsSolver, DEFAULT_NODES};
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
