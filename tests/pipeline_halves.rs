//! A lockstep batch run as two halves that ping-pong on two threads (issue 26,
//! `RunOptions::pipeline_halves`, `Backend::split`) and the simulated device
//! (`SimulatedDevice`): the halves change no number (bit-identical records and
//! histories except the wall times, against the same batch in one lockstep, a case
//! that halves steps and a case that cannot be built included; source of the expected
//! values: the one-lockstep run itself, tolerance none); the simulated device waits its
//! latency and its queue; with a device slow against the host, each half's host work
//! runs while the other half waits for the device (from the device's timestamps, not
//! a timed target); a failure of either half's backend ends both.

mod common;
#[path = "common/sweepdir.rs"]
mod sweepdir;

use gearsweep::backend::{host_hidden_fraction, Backend, BatchBackend, CpuBackend, SimulatedDevice, TwinBackend};
use gearsweep::config::{builtin, BuiltinRig};
use gearsweep::dynamics::{run_batch, CaseResult, CaseSpec, HistoryRow, RunOptions};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// Short paper-spur cases (2 mesh periods of 16 steps) at `speeds` rad/s.
fn short(speeds: &[f64]) -> Vec<CaseSpec> {
    let mut c = builtin(BuiltinRig::PaperSpur);
    c.simulation.mesh_periods = 2;
    c.simulation.output_periods = 1;
    c.simulation.steps_per_mesh_period = 16;
    let (t, s) = (c.operating.torque_n_m, c.shafts.bearing_spacing_mm);
    speeds.iter().map(|&w| CaseSpec::new(&c, w, t, s)).collect()
}

/// Five short cases, one of them limited to two Newton iterations per step (its steps
/// fail and are halved), and one that cannot be built: halves of 3 and 3.
fn mixed() -> Vec<CaseSpec> {
    let mut out = short(&[300.0, 450.0, 550.0, 400.0]);
    let mut halving = short(&[300.0]).remove(0);
    halving.config.simulation.max_newton_iterations = 2;
    out.insert(1, halving);
    let mut broken = short(&[500.0]).remove(0);
    broken.config.shafts.bearing_spacing_mm = -1.0;
    out.push(broken);
    out
}

fn run(specs: &[CaseSpec], backend: &mut dyn Backend, halves: usize) -> Vec<(CaseResult, Vec<HistoryRow>)> {
    let mut out = run_batch(
        specs,
        backend,
        &RunOptions {
            history: true,
            pipeline_halves: Some(halves),
            ..Default::default()
        },
    );
    for (r, _) in &mut out {
        r.wall_time_s = 0.0;
    }
    out
}

fn assert_same(a: &[(CaseResult, Vec<HistoryRow>)], b: &[(CaseResult, Vec<HistoryRow>)], what: &str) {
    assert_eq!(a.len(), b.len(), "{what}");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        common::assert_same_run(x, y, &format!("{what}: case {i} ({} rad/s)", x.0.speed_rad_s));
    }
}

#[test]
fn two_halves_give_the_numbers_of_one_lockstep_bit_for_bit() {
    let specs = mixed();
    assert!(TwinBackend::new().split().is_some(), "the twins split");
    let one = run(&specs, &mut TwinBackend::new(), 1);
    let two = run(&specs, &mut TwinBackend::new(), 2);
    assert!(
        one[1].0.halvings > 0,
        "the 2nd case must halve steps: {}",
        one[1].0.status
    );
    assert!(one[5].0.status.starts_with("failed"), "{}", one[5].0.status);
    assert!(one.iter().take(5).all(|(r, h)| r.status == "ok" && !h.is_empty()));
    assert_same(&one, &two, "twins, 2 halves vs 1");
    // The default (None) splits on the twins: the same numbers.
    let mut default = run_batch(
        &specs,
        &mut TwinBackend::new(),
        &RunOptions {
            history: true,
            ..Default::default()
        },
    );
    default.iter_mut().for_each(|(r, _)| r.wall_time_s = 0.0);
    assert_same(&one, &default, "twins, default vs 1 half");
    // The simulated device answering from the twins: the twins' numbers, in halves too.
    let sim = |halves| {
        let mut d = SimulatedDevice::new(Box::new(TwinBackend::new()), Duration::from_micros(50), 1e6);
        assert!(
            d.for_one_case().is_none(),
            "a simulated device runs its batch in lockstep"
        );
        assert!(
            d.name().starts_with("simulated device (50 µs per submission"),
            "{}",
            d.name()
        );
        assert!(d.name().contains("answers from cpu twin (f32)"), "{}", d.name());
        run(&specs[..3], &mut d, halves)
    };
    assert_same(&one[..3], &sim(2), "simulated device on the twins, 2 halves");
    // Answering from the CPU backend (split through its backend for one case): the
    // CPU backend's numbers (each case alone on its own thread).
    let cpu = run(&specs[..3], &mut CpuBackend::new(), 1);
    let mut d = SimulatedDevice::new(Box::new(CpuBackend::new()), Duration::ZERO, f64::INFINITY);
    assert!(d.split().is_some());
    assert_same(
        &cpu,
        &run(&specs[..3], &mut d, 2),
        "simulated device on the cpu, 2 halves",
    );
    assert!(d.name().contains("answers from cpu"), "{}", d.name());
}

