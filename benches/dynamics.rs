//! Cost of one coupled case (issue 5): the set-up (assembly, modal damping, static
//! start with the thermal loop) and the time stepping, measured as two run lengths so
//! that the per-case-step cost is their slope; the f64 mesh contact of one case, per
//! slice and by contact-line moments (issue 14); the per-case set-up cold and warm and
//! one full-model eigenproblem and one mesh rebuild of the static start (issue 14); the
//! integrator's per-step matrix–vector products at the paper rig's reduced size.
//! `GEARSWEEP_BENCH_QUICK=1` shrinks it.

use criterion::{criterion_group, criterion_main, Criterion};
use gearsweep::backend::CpuBackend;
use gearsweep::config::{builtin, BuiltinRig};
use gearsweep::dynamics::integrator::gemv_acc;
use gearsweep::dynamics::reduction::Reduced;
use gearsweep::dynamics::{run_case, shared_setup, static_start, CaseModel, CaseSpec, RunOptions};
use gearsweep::gear::{MeshModel, Slice, Vec12};
use gearsweep::shaft::modes::generalized_eigen;
use std::hint::black_box;
use std::time::Duration;

fn spec(periods: usize) -> CaseSpec {
    let mut cfg = builtin(BuiltinRig::PaperSpur);
    cfg.simulation.mesh_periods = periods;
    cfg.simulation.output_periods = periods / 2;
    CaseSpec::new(&cfg, 550.0, 1540.0, 640.0)
}

fn bench(c: &mut Criterion) {
    let quick = std::env::var_os("GEARSWEEP_BENCH_QUICK").is_some();
    let mut g = c.benchmark_group("dynamics");
    g.sample_size(10);
    if quick {
        g.warm_up_time(Duration::from_millis(100))
            .measurement_time(Duration::from_millis(500));
    } else {
        g.measurement_time(Duration::from_secs(20));
    }
    g.bench_function("setup_and_static_start", |b| {
        b.iter(|| {
            let mut m = CaseModel::new(&spec(8)).unwrap();
            black_box(static_start(&mut m).unwrap());
        })
    });
    // The per-case set-up (issue 14): the case model, the static start and the
    // Craig–Bampton reduction, cold (every shared cache emptied first: the two dense
    // eigenproblems and the static condensation are computed) and warm (the caches
    // hold the rig: what a speed sweep pays per case), and one dense generalised
    // eigenproblem of the full model (n ≈ 344).
    let setup = |s: &CaseSpec| {
        let mut m = CaseModel::new(s).unwrap();
        let st = static_start(&mut m).unwrap();
        let constant = &m.forces - &m.stiffness_couplings * &st.datum;
        black_box(Reduced::new(&m, &constant, 6000.0).unwrap());
    };
    g.bench_function("setup_cold", |b| {
        b.iter(|| {
            shared_setup::clear();
            setup(&spec(8))
        })
    });
    setup(&spec(8));
    let mut warm = spec(8);
    warm.config.operating.speed_rad_s = 500.0;
    g.bench_function("setup_warm_other_speed", |b| b.iter(|| setup(&warm)));
    {
        let m = CaseModel::new(&spec(8)).unwrap();
        let (kbar, _) = m.mesh.averaged_matrices(64).unwrap();
        let ksub = m.rig.subsystem_stiffness(&kbar);
        g.bench_function(format!("generalized_eigen_{}dofs", m.dofs()), |b| {
            b.iter(|| black_box(generalized_eigen(black_box(&m.mass), black_box(&ksub)).unwrap()))
        });
    }
    // One mesh rebuild of the static start (issue 14): the mesh element on a datum
    // whose centre distance moved by 10 µm, the tooth profiles cached — the pair
    // stiffness table on the profiles' cumulated section integrals.
    {
        let mut cfg = builtin(BuiltinRig::PaperSpur);
        MeshModel::new(&cfg, 1540.0).unwrap();
        cfg.gears.centre_distance_mm += 0.01;
        g.bench_function("mesh_rebuild_moved_centre_distance", |b| {
            b.iter(|| black_box(MeshModel::new(black_box(&cfg), 1540.0).unwrap()))
        });
    }
    for periods in [8usize, 40] {
        g.bench_function(format!("run_case_{}_steps", periods * 64), |b| {
            b.iter(|| {
                let mut backend = CpuBackend::new();
                black_box(run_case(&spec(periods), &mut backend, &RunOptions::default()))
            })
        });
    }
    // The f64 mesh contact of one case (the CPU backend's per-iteration mesh call): the
    // paper rig's slices at ξ = 0.3 at the quasi-static contact of the design torque.
    let m = CaseModel::new(&spec(8)).unwrap();
    let qs = m.mesh.quasi_static(0.3, m.mesh.design_force()).unwrap();
    let slices: Vec<Slice> = qs.slices.iter().map(|(s, _)| s.clone()).collect();
    let mut x = Vec12::zeros();
    x[5] = qs.transmission_error / m.mesh.geometry.pinion.rb();
    g.bench_function(format!("mesh_contact_f64_{}slices", slices.len()), |b| {
        b.iter(|| black_box(MeshModel::contact_matrices(black_box(&slices), black_box(&x))))
    });
    // The same contact by contact-line moments (what the CPU backend evaluates).
    g.bench_function(format!("mesh_contact_by_lines_f64_{}slices", slices.len()), |b| {
        b.iter(|| black_box(MeshModel::contact_matrices_by_lines(black_box(&slices), black_box(&x))))
    });
    // The integrator's per-step products at the paper rig's reduced size m (550 rad/s,
    // the run's modal cut-off max(4 f_mesh, 6 kHz)): the prediction's m × 2m product
    // [S⁻¹M | S⁻¹C′] [w_M; w_C] and the closing's m × 20 Φ f, register-blocked.
    {
        let mut cm = CaseModel::new(&spec(8)).unwrap();
        let st = static_start(&mut cm).unwrap();
        let constant = &cm.forces - &cm.stiffness_couplings * &st.datum;
        let f_mesh = cm.rig.teeth[0] as f64 * cm.speed / (2.0 * std::f64::consts::PI);
        let n = Reduced::new(&cm, &constant, (4.0 * f_mesh).max(6000.0)).unwrap().size();
        for k in [2 * n, 20] {
            let a: Vec<f64> = (0..n * k).map(|i| ((i * 7919) % 1013) as f64 * 1e-3 - 0.5).collect();
            let xv: Vec<f64> = (0..k).map(|i| i as f64 * 1e-2).collect();
            let mut y = vec![0.0; n];
            g.bench_function(format!("stepping_gemv_{n}x{k}"), |b| {
                b.iter(|| gemv_acc(black_box(&mut y), black_box(&a), black_box(&xv)))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
