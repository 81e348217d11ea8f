//! `gearsweep bench --pipeline-halves 1,2 [--simulate-device-latency-us X]
//! [--simulate-device-fields-per-s Y]`: the overlap of host and device (issue 26).
//!
//! The design-map sweep of `bench` (`--sweep-cases` cases, `--sweep-mesh-periods`)
//! through the lockstep integrator on a batch backend — the simulated device
//! ([`gearsweep::backend::SimulatedDevice`]: the kernels' CPU twins answering at the
//! pace of a device of the given latency per submission and fields per second) when a
//! `--simulate-device-*` flag is given, else the GPU backend (`--backend gpu`) or the
//! twins (`--backend twin`) — once per number of halves: 1 (one lockstep) and 2 (two
//! halves that ping-pong on two threads). Per case-step (wall and stage clock,
//! µs): the stepping's wall time, each stage of the step summed over the threads
//! (`backend` is the wait for the device, packing and unpacking included), the host
//! stages' sum, and the sum of all stages; wall < sum is the overlap. Stepping is
//! the slope between the sweep at its mesh periods and at 2 (so the set-ups drop out).
//! On the simulated device also: its submissions, fields, the twins' own share of
//! the wait, the submissions it could not simulate (twins slower than the device) and,
//! for two halves, the fraction of each half's host time spent while the other half
//! waited for the device (from the device's log of submissions).

use anyhow::{bail, Result};
use gearsweep::backend::{
    Backend, BearingAnswer, BearingQuery, CpuBackend, GpuBackend, MeshAnswer, MeshQuery, SimulatedDevice,
    SimulatedTimings, TwinBackend,
};
use gearsweep::bearing::{Bearing, BearingError};
use gearsweep::dynamics::{run_batch, stage_clock, CaseSpec, RunOptions};
use std::collections::{BTreeMap, HashMap};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// What to measure (from `gearsweep bench`'s flags).
#[derive(Debug, Clone)]
pub struct Plan {
    /// `gpu` or `twin`; with a simulated device what answers for it: `cpu` or `twin`.
    pub backend: String,
    /// GPU adapter name substring.
    pub adapter: Option<String>,
    /// Latency per submission of the simulated device (µs), when simulated.
    pub latency_us: Option<f64>,
    /// Fields per second of the simulated device, when simulated.
    pub fields_per_s: Option<f64>,
    /// Halves to measure (1, 2).
    pub halves: Vec<usize>,
    /// Cases of the design-map batch.
    pub cases: usize,
    /// Mesh periods of each case.
    pub mesh_periods: usize,
}

/// One measurement: one backend, one number of halves.
#[derive(Debug, serde::Serialize)]
pub struct OverlapRow {
    backend: String,
    pipeline_halves: usize,
    cases: usize,
    /// Case-steps of the stepping measured (the long run's minus the short run's).
    case_steps: usize,
    /// Wall time of the stepping per case-step (µs).
    wall_us_per_case_step: f64,
    /// Each stage per case-step, summed over the threads (µs).
    stages_us_per_case_step: BTreeMap<&'static str, f64>,
    /// The host's stages (all but `backend`) per case-step (µs).
    host_us_per_case_step: f64,
    /// The wait for the device (`backend`) per case-step (µs).
    device_wait_us_per_case_step: f64,
    /// All stages per case-step (µs): host + device wait.
    sum_us_per_case_step: f64,
    /// Wall over sum: 1 without overlap, below where host and device overlap.
    wall_over_sum: f64,
    /// Simulated device only: submissions per case-step.
    submissions_per_case_step: Option<f64>,
    /// Simulated device only: of the device wait, the twins' computation (µs per case-step).
    twin_us_per_case_step: Option<f64>,
    /// Simulated device only: submissions slower than the device simulated (the twins').
    overruns: Option<u64>,
    /// Simulated device answering from the recorded CPU answers: queries not in the
    /// recording (answered by the CPU backend; 0 expected).
    recording_misses: Option<u64>,
    /// Simulated device only, two halves: the fraction of the halves' host time spent
    /// while the other half waited for the device.
    host_hidden_fraction: Option<f64>,
}

