//! `gearsweep bench --paper-case`: the figures of one paper case on this process's
//! threads (run it under `taskset -c 1` for "one core").
//!
//! All times are the process's CPU time (user + system of all its threads), so that a
//! shared machine's load does not inflate them; the cold case's wall time is given too.
//!
//! - set-up (cold: the first case of the process; warm: a second case of the same rig,
//!   as in a speed sweep) and stepping per case-step, from the wall times of the same
//!   case at 2 and at its full 128 mesh periods (stepping = the slope, set-up = the
//!   intercept);
//! - the integrator's own CPU cost per case-step (Newmark algebra, assembly, Newton
//!   update, query packing and unpacking, outputs) with a backend that answers
//!   instantly: the case is run once on the CPU backend recording every answer, then
//!   again on a backend that replays them (the same case takes the same path), so the
//!   second run's stepping is the CPU share a GPU backend leaves on the host;
//! - the same two figures split by stage of the step (`gearsweep::dynamics::stage_clock`:
//!   predict, pack, backend, newton, close, record, and `other` for the loop's own
//!   bookkeeping), from one more run of each with the stage clock on: their sums
//!   include the clock's own reads (≈ 0.5 µs per case-step), so they are a little above
//!   the unclocked figures.

use anyhow::{bail, Result};
use gearsweep::backend::{Backend, BearingAnswer, BearingQuery, CpuBackend, MeshAnswer, MeshQuery};
use gearsweep::bearing::{Bearing, BearingError};
use gearsweep::dynamics::{run_case, stage_clock, CaseSpec, RunOptions};
use std::collections::BTreeMap;
use std::time::Instant;

/// One evaluation's answers, in call order (the paper case has no bearing errors).
type Answers = (Vec<BearingAnswer>, Vec<MeshAnswer>);

/// The CPU backend, keeping a copy of every answer of [`Backend::evaluate`].
struct Recording {
    inner: CpuBackend,
    log: Vec<Answers>,
}

/// Answers [`Backend::evaluate`] from a [`Recording`]'s log, in the same order.
struct Replay {
    log: std::vec::IntoIter<Answers>,
}

