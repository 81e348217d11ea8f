//! Sharing the speed-independent set-up (modal damping, Craig–Bampton modes, the
//! static condensation of K_S + K_C: K_ii's factor and constraint modes) across
//! the cases of a sweep changes no result: a short speed sweep (with a second torque,
//! so that two rigs share the caches) run with sharing off, then with sharing on from
//! empty caches and again from full ones, gives bit-identical records and histories
//! except the wall times. Source of the expected values: the unshared run itself;
//! tolerance: none (exact equality). Its own test binary, since sharing is a
//! process-wide switch.

mod common;

use gearsweep::backend::CpuBackend;
use gearsweep::config::{builtin, BuiltinRig};
use gearsweep::dynamics::{condensation, run_batch, shared_setup, CaseResult, CaseSpec, HistoryRow, RunOptions};

fn sweep() -> Vec<(CaseResult, Vec<HistoryRow>)> {
    let mut c = builtin(BuiltinRig::PaperSpur);
    c.simulation.set_mesh_periods(8);
    let t = c.operating.torque_n_m;
    let s = c.shafts.bearing_spacing_mm;
    let specs: Vec<CaseSpec> = [(300.0, t), (450.0, t), (550.0, t), (550.0, 0.5 * t)]
        .iter()
        .map(|&(w, tq)| CaseSpec::new(&c, w, tq, s))
        .collect();
    let mut out = run_batch(
        &specs,
        &mut CpuBackend::new(),
        &RunOptions {
            history: true,
            ..Default::default()
        },
    );
    for (r, _) in &mut out {
        assert_eq!(r.status, "ok", "case at {} rad/s: {}", r.speed_rad_s, r.status);
        r.wall_time_s = 0.0;
    }
    out
}

#[test]
fn shared_setup_gives_identical_records() {
    shared_setup::set_sharing(false);
    shared_setup::clear();
    let unshared = sweep();
    assert!(shared_setup::modal_damping().is_empty(), "sharing off stores nothing");
    assert!(condensation::cache().is_empty(), "sharing off stores nothing");
    shared_setup::set_sharing(true);
    let cold = sweep();
    // Two rigs (two torques): two damping matrices; the interface modes do not
    // depend on the torque (K_S + K_C, M), so one entry.
    assert_eq!(shared_setup::modal_damping().len(), 2);
    assert_eq!(shared_setup::interface_modes().len(), 1);
    // K_S + K_C condensed for the static start (20 nonlinear DOFs and the brake) and for
    // the Craig–Bampton reduction (the 20): torque-independent, so two entries.
    assert_eq!(condensation::cache().len(), 2);
    // The mesh at the rigid datum: one per torque.
    assert_eq!(shared_setup::mesh_at_datum().len(), 2);
    let warm = sweep();
    for (name, shared) in [("cold caches", &cold), ("full caches", &warm)] {
        for (a, b) in unshared.iter().zip(shared.iter()) {
            common::assert_same_run(a, b, &format!("{name}, {} rad/s", a.0.speed_rad_s));
        }
    }
}
