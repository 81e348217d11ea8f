//! The cluster documentation: the job scripts that scripts/slurm-e2e.sh submits to a
//! real Slurm (and the manifest scripts/k8s-validate.sh validates) are the ones
//! docs/cluster.md shows, so the tested and the documented copies cannot drift.

use std::path::Path;

#[test]
fn documented_job_scripts_are_the_tested_files() {
    let doc = std::fs::read_to_string("docs/cluster.md").unwrap();
    for (file, fence) in [
        ("docs/cluster/gearsweep-array.sbatch", "```bash\n"),
        ("docs/cluster/gearsweep-merge.sbatch", "```bash\n"),
        ("docs/cluster/gearsweep-indexed-job.yaml", "```yaml\n"),
    ] {
        let text = std::fs::read_to_string(file).unwrap();
        let block = format!("{fence}{text}```\n");
        assert!(doc.contains(&block), "docs/cluster.md does not show {file} verbatim");
        let name = Path::new(file).file_name().unwrap().to_str().unwrap();
        assert!(
            doc.contains(&format!("(cluster/{name})")),
            "docs/cluster.md does not link {file}"
        );
    }
    // The e2e spec is the one the e2e script runs, sharded as the docs say.
    let e2e = std::fs::read_to_string("scripts/slurm-e2e.sh").unwrap();
    assert!(e2e.contains("docs/cluster/gearsweep-array.sbatch") && e2e.contains("docs/cluster/gearsweep-merge.sbatch"));
    let sweep = gearsweep::sweep::Sweep::load(Path::new("configs/sweeps/cluster-e2e.json")).unwrap();
    assert_eq!(sweep.count, 36, "scripts/slurm-e2e.sh checks 36 cases");
}

#[path = "common/sweepdir.rs"]
mod sweepdir;
#[path = "common/synthetic.rs"]
mod synthetic;

/// Runs `cmd` to its end: (exit code, peak resident memory in MiB, wall time in s).
/// The peak is the child's own high-water mark (`VmHWM` of /proc/PID/status, which
/// starts afresh at exec, unlike rusage's ru_maxrss that inherits the spawning test's
/// pages), read every 5 ms while it runs: it misses at most the last 5 ms of growth.
fn peak_memory(cmd: &mut std::process::Command) -> (i32, f64, f64) {
    let t = std::time::Instant::now();
    let mut child = cmd
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let status_file = format!("/proc/{}/status", child.id());
    let mut peak_kib = 0u64;
    let code = loop {
        if let Ok(text) = std::fs::read_to_string(&status_file) {
            let hwm = text
                .lines()
                .find_map(|l| l.strip_prefix("VmHWM:"))
                .and_then(|v| v.trim().trim_end_matches("kB").trim().parse::<u64>().ok());
            peak_kib = peak_kib.max(hwm.unwrap_or(0));
        }
        if let Some(s) = child.try_wait().unwrap() {
            break s.code().unwrap_or(-1);
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    };
    (code, peak_kib as f64 / 1024.0, t.elapsed().as_secs_f64())
}

/// Synthetic shard directories of `n` cases (4 shards of valid records of a real spec,
/// ~3 KiB each, as in the 10⁶-case campaign of the issue), merged, exported to CSV and
/// plotted: the report lines and the peak memory (MiB) of merge, export and plot.
fn scale_run(n: usize) -> (Vec<String>, [f64; 3]) {
    let mut report = Vec::new();
    let d = sweepdir::tmp(&format!("scale-{n}"));
    let spec = sweepdir::tiny_grid(n / 2);
    let t = std::time::Instant::now();
    let shards: Vec<std::path::PathBuf> = (0..4)
        .map(|i| {
            let s = d.join(format!("shard-{i}"));
            synthetic::write_shard(&spec, &s, Some((i, 4)));
            s
        })
        .collect();
    report.push(format!(
        "{n} cases: synthetic shards written in {:.1} s",
        t.elapsed().as_secs_f64()
    ));
    let all = d.join("all");
    let mut merge = std::process::Command::new(sweepdir::BIN);
    merge.arg("merge").args(&shards).arg("--out").arg(&all);
    let m = peak_memory(&mut merge);
    assert_eq!(m.0, 0, "merge of {n} cases failed");
    let mut export = std::process::Command::new(sweepdir::BIN);
    export.arg("export").arg(&all).arg("--csv");
    let e = peak_memory(&mut export);
    assert_eq!(e.0, 0, "export of {n} cases failed");
    let csv = std::io::BufReader::new(std::fs::File::open(all.join("results.csv")).unwrap());
    assert_eq!(std::io::BufRead::lines(csv).count(), n + 1);
    let mut plot = std::process::Command::new(sweepdir::BIN);
    plot.arg("plot")
        .arg(&all)
        .args(["--x", "speed_rad_s", "--output", "dte_rms_um"]);
    let p = peak_memory(&mut plot);
    assert_eq!(p.0, 0, "plot of {n} cases failed");
    let bytes = std::fs::metadata(all.join(gearsweep::sweep::runner::RESULTS))
        .unwrap()
        .len();
    for (what, r) in [("merge", m), ("export --csv", e), ("plot", p)] {
        report.push(format!(
            "{n} cases ({:.0} MB): {what}: {:.2} s, peak {:.1} MiB",
            bytes as f64 / 1e6,
            r.2,
            r.1
        ));
        assert!(r.1 <= 256.0, "{what} of {n} cases peaked at {:.1} MiB", r.1);
    }
    let _ = std::fs::remove_dir_all(&d);
    (report, [m.1, e.1, p.1])
}

/// Merge, CSV export and plot stream: at 10⁴ and 10⁵ cases their peak memory stays
/// under 256 MiB and does not grow with the count; the times are printed (measured,
/// not asserted: the machine is shared).
#[test]
fn merge_export_and_plot_stream_at_ten_thousand_and_a_hundred_thousand_cases() {
    let (mut report, small) = scale_run(10_000);
    let (more, large) = scale_run(100_000);
    report.extend(more);
    eprintln!("{}", report.join("\n"));
    // Ten times the cases: the peaks grow by the 24-byte-per-case index at most
    // (2.4 MB), nowhere near the 290 MB more of records.
    for k in 0..3 {
        assert!(
            large[k] <= small[k] + 32.0,
            "peak grew with the count: {small:?} → {large:?}"
        );
    }
    // The 10⁶-case campaign of docs/cluster.md (≈ 3.2 GB of results.jsonl) is the same
    // run at a count given by hand: GEARSWEEP_SCALE_CASES=1000000 cargo test --release
    // --test cluster -- --nocapture (its peaks must stay under the same bound).
    if let Some(n) = std::env::var("GEARSWEEP_SCALE_CASES").ok().and_then(|v| v.parse().ok()) {
        let (report, peaks) = scale_run(n);
        eprintln!("{}", report.join("\n"));
        assert!(
            peaks.iter().all(|&p| p <= 256.0),
            "peak above 256 MiB at {n} cases: {peaks:?}"
        );
    }
}
