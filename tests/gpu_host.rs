//! The GPU host path (issue 26): the device timeout and the device's own errors become
//! returned errors (never a panic) and the CPU takes over; `--device-timeout-s` is
//! checked; `--backend auto` says what it chose and why.
//!
//! Like tests/gpu.rs, a test that needs an adapter FAILS when none is found, unless
//! `GEARSWEEP_ALLOW_NO_GPU=1` (then it prints that it skipped).

#[path = "common/gpu_adapter.rs"]
mod gpu_adapter;
#[path = "common/sweepdir.rs"]
mod sweepdir;

use gearsweep::backend::{Backend, GpuBackend};
use gearsweep::gpu::KernelExecutor;
use gpu_adapter::gpu;
use std::process::Command;
use sweepdir::*;

/// Four short paper-spur cases.
fn short_specs() -> Vec<gearsweep::dynamics::CaseSpec> {
    use gearsweep::config::{builtin, BuiltinRig};
    let mut cfg = builtin(BuiltinRig::PaperSpur);
    cfg.simulation.mesh_periods = 2;
    cfg.simulation.output_periods = 1;
    cfg.simulation.steps_per_mesh_period = 16;
    let (torque, spacing) = (cfg.operating.torque_n_m, cfg.shafts.bearing_spacing_mm);
    (0..4)
        .map(|k| gearsweep::dynamics::CaseSpec::new(&cfg, 200.0 + 100.0 * k as f64, torque, spacing))
        .collect()
}

/// Purpose: a device that does not finish within the timeout (here 1 ns, so every
/// submission of lavapipe is late) fails the batch with a returned "did not finish"
/// error marked as the machine's (infrastructure), without a panic, and the executor
/// then refuses every later call instead of touching its pending buffers.
#[test]
fn a_device_timeout_is_a_returned_infrastructure_failure_and_the_device_stays_failed() {
    let Some(mut g) = gpu("device timeout") else {
        return;
    };
    g.set_device_timeout(std::time::Duration::from_nanos(1));
    let mut gb = GpuBackend::with_executor(g);
    let r = gearsweep::dynamics::run_batch(&short_specs(), &mut gb, &Default::default());
    assert_eq!(r.len(), 4);
    for (c, _) in &r {
        assert!(c.infrastructure_failure, "{}", c.status);
        assert!(c.status.contains("did not finish"), "{}", c.status);
    }
    let again = gb.executor_mut().run(&mut Default::default());
    let e = again.expect_err("a timed-out device must stay failed").to_string();
    assert!(
        e.contains("unusable after an earlier failure") && e.contains("did not finish"),
        "{e}"
    );
    assert!(gb.name().starts_with("gpu"));
}

