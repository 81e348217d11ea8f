//! Fault injection on real sweeps run by the binary: kills at random moments (sweep
//! and merge), a full disk, hand-edited results, cases that fail or panic or hang, a
//! GPU device lost mid-batch, two processes on one directory. Each checks that no
//! finished case is lost or duplicated, that the files stay parseable, and that the
//! error says what happened.

#[path = "common/sweepdir.rs"]
mod sweepdir;
#[path = "common/synthetic.rs"]
mod synthetic;

use gearsweep::sweep::runner::{read_results, MANIFEST, RESULTS};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::Stdio;
use std::time::{Duration, Instant};
use sweepdir::*;

/// A reference run of the 2 × 7 tiny grid (14 cases): (spec, directory).
fn reference(d: &Path) -> (PathBuf, PathBuf) {
    let spec = write_spec(d, "spec.json", &tiny_grid(7));
    let full = d.join("full");
    let o = sweep(&spec, &full, &["--batch-size", "2", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    (spec, full)
}

/// Starts `cmd`, SIGKILLs it after `delay_s`; whether it was still running then.
fn kill_after(cmd: &mut std::process::Command, delay_s: f64) -> bool {
    let mut child = cmd.stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    std::thread::sleep(Duration::from_secs_f64(delay_s));
    let running = child.try_wait().unwrap().is_none();
    child.kill().unwrap(); // SIGKILL on Unix
    child.wait().unwrap();
    running
}

#[test]
fn sigkill_at_random_moments_during_a_sweep_then_resume_gives_the_uninterrupted_result() {
    let d = tmp("kill-sweep");
    let (spec, full) = reference(&d);
    let want = case_set(&full);
    let t = Instant::now();
    let _ = sweep(&spec, &d.join("timing"), &["--batch-size", "2", "--quiet"]);
    let run_s = t.elapsed().as_secs_f64();
    let mut seed = 16u64;
    let mut kills = 0;
    for k in 0..10 {
        let cut = d.join(format!("cut{k}"));
        // A moment anywhere in the first 80 % of a run, start-up included.
        let delay = 0.8 * run_s * (splitmix(&mut seed) % 1000) as f64 / 1000.0;
        kills += usize::from(kill_after(
            &mut sweep_cmd(&spec, &cut, &["--batch-size", "2", "--quiet"]),
            delay,
        ));
        // What the kill left is readable (a torn last line at most).
        let partial = read_results(&cut.join(RESULTS)).unwrap();
        assert!(partial.lines.len() <= 14);
        let o = sweep(&spec, &cut, &["--resume", "--batch-size", "3"]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "seed {k}, killed after {delay:.2} s: {}",
            err(&o)
        );
        assert_eq!(case_set(&cut), want, "seed {k}, killed after {delay:.2} s");
    }
    eprintln!("sweep kills: 10 runs, {kills} killed mid-run (run {run_s:.2} s), 0 cases lost or duplicated");
    assert!(kills >= 4, "only {kills} of 10 kills landed mid-run");
}

#[test]
fn sigkill_during_a_merge_then_merging_again_gives_the_uninterrupted_result() {
    let d = tmp("kill-merge");
    let spec = tiny_grid(2000); // 4000 cases, never run: shards of synthetic records
    let shards: Vec<PathBuf> = (0..4)
        .map(|i| {
            let s = d.join(format!("shard-{i}"));
            synthetic::write_shard(&spec, &s, Some((i, 4)));
            s
        })
        .collect();
    let full = d.join("full");
    let t = Instant::now();
    let o = merge(&shards, &full);
    let merge_s = t.elapsed().as_secs_f64();
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    let want = std::fs::read(full.join(RESULTS)).unwrap();
    let mut seed = 61u64;
    let mut kills = 0;
    for k in 0..10 {
        let out = d.join(format!("m{k}"));
        let delay = merge_s * (splitmix(&mut seed) % 1000) as f64 / 1000.0;
        let mut cmd = std::process::Command::new(BIN);
        cmd.arg("merge").args(&shards).arg("--out").arg(&out);
        kills += usize::from(kill_after(&mut cmd, delay));
        // Never a half-merged directory: either the whole merge or nothing.
        if out.join(MANIFEST).exists() {
            assert_eq!(std::fs::read(out.join(RESULTS)).unwrap(), want, "seed {k}");
            continue;
        }
        assert!(!out.join(RESULTS).exists(), "seed {k}: results without a manifest");
        let o = merge(&shards, &out);
        assert_eq!(o.status.code(), Some(0), "seed {k}: {}", err(&o));
        assert_eq!(std::fs::read(out.join(RESULTS)).unwrap(), want, "seed {k}");
    }
    eprintln!("merge kills: 10 runs, {kills} killed mid-merge (merge {merge_s:.2} s), 0 cases lost or duplicated");
    assert!(kills >= 3, "only {kills} of 10 kills landed mid-merge");
}

#[test]
fn a_full_disk_stops_with_a_clear_error_and_resume_completes_once_space_is_freed() {
    let d = tmp("disk-full");
    let (spec, full) = reference(&d);
    let want = case_set(&full);
    let mnt = d.join("small");
    std::fs::create_dir_all(&mnt).unwrap();
    let mounted = std::process::Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=2m", "tmpfs"])
        .arg(&mnt)
        .output();
    match mounted {
        Ok(o) if o.status.success() => {}
        Ok(o) => {
            eprintln!("skipped: cannot mount a tmpfs here ({})", err(&o).trim());
            return;
        }
        Err(e) => {
            eprintln!("skipped: cannot run mount ({e})");
            return;
        }
    }
    struct Unmount(PathBuf);
    impl Drop for Unmount {
        fn drop(&mut self) {
            let _ = std::process::Command::new("umount").arg(&self.0).status();
        }
    }
    let _guard = Unmount(mnt.clone());
    // Fill the disk but ~10 KiB: the manifest and about two batches fit.
    let filler = mnt.join("filler");
    let free = |p: &Path| {
        let c = std::ffi::CString::new(p.to_str().unwrap()).unwrap();
        let mut s: libc::statvfs = unsafe { std::mem::zeroed() };
        // SAFETY: statvfs on a valid C string into a zeroed struct.
        assert_eq!(unsafe { libc::statvfs(c.as_ptr(), &mut s) }, 0);
        s.f_bavail as u64 * s.f_frsize as u64
    };
    let leave = 20 * 1024;
    std::fs::write(&filler, vec![0u8; (free(&mnt) - leave) as usize]).unwrap();
    let out = mnt.join("run");
    let o = sweep(&spec, &out, &["--batch-size", "2", "--quiet"]);
    let e = err(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains("no space left on the device") && e.contains("--resume"),
        "{e}"
    );
    // What is on disk is whole batches of good lines, and part of the cases.
    let partial = read_results(&out.join(RESULTS)).unwrap();
    assert!(!partial.torn, "the cut-back batch left a torn line");
    assert!(
        partial.lines.len() < 14 && partial.lines.len() % 2 == 0,
        "{}",
        partial.lines.len()
    );
    // Still full: resume says so again and loses nothing.
    let o = sweep(&spec, &out, &["--resume", "--batch-size", "2", "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(read_results(&out.join(RESULTS)).unwrap().lines.len() >= partial.lines.len());
    std::fs::remove_file(&filler).unwrap();
    let o = sweep(&spec, &out, &["--resume", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert_eq!(case_set(&out), want);
    eprintln!(
        "disk full: stopped after {} of 14 cases, resumed to 14, 0 lost",
        partial.lines.len()
    );
}

#[test]
fn hand_edited_results_are_refused_by_resume_and_merge_with_the_line_number() {
    let d = tmp("edited");
    let (spec, full) = reference(&d);
    let text = std::fs::read_to_string(full.join(RESULTS)).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    // A line of another spec: the same index, other inputs.
    let other_spec = write_spec(&d, "other.json", &tiny_grid(6));
    let other = d.join("other");
    assert_eq!(sweep(&other_spec, &other, &["--quiet"]).status.code(), Some(0));
    let foreign = std::fs::read_to_string(other.join(RESULTS))
        .unwrap()
        .lines()
        .nth(4)
        .unwrap()
        .to_string();
    let mut corrupt = lines.clone();
    corrupt[4] = "{\"case_id\": \"c0004\", \"index\": 4, \"inputs\": {\"operating.sp";
    let mut mixed = lines.clone();
    mixed[4] = &foreign;
    let mut dup = lines.clone();
    dup.insert(9, lines[2]);
    for (what, edited, needle) in [
        ("corrupted line", corrupt, "line 5 is not a case record"),
        ("line of another spec", mixed, "line 5: case c0004 has inputs"),
        ("duplicate", dup, "line 10: case c0002 is already on line 3"),
    ] {
        let dir = d.join(what.replace(' ', "-"));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::copy(full.join(MANIFEST), dir.join(MANIFEST)).unwrap();
        let body = edited.join("\n") + "\n";
        std::fs::write(dir.join(RESULTS), &body).unwrap();
        let o = sweep(&spec, &dir, &["--resume", "--quiet"]);
        assert_eq!(o.status.code(), Some(2), "{what}: {}", err(&o));
        assert!(err(&o).contains(needle), "{what}: resume said: {}", err(&o));
        let o = merge(std::slice::from_ref(&dir), &d.join(format!("{what}-merged")));
        assert_eq!(o.status.code(), Some(2), "{what}: {}", err(&o));
        assert!(err(&o).contains(needle), "{what}: merge said: {}", err(&o));
        // Refusing changed nothing.
        assert_eq!(std::fs::read_to_string(dir.join(RESULTS)).unwrap(), body, "{what}");
        assert!(!d.join(format!("{what}-merged")).join(RESULTS).exists());
    }
}

#[test]
fn failing_panicking_and_slow_cases_are_recorded_with_the_reason_and_the_sweep_goes_on() {
    let d = tmp("bad-cases");
    // Extreme but valid inputs: no lift at 0.01 rad/s, 3·10⁴ N·m (a nominal tooth
    // stress F_t/(b m_n) of 597 MPa, just inside the physical range) at 100 rad/s, where
    // the static film of B4 (3.24 µm) is below the Λ = 3 limit of 3.36 µm (at 550 rad/s
    // the same torque is carried at ε ≈ 0.84 with 11.8 µm of film: it ran ok once the
    // 2026-12-21 stepping changes stopped a Newton iterate from crossing ε = 1 at 16
    // steps per mesh period, and an ok case is not what this test needs), a 4 µm clearance
    // (c/R = 0.11 ‰, just inside the physical range of src/config/plausibility.rs:
    // thermal runaway), a 5 µm clearance on the gear's bearings (thermal runaway of B3;
    // it replaces 3800 rad/s, whose failure — a Newton iterate of the coarse 16-step
    // mesh period crossing ε = 1 — came and went with rounding-level changes of the
    // Newton path: ok at 16 and 64 steps, failed at 32, on the 2026-12-21 build); and
    // one case 2000× longer than the others.
    let spec = write_spec(
        &d,
        "spec.json",
        &tiny_spec(
            json!([]),
            json!({"type": "cases", "cases": [
                {"operating.speed_rad_s": 300},
                {"operating.speed_rad_s": 0.01},
                {"operating.torque_n_m": 3e4, "operating.speed_rad_s": 100},
                {"bearings.pinion.radial_clearance_um": 4},
                {"operating.speed_rad_s": 400},
                {"bearings.gear.radial_clearance_um": 5},
                {"simulation.mesh_periods": 8000},
                {"operating.speed_rad_s": 500}
            ]}),
        ),
    );
    let out = d.join("run");
    let t = Instant::now();
    let o = sweep_cmd(
        &spec,
        &out,
        &["--batch-size", "1", "--case-timeout-s", "1.5", "--quiet"],
    )
    .env("GEARSWEEP_INJECT_FAULTS", "panic=c0004")
    .output()
    .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    assert!(t.elapsed() < Duration::from_secs(60), "the slow case was not cut off");
    let recs = records(&out);
    assert_eq!(recs.len(), 8);
    let reason = |i: usize| recs[i]["failure_reason"].as_str().unwrap_or("").to_string();
    for i in [0, 7] {
        assert_eq!(recs[i]["status"], "ok", "{}", reason(i));
    }
    for i in [1, 2, 3, 5] {
        assert_eq!(recs[i]["status"], "failed", "case {i}: {}", recs[i]);
        assert_eq!(recs[i]["failure_kind"], "case");
        assert!(reason(i).contains("bearing `"), "{}", reason(i));
    }
    assert!(reason(3).contains("thermal runaway"), "{}", reason(3));
    assert!(
        reason(4).contains("panic: injected panic in case c0004"),
        "{}",
        reason(4)
    );
    assert!(recs[4]["backend"].as_str().unwrap().starts_with("cpu"));
    assert!(reason(6).contains("--case-timeout-s"), "{}", reason(6));
    // No NaN or infinity reaches the file (null instead): every line parsed above.
    // A resume keeps case failures; --retry-failed reruns them (the panic is gone now).
    let o = sweep(
        &spec,
        &out,
        &["--resume", "--quiet", "--batch-size", "1", "--case-timeout-s", "1.5"],
    );
    assert_eq!(o.status.code(), Some(1));
    assert_eq!(records(&out), recs);
    let o = sweep(
        &spec,
        &out,
        &[
            "--resume",
            "--retry-failed",
            "--batch-size",
            "1",
            "--case-timeout-s",
            "1.5",
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    assert!(err(&o).contains("reran 6 cases"), "{}", err(&o));
    let again = case_set(&out);
    assert_eq!(again.len(), 8);
    assert_eq!(again["c0004"][2], "ok");
    assert_eq!(again["c0006"][2], "failed");
}

#[test]
fn a_device_lost_mid_batch_reruns_the_batch_on_the_cpu_and_records_who_ran_each_case() {
    let d = tmp("device-lost");
    let (spec, full) = reference(&d);
    let want = case_set(&full);
    let out = d.join("run");
    // The twin executor behind the GPU backend's interface works for 250 submissions,
    // then its device is lost: one batch of 3 of these cases takes ≈ 150 (64 steps ×
    // ≈ 2.3 Newton iterations, one submission each, measured 2026-12-15), so the loss
    // falls in the second batch; the assertions below check that it did.
    let o = sweep_cmd(&spec, &out, &["--backend", "gpu", "--batch-size", "3"])
        .env("GEARSWEEP_INJECT_FAULTS", "device-lost-after=250")
        .output()
        .unwrap();
    let e = err(&o);
    assert_eq!(o.status.code(), Some(0), "{e}");
    assert!(e.contains("failed mid-batch") && e.contains("device lost"), "{e}");
    let recs = records(&out);
    assert_eq!(recs.len(), 14);
    let on_gpu: Vec<bool> = recs
        .iter()
        .map(|r| r["backend"].as_str().unwrap().starts_with("gpu-test"))
        .collect();
    let first_cpu = on_gpu.iter().position(|g| !g).expect("the device was never lost");
    assert!(first_cpu > 0, "the device was lost before the first batch");
    assert!(on_gpu[first_cpu..].iter().all(|g| !g), "a case ran on the lost device");
    assert!(recs[first_cpu]["rerun_after_backend_failure"]
        .as_str()
        .unwrap()
        .contains("device lost"));
    assert!(recs.iter().all(|r| r["status"] == "ok"));
    // The cases the CPU ran are the CPU's numbers.
    let got = case_set(&out);
    for r in &recs[first_cpu..] {
        let id = r["case_id"].as_str().unwrap();
        assert_eq!(got[id], want[id], "{id}");
    }

    // A record of an infrastructure failure (as an older run, or a CPU rerun that
    // failed too, leaves it) is rerun by a plain resume, and stays one line.
    let mut lines: Vec<Value> = records(&full);
    lines[5]["status"] = "failed".into();
    lines[5]["failure_kind"] = "infrastructure".into();
    lines[5]["failure_reason"] = "bearing `B1`: gpu backend failed: device lost".into();
    lines[5]["outputs"] = Value::Null;
    lines[8]["status"] = "failed".into();
    lines[8]["failure_kind"] = Value::Null; // written before failure_kind existed
    lines[8]["failure_reason"] = "bearing `B2`: gpu (x) backend failed: read-back failed".into();
    let dir = d.join("infra");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::copy(full.join(MANIFEST), dir.join(MANIFEST)).unwrap();
    let body: String = lines.iter().map(|l| l.to_string() + "\n").collect();
    std::fs::write(dir.join(RESULTS), body).unwrap();
    let o = sweep(&spec, &dir, &["--resume"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(err(&o).contains("reran 2 cases"), "{}", err(&o));
    assert_eq!(case_set(&dir), want);
}

#[test]
fn a_second_process_is_refused_with_the_holders_pid_and_a_killed_holder_leaves_no_stale_lock() {
    let d = tmp("lock");
    let spec = write_spec(&d, "spec.json", &tiny_grid(15));
    let out = d.join("run");
    let mut first = sweep_cmd(&spec, &out, &["--batch-size", "1", "--quiet"])
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let t = Instant::now();
    while read_results(&out.join(RESULTS)).map_or(0, |f| f.lines.len()) < 1 && t.elapsed() < Duration::from_secs(60) {
        std::thread::sleep(Duration::from_millis(20));
    }
    let o = sweep(&spec, &out, &["--resume", "--quiet"]);
    let e = err(&o);
    let still_running = first.try_wait().unwrap().is_none();
    first.kill().unwrap();
    first.wait().unwrap();
    assert!(still_running, "the first run ended before the second started");
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(
        e.contains(&format!("another gearsweep process (pid {})", first.id())),
        "{e}"
    );
    // The killed holder's .lock (with its pid) is still there, and blocks nothing.
    assert!(out.join(".lock").exists());
    let o = sweep(&spec, &out, &["--resume", "--quiet"]);
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert_eq!(case_set(&out).len(), 30);
}

/// A short dynamic calibration of the paper spur rig (seconds): one parameter, one
/// dynamic target at two speeds, two dynamic generations of 4 and the Jacobian stage.
fn short_calibration(d: &Path) -> PathBuf {
    let spec = json!({
        "name": "kill-calibration",
        "base": {"builtin": "paper_spur"},
        "set": {"simulation.mesh_periods": 36, "simulation.output_periods": 28, "shafts.elements_per_span": 3},
        "parameters": [
            {"path": "shafts.pinion.coupling.torsional_stiffness_n_m_per_rad", "min": 1e5, "max": 1e8, "scale": "log"}
        ],
        "targets": [
            {"target": "max_dynamic_coefficient", "at": {"spacing_mm": 640, "speeds_rad_s": [300, 500, 100]},
             "value": 1.2, "tolerance": 0.05}
        ],
        "search": {"seed": 5, "modal": {"population": 4, "generations": 0}, "dynamic": {"population": 4, "generations": 1}}
    });
    write_spec(d, "calibration.json", &spec)
}

/// The paper spur rig's static tip-relief optimisation, shortened (quasi-static: seconds).
fn short_optimisation(d: &Path) -> PathBuf {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/optimize/paper-spur-relief-static.json");
    let mut spec: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    spec["base"] = json!({"builtin": "paper_spur"});
    spec["search"]["population"] = json!(8);
    spec["search"]["generations"] = json!(4);
    write_spec(d, "optimisation.json", &spec)
}

/// `gearsweep TOOL SPEC --out OUT --backend cpu --quiet EXTRA…` (faults removed).
fn tool_cmd(tool: &str, spec: &Path, out: &Path, extra: &[&str]) -> std::process::Command {
    let mut c = std::process::Command::new(BIN);
    c.arg(tool)
        .arg(spec)
        .arg("--out")
        .arg(out)
        .args(["--quiet", "--no-plots"])
        .args(extra)
        .env_remove("GEARSWEEP_INJECT_FAULTS");
    if !extra.contains(&"--backend") {
        c.args(["--backend", "cpu"]);
    }
    c
}

/// The lines of `dir/candidates.jsonl`, sorted (a lost or duplicated candidate shows).
fn candidate_lines(dir: &Path) -> Vec<String> {
    let mut l: Vec<String> = std::fs::read_to_string(dir.join("candidates.jsonl"))
        .unwrap_or_default()
        .lines()
        .map(String::from)
        .collect();
    l.sort();
    l
}

/// Kills `tool` at `runs` moments spread over its uninterrupted run time (seeded, so
/// the moments are the same on every machine's share), resumes each killed folder to
/// the end and checks that its candidates and its answer (`answer`, a file of the
/// folder) equal the uninterrupted run's.
fn kill_and_resume(tool: &str, spec: &Path, d: &Path, answer: &str, runs: usize) {
    let full = d.join("full");
    let t = Instant::now();
    let o = tool_cmd(tool, spec, &full, &[]).output().unwrap();
    let run_s = t.elapsed().as_secs_f64();
    assert!(o.status.code().is_some_and(|c| c <= 1), "{}", err(&o));
    let want = candidate_lines(&full);
    let want_answer = std::fs::read_to_string(full.join(answer)).unwrap();
    let mut kills = 0;
    for k in 0..runs {
        let cut = d.join(format!("cut{k}"));
        // Moments from 5 % to 95 % of the run, in a seeded shuffled order.
        let delay = run_s * (0.05 + 0.9 * ((k * 7 + 3) % runs) as f64 / (runs - 1).max(1) as f64);
        kills += usize::from(kill_after(&mut tool_cmd(tool, spec, &cut, &[]), delay));
        let resume: &[&str] = if cut.join("manifest.json").exists() {
            &["--resume"]
        } else {
            &[]
        };
        let o = tool_cmd(tool, spec, &cut, resume).output().unwrap();
        assert!(
            o.status.code().is_some_and(|c| c <= 1),
            "{tool}, killed after {delay:.2} s: {}",
            err(&o)
        );
        assert_eq!(candidate_lines(&cut), want, "{tool}, killed after {delay:.2} s");
        assert_eq!(
            std::fs::read_to_string(cut.join(answer)).unwrap(),
            want_answer,
            "{tool}, killed after {delay:.2} s"
        );
    }
    eprintln!("{tool} kills: {runs} runs, {kills} killed mid-run (run {run_s:.2} s), 0 candidates lost or duplicated");
    assert!(kills >= runs / 2, "only {kills} of {runs} kills landed mid-run");
}

#[test]
fn sigkill_at_random_moments_during_a_calibration_then_resume_gives_the_uninterrupted_result() {
    let d = tmp("kill-calibrate");
    let spec = short_calibration(&d);
    kill_and_resume("calibrate", &spec, &d, "calibrated.json", 5);
}

#[test]
fn sigkill_at_random_moments_during_an_optimisation_then_resume_gives_the_uninterrupted_result() {
    let d = tmp("kill-optimize");
    let spec = short_optimisation(&d);
    kill_and_resume("optimize", &spec, &d, "best.json", 5);
}

#[test]
fn a_device_lost_mid_calibration_reruns_on_the_cpu_and_no_candidate_fails_for_it() {
    // Issue 26: before, calibrate and optimize ran guarded_batch without the sweep's
    // lost-backend fallback, so a lost device became failed candidates, replayed on
    // every resume.
    let d = tmp("device-lost-calibrate");
    let spec = short_calibration(&d);
    let out = d.join("run");
    let o = tool_cmd("calibrate", &spec, &out, &["--backend", "gpu"])
        .env("GEARSWEEP_INJECT_FAULTS", "device-lost-after=3")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert!(
        err(&o).contains("which runs the rest of this calibration"),
        "{}",
        err(&o)
    );
    let rep: Value = serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert!(rep["backend"].as_str().unwrap().starts_with("cpu"), "{rep}");
    for l in candidate_lines(&out) {
        let v: Value = serde_json::from_str(&l).unwrap();
        assert!(v["details"]["failure"].is_null(), "{l}");
        assert!(v["details"]["misfit"].is_number(), "{l}");
    }
    // The device was lost at the first dynamic batch, so the CPU ran every dynamic
    // case: the candidates and the answer are the uninterrupted CPU run's.
    let full = d.join("full");
    let o = tool_cmd("calibrate", &spec, &full, &[]).output().unwrap();
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    assert_eq!(candidate_lines(&out), candidate_lines(&full));
    let answer = |dir: &Path| std::fs::read_to_string(dir.join("calibrated.json")).unwrap();
    assert_eq!(answer(&out), answer(&full));
}

#[test]
fn a_device_lost_mid_optimisation_reruns_on_the_cpu_and_gives_the_uninterrupted_result() {
    // Issue 26 item 3, for optimize (calibrate above): a lost device is replaced by the
    // CPU for the rest of the optimisation; no candidate fails for it, and the
    // candidates and the report equal the uninterrupted CPU run's (the device is lost
    // at the first dynamic batch, so the CPU ran every dynamic case).
    let d = tmp("device-lost-optimize");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/optimize/paper-spur-relief.json");
    let mut spec: Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    spec["base"] = json!({"builtin": "paper_spur"});
    spec["set"] = json!({"simulation.mesh_periods": 36, "simulation.output_periods": 28});
    spec["operating_points"]["speeds_rad_s"] = json!([400, 600, 200]);
    spec["search"] = json!({"seed": 1, "population": 4, "generations": 1});
    let spec = write_spec(&d, "optimisation.json", &spec);
    let (out, full) = (d.join("run"), d.join("full"));
    let o = tool_cmd("optimize", &spec, &out, &["--backend", "gpu"])
        .env("GEARSWEEP_INJECT_FAULTS", "device-lost-after=3")
        .output()
        .unwrap();
    assert!(o.status.code().is_some_and(|c| c <= 1), "{}", err(&o));
    assert!(
        err(&o).contains("which runs the rest of this optimisation"),
        "{}",
        err(&o)
    );
    let lines = candidate_lines(&out);
    assert!(lines.len() >= 5, "{} candidates", lines.len());
    for l in &lines {
        let v: Value = serde_json::from_str(l).unwrap();
        assert!(v["details"]["outcome"]["failure"].is_null(), "{l}");
        assert_ne!(v["details"]["status"], "failed", "{l}");
    }
    let o = tool_cmd("optimize", &spec, &full, &[]).output().unwrap();
    assert!(o.status.code().is_some_and(|c| c <= 1), "{}", err(&o));
    assert_eq!(lines, candidate_lines(&full));
    let report = |dir: &Path| {
        let mut v: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("report.json")).unwrap()).unwrap();
        v.as_object_mut().unwrap().remove("wall_s");
        v
    };
    assert_eq!(report(&out), report(&full));
}

#[test]
fn a_merge_holds_the_shards_locks_and_is_refused_while_a_shard_is_written() {
    // Issue 27 item 5: before, merge read the shards without their locks, so a
    // concurrent `--resume --retry-failed` could rewrite a file between the scan and
    // the copy by byte range.
    let d = tmp("merge-lock");
    let spec = write_spec(&d, "spec.json", &tiny_grid(3));
    let (a, b) = (d.join("s0"), d.join("s1"));
    for (dir, s) in [(&a, "0/2"), (&b, "1/2")] {
        let o = sweep(&spec, dir, &["--shard", s, "--quiet"]);
        assert_eq!(o.status.code(), Some(0), "{}", err(&o));
    }
    let lock = gearsweep::result_dir::DirLock::acquire(&b, "a sweep").unwrap();
    let o = merge(&[a.clone(), b.clone()], &d.join("merged"));
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(
        err(&o).contains(&format!("another gearsweep process (pid {})", std::process::id())),
        "{}",
        err(&o)
    );
    drop(lock);
    let o = merge(&[a, b], &d.join("merged"));
    assert_eq!(o.status.code(), Some(0), "{}", err(&o));
}

#[test]
fn one_slow_case_of_a_lockstep_batch_times_out_alone_and_the_others_finish() {
    // Issue 26 item 1: before, --case-timeout-s in a lockstep batch was measured from
    // the batch's start, so one slow case failed every case of its batch (as case
    // failures, never retried). A lockstep batch of 4 on the kernels' CPU twins (the
    // `twin` hook: the GPU backend's path without a GPU): a case whose set-up (50 shaft
    // elements per span) takes ≈ 9 s, one 2000× longer than the others, and two
    // ordinary ones (≈ 0.2 s each, measured 2026-12-24: margins of ≈ 4× and ≈ 12× on the
    // 2.5 s limit). Each case's own clock is limited: the two slow ones time out, the
    // ordinary ones finish.
    let d = tmp("lockstep-timeout");
    let spec = write_spec(
        &d,
        "spec.json",
        &tiny_spec(
            json!([]),
            json!({"type": "cases", "cases": [
                {"operating.speed_rad_s": 300},
                {"shafts.elements_per_span": 50},
                {"operating.speed_rad_s": 500},
                {"simulation.mesh_periods": 8000}
            ]}),
        ),
    );
    let out = d.join("run");
    let o = sweep_cmd(
        &spec,
        &out,
        &[
            "--backend",
            "gpu",
            "--batch-size",
            "4",
            "--case-timeout-s",
            "2.5",
            "--quiet",
        ],
    )
    .env("GEARSWEEP_INJECT_FAULTS", "twin")
    .output()
    .unwrap();
    assert_eq!(o.status.code(), Some(1), "{}", err(&o));
    let recs = records(&out);
    assert_eq!(recs.len(), 4);
    for r in &recs {
        assert!(r["backend"].as_str().unwrap().contains("twin"), "{r}");
    }
    for i in [0, 2] {
        assert_eq!(recs[i]["status"], "ok", "case {i}: {}", recs[i]);
    }
    for i in [1, 3] {
        assert_eq!(recs[i]["failure_kind"], "case", "case {i}: {}", recs[i]);
        let why = recs[i]["failure_reason"].as_str().unwrap();
        assert!(why.contains("--case-timeout-s"), "case {i}: {why}");
    }
}

/// A kernel executor of the tests: the lost device of `backend::faults` (`inner`),
/// counting the submissions it refused after the loss.
struct CountedLoss {
    inner: gearsweep::backend::faults::DeviceLoss<gearsweep::kernels::TwinKernels>,
    refused: usize,
}

impl CountedLoss {
    /// The twins, lost after `n` submissions.
    fn after(n: usize) -> Self {
        CountedLoss {
            inner: gearsweep::backend::faults::DeviceLoss {
                inner: gearsweep::kernels::TwinKernels::new(),
                submissions: 0,
                lost_after: n,
            },
            refused: 0,
        }
    }
}

impl gearsweep::gpu::KernelExecutor for CountedLoss {
    fn name(&self) -> String {
        self.inner.name()
    }
    fn set_slots(
        &mut self,
        nodes: u32,
        slots: &[gearsweep::kernels::reynolds::ReynoldsSlot],
    ) -> Result<(), gearsweep::gpu::GpuError> {
        self.inner.set_slots(nodes, slots)
    }
    fn set_film_slots(
        &mut self,
        slots: &[gearsweep::kernels::film2d::FilmSlot],
    ) -> Result<(), gearsweep::gpu::GpuError> {
        self.inner.set_film_slots(slots)
    }
    fn fields(&mut self) -> Result<Vec<f32>, gearsweep::gpu::GpuError> {
        self.inner.fields()
    }
    fn run(&mut self, batch: &mut gearsweep::kernels::KernelBatch) -> Result<(), gearsweep::gpu::GpuError> {
        let r = self.inner.run(batch);
        self.refused += usize::from(r.is_err());
        r
    }
}

/// `n` short cases (4 mesh periods of 16 steps) of `cfg` at 300, 400, … rad/s.
fn short_specs(cfg: &gearsweep::config::RigConfig, n: usize) -> Vec<gearsweep::dynamics::CaseSpec> {
    let mut c = cfg.clone();
    c.simulation.mesh_periods = 4;
    c.simulation.output_periods = 2;
    c.simulation.steps_per_mesh_period = 16;
    c.shafts.elements_per_span = 3;
    (0..n)
        .map(|i| {
            gearsweep::dynamics::CaseSpec::new(
                &c,
                300.0 + 100.0 * i as f64,
                c.operating.torque_n_m,
                c.shafts.bearing_spacing_mm,
            )
        })
        .collect()
}

#[test]
fn a_device_lost_mid_batch_fails_the_batch_at_once_without_step_halving() {
    // Issue 26 item 2: before, each case of a lockstep batch whose device was lost went
    // through step-halving recovery on the lost device (one more submission per halving
    // level, 3 per case, each up to the device's time-out) before failing. Now the first
    // failed submission ends the batch: every case fails as the machine's failure
    // (rerun elsewhere by the runner), and no further submission is made.
    let cfg = gearsweep::config::builtin(gearsweep::config::BuiltinRig::PaperSpur);
    let specs = short_specs(&cfg, 3);
    let mut b = gearsweep::backend::BatchBackend::with_executor(CountedLoss::after(20));
    let out = gearsweep::dynamics::run_batch(&specs, &mut b, &gearsweep::dynamics::RunOptions::default());
    for (r, _) in &out {
        assert!(r.infrastructure_failure, "{}", r.status);
        assert!(r.status.contains("device lost"), "{}", r.status);
    }
    assert_eq!(b.executor().refused, 1, "submissions made on the lost device");
}

/// A CPU backend that counts the Reynolds fields it is asked for.
struct CountingFields {
    inner: gearsweep::backend::CpuBackend,
    fields: usize,
}

impl gearsweep::backend::Backend for CountingFields {
    fn name(&self) -> String {
        "counting cpu".into()
    }
    fn set_bearings(&mut self, b: &[gearsweep::bearing::Bearing]) -> Result<(), gearsweep::bearing::BearingError> {
        self.inner.set_bearings(b)
    }
    fn bearings(
        &mut self,
        slots: &[usize],
        queries: &[gearsweep::batch::BearingQuery],
        out: &mut [Result<gearsweep::batch::BearingAnswer, gearsweep::bearing::BearingError>],
    ) {
        self.fields += queries.len();
        self.inner.bearings(slots, queries, out)
    }
    fn mesh_contact(&mut self, q: &[gearsweep::batch::MeshQuery<'_>], out: &mut [gearsweep::batch::MeshAnswer]) {
        self.inner.mesh_contact(q, out)
    }
}

#[test]
fn linear_bearings_send_no_reynolds_field_to_the_backend() {
    // Issue 26 item 4: before, `simulation.bearing_model: linear` solved every Reynolds
    // field of every Newton iteration and threw the answers away (the springs' forces
    // replaced them). The same results without a field asked for.
    let mut cfg = gearsweep::config::builtin(gearsweep::config::BuiltinRig::PaperSpur);
    cfg.simulation.bearing_model = gearsweep::config::BearingModel::Linear;
    let specs = short_specs(&cfg, 2);
    let mut b = CountingFields {
        inner: gearsweep::backend::CpuBackend::new(),
        fields: 0,
    };
    let out = gearsweep::dynamics::run_batch(&specs, &mut b, &gearsweep::dynamics::RunOptions::default());
    for (r, _) in &out {
        assert_eq!(r.status, "ok");
    }
    assert_eq!(b.fields, 0, "Reynolds fields asked for with linear bearings");
}

#[test]
fn a_device_lost_under_linear_bearings_or_linear_supports_is_reported_as_lost() {
    // Issue 26 item 4: before, a rig without Reynolds fields (linear bearings, or all
    // four main supports linear) saw a lost device only as NaN mesh answers, and the
    // case failed for a singular Newton matrix, a failure of the case that no resume
    // reruns. Now it is the machine's failure, named as the lost device.
    let mut linear = gearsweep::config::builtin(gearsweep::config::BuiltinRig::PaperSpur);
    linear.simulation.bearing_model = gearsweep::config::BearingModel::Linear;
    let mut v: Value = serde_json::from_str(gearsweep::config::BuiltinRig::PaperSpur.json()).unwrap();
    let support =
        json!({"kind": "linear", "stiffness_n_per_m": [[1e9, 0.0], [0.0, 1e9]], "tilting_stiffness_n_m_per_rad": 0.0});
    for s in ["pinion", "gear"] {
        v["shafts"][s]["supports"] = json!([support, support]);
    }
    v["bearings"] = json!({});
    let supports = gearsweep::config::from_json_str(&v.to_string()).unwrap();
    for (what, cfg) in [("linear bearings", linear), ("linear supports", supports)] {
        let specs = short_specs(&cfg, 2);
        let mut b = gearsweep::backend::faults::Faults::parse("device-lost-after=20")
            .lossy_backend()
            .unwrap();
        let out = gearsweep::dynamics::run_batch(&specs, b.as_mut(), &gearsweep::dynamics::RunOptions::default());
        for (r, _) in &out {
            assert!(r.infrastructure_failure, "{what}: {}", r.status);
            assert!(r.status.contains("device lost"), "{what}: {}", r.status);
        }
    }
}