impl OverlapRow {
    /// One line for stderr: wall vs sum per case-step and the overlap.
    pub fn summary(&self) -> String {
        let mut line = format!(
            "{} halves={} ({} cases, {} case-steps): wall {:.1} µs per case-step, stages {:.1} (host {:.1} + device wait {:.1}), wall/sum {:.2}",
            self.backend,
            self.pipeline_halves,
            self.cases,
            self.case_steps,
            self.wall_us_per_case_step,
            self.sum_us_per_case_step,
            self.host_us_per_case_step,
            self.device_wait_us_per_case_step,
            self.wall_over_sum
        );
        if let (Some(n), Some(t), Some(o)) = (
            self.submissions_per_case_step,
            self.twin_us_per_case_step,
            self.overruns,
        ) {
            line += &format!("; {n:.3} submissions and {t:.1} µs of answering per case-step, {o} overruns");
        }
        if let Some(h) = self.host_hidden_fraction {
            line += &format!(
                "; host time hidden behind the other half's device wait {:.0} %",
                100.0 * h
            );
        }
        line
    }
}

/// Answers from a recording (a key of each query's bits, the bearing's name or the
/// mesh's slice count, to its answer), filled by the CPU backend on a first run of the
/// same batch and looked up on the later runs (≈ 1 µs per case-step): the simulated
/// device's answers cost the host almost nothing, as a device's would. A query not in
/// the recording (none on the same batch: each case's queries are the same, in the
/// same order, whatever its batch-mates) is answered by the CPU backend and counted.
struct Recorded {
    cpu: CpuBackend,
    /// A hash of each declared slot's bearing name.
    names: Vec<u64>,
    book: Arc<Mutex<Book>>,
}

/// The recording of [`Recorded`] and its misses; `recording`: store new answers.
#[derive(Default)]
struct Book {
    bearings: HashMap<(u64, [u64; 6], bool), BearingAnswer>,
    meshes: HashMap<(usize, [u64; 12]), MeshAnswer>,
    recording: bool,
    misses: u64,
}

fn bearing_key(name: u64, q: &BearingQuery) -> (u64, [u64; 6], bool) {
    let b = [q.pos[0], q.pos[1], q.vel[0], q.vel[1], q.omega, q.mu].map(f64::to_bits);
    (name, b, q.jacobian)
}

fn mesh_key(q: &MeshQuery<'_>) -> (usize, [u64; 12]) {
    (q.slices.len(), std::array::from_fn(|i| q.x[i].to_bits()))
}