#[test]
fn the_simulated_device_waits_its_latency_and_serves_its_queue_in_turn() {
    // Two backends of one simulated device (a split) submitting together: each
    // submission returns no sooner than its queue's compute (fields / rate, one after
    // the other on the one queue) plus the latency.
    let specs = short(&[300.0, 400.0]);
    let latency = Duration::from_millis(1);
    let rate = 4000.0; // 4 fields of a case: 1 ms of compute
    let mut d = SimulatedDevice::new(Box::new(TwinBackend::new()), latency, rate);
    d.record(true);
    let t = Instant::now();
    let out = run_batch(&specs, &mut d, &RunOptions::default());
    let wall = t.elapsed();
    assert!(out.iter().all(|(r, _)| r.status == "ok"), "{}", out[0].0.status);
    let log = d.submissions();
    let timings = d.device_timings();
    assert_eq!(timings.submissions as usize, log.len());
    assert!(log.iter().any(|s| s.executor == 0) && log.iter().any(|s| s.executor == 1));
    assert!(
        timings.submissions > d.timings.submissions,
        "the split's submissions count too"
    );
    for s in &log {
        let compute = s.compute.1 - s.compute.0;
        assert!(compute.as_secs_f64() >= s.fields as f64 / rate * 0.999, "{s:?}");
        assert!(
            s.end >= s.compute.1 + latency,
            "returned before compute + latency: {s:?}"
        );
        assert!(s.compute.0 >= s.start, "{s:?}");
    }
    // The one queue: no two submissions' computes overlap.
    let mut c: Vec<_> = log.iter().map(|s| s.compute).collect();
    c.sort();
    assert!(
        c.windows(2).all(|w| w[1].0 >= w[0].1),
        "computes overlap on the one queue"
    );
    let busy: f64 = c.iter().map(|(a, b)| (*b - *a).as_secs_f64()).sum();
    assert!(
        wall.as_secs_f64() >= busy,
        "wall {wall:?} below the queue's busy time {busy}"
    );
}

#[test]
fn with_a_slow_device_each_halfs_host_work_runs_while_the_other_half_waits() {
    // A device slow against the host (latency 0, 400 fields/s: ≈ 20 ms of compute per
    // half-batch submission of 2 cases, against ≈ 0.01 ms of host work per case and
    // iteration in a release build, ≈ 0.5 ms in a debug build) answering from the CPU
    // backend: in two halves the device's one queue serves one half while the other
    // integrates, so most of each half's host time (between its submissions) falls
    // inside the other half's wait. The property is read from the device's own
    // timestamps, not from a timed target; one lockstep has no second half to hide
    // behind. Measured 2026-12-24 (2-core sandbox, debug build): 99 %.
    const RATE: f64 = 400.0;
    let specs = short(&[300.0, 400.0, 500.0, 600.0]);
    let device = || SimulatedDevice::new(Box::new(CpuBackend::new()), Duration::ZERO, RATE);
    let timed = |halves| {
        let mut d = device();
        d.record(true);
        let t = Instant::now();
        let out = run(&specs, &mut d, halves);
        let wall = t.elapsed().as_secs_f64();
        assert!(out.iter().all(|(r, _)| r.status == "ok"), "{}", out[0].0.status);
        (out, wall, host_hidden_fraction(&d.submissions()), d.device_timings())
    };
    let _warm = timed(1); // the set-ups' cache, so both timed runs start warm
    let (one, wall_one, hidden_one, t_one) = timed(1);
    let (two, wall_two, hidden_two, t_two) = timed(2);
    assert_same(&one, &two, "simulated device on the cpu, 2 halves vs 1");
    assert_eq!(hidden_one, None, "one lockstep: one backend");
    let hidden = hidden_two.expect("two halves: two backends");
    eprintln!(
        "one lockstep: {wall_one:.2} s, {t_one:?}; two halves: {wall_two:.2} s, {t_two:?}, host time hidden {:.0} %",
        100.0 * hidden
    );
    assert!(
        hidden > 0.5,
        "only {:.0} % of the halves' host time overlapped the device",
        100.0 * hidden
    );
    // The same fields in twice the submissions: the device's queue is as busy, and the
    // batch is not slower for it (wide margin: a loaded machine).
    assert_eq!(t_one.fields, t_two.fields);
    assert!(
        wall_two < 1.25 * wall_one,
        "two halves {wall_two:.2} s vs one {wall_one:.2} s"
    );
}

/// The twins behind the executor interface, split into siblings that share a count
/// of submissions; the executors numbered `lose_on` lose their device after `after`
/// submissions of the pair.
struct Shared {
    inner: gearsweep::kernels::TwinKernels,
    count: Arc<AtomicUsize>,
    me: usize,
    lose_on: Vec<usize>,
    after: usize,
}