impl Backend for Recording {
    fn name(&self) -> String {
        "cpu (recording)".into()
    }
    fn set_bearings(&mut self, bearings: &[Bearing]) -> Result<(), BearingError> {
        self.inner.set_bearings(bearings)
    }
    fn bearings(&mut self, slots: &[usize], queries: &[BearingQuery], out: &mut [Result<BearingAnswer, BearingError>]) {
        self.inner.bearings(slots, queries, out);
    }
    fn mesh_contact(&mut self, queries: &[MeshQuery<'_>], out: &mut [MeshAnswer]) {
        self.inner.mesh_contact(queries, out);
    }
    fn evaluate(
        &mut self,
        slots: &[usize],
        queries: &[BearingQuery],
        out: &mut [Result<BearingAnswer, BearingError>],
        mesh_queries: &[MeshQuery<'_>],
        mesh_out: &mut [MeshAnswer],
    ) {
        self.inner.evaluate(slots, queries, out, mesh_queries, mesh_out);
        let bearings = out.iter().map(|o| o.as_ref().copied().unwrap_or_default()).collect();
        self.log.push((bearings, mesh_out.to_vec()));
    }
}

impl Backend for Replay {
    fn name(&self) -> String {
        "replay".into()
    }
    fn set_bearings(&mut self, _: &[Bearing]) -> Result<(), BearingError> {
        Ok(())
    }
    fn bearings(&mut self, _: &[usize], _: &[BearingQuery], _: &mut [Result<BearingAnswer, BearingError>]) {
        unreachable!("the integrator calls evaluate")
    }
    fn mesh_contact(&mut self, _: &[MeshQuery<'_>], _: &mut [MeshAnswer]) {
        unreachable!("the integrator calls evaluate")
    }
    fn evaluate(
        &mut self,
        _: &[usize],
        _: &[BearingQuery],
        out: &mut [Result<BearingAnswer, BearingError>],
        _: &[MeshQuery<'_>],
        mesh_out: &mut [MeshAnswer],
    ) {
        let (b, m) = self.log.next().expect("the replayed case takes the recorded path");
        for (o, a) in out.iter_mut().zip(b) {
            *o = Ok(a);
        }
        mesh_out.copy_from_slice(&m);
    }
}

/// Figures of one paper case (seconds, microseconds).
#[derive(Debug, serde::Serialize)]
pub struct CaseFigures {
    /// Speed of the case (rad/s).
    speed_rad_s: f64,
    /// Time steps of the full case.
    steps: usize,
    /// Threads of the process (1 under `taskset -c 1`).
    threads: usize,
    /// Whole case, first of the process: CPU time (s).
    case_cold_s: f64,
    /// The same, wall time (s).
    case_cold_wall_s: f64,
    /// Set-up of the first case of the process (s).
    setup_cold_s: f64,
    /// Set-up of a later case of the same rig (s).
    setup_warm_s: f64,
    /// Stepping per case-step on the CPU backend (µs).
    stepping_us_per_case_step: f64,
    /// Mean Newton iterations per step.
    newton_iterations_mean: f64,
    /// The integrator's own CPU time per case-step, the backend answering instantly (µs).
    integrator_cpu_us_per_case_step: f64,
    /// The replayed case's time per case-step by stage (µs; clock on).
    integrator_stages_us_per_case_step: BTreeMap<&'static str, f64>,
    /// The CPU backend's case time per case-step by stage (µs; clock on).
    cpu_stages_us_per_case_step: BTreeMap<&'static str, f64>,
}

/// Time per case-step by stage (µs) of a run of `steps` steps that took `total` s of
/// CPU time of which `setup` s were its set-up: each stage of
/// [`stage_clock::Stage::ALL`], `other` (what no stage holds) and `total`.
fn by_stage(
    stages: [(stage_clock::Stage, f64); 6],
    total: f64,
    setup: f64,
    steps: usize,
) -> BTreeMap<&'static str, f64> {
    let per = |t: f64| t / steps as f64 * 1e6;
    let mut m: BTreeMap<&'static str, f64> = stages.iter().map(|(s, t)| (s.name(), per(*t))).collect();
    let stepping = per((total - setup).max(0.0));
    let staged: f64 = m.values().sum();
    m.insert("other", (stepping - staged).max(0.0));
    m.insert("total", stepping);
    m
}

/// CPU time of this process so far (s), all threads.
fn cpu_time() -> f64 {
    let mut t = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes the timespec we pass and nothing else.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) };
    if rc != 0 {
        return f64::NAN;
    }
    t.tv_sec as f64 + 1e-9 * t.tv_nsec as f64
}

fn spec(speed: f64, periods: usize) -> CaseSpec {
    let mut c = gearsweep::config::builtin(gearsweep::config::BuiltinRig::PaperSpur);
    if periods != c.simulation.mesh_periods {
        c.simulation.set_mesh_periods(periods);
    }
    CaseSpec::new(&c, speed, c.operating.torque_n_m, c.shafts.bearing_spacing_mm)
}

/// Measures the paper spur case at `speed` rad/s (see the module doc).
pub fn paper_case(speed: f64) -> Result<CaseFigures> {
    let full = gearsweep::config::builtin(gearsweep::config::BuiltinRig::PaperSpur)
        .simulation
        .mesh_periods;
    let opts = RunOptions::default();
    let timed = |s: &CaseSpec, b: &mut dyn Backend| {
        let t = cpu_time();
        let (r, _) = run_case(s, b, &opts);
        (cpu_time() - t, r)
    };
    let wall = Instant::now();
    let (cold, r_full) = timed(&spec(speed, full), &mut CpuBackend::new());
    let cold_wall = wall.elapsed().as_secs_f64();
    if r_full.status != "ok" {
        bail!("the paper case at {speed} rad/s did not run: {}", r_full.status);
    }
    let (short, r_short) = timed(&spec(speed, 2), &mut CpuBackend::new());
    let (long, _) = timed(&spec(speed, full), &mut CpuBackend::new());
    let per_step = (long - short) / (r_full.steps - r_short.steps) as f64;
    let setup_warm = short - per_step * r_short.steps as f64;
    // Integrator share: record the full case, replay it.
    let mut rec = Recording {
        inner: CpuBackend::new(),
        log: Vec::new(),
    };
    let _ = timed(&spec(speed, full), &mut rec);
    let _ = timed(&spec(speed, 2), &mut CpuBackend::new()); // set-up of the replay's rig, warm
    let log = rec.log;
    let mut replay = Replay {
        log: log.clone().into_iter(),
    };
    let (replayed, _) = timed(&spec(speed, full), &mut replay);
    // The same two runs with the stage clock on.
    let mut replay = Replay { log: log.into_iter() };
    stage_clock::start(true);
    let (replayed_clocked, _) = timed(&spec(speed, full), &mut replay);
    let integrator_stages = by_stage(stage_clock::stop(), replayed_clocked, setup_warm, r_full.steps);
    stage_clock::start(true);
    let (cpu_clocked, _) = timed(&spec(speed, full), &mut CpuBackend::new());
    let cpu_stages = by_stage(stage_clock::stop(), cpu_clocked, setup_warm, r_full.steps);
    Ok(CaseFigures {
        speed_rad_s: speed,
        steps: r_full.steps,
        threads: rayon::current_num_threads(),
        case_cold_s: cold,
        case_cold_wall_s: cold_wall,
        setup_cold_s: cold - per_step * r_full.steps as f64,
        setup_warm_s: setup_warm,
        stepping_us_per_case_step: per_step * 1e6,
        newton_iterations_mean: r_full.newton_iterations_mean,
        integrator_cpu_us_per_case_step: (replayed - setup_warm).max(0.0) / r_full.steps as f64 * 1e6,
        integrator_stages_us_per_case_step: integrator_stages,
        cpu_stages_us_per_case_step: cpu_stages,
    })
}
