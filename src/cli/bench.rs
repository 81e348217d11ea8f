//! `gearsweep bench --backend cpu|gpu|all [--sizes 1,64,1024,8192,65536] [--json]`:
//! throughput of the backends on batches of the paper rig's bearings and mesh.
//!
//! Rows `{backend, adapter, batch_size, reynolds_fields_per_s, mesh_slices_per_s,
//! case_steps_per_s}`:
//! - Reynolds fields/s: warm-started fields (no Jacobian) through `Backend::bearings`,
//!   the journal moved by 0.1 % of the clearance between calls (a Newton iteration);
//! - mesh slices/s: `Backend::mesh_contact` on the rig's slices at ξ = 0.3;
//! - case-steps/s: backend-bound step rate, one step = `Backend::mesh_step` (the
//!   step's slices, uploaded once) + 3 Newton iterations of `Backend::evaluate` with 4
//!   bearings (Jacobian) + 1 mesh case per case; the CPU Newton update and assembly
//!   are not included;
//! - gpu rows only: per-submission stage times (upload, encode + submit + wait,
//!   read-back, host packing/unpacking = CPU share) and, over the case-step
//!   measurement, bytes uploaded and read back per case-step and each stage's time per
//!   case-step;
//! - sweep cases/s and case-steps/s: a whole design-map sweep (spacing × tip relief,
//!   `--sweep-cases`, shortened runs) through the lockstep integrator on the backend,
//!   measured once per backend and repeated on its rows.
//!
//! `--pipeline-halves 1,2` and/or `--simulate-device-latency-us X`
//! `--simulate-device-fields-per-s Y` instead measure the overlap of host and device
//! (`bench_overlap.rs`).

