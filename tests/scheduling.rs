//! On the CPU backend the cases of a batch run alone, each on its own thread with a
//! backend of its own (`Backend::for_one_case`), instead of in lockstep. That changes
//! no number: the same batch run in lockstep on one shared CPU backend (a wrapper
//! that offers no per-case backend) gives bit-identical records and histories except
//! the wall times, including a case that halves steps (its recovery the same
//! arithmetic alone or beside other recovering cases) and a case whose config fails to
//! build. Source of the
//! expected values: the lockstep run itself; tolerance: none (exact equality of the
//! serialised results).

mod common;

use gearsweep::backend::{Backend, BearingAnswer, BearingQuery, CpuBackend, MeshAnswer, MeshQuery};
use gearsweep::bearing::{Bearing, BearingError};
use gearsweep::config::{builtin, BuiltinRig};
use gearsweep::dynamics::{run_batch, CaseResult, CaseSpec, HistoryRow, RunOptions};

/// The CPU backend behind the trait's defaults: no per-case backend, so `run_batch`
/// runs the batch in lockstep on it; it counts its backend calls (mesh evaluations,
/// one per call of the integrator).
struct Lockstep(CpuBackend, usize);

impl Backend for Lockstep {
    fn name(&self) -> String {
        self.0.name()
    }
    fn set_bearings(&mut self, bearings: &[Bearing]) -> Result<(), BearingError> {
        self.0.set_bearings(bearings)
    }
    fn bearings(&mut self, slots: &[usize], queries: &[BearingQuery], out: &mut [Result<BearingAnswer, BearingError>]) {
        self.0.bearings(slots, queries, out)
    }
    fn mesh_contact(&mut self, queries: &[MeshQuery<'_>], out: &mut [MeshAnswer]) {
        self.1 += 1;
        self.0.mesh_contact(queries, out)
    }
}

fn specs() -> Vec<CaseSpec> {
    let mut c = builtin(BuiltinRig::PaperSpur);
    c.simulation.set_mesh_periods(8);
    let (t, s) = (c.operating.torque_n_m, c.shafts.bearing_spacing_mm);
    let mut out: Vec<CaseSpec> = [300.0, 450.0, 550.0]
        .iter()
        .map(|&w| CaseSpec::new(&c, w, t, s))
        .collect();
    // Two Newton iterations per step force halvings (tests/dynamics.rs). At 300 rad/s:
    // since the issue-24 mesh (stiffer, smaller single/double contact jump) two
    // iterations converge at every step at 550 rad/s, but still fail on 2 steps here.
    let mut halving = CaseSpec::new(&c, 300.0, t, s);
    halving.config.simulation.max_newton_iterations = 2;
    out.push(halving);
    // A case that cannot be built (no set-up): failed in both schedules.
    let mut broken = CaseSpec::new(&c, 500.0, t, s);
    broken.config.shafts.bearing_spacing_mm = -1.0;
    out.push(broken);
    out
}

fn run(backend: &mut dyn Backend) -> Vec<(CaseResult, Vec<HistoryRow>)> {
    let mut out = run_batch(
        &specs(),
        backend,
        &RunOptions {
            history: true,
            ..Default::default()
        },
    );
    for (r, _) in &mut out {
        r.wall_time_s = 0.0;
    }
    out
}

#[test]
fn cases_run_alone_on_the_cpu_give_the_lockstep_numbers() {
    assert!(CpuBackend::new().for_one_case().is_some());
    let lockstep = run(&mut Lockstep(CpuBackend::new(), 0));
    let alone = run(&mut CpuBackend::new());
    assert_eq!(lockstep.len(), alone.len());
    assert!(lockstep[3].0.halvings > 0, "the 4th case must halve steps");
    assert_eq!(lockstep[3].0.status, "ok");
    assert!(lockstep[4].0.status.starts_with("failed"), "{}", lockstep[4].0.status);
    for (i, (a, b)) in lockstep.iter().zip(&alone).enumerate() {
        common::assert_same_run(a, b, &format!("case {i} ({} rad/s)", a.0.speed_rad_s));
    }
}

#[test]
fn cases_whose_steps_fail_together_recover_together() {
    // Issue 26: the step-halving recovery of several cases of a lockstep batch shares
    // its backend calls (one per Newton iteration for all the cases still iterating),
    // where it used to retry each case alone (one call per case per iteration). Three
    // copies of the halving case of `specs()` fail the same steps: in one batch they
    // must take exactly the backend calls of one copy alone (before: the main steps'
    // calls once, the recoveries' three times), and each gives the numbers of the copy
    // alone, bit for bit (each case's recovery is the same arithmetic in the same order).
    let halving = specs()[3].clone();
    let run = |specs: &[CaseSpec]| {
        let mut b = Lockstep(CpuBackend::new(), 0);
        let mut out = run_batch(
            specs,
            &mut b,
            &RunOptions {
                history: true,
                ..Default::default()
            },
        );
        for (r, _) in &mut out {
            r.wall_time_s = 0.0;
        }
        (out, b.1)
    };
    let (one, calls_one) = run(std::slice::from_ref(&halving));
    assert!(one[0].0.halvings > 0, "the case must halve steps");
    let (three, calls_three) = run(&[halving.clone(), halving.clone(), halving]);
    assert_eq!(
        calls_three, calls_one,
        "three recoveries together take one recovery's backend calls"
    );
    for (i, r) in three.iter().enumerate() {
        common::assert_same_run(r, &one[0], &format!("copy {i}"));
    }
}