impl Recorded {
    fn book(&self) -> std::sync::MutexGuard<'_, Book> {
        self.book.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl Backend for Recorded {
    fn name(&self) -> String {
        "a recording of the cpu backend's answers".into()
    }
    fn set_bearings(&mut self, bearings: &[Bearing]) -> Result<(), BearingError> {
        use std::hash::{BuildHasher, BuildHasherDefault, DefaultHasher};
        let h = BuildHasherDefault::<DefaultHasher>::default();
        self.names = bearings.iter().map(|b| h.hash_one(&b.name)).collect();
        self.cpu.set_bearings(bearings)
    }
    fn bearings(&mut self, slots: &[usize], queries: &[BearingQuery], out: &mut [Result<BearingAnswer, BearingError>]) {
        self.evaluate(slots, queries, out, &[], &mut []);
    }
    fn mesh_contact(&mut self, queries: &[MeshQuery<'_>], out: &mut [MeshAnswer]) {
        self.evaluate(&[], &[], &mut [], queries, out);
    }
    fn evaluate(
        &mut self,
        slots: &[usize],
        queries: &[BearingQuery],
        out: &mut [Result<BearingAnswer, BearingError>],
        mesh_queries: &[MeshQuery<'_>],
        mesh_out: &mut [MeshAnswer],
    ) {
        let name = |s: usize| self.names.get(s).copied().unwrap_or(0);
        let hit = {
            let book = self.book();
            !book.recording
                && slots.iter().zip(queries).zip(out.iter_mut()).all(|((s, q), o)| {
                    book.bearings
                        .get(&bearing_key(name(*s), q))
                        .map(|a| *o = Ok(*a))
                        .is_some()
                })
                && mesh_queries
                    .iter()
                    .zip(mesh_out.iter_mut())
                    .all(|(q, o)| book.meshes.get(&mesh_key(q)).map(|a| *o = *a).is_some())
        };
        if hit {
            return;
        }
        self.cpu.evaluate(slots, queries, out, mesh_queries, mesh_out);
        let mut book = self.book.lock().unwrap_or_else(|p| p.into_inner());
        if !book.recording {
            book.misses += 1;
            return;
        }
        for ((s, q), o) in slots.iter().zip(queries).zip(out.iter()) {
            if let Ok(a) = o {
                book.bearings
                    .insert(bearing_key(self.names.get(*s).copied().unwrap_or(0), q), *a);
            }
        }
        for (q, o) in mesh_queries.iter().zip(mesh_out.iter()) {
            book.meshes.insert(mesh_key(q), *o);
        }
    }
    /// The same recording on a CPU backend of its own (whose answers are the shared
    /// one's: [`Backend::for_one_case`]).
    fn split(&self) -> Option<Box<dyn Backend>> {
        Some(Box::new(Recorded {
            cpu: CpuBackend::new(),
            names: Vec::new(),
            book: self.book.clone(),
        }))
    }
}

/// The design-map batch of `bench` (spacing × tip relief at 550 rad/s), `periods` mesh periods.
fn specs(cases: usize, periods: usize) -> Vec<CaseSpec> {
    let mut cfg = gearsweep::config::builtin(gearsweep::config::BuiltinRig::PaperSpur);
    cfg.simulation.mesh_periods = periods.max(2);
    cfg.simulation.output_periods = (periods / 2).max(1);
    (0..cases)
        .map(|i| {
            let mut c = cfg.clone();
            c.gears.pinion.tip_relief.amplitude_um = 10.0 * (i % 5) as f64;
            let spacing = 320.0 + 80.0 * ((i / 5) % 5) as f64;
            CaseSpec::new(&c, 550.0, 1540.0, spacing)
        })
        .collect()
}

/// One run of the batch: (wall s, stages s, case-steps, device timings after it).
type Run = (f64, [(stage_clock::Stage, f64); 6], usize);

fn run_once(b: &mut dyn Backend, specs: &[CaseSpec], halves: usize) -> Result<Run> {
    let opts = RunOptions {
        pipeline_halves: Some(halves),
        ..RunOptions::default()
    };
    stage_clock::start(true);
    let t = Instant::now();
    let out = run_batch(specs, b, &opts);
    let wall = t.elapsed().as_secs_f64();
    let stages = stage_clock::stop();
    if let Some((r, _)) = out.iter().find(|(r, _)| r.status != "ok") {
        bail!("bench overlap: a case failed on {}: {}", b.name(), r.status);
    }
    Ok((wall, stages, out.iter().map(|(r, _)| r.steps).sum()))
}

/// Measures every number of halves of `plan` (see the module doc).
pub fn run(plan: &Plan) -> Result<Vec<OverlapRow>> {
    let simulated = plan.latency_us.is_some() || plan.fields_per_s.is_some();
    let latency_us = plan.latency_us.unwrap_or(0.0);
    let rate = plan.fields_per_s.unwrap_or(f64::INFINITY);
    if !(latency_us.is_finite() && latency_us >= 0.0) {
        bail!("--simulate-device-latency-us {latency_us}: expected a finite number ≥ 0");
    }
    if rate.is_nan() || rate <= 0.0 {
        bail!("--simulate-device-fields-per-s {rate}: expected a number > 0");
    }
    if plan.cases < 2 {
        bail!(
            "--sweep-cases {}: the halves need a batch of at least 2 cases",
            plan.cases
        );
    }
    let long = specs(plan.cases, plan.mesh_periods);
    let short = specs(plan.cases, 2);
    let mut rows = Vec::new();
    // The simulated device's answers from the CPU backend: recorded once, on both batches.
    let book = Arc::new(Mutex::new(Book {
        recording: true,
        ..Book::default()
    }));
    let recorded = || Recorded {
        cpu: CpuBackend::new(),
        names: Vec::new(),
        book: book.clone(),
    };
    if simulated && plan.backend == "cpu" {
        for specs in [&short, &long] {
            run_once(&mut recorded(), specs, 1)?;
        }
        book.lock().unwrap_or_else(|p| p.into_inner()).recording = false;
    }
    for &halves in &plan.halves {
        if !(1..=2).contains(&halves) {
            bail!("--pipeline-halves {halves}: expected 1 or 2");
        }
        let mut other: Box<dyn Backend> = match plan.backend.as_str() {
            "cpu" if simulated => Box::new(recorded()),
            "twin" => Box::new(TwinBackend::new()),
            "gpu" => Box::new(GpuBackend::new(&gearsweep::gpu::AdapterChoice {
                name: plan.adapter.clone(),
                allow_software: true,
            })?),
            other => bail!("--backend {other}: the overlap bench runs on gpu, twin, or a simulated device answering from cpu or twin"),
        };
        let mut sim = simulated.then(|| {
            let inner = std::mem::replace(&mut other, Box::new(TwinBackend::new()));
            SimulatedDevice::new(inner, Duration::from_secs_f64(latency_us * 1e-6), rate)
        });
        let name = pick(&mut sim, &mut other).name();
        run_once(pick(&mut sim, &mut other), &short, halves)?; // warm: set-up cache, buffers
        let d0 = device_timings(&sim);
        let (w_short, s_short, n_short) = run_once(pick(&mut sim, &mut other), &short, halves)?;
        let d1 = device_timings(&sim);
        if let Some(s) = sim.as_mut() {
            s.record(true);
        }
        let (w_long, s_long, n_long) = run_once(pick(&mut sim, &mut other), &long, halves)?;
        let d2 = device_timings(&sim);
        let log = sim.as_ref().map(|s| s.submissions()).unwrap_or_default();
        let steps = n_long.saturating_sub(n_short).max(1);
        let per = |long: f64, short: f64| (long - short).max(0.0) / steps as f64 * 1e6;
        let stages: BTreeMap<&'static str, f64> = s_long
            .iter()
            .zip(&s_short)
            .map(|((s, l), (_, sh))| (s.name(), per(*l, *sh)))
            .collect();
        let wall = per(w_long, w_short);
        let device_wait = stages["backend"];
        let sum: f64 = stages.values().sum();
        let delta = |f: fn(&SimulatedTimings) -> f64| match (d0, d1, d2) {
            (Some(a), Some(b), Some(c)) => Some(((f(&c) - f(&b)) - (f(&b) - f(&a))).max(0.0) / steps as f64),
            _ => None,
        };
        rows.push(OverlapRow {
            backend: name,
            pipeline_halves: halves,
            cases: plan.cases,
            case_steps: steps,
            wall_us_per_case_step: wall,
            host_us_per_case_step: sum - device_wait,
            device_wait_us_per_case_step: device_wait,
            sum_us_per_case_step: sum,
            wall_over_sum: wall / sum,
            stages_us_per_case_step: stages,
            submissions_per_case_step: delta(|t| t.submissions as f64),
            twin_us_per_case_step: delta(|t| t.inner_s).map(|s| s * 1e6),
            overruns: d2.map(|t| t.overruns),
            recording_misses: (simulated && plan.backend == "cpu")
                .then(|| book.lock().unwrap_or_else(|p| p.into_inner()).misses),
            host_hidden_fraction: if halves == 2 {
                gearsweep::backend::host_hidden_fraction(&log)
            } else {
                None
            },
        });
    }
    Ok(rows)
}

/// The simulated device when there is one, else `other`.
fn pick<'a>(sim: &'a mut Option<SimulatedDevice>, other: &'a mut Box<dyn Backend>) -> &'a mut dyn Backend {
    match sim {
        Some(s) => s,
        None => other.as_mut(),
    }
}

/// The simulated device's timings (all its executors), when there is one.
fn device_timings(sim: &Option<SimulatedDevice>) -> Option<SimulatedTimings> {
    sim.as_ref().map(|s| s.device_timings())
}