/// Purpose: a sweep on a device that times out (`--device-timeout-s 0.000001`) ends
/// cleanly: the batch is rerun on the CPU, which runs the rest, and every case has the
/// CPU's result.
#[test]
fn a_sweep_whose_device_times_out_is_finished_by_the_cpu() {
    if gpu("sweep device timeout").is_none() {
        return;
    }
    let d = tmp("device-timeout");
    let spec = write_spec(&d, "spec.json", &tiny_grid(2));
    let full = d.join("cpu");
    let o = sweep(&spec, &full, &["--batch-size", "2", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let out = d.join("gpu");
    let o = sweep(
        &spec,
        &out,
        &[
            "--backend",
            "gpu",
            "--device-timeout-s",
            "0.000001",
            "--batch-size",
            "2",
        ],
    );
    let e = err(&o);
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert!(e.contains("failed mid-batch") && e.contains("did not finish"), "{e}");
    let recs = records(&out);
    assert_eq!(recs.len(), 4);
    assert!(recs.iter().all(|r| r["status"] == "ok"), "{recs:?}");
    assert!(recs.iter().all(|r| r["backend"].as_str().unwrap().starts_with("cpu")));
    assert_eq!(case_set(&out), case_set(&full));
}

/// Purpose: a device timeout outside (0, 86400] s, on the flag or in the environment,
/// is refused with the flag (or variable), the value and the limit.
#[test]
fn a_device_timeout_out_of_range_is_refused_with_the_flag_the_value_and_the_limit() {
    for (cmd, v) in [("run", "0"), ("run", "-2"), ("sweep", "100000"), ("calibrate", "0")] {
        let spec: &[&str] = if cmd == "calibrate" { &["missing.json"] } else { &[] };
        let o = Command::new(BIN)
            .arg(cmd)
            .args(spec)
            .args(["--device-timeout-s", v, "--backend", "gpu"])
            .output()
            .unwrap();
        let e = err(&o);
        assert_ne!(o.status.code(), Some(0), "{cmd} {v}: {e}");
        assert!(
            e.contains("--device-timeout-s") && e.contains(v) && e.contains("86400"),
            "{cmd} {v}: {e}"
        );
    }
    if gpu("device timeout env").is_none() {
        return;
    }
    let o = Command::new(BIN)
        .args(["run", "--backend", "gpu"])
        .env("GEARSWEEP_DEVICE_TIMEOUT_S", "soon")
        .output()
        .unwrap();
    let e = err(&o);
    assert_ne!(o.status.code(), Some(0), "{e}");
    assert!(
        e.contains("GEARSWEEP_DEVICE_TIMEOUT_S") && e.contains("soon") && e.contains("86400"),
        "{e}"
    );
}

/// Purpose: `--backend auto` says once on stderr which backend it chose and why (here,
/// with lavapipe only, the CPU because only software adapters were found; with a
/// hardware GPU the adapter), and records that sentence in the results' backend
/// record: `run --json` (`backend_choice`) and a sweep's manifest.json (the speed
/// sweep's backend.json gets the same key, untested here); the existing `backend`
/// keys are kept.
#[test]
fn backend_auto_says_what_it_chose_and_why_on_stderr_and_in_the_backend_record() {
    let hardware = gearsweep::gpu::hardware_available();
    let check = |why: &str| {
        if hardware {
            assert!(why.starts_with("auto chose gpu: hardware adapter"), "{why}");
        } else {
            assert!(why.starts_with("auto chose cpu: "), "{why}");
            assert!(
                why.contains("no GPU adapter") || why.contains("only software adapters"),
                "{why}"
            );
        }
    };
    let o = Command::new(BIN)
        .args(["run", "--backend", "auto", "--mesh-periods", "2", "--json"])
        .env_remove("GEARSWEEP_ADAPTER")
        .env_remove("WGPU_ADAPTER_NAME")
        .output()
        .unwrap();
    let e = err(&o);
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert_eq!(e.matches("backend auto chose").count(), 1, "{e}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert!(v["backend"].is_string());
    check(v["backend_choice"].as_str().unwrap());
    assert!(e.contains(v["backend_choice"].as_str().unwrap()), "{e}");

    let d = tmp("auto-choice");
    let spec = write_spec(&d, "spec.json", &tiny_grid(1));
    let out = d.join("run");
    let o = sweep_cmd(&spec, &out, &["--backend", "auto", "--quiet"])
        .env_remove("GEARSWEEP_ADAPTER")
        .env_remove("WGPU_ADAPTER_NAME")
        .output()
        .unwrap();
    let e = err(&o);
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert_eq!(e.matches("backend auto chose").count(), 1, "{e}");
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("manifest.json")).unwrap()).unwrap();
    assert!(m["backend"].is_string());
    check(m["backend_choice"].as_str().unwrap());
}

/// Purpose: the cases one submission holds are derived from the adapter's limits
/// (`max_storage_buffer_binding_size`, `max_buffer_size`) and the per-case bytes of
/// each buffer: on this adapter at least 1, every buffer of that many cases within
/// the limit, and one case more overflowing some buffer.
#[test]
fn the_cases_per_submission_follow_the_adapters_limits() {
    let Some(g) = gpu("cases per submission") else {
        return;
    };
    use gearsweep::gpu::{buffer_limit, max_cases_per_submission, per_case_bytes};
    let limits = &g.context().limits;
    let limit = buffer_limit(limits);
    assert!(limit <= limits.max_storage_buffer_binding_size && limit <= limits.max_buffer_size);
    let per_case = per_case_bytes(4, gearsweep::bearing::DEFAULT_NODES, 120, false);
    assert_eq!(per_case.len(), 8);
    assert!(per_case.iter().all(|(_, b)| *b > 0), "{per_case:?}");
    let n = max_cases_per_submission(limit, &per_case);
    assert_eq!(n, g.max_cases_per_submission(4, gearsweep::bearing::DEFAULT_NODES, 120));
    eprintln!("cases per submission: {n} (buffer limit {limit} B, per case {per_case:?})");
    assert!(n >= 1);
    assert!(per_case.iter().all(|(_, b)| n * b <= limit));
    assert!(per_case.iter().any(|(_, b)| (n + 1) * b > limit));
    // Per-slice outputs, when asked, are one more buffer and never raise the figure.
    let with_slices = per_case_bytes(4, gearsweep::bearing::DEFAULT_NODES, 120, true);
    assert!(max_cases_per_submission(limit, &with_slices) <= n);
}

/// Purpose (issue 26, overlap): a lockstep batch on the GPU runs as two halves that
/// ping-pong on two threads, each with an executor of its own on the one device
/// (`Backend::split`: the device, queue and compiled pipelines shared, buffers and warm
/// fields its own, each waiting for its own submissions), and gives the numbers of the
/// same batch in one lockstep bit for bit (records and histories, wall times aside:
/// each case's fields and mesh contact are computed from its own slots and slices
/// alone).
#[test]
fn two_halves_on_one_device_give_the_one_lockstep_numbers_bit_for_bit() {
    let Some(g) = gpu("pipeline halves") else {
        return;
    };
    let mut gb = GpuBackend::with_executor(g);
    let sibling = gb.split().expect("the GPU backend splits");
    assert_eq!(sibling.name(), gb.name());
    drop(sibling);
    let specs = short_specs();
    let mut run = |halves: usize| {
        let before = gb.executor().timings.submissions;
        let t = std::time::Instant::now();
        let mut out = gearsweep::dynamics::run_batch(
            &specs,
            &mut gb,
            &gearsweep::dynamics::RunOptions {
                history: true,
                pipeline_halves: Some(halves),
                ..Default::default()
            },
        );
        let wall = t.elapsed().as_secs_f64();
        for (r, _) in &mut out {
            assert_eq!(r.status, "ok", "{halves} halves");
            r.wall_time_s = 0.0;
        }
        let json: Vec<String> = out
            .iter()
            .map(|(r, h)| serde_json::to_string(&(r, h)).unwrap())
            .collect();
        (json, wall, gb.executor().timings.submissions - before)
    };
    let (one, wall_one, subs_one) = run(1);
    let (two, wall_two, subs_two) = run(2);
    eprintln!("lavapipe: one lockstep {wall_one:.2} s ({subs_one} submissions), two halves {wall_two:.2} s ({subs_two} of the first half's)");
    assert_eq!(one.len(), two.len());
    for (i, (a, b)) in one.iter().zip(&two).enumerate() {
        assert_eq!(a, b, "case {i}: two halves vs one lockstep");
    }
    // The first half's executor submitted its own half's Newton iterations (a half has
    // about the batch's count: one submission per iteration of its cases).
    assert!(subs_two > 0 && subs_two <= subs_one, "{subs_two} vs {subs_one}");
}
