//! Throughput of the batch kernels (issue 6): the f32 CPU twins (serial) and, when an
//! adapter is found, the WGSL kernels through the wgpu executor, on batches of the
//! paper's pinion bearing and of random mesh cases. The device is built outside the
//! timed closures. `GEARSWEEP_BENCH_QUICK=1` shrinks the run to a smoke test (small
//! batches, short measurements); without an adapter the GPU group is left out and
//! says so (benches are not tests).

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use gearsweep::backend::reynolds_pack as rp;
use gearsweep::bearing::{Bearing, DEFAULT_NODES};
use gearsweep::gpu::KernelExecutor;
use gearsweep::gpu::{AdapterChoice, GpuContext, GpuKernels};
use gearsweep::kernels::mesh_contact::{MeshCase, MeshSlice};
use gearsweep::kernels::reynolds::{self as rk, ReynoldsQuery};
use gearsweep::kernels::{KernelBatch, TwinKernels};
use std::time::Duration;

fn pinion_bearing() -> Bearing {
    gearsweep::samples::paper_pinion_bearing()
}

fn reynolds_batch(n: usize) -> (Vec<rk::ReynoldsSlot>, Vec<ReynoldsQuery>) {
    let b = pinion_bearing();
    let slot = rp::slot_of(&b, DEFAULT_NODES).unwrap();
    let c = b.clearance;
    let q = (0..n)
        .map(|i| {
            let a = 1.3 + 0.01 * (i % 97) as f64;
            let e = 0.3 + 0.5 * (i % 13) as f64 / 13.0;
            let bq = gearsweep::backend::BearingQuery {
                pos: [e * c * a.cos(), -e * c * a.sin()],
                vel: [0.01 * c * 550.0, 0.0],
                omega: 550.0,
                mu: 0.025,
                jacobian: false,
            };
            rp::prepare(&b, i as u32, &bq).unwrap().0
        })
        .collect();
    (vec![slot; n], q)
}

fn mesh_batch(n: usize) -> (Vec<MeshCase>, Vec<MeshSlice>, Vec<f32>) {
    let per = 60;
    let mut cases = Vec::with_capacity(n);
    let mut slices = Vec::with_capacity(n * per);
    let mut gaps = Vec::with_capacity(n * per);
    for c in 0..n {
        cases.push(MeshCase {
            first: (c * per) as u32,
            count: per as u32,
            gap_first: (c * per) as u32,
            flags: 0,
            x: [1.0, 2.0, 0.0, 10.0, -5.0, 30.0, -1.0, -2.0, 0.0, 3.0, 2.0, 40.0],
        });
        for j in 0..per {
            let t = j as f32 / per as f32;
            slices.push(MeshSlice {
                v: [0.34, 0.94, 0.0, 0.0, 0.0, 0.04, -0.34, -0.94, 0.0, 0.0, 0.0, 0.05],
                stiffness: 100.0 + 50.0 * t,
            });
            gaps.push(5.0 * t);
        }
    }
    (cases, slices, gaps)
}

/// A benchmark group of 10 samples (shortened warm-up and measurement when `quick`).
fn group<'a>(
    c: &'a mut Criterion,
    name: &str,
    quick: bool,
) -> criterion::BenchmarkGroup<'a, criterion::measurement::WallTime> {
    let mut g = c.benchmark_group(name);
    if quick {
        g.warm_up_time(Duration::from_millis(100))
            .measurement_time(Duration::from_millis(300));
    }
    g.sample_size(10);
    g
}

/// The host packing of `n` paper-rig mesh cases (80 slices each at ξ = 0.3) by the
/// batch backend: per step the static slices, per Newton iteration the states and
/// gaps (rayon from `mesh_pack::PARALLEL_CASES` cases on).
fn pack_group(c: &mut Criterion, sizes: &[usize], quick: bool) {
    use gearsweep::backend::mesh_pack as mp;
    use gearsweep::backend::MeshQuery;
    let mut g = group(c, "mesh_pack", quick);
    let cfg = gearsweep::config::builtin(gearsweep::config::BuiltinRig::PaperSpur);
    let mesh = gearsweep::gear::MeshModel::new(&cfg, cfg.operating.torque_n_m).unwrap();
    let slices = mesh.slices_at(0.3);
    let x = gearsweep::gear::Vec12::from_fn(|i, _| if i == 5 { 1e-4 } else { 1e-7 * i as f64 });
    for &n in sizes {
        let q: Vec<MeshQuery<'_>> = (0..n).map(|_| MeshQuery { slices: &slices, x }).collect();
        let (mut cases, mut s, mut gaps, mut refs) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(format!("static_slices_cases{n}"), |bb| {
            bb.iter(|| mp::pack_slices(&q, &mut s))
        });
        g.bench_function(format!("states_and_gaps_cases{n}"), |bb| {
            bb.iter(|| mp::pack_states(&q, &[], 0, &mut cases, &mut gaps, &mut refs))
        });
    }
    g.finish();
}

fn run_group(c: &mut Criterion, name: &str, exec: &mut dyn KernelExecutor, sizes: &[usize], quick: bool) {
    let mut g = group(c, name, quick);
    for &n in sizes {
        let (slots, queries) = reynolds_batch(n);
        exec.set_slots(DEFAULT_NODES as u32, &slots).unwrap();
        let mut b = KernelBatch {
            queries,
            ..Default::default()
        };
        exec.run(&mut b).unwrap(); // cold: fills the warm fields
        g.throughput(Throughput::Elements(n as u64));
        g.bench_function(format!("reynolds_warm_N{DEFAULT_NODES}_batch{n}"), |bb| {
            bb.iter(|| exec.run(&mut b).unwrap())
        });
        let (cases, slices, gaps) = mesh_batch(n);
        let ns = slices.len() as u64;
        let mut m = KernelBatch {
            cases,
            slices,
            gaps,
            ..Default::default()
        };
        g.throughput(Throughput::Elements(ns));
        g.bench_function(format!("mesh_contact_60slices_batch{n}"), |bb| {
            bb.iter(|| exec.run(&mut m).unwrap())
        });
        // A Newton iteration after the step's first: the static slices stay on the device.
        m.slices_resident = true;
        g.bench_function(format!("mesh_contact_60slices_resident_batch{n}"), |bb| {
            bb.iter(|| exec.run(&mut m).unwrap())
        });
    }
    g.finish();
}

fn bench(c: &mut Criterion) {
    let quick = std::env::var_os("GEARSWEEP_BENCH_QUICK").is_some();
    let sizes: &[usize] = if quick { &[1, 64] } else { &[1, 64, 1024, 8192] };
    let mut twin = TwinKernels::new();
    run_group(c, "kernels_twin", &mut twin, sizes, quick);
    let pack_sizes: &[usize] = if quick { &[64, 1024] } else { &[64, 1024, 8192, 65536] };
    pack_group(c, pack_sizes, quick);
    match GpuContext::new(&AdapterChoice::any()).and_then(GpuKernels::new) {
        Ok(mut g) => {
            let sizes: &[usize] = if quick { &[1, 64] } else { &[1, 64, 1024, 8192, 65536] };
            run_group(c, "kernels_gpu", &mut g, sizes, quick);
        }
        Err(e) => eprintln!("kernels_gpu: left out, no adapter: {e}"),
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