use anyhow::{bail, Result};
use gearsweep::backend::{
    Backend, BearingAnswer, BearingQuery, CpuBackend, GpuBackend, HostTimings, MeshAnswer, MeshQuery,
};
use gearsweep::bearing::{Bearing, BearingError};
use gearsweep::gear::{MeshModel, Vec12};
use gearsweep::gpu::AdapterChoice;
use gearsweep::gpu::StageTimings;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `gearsweep bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// cpu, gpu or all.
    #[arg(long, default_value = "all")]
    backend: String,
    /// GPU adapter whose name contains NAME; env GEARSWEEP_ADAPTER.
    #[arg(long)]
    adapter: Option<String>,
    /// Longest wait for one GPU submission (s, default 120, at most 86400).
    #[arg(long)]
    device_timeout_s: Option<f64>,
    /// Batch sizes (comma-separated).
    #[arg(long, value_delimiter = ',', default_value = "1,64,1024,8192,65536")]
    sizes: Vec<usize>,
    /// Least wall time per measurement (s).
    #[arg(long, default_value_t = 0.5)]
    min_time_s: f64,
    /// Cases of the design-map sweep measured per backend (spacing × tip relief at
    /// 550 rad/s, shortened runs); 0 skips it.
    #[arg(long, default_value_t = 8)]
    sweep_cases: usize,
    /// Mesh periods of each sweep case (the output window is the last half).
    #[arg(long, default_value_t = 16)]
    sweep_mesh_periods: usize,
    /// Print JSON rows.
    #[arg(long)]
    json: bool,
    /// Measure case-steps without `mesh_step`: every Newton iteration uploads all
    /// mesh slices again (the path before the slices were kept per step; comparison).
    #[arg(long)]
    upload_slices_per_iteration: bool,
    /// Instead: the figures of one paper spur case at this pinion speed (rad/s): set-up
    /// cold and warm, stepping per case-step, the integrator's CPU share per case-step
    /// with an instantly answering backend (run under `taskset -c 1` for one core).
    #[arg(long)]
    paper_case: Option<f64>,
    /// Instead: bearing fields per second of both film models (rhode_li, jfo_2d) on the
    /// CPU backend, at `--sizes` cases of the paper rig's four bearings.
    #[arg(long)]
    films: bool,
    /// Instead: the overlap of host and device — the design-map batch (`--sweep-cases`,
    /// `--sweep-mesh-periods`) in lockstep as 1 and/or 2 halves that ping-pong, wall per
    /// case-step vs the sum of its stages (host + device wait), on `--backend gpu|twin`
    /// or the simulated device (answering from `--backend cpu|twin`, default cpu).
    #[arg(long, value_delimiter = ',')]
    pipeline_halves: Option<Vec<usize>>,
    /// The overlap bench on a simulated device (the kernels' CPU twins answering at a
    /// device's pace): its latency per submission (µs; default 0).
    #[arg(long)]
    simulate_device_latency_us: Option<f64>,
    /// The simulated device's Reynolds fields per second on its one queue (default:
    /// unlimited).
    #[arg(long)]
    simulate_device_fields_per_s: Option<f64>,
    /// Instead: list the adapters wgpu finds (name, driver, backend, device type,
    /// whether it is a software adapter) and exit.
    #[arg(long)]
    adapters: bool,
}

/// One adapter as `--adapters` lists it.
#[derive(Debug, serde::Serialize)]
struct AdapterRow {
    name: String,
    driver: String,
    driver_info: String,
    backend: String,
    device_type: String,
    /// A CPU (software) adapter such as lavapipe: no GPU figure can come from it.
    software: bool,
}

/// One row of the table.
#[derive(Debug, serde::Serialize)]
pub struct Row {
    backend: String,
    adapter: String,
    batch_size: usize,
    reynolds_fields_per_s: f64,
    mesh_slices_per_s: f64,
    case_steps_per_s: f64,
    /// Whole-run throughput of a design-map sweep on this backend (cases/s): static
    /// starts, CPU Newton updates and assembly included (NaN when not measured).
    sweep_cases_per_s: f64,
    /// The same in time steps per second over all cases of the sweep.
    sweep_case_steps_per_s: f64,
    /// GPU only (null on cpu), per submission of this batch size's measurements (ms):
    /// packing + `write_buffer`, encode + submit + device wait, read-back.
    upload_ms: f64,
    dispatch_wait_ms: f64,
    readback_ms: f64,
    /// GPU only, per submission (ms): the host's packing of the queries and
    /// unpacking of the answers (the CPU share behind the device).
    cpu_share_ms: f64,
    /// GPU only, over the case-step measurement: bytes written to the device per
    /// case-step (all inputs), of which static mesh slices, and bytes read back.
    upload_bytes_per_case_step: f64,
    slice_upload_bytes_per_case_step: f64,
    readback_bytes_per_case_step: f64,
    /// GPU only, over the case-step measurement, per case-step (µs): upload, encode +
    /// submit + wait, read-back, host packing + unpacking.
    case_step_upload_us: f64,
    case_step_dispatch_wait_us: f64,
    case_step_readback_us: f64,
    case_step_cpu_share_us: f64,
    /// GPU only: the most paper-spur cases (4 bearings, one mesh) one submission holds
    /// on this adapter, from its buffer limits and the per-case bytes of each buffer.
    max_cases_per_submission: Option<u64>,
}

/// The GPU backend's counters (executor stages, host packing).
type Counters = (StageTimings, HostTimings);

fn cpu_share(h: &HostTimings) -> f64 {
    h.pack_s + h.pack_slices_s + h.unpack_s
}

/// Runs a small design-map sweep (bearing spacing × pinion tip relief, 550 rad/s) of
/// `cases` cases, `periods` mesh periods each, in one lockstep batch on `b`.
/// Returns (cases/s, case-steps/s).
fn bench_sweep(b: &mut dyn Backend, cases: usize, periods: usize) -> Result<(f64, f64)> {
    use gearsweep::dynamics::{run_batch, CaseSpec, RunOptions};
    let mut cfg = gearsweep::config::builtin(gearsweep::config::BuiltinRig::PaperSpur);
    cfg.simulation.mesh_periods = periods.max(2);
    cfg.simulation.output_periods = (periods / 2).max(1);
    let specs: Vec<CaseSpec> = (0..cases)
        .map(|i| {
            let mut c = cfg.clone();
            c.gears.pinion.tip_relief.amplitude_um = 10.0 * (i % 5) as f64;
            let spacing = 320.0 + 80.0 * ((i / 5) % 5) as f64;
            CaseSpec::new(&c, 550.0, 1540.0, spacing)
        })
        .collect();
    let t0 = Instant::now();
    let results = run_batch(&specs, b, &RunOptions::default());
    let wall = t0.elapsed().as_secs_f64();
    let steps: usize = results.iter().map(|(r, _)| r.steps).sum();
    let failed = results.iter().filter(|(r, _)| r.status != "ok").count();
    if failed > 0 {
        eprintln!("bench sweep: {failed} of {cases} cases failed");
    }
    Ok((cases as f64 / wall, steps as f64 / wall))
}

/// Newton iterations per step of `case_steps_per_s`.
const NEWTON_PER_STEP: usize = 3;

fn timed(min_time: f64, mut f: impl FnMut(usize)) -> f64 {
    f(0); // cold call: buffers, warm fields
    let t0 = Instant::now();
    let mut reps = 0;
    while reps == 0 || t0.elapsed().as_secs_f64() < min_time {
        reps += 1;
        f(reps);
    }
    t0.elapsed().as_secs_f64() / reps as f64
}

fn bench_one<B: Backend + ?Sized>(
    b: &mut B,
    counters: impl Fn(&B) -> Option<Counters>,
    adapter: &str,
    kind: &str,
    n: usize,
    min_time: f64,
    per_iteration: bool,
) -> Result<Row> {
    let failed = |what: &str, e: &dyn std::fmt::Display| {
        eprintln!("{kind} batch {n}: {what} not measured: {e}");
        f64::NAN
    };
    let cfg = gearsweep::config::builtin(gearsweep::config::BuiltinRig::PaperSpur);
    let spec = gearsweep::dynamics::CaseSpec::new(
        &cfg,
        cfg.operating.speed_rad_s,
        cfg.operating.torque_n_m,
        cfg.shafts.bearing_spacing_mm,
    );
    let model = gearsweep::dynamics::CaseModel::new(&spec)?;
    let base: Vec<Bearing> = model.bearings.to_vec();
    let bearings: Vec<Bearing> = (0..4 * n).map(|i| base[i % 4].clone()).collect();
    b.set_bearings(&bearings)?;
    let omega = cfg.operating.speed_rad_s;
    let query = |i: usize, rep: usize, jac: bool| {
        let c = bearings[i].clearance;
        let a = 1.3 + 0.001 * (i % 97) as f64;
        let e = 0.5 + 0.2 * ((i % 13) as f64 / 13.0) + 1e-3 * (rep % 2) as f64;
        BearingQuery {
            pos: [e * c * a.cos(), -e * c * a.sin()],
            vel: [1e-3 * c * omega, -2e-3 * c * omega],
            omega,
            mu: 0.02,
            jacobian: jac,
        }
    };
    // Reynolds fields: n fields (slots 0..n).
    let slots: Vec<usize> = (0..n).collect();
    let mut out: Vec<Result<BearingAnswer, BearingError>> = (0..n).map(|_| Ok(BearingAnswer::default())).collect();
    let t_r = timed(min_time, |rep| {
        let q: Vec<BearingQuery> = (0..n).map(|i| query(i, rep, false)).collect();
        b.bearings(&slots, &q, &mut out);
    });
    let reynolds_fields_per_s = match out.iter().find_map(|o| o.as_ref().err()) {
        Some(e) => failed("Reynolds fields", e),
        None => n as f64 / t_r,
    };
    // Mesh slices.
    let mesh = MeshModel::new(&cfg, cfg.operating.torque_n_m)?;
    let slices = mesh.slices_at(0.3);
    let x = Vec12::from_fn(|i, _| if i == 5 { 1e-4 } else { 0.0 });
    let mq: Vec<MeshQuery<'_>> = (0..n).map(|_| MeshQuery { slices: &slices, x }).collect();
    let mut mo = vec![MeshAnswer::default(); n];
    let t_m = timed(min_time, |_| b.mesh_contact(&mq, &mut mo));
    let mesh_slices_per_s = if mo.iter().all(|m| m.force.iter().all(|v| v.is_finite()) && m.active > 0) {
        (n * slices.len()) as f64 / t_m
    } else {
        failed("mesh slices", &"the backend returned no contact (see the error above)")
    };
    // Case iterations: 4 bearings with Jacobian + 1 mesh case per case.
    let slots4: Vec<usize> = (0..4 * n).collect();
    let mut out4: Vec<Result<BearingAnswer, BearingError>> = (0..4 * n).map(|_| Ok(BearingAnswer::default())).collect();
    let c0 = counters(b);
    let mut steps = 0usize;
    let t_c = timed(min_time, |rep| {
        if !per_iteration {
            b.mesh_step(&mq);
        }
        for it in 0..NEWTON_PER_STEP {
            let q: Vec<BearingQuery> = (0..4 * n).map(|i| query(i, rep + it, true)).collect();
            b.evaluate(&slots4, &q, &mut out4, &mq, &mut mo);
        }
        steps += 1;
    });
    let c1 = counters(b);
    let case_steps_per_s = match out4.iter().find_map(|o| o.as_ref().err()) {
        Some(e) => failed("case steps", e),
        None => n as f64 / t_c,
    };
    let per_step = |f: &dyn Fn(&Counters) -> f64| match (&c0, &c1) {
        (Some(a), Some(b)) => (f(b) - f(a)) / (steps * n) as f64,
        _ => f64::NAN,
    };
    Ok(Row {
        backend: kind.to_string(),
        adapter: adapter.to_string(),
        batch_size: n,
        reynolds_fields_per_s,
        mesh_slices_per_s,
        case_steps_per_s,
        sweep_cases_per_s: f64::NAN,
        sweep_case_steps_per_s: f64::NAN,
        upload_ms: f64::NAN,
        dispatch_wait_ms: f64::NAN,
        readback_ms: f64::NAN,
        cpu_share_ms: f64::NAN,
        upload_bytes_per_case_step: per_step(&|c| c.0.upload_bytes as f64),
        slice_upload_bytes_per_case_step: per_step(&|c| c.0.slice_upload_bytes as f64),
        readback_bytes_per_case_step: per_step(&|c| c.0.readback_bytes as f64),
        case_step_upload_us: 1e6 * per_step(&|c| c.0.upload_s),
        case_step_dispatch_wait_us: 1e6 * per_step(&|c| c.0.dispatch_s),
        case_step_readback_us: 1e6 * per_step(&|c| c.0.readback_s),
        case_step_cpu_share_us: 1e6 * per_step(&|c| cpu_share(&c.1)),
        max_cases_per_submission: None,
    })
}

/// The most paper-spur cases (its 4 bearings on the default grid, its mesh's slices
/// at ξ = 0.3) one submission holds on `g`'s device; printed on stderr with the limit.
fn max_cases_per_submission(g: &gearsweep::gpu::GpuKernels) -> u64 {
    let cfg = gearsweep::config::builtin(gearsweep::config::BuiltinRig::PaperSpur);
    let slices = MeshModel::new(&cfg, cfg.operating.torque_n_m).map_or(0, |m| m.slices_at(0.3).len());
    let nodes = gearsweep::bearing::DEFAULT_NODES;
    let n = g.max_cases_per_submission(4, nodes, slices);
    let limit = gearsweep::gpu::buffer_limit(&g.context().limits);
    eprintln!(
        "gpu: at most {n} paper-spur cases per submission (4 bearings × {nodes} nodes, {slices} mesh slices; buffer limit {limit} B)"
    );
    n
}

/// `gearsweep bench --pipeline-halves …` / `--simulate-device-*`
/// ([`super::bench_overlap`]): prints each row on stderr (and the rows as JSON).
fn overlap(a: &Args) -> Result<ExitCode> {
    let simulated = a.simulate_device_latency_us.is_some() || a.simulate_device_fields_per_s.is_some();
    let plan = super::bench_overlap::Plan {
        backend: match (a.backend.as_str(), simulated) {
            ("all", true) => "cpu".into(),
            ("all", false) => "gpu".into(),
            (b, _) => b.to_string(),
        },
        adapter: a.adapter.clone(),
        latency_us: a.simulate_device_latency_us,
        fields_per_s: a.simulate_device_fields_per_s,
        halves: a.pipeline_halves.clone().unwrap_or_else(|| vec![1, 2]),
        cases: a.sweep_cases,
        mesh_periods: a.sweep_mesh_periods,
    };
    let rows = super::bench_overlap::run(&plan)?;
    for r in &rows {
        eprintln!("{}", r.summary());
    }
    if a.json {
        super::print_json(&rows)?;
    }
    Ok(ExitCode::SUCCESS)
}

/// Runs `gearsweep bench`.
pub fn run(a: Args) -> Result<ExitCode> {
    if a.adapters {
        let rows: Vec<AdapterRow> = gearsweep::gpu::adapters()
            .into_iter()
            .map(|i| AdapterRow {
                software: i.device_type == wgpu::DeviceType::Cpu,
                name: i.name,
                driver: i.driver,
                driver_info: i.driver_info,
                backend: format!("{:?}", i.backend),
                device_type: format!("{:?}", i.device_type),
            })
            .collect();
        super::print_json(&rows)?;
        return Ok(ExitCode::SUCCESS);
    }
    if a.films {
        let rows = super::bench_film::film_rows(&a.sizes, a.min_time_s)?;
        if a.json {
            super::print_json(&rows)?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    if let Some(speed) = a.paper_case {
        let f = super::bench_case::paper_case(speed)?;
        if a.json {
            super::print_json(&f)?;
        } else {
            eprintln!("{f:#?}");
        }
        return Ok(ExitCode::SUCCESS);
    }
    super::backend::apply_device_timeout(a.device_timeout_s)?;
    if a.pipeline_halves.is_some() || a.simulate_device_latency_us.is_some() || a.simulate_device_fields_per_s.is_some()
    {
        return overlap(&a);
    }
    let kinds: Vec<&str> = match a.backend.as_str() {
        "cpu" => vec!["cpu"],
        "gpu" => vec!["gpu"],
        "all" => vec!["cpu", "gpu"],
        other => bail!("--backend {other}: expected cpu, gpu or all"),
    };
    let mut rows = Vec::new();
    if a.sizes.contains(&0) {
        bail!("--sizes: batch sizes must be ≥ 1");
    }
    for kind in kinds {
        let mut cpu = CpuBackend::new();
        let mut gpu = match kind {
            "cpu" => None,
            _ => Some(GpuBackend::new(&AdapterChoice {
                name: a.adapter.clone(),
                allow_software: true,
            })?),
        };
        let max_cases = gpu.as_ref().map(|g| max_cases_per_submission(g.executor()));
        let mut sweep_rate = (f64::NAN, f64::NAN);
        if a.sweep_cases > 0 {
            let b: &mut dyn Backend = match gpu.as_mut() {
                Some(g) => g,
                None => &mut cpu,
            };
            sweep_rate = bench_sweep(b, a.sweep_cases, a.sweep_mesh_periods)?;
            eprintln!(
                "{kind}: design-map sweep of {} cases × {} mesh periods: {:.3} cases/s, {:.0} case-steps/s (whole run)",
                a.sweep_cases, a.sweep_mesh_periods, sweep_rate.0, sweep_rate.1
            );
        }
        for &n in &a.sizes {
            let before = gpu.as_ref().map(|g| (g.executor().timings, g.host_timings()));
            let mut row = match gpu.as_mut() {
                Some(g) => {
                    let adapter = g.name();
                    let counters = |g: &GpuBackend| Some((g.executor().timings, g.host_timings()));
                    bench_one(
                        g,
                        counters,
                        &adapter,
                        kind,
                        n,
                        a.min_time_s,
                        a.upload_slices_per_iteration,
                    )?
                }
                None => {
                    let adapter = cpu.name();
                    bench_one(&mut cpu, |_| None, &adapter, kind, n, a.min_time_s, false)?
                }
            };
            row.sweep_cases_per_s = sweep_rate.0;
            row.sweep_case_steps_per_s = sweep_rate.1;
            if let (Some(g), Some((t0, h0))) = (gpu.as_ref(), before) {
                let (t, h) = (g.executor().timings, g.host_timings());
                let k = (t.submissions - t0.submissions).max(1) as f64;
                row.upload_ms = 1e3 * (t.upload_s - t0.upload_s) / k;
                row.dispatch_wait_ms = 1e3 * (t.dispatch_s - t0.dispatch_s) / k;
                row.readback_ms = 1e3 * (t.readback_s - t0.readback_s) / k;
                row.cpu_share_ms = 1e3 * (cpu_share(&h) - cpu_share(&h0)) / k;
                eprintln!(
                    "gpu batch {n}: per submission upload {:.3} ms, encode+submit+wait {:.3} ms, read-back {:.3} ms, host pack+unpack {:.3} ms ({} submissions, {} dispatches); per case-step {:.0} B up ({:.0} B of slices), {:.0} B back",
                    row.upload_ms,
                    row.dispatch_wait_ms,
                    row.readback_ms,
                    row.cpu_share_ms,
                    t.submissions - t0.submissions,
                    t.dispatches - t0.dispatches,
                    row.upload_bytes_per_case_step,
                    row.slice_upload_bytes_per_case_step,
                    row.readback_bytes_per_case_step,
                );
            }
            if !a.json {
                eprintln!(
                    "{:4} {:>6}: {:>12.0} fields/s {:>14.0} slices/s {:>12.1} case-steps/s  [{}]",
                    row.backend,
                    row.batch_size,
                    row.reynolds_fields_per_s,
                    row.mesh_slices_per_s,
                    row.case_steps_per_s,
                    row.adapter
                );
            }
            row.max_cases_per_submission = max_cases;
            rows.push(row);
        }
    }
    if a.json {
        super::print_json(&rows)?;
    }
    Ok(ExitCode::SUCCESS)
}