impl gearsweep::gpu::KernelExecutor for Shared {
    fn name(&self) -> String {
        "shared twins (test)".into()
    }
    fn set_slots(
        &mut self,
        nodes: u32,
        slots: &[gearsweep::kernels::reynolds::ReynoldsSlot],
    ) -> Result<(), gearsweep::gpu::GpuError> {
        Ok(self.inner.set_slots(nodes, slots)?)
    }
    fn set_film_slots(
        &mut self,
        slots: &[gearsweep::kernels::film2d::FilmSlot],
    ) -> Result<(), gearsweep::gpu::GpuError> {
        self.inner.set_film_slots(slots);
        Ok(())
    }
    fn fields(&mut self) -> Result<Vec<f32>, gearsweep::gpu::GpuError> {
        Ok(self.inner.fields()?)
    }
    fn run(&mut self, batch: &mut gearsweep::kernels::KernelBatch) -> Result<(), gearsweep::gpu::GpuError> {
        let n = self.count.fetch_add(1, Ordering::SeqCst);
        if self.lose_on.contains(&self.me) && n >= self.after {
            return Err(gearsweep::gpu::GpuError::Readback {
                what: "reynolds_out",
                message: format!("device lost (test, executor {})", self.me),
            });
        }
        Ok(self.inner.run(batch)?)
    }
    fn sibling(&self) -> Option<Self> {
        Some(Shared {
            inner: gearsweep::kernels::TwinKernels::new(),
            count: self.count.clone(),
            me: self.me + 1,
            lose_on: self.lose_on.clone(),
            after: self.after,
        })
    }
}

#[test]
fn a_backend_failure_of_either_half_ends_both_halves() {
    // Issue 26: a backend that fails as a whole ends its batch (every unfinished case
    // a failure of the machine, rerun elsewhere by the runner). In two halves the half
    // whose backend fails tells the other, which gives up its cases before its next
    // step, with the same backend and message — whichever half it was.
    let specs = short(&[300.0, 400.0, 500.0, 600.0]);
    for lose_on in [0, 1] {
        let mut b = BatchBackend::with_executor(Shared {
            inner: gearsweep::kernels::TwinKernels::new(),
            count: Arc::new(AtomicUsize::new(0)),
            me: 0,
            lose_on: vec![lose_on],
            after: 20,
        });
        let out = run(&specs, &mut b, 2);
        for (r, _) in &out {
            assert!(r.infrastructure_failure, "executor {lose_on} lost: {}", r.status);
            let want = format!("device lost (test, executor {lose_on})");
            assert!(r.status.contains(&want), "executor {lose_on} lost: {}", r.status);
        }
    }
}

/// `gearsweep sweep --pipeline-halves 1|2` on the GPU backend (lavapipe in CI): a
/// 2 × 2 grid in one lockstep batch gives the same records either way, bit for bit but
/// for the wall times (source of the expected values: the one-lockstep run; tolerance
/// none); a value outside {1, 2} is refused naming the flag (exit 2). Skips only with
/// GEARSWEEP_ALLOW_NO_GPU=1 and no adapter.
#[test]
fn the_sweep_flag_chooses_one_lockstep_or_two_halves() {
    use sweepdir::{err, records, sweep, tiny_grid, tmp, write_spec};
    if gearsweep::gpu::adapters().is_empty() {
        assert_eq!(
            std::env::var("GEARSWEEP_ALLOW_NO_GPU").as_deref(),
            Ok("1"),
            "no GPU adapter (install mesa-vulkan-drivers or set GEARSWEEP_ALLOW_NO_GPU=1)"
        );
        eprintln!("SKIPPED (no GPU adapter)");
        return;
    }
    let dir = tmp("pipeline-halves-flag");
    let f = write_spec(&dir, "s.json", &tiny_grid(2));
    let strip = |mut v: Vec<serde_json::Value>| {
        for r in &mut v {
            r["outputs"].as_object_mut().map(|o| o.remove("wall_time_s"));
            r.as_object_mut().map(|o| o.remove("wall_time_s"));
        }
        v
    };
    let mut runs = Vec::new();
    for halves in ["1", "2"] {
        let out = dir.join(format!("h{halves}"));
        let o = sweep(&f, &out, &["--backend", "gpu", "--pipeline-halves", halves]);
        assert!(o.status.success(), "{}", err(&o));
        runs.push(strip(records(&out)));
    }
    assert_eq!(runs[0].len(), 4);
    assert!(runs[0].iter().all(|r| r["status"] == "ok"), "{:?}", runs[0]);
    assert_eq!(runs[0], runs[1], "one lockstep vs two halves");
    let o = sweep(&f, &dir.join("bad"), &["--pipeline-halves", "3"]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(
        err(&o).contains("--pipeline-halves") && err(&o).contains('3'),
        "{}",
        err(&o)
    );
}
