//! `gearsweep sweep [SPEC] [--out DIR] [--dry-run] [--resume [--retry-failed]] [--shard i/n] [--yes]
//! [--backend cpu|gpu|auto] [--case-timeout-s S] [--quiet]`.
//!
//! Without SPEC: the built-in paper study (spur and helical speed sweeps at both
//! bearing spacings, 640 and 320 mm) into `./gearsweep-out/` with the paper's figures.
//!
//! Exit code: 0 when every case is ok, 1 when some case failed (its reason is in
//! `results.jsonl`), 2 for a usage or input error (nothing run).

use anyhow::{anyhow, Context, Result};
use gearsweep::dynamics::{run_batch, BearingResult, CaseResult, CaseSpec, RunOptions};
use gearsweep::sweep::progress::{Progress, ProgressMode};
use gearsweep::sweep::runner::{default_batch_size, shard_cases};
use gearsweep::sweep::spec::DEFAULT_CONFIRM_ABOVE;
use gearsweep::sweep::{make_backend, BackendChoice, Shard, Sweep, SweepRunner};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::{Duration, Instant};

/// The built-in paper study on the calibrated rigs (the default): (sub-folder, spec text).
/// The rigs carry the values identified by `gearsweep calibrate` on Fig. 4 within the
/// bounds declared in docs/paper-rig.md; the helical study is a prediction.
const PAPER_STUDY: [(&str, &str); 2] = [
    ("spur", include_str!("../../configs/sweeps/paper-fig4-calibrated.json")),
    (
        "helical",
        include_str!("../../configs/sweeps/paper-helical-calibrated.json"),
    ),
];

/// The same study on the table-faithful rigs (`--table-faithful`): Tables 1–3 of the
/// paper and the documented physical choices, nothing fitted.
const PAPER_STUDY_TABLE_FAITHFUL: [(&str, &str); 2] = [
    ("spur", include_str!("../../configs/sweeps/paper-fig4.json")),
    ("helical", include_str!("../../configs/sweeps/paper-helical.json")),
];

/// The sub-study (`spur`, `helical`) of the built-in paper study whose spec is named
/// `spec_name` (either set of rigs), if it is one: `merge` draws its figures as an
/// unsharded run does.
pub(super) fn paper_sub_study(spec_name: &str) -> Option<&'static str> {
    PAPER_STUDY
        .iter()
        .chain(&PAPER_STUDY_TABLE_FAITHFUL)
        .find(|(_, text)| serde_json::from_str::<Value>(text).is_ok_and(|v| v["name"].as_str() == Some(spec_name)))
        .map(|(sub, _)| *sub)
}

/// The paper's stated values for the study's dynamic-coefficient figures, by sub-folder
/// and bearing spacing (mm): §4 of the paper (Figs. 4 and 6).
fn paper_marks(sub: &str, spacing_mm: f64) -> Vec<super::figures::PaperMark> {
    let mark = |label: &str, w: f64, r: Option<f64>| super::figures::PaperMark {
        label: label.to_string(),
        speed_rad_s: w,
        dynamic_coefficient: r,
    };
    match (sub, spacing_mm as i64) {
        ("spur", 640) => vec![mark(
            "paper Fig. 4a: top critical speed ≈ 550 rad/s, max ≈ 1.6",
            550.0,
            Some(1.6),
        )],
        ("spur", 320) => vec![mark("paper Fig. 4b: top critical speed above 600 rad/s", 600.0, None)],
        ("helical", 640) => vec![mark(
            "paper Fig. 6: main critical speed ≈ 540 rad/s (PA2), max ≈ 1.3",
            540.0,
            Some(1.3),
        )],
        _ => Vec::new(),
    }
}

/// Arguments of `gearsweep sweep`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Sweep spec (JSON, see configs/sweeps/), or a result directory (its manifest's
    /// spec; --out defaults to it); the built-in paper study when left out.
    spec: Option<PathBuf>,
    /// Result directory; `gearsweep-out/<spec name>` by default (`gearsweep-out` for the paper study).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Print the case count, an estimated time (from a short calibration run) and the memory needed; run nothing.
    #[arg(long)]
    dry_run: bool,
    /// Continue the sweep in --out: skip finished cases (the spec must be the same).
    #[arg(long)]
    resume: bool,
    /// Run shard i of n (0 ≤ i < n); read from SLURM_ARRAY_TASK_ID/COUNT when left out.
    #[arg(long)]
    shard: Option<String>,
    /// Run a sweep larger than --confirm-above cases.
    #[arg(long)]
    yes: bool,
    /// Sweeps with more cases than this need --yes.
    #[arg(long, default_value_t = DEFAULT_CONFIRM_ABOVE)]
    confirm_above: usize,
    /// Backend: cpu, gpu or auto (gpu when a hardware adapter exists, else cpu).
    #[arg(long, default_value = "auto")]
    backend: String,
    /// GPU adapter whose name contains NAME (case-insensitive); sets GEARSWEEP_ADAPTER.
    #[arg(long)]
    adapter: Option<String>,
    /// Longest wait for one GPU submission (s, default 120, at most 86400): a hung
    /// or lost device fails the batch and the CPU reruns it and runs the rest.
    #[arg(long)]
    device_timeout_s: Option<f64>,
    /// Cases per lockstep batch (results are fsynced per batch); the spec's, else 8 ×
    /// cores on the CPU, 4096 on the GPU (fewer where host memory is short).
    #[arg(long)]
    batch_size: Option<usize>,
    /// Override simulation.mesh_periods of every case (the output window keeps its share);
    /// part of the spec, so of its hash.
    #[arg(long)]
    mesh_periods: Option<usize>,
    /// With --resume: rerun the cases recorded as failed for a reason of the case too
    /// (infrastructure failures, such as a lost GPU, are rerun by every resume).
    #[arg(long)]
    retry_failed: bool,
    /// Wall-time limit of one case (s): a case still running after this long of its
    /// own time is recorded as failed with the reason, and the sweep goes on. Its own
    /// time: on the CPU its wall time; in a lockstep GPU batch its set-up, its share
    /// of each step (the step's wall time over the cases in it) and its own
    /// step-halving retries, so one slow case does not time out the batch.
    #[arg(long)]
    case_timeout_s: Option<f64>,
    /// Lockstep batches on a batch backend (GPU) as two halves that ping-pong, the
    /// host integrating one while the device solves the other (2, the default), or as
    /// one (1); the results are the same bit for bit. The CPU backend runs each case
    /// alone either way.
    #[arg(long, value_parser = clap::value_parser!(u8).range(1..=2))]
    pipeline_halves: Option<u8>,
    /// No progress output.
    #[arg(long)]
    quiet: bool,
    /// Seconds between plain progress lines when stderr is not a terminal.
    #[arg(long, default_value_t = 10.0)]
    progress_interval_s: f64,
    /// No figures (paper study).
    #[arg(long)]
    no_plots: bool,
    /// Without SPEC: the paper study on the table-faithful rigs (configs/paper-spur.json,
    /// configs/paper-helical.json: nothing fitted) instead of the calibrated ones, into
    /// `gearsweep-out/table-faithful/` by default.
    #[arg(long, conflicts_with = "spec")]
    table_faithful: bool,
}

/// Runs `gearsweep sweep`.
pub fn run(a: Args) -> Result<ExitCode> {
    let backend: BackendChoice = a.backend.parse()?;
    super::backend::apply_device_timeout(a.device_timeout_s)?;
    if let Some(t) = a.case_timeout_s.filter(|t| !(t.is_finite() && *t > 0.0)) {
        anyhow::bail!("--case-timeout-s = {t}: must be a positive number of seconds");
    }
    if a.retry_failed && !a.resume {
        anyhow::bail!("--retry-failed reruns failed cases of an existing directory: pass --resume too");
    }
    if let Some(name) = &a.adapter {
        // Read by the backend factory (`AdapterChoice::any`); set before any thread starts work.
        std::env::set_var("GEARSWEEP_ADAPTER", name);
    }
    let shard = match &a.shard {
        Some(s) => Some(Shard::parse(s)?),
        None => Shard::from_slurm(|k| std::env::var(k).ok())?,
    };
    let mut studies: Vec<(PathBuf, Sweep)> = Vec::new();
    match &a.spec {
        Some(path) if path.join(gearsweep::sweep::runner::MANIFEST).is_file() => {
            // A result directory: its manifest's resolved spec (base inline), into itself.
            let m = gearsweep::sweep::Manifest::read(path)?;
            let text = serde_json::to_string(&m.spec)?;
            let sweep = load(&text, path, a.mesh_periods)
                .with_context(|| format!("the spec of {}", path.join("manifest.json").display()))?;
            studies.push((a.out.clone().unwrap_or_else(|| path.clone()), sweep));
        }
        Some(path) if path.is_dir() => {
            // A directory without a manifest: the same error as plot, export and merge give.
            gearsweep::sweep::Manifest::read(path)?;
        }
        Some(path) => {
            let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
            let dir = path.parent().unwrap_or(Path::new("."));
            let sweep = load(&text, dir, a.mesh_periods).with_context(|| format!("sweep spec {}", path.display()))?;
            let out = a
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from("gearsweep-out").join(&sweep.spec.name));
            studies.push((out, sweep));
        }
        None => {
            let (study, default_root) = match a.table_faithful {
                false => (PAPER_STUDY, PathBuf::from("gearsweep-out")),
                true => (
                    PAPER_STUDY_TABLE_FAITHFUL,
                    Path::new("gearsweep-out").join("table-faithful"),
                ),
            };
            let root = a.out.clone().unwrap_or(default_root);
            for (sub, text) in study {
                let sweep = load(text, Path::new("."), a.mesh_periods).context("built-in paper study")?;
                studies.push((root.join(sub), sweep));
            }
        }
    }
    for (_, sweep) in &studies {
        let n = shard.map_or(sweep.count, |s| s.size(sweep.count));
        sweep.confirm(n, a.confirm_above, a.yes)?;
    }
    if a.dry_run {
        for (out, sweep) in &studies {
            dry_run(sweep, out, shard, backend, a.batch_size)?;
        }
        return Ok(ExitCode::SUCCESS);
    }
    let mut any_failed = false;
    for (out, sweep) in &studies {
        let mode = if a.quiet {
            ProgressMode::Quiet
        } else {
            ProgressMode::Auto {
                interval: Duration::from_secs_f64(a.progress_interval_s.max(0.0)),
            }
        };
        let runner = SweepRunner {
            sweep,
            dir: out.clone(),
            shard,
            resume: a.resume,
            batch_size: a.batch_size.unwrap_or_else(|| default_batch_size(sweep, backend)),
            backend,
            retry_failed: a.retry_failed,
            case_timeout_s: a.case_timeout_s,
            pipeline_halves: a.pipeline_halves.map(usize::from),
        };
        if !a.quiet {
            eprintln!(
                "sweep `{}`: {} cases{} (spec {}) into {}",
                sweep.spec.name,
                sweep.count,
                shard.map_or(String::new(), |s| format!(", shard {}/{}", s.index, s.count)),
                sweep.hash,
                out.display()
            );
        }
        let s = runner.run(&mut Progress::new(mode))?;
        if !a.quiet {
            if s.dropped_torn_line {
                eprintln!("  dropped a torn last line (the previous run was killed mid-write)");
            }
            if s.retried > 0 {
                eprintln!("  reran {} cases that had failed before", s.retried);
            }
            if s.rerun_on_cpu > 0 {
                eprintln!(
                    "  {} cases were rerun on the CPU after the backend failed",
                    s.rerun_on_cpu
                );
            }
            eprintln!(
                "  {} cases: {} run now, {} already done; {} failed in total; {:.1} s on {}",
                s.cases, s.ran, s.skipped, s.failed_total, s.wall_s, s.backend
            );
        }
        // The summary goes into the manifest whether or not it is printed.
        let summary = gearsweep::sweep::result_dir::write_summary(out)?;
        if !a.quiet {
            for w in summary.warning_lines() {
                eprintln!("  {w}");
            }
            eprintln!("  {}", summary.line());
        }
        any_failed |= s.failed_total > 0;
        if a.spec.is_none() && !a.no_plots {
            let sub = out.file_name().and_then(|n| n.to_str()).unwrap_or("");
            match shard {
                None => {
                    paper_figures(out, sub)?;
                    if !a.quiet {
                        eprintln!("  figures in {}", out.join("figures-E*").display());
                    }
                }
                Some(sh) if !a.quiet => eprintln!(
                    "  no figures for a shard (it holds 1/{} of the speeds): `gearsweep merge` of the {} shards' {sub}/ directories draws them",
                    sh.count, sh.count
                ),
                Some(_) => {}
            }
        }
    }
    Ok(if any_failed {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// Parses a spec, with `--mesh-periods` folded into its `set`.
fn load(text: &str, dir: &Path, mesh_periods: Option<usize>) -> Result<Sweep> {
    let mut spec = gearsweep::sweep::SweepSpec::parse(text)?;
    if let Some(n) = mesh_periods {
        let probe = Sweep::from_spec(spec.clone(), dir)?.base_config();
        spec.set.insert("simulation.mesh_periods".into(), n as f64);
        spec.set.insert(
            "simulation.output_periods".into(),
            probe.simulation.output_periods_for(n) as f64,
        );
    }
    Ok(Sweep::from_spec(spec, dir)?)
}

/// `--dry-run`: case count, calibration-based time estimate, memory.
fn dry_run(
    sweep: &Sweep,
    out: &Path,
    shard: Option<Shard>,
    backend: BackendChoice,
    batch: Option<usize>,
) -> Result<()> {
    let t = Instant::now();
    let cases = shard_cases(sweep, shard);
    let expand_s = t.elapsed().as_secs_f64();
    let n = cases.len();
    let batch = batch.unwrap_or_else(|| default_batch_size(sweep, backend)).max(1);
    let cores = std::thread::available_parallelism().map_or(1, |c| c.get());
    println!(
        "sweep `{}` (spec {}) into {}",
        sweep.spec.name,
        sweep.hash,
        out.display()
    );
    println!(
        "  cases: {} of {}{}; axes: {}",
        n,
        sweep.count,
        shard.map_or(String::new(), |s| format!(" (shard {}/{})", s.index, s.count)),
        if sweep.paths.is_empty() {
            "none".into()
        } else {
            sweep.paths.join(", ")
        }
    );
    println!(
        "  batches: {} of up to {batch} cases; expansion took {:.3} s",
        n.div_ceil(batch),
        expand_s
    );
    if n == 0 {
        return Ok(());
    }
    for w in advance_warnings(sweep, &cases) {
        println!("  {w}");
    }
    // Calibration: one batch of the sweep's own size (the cases of a batch advance in
    // lockstep, one parallel Newton update per iteration: a smaller batch than the
    // sweep's leaves cores waiting at every iteration and overestimates), its cases
    // spread evenly over the list from its first case to its last (a grid's fast axis —
    // often the speed — then contributes both ends of its range, which cost more per
    // case than its middle, and not its first value only).
    let k = n.min(batch.max(2));
    let picks: Vec<usize> = (0..k)
        .map(|i| {
            if k > 1 {
                (i * (n - 1) + (k - 1) / 2) / (k - 1)
            } else {
                n / 2
            }
        })
        .collect();
    let mut cfgs = Vec::new();
    let mut picked = Vec::new();
    for &i in &picks {
        if let Ok(c) = sweep.config_of(&cases[i]) {
            cfgs.push(c);
            picked.push(i);
        }
    }
    if cfgs.is_empty() {
        println!("  estimate: none (the sampled cases have invalid configs; see a run's failure reasons)");
        return Ok(());
    }
    let periods_full = sweep.base_config().simulation.mesh_periods as f64;
    // The output window keeps its share of the run (its per-period cost differs).
    let share = sweep.base_config().simulation.output_periods as f64 / periods_full.max(1.0);
    let mut times = Vec::new();
    // The record lines the sweep would write for the calibration cases' runs at the
    // longer length (the sweep's own where it is ≤ 34 periods): bytes, newline included.
    let mut line_bytes = Vec::new();
    // The first pass is a warm-up, not timed: it fills the per-process caches (the
    // generated tooth profiles) that every later case of the sweep finds filled.
    // The two timed lengths are 32 periods apart (or the full length): a mesh period
    // costs milliseconds, so a short difference drowns in the set-up's jitter.
    let long = (sweep.base_config().simulation.mesh_periods).clamp(3, 34);
    for (pass, p) in [2usize, 2, long].into_iter().enumerate() {
        let specs: Vec<CaseSpec> = cfgs
            .iter()
            .map(|c| {
                let mut c = c.clone();
                c.simulation.mesh_periods = p;
                c.simulation.output_periods = ((share * p as f64).round() as usize).clamp(1, p);
                CaseSpec { config: c }
            })
            .collect();
        let mut b = make_backend(backend)?;
        let t = Instant::now();
        let ran = run_batch(&specs, b.as_mut(), &RunOptions::default());
        let wall = t.elapsed().as_secs_f64();
        if pass == 2 {
            let per = wall / ran.len().max(1) as f64;
            line_bytes = picked
                .iter()
                .zip(&ran)
                .map(|(&i, (r, _))| {
                    let line = gearsweep::sweep::runner::record(sweep, &cases[i], Some(r), None, &b.name(), per);
                    serde_json::to_string(&line).map_or(0, |t| t.len() + 1)
                })
                .collect();
        }
        drop(ran);
        if std::env::var_os("GEARSWEEP_DRY_RUN_TRACE").is_some() {
            eprintln!(
                "dry run: pass {pass}, {} cases at {p} periods: {:.3} s",
                specs.len(),
                t.elapsed().as_secs_f64()
            );
        }
        if pass > 0 {
            times.push(t.elapsed().as_secs_f64());
        }
    }
    let per_period = ((times[1] - times[0]) / (long - 2) as f64).max(0.0);
    let fixed = (times[0] - 2.0 * per_period).max(0.0);
    let per_case = (fixed + per_period * periods_full) / cfgs.len() as f64;
    let total = per_case * n as f64;
    println!(
        "  estimate: {} on this machine ({:.2} s per case at {} mesh periods with {} cores busy; calibrated on {} cases at 2 and {} periods in {:.1} s after a warm-up)",
        human(total),
        per_case,
        periods_full,
        cores,
        cfgs.len(),
        long,
        times.iter().sum::<f64>()
    );
    let window_steps = {
        let sim = &sweep.base_config().simulation;
        sim.output_periods * sim.steps_per_mesh_period
    };
    print_memory(
        super::dry_run_memory::measure(&cfgs, backend, cores, window_steps),
        batch,
    );
    let line = line_bytes.iter().sum::<usize>() as f64 / line_bytes.len().max(1) as f64;
    println!(
        "  results: about {:.1} KiB of results.jsonl ({:.2} KiB per record line, the mean of the {} calibration cases' records)",
        n as f64 * line / 1024.0,
        line / 1024.0,
        line_bytes.len()
    );
    Ok(())
}

/// The plausibility warnings the cases' configs give, before anything runs: up to
/// 2000 cases spread over the list are checked, grouped by key with their counts.
fn advance_warnings(sweep: &Sweep, cases: &[gearsweep::sweep::Case]) -> Vec<String> {
    let step = cases.len().div_ceil(2000).max(1);
    let mut s = gearsweep::sweep::summary::Summary::default();
    let mut checked = 0;
    for c in cases.iter().step_by(step) {
        if let Ok(cfg) = sweep.config_of(c) {
            let w = cfg.plausibility_warnings();
            let null = gearsweep::config::plausibility::null_dynamic_coefficient_reason(&cfg).is_some();
            s.add(true, null, &w);
            checked += 1;
        }
    }
    let mut lines = s.warning_lines();
    if step > 1 && !lines.is_empty() {
        lines.push(format!("(warnings counted over {checked} of {} cases)", cases.len()));
    }
    lines
}

fn human(s: f64) -> String {
    if s < 120.0 {
        format!("{s:.0} s")
    } else if s < 7200.0 {
        format!("{:.1} min", s / 60.0)
    } else {
        format!("{:.1} h", s / 3600.0)
    }
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// A `CaseResult` back from its JSON record (NaN where JSON has null).
fn case_result(o: &Value) -> Option<CaseResult> {
    let vec = |k: &str| -> Vec<f64> { o[k].as_array().map(|a| a.iter().map(f).collect()).unwrap_or_default() };
    let bearings = o["bearings"]
        .as_array()?
        .iter()
        .map(|b| BearingResult {
            name: b["name"].as_str().unwrap_or("").to_string(),
            eccentricity_ratio: f(&b["eccentricity_ratio"]),
            attitude_angle_deg: f(&b["attitude_angle_deg"]),
            temperature_c: f(&b["temperature_c"]),
            viscosity_pa_s: f(&b["viscosity_pa_s"]),
            force_n: f(&b["force_n"]),
            force_angle_to_base_plane_deg: f(&b["force_angle_to_base_plane_deg"]),
            min_film_thickness_um: f(&b["min_film_thickness_um"]),
            journal_position_um: [f(&b["journal_position_um"][0]), f(&b["journal_position_um"][1])],
            dynamic_min_film_thickness_um: f(&b["dynamic_min_film_thickness_um"]),
            orbit_radius_um: f(&b["orbit_radius_um"]),
            dynamic_max_pressure_mpa: f(&b["dynamic_max_pressure_mpa"]),
        })
        .collect();
    let h = vec("dte_mesh_harmonics_um");
    Some(CaseResult {
        speed_rad_s: f(&o["speed_rad_s"]),
        torque_n_m: f(&o["torque_n_m"]),
        spacing_mm: f(&o["spacing_mm"]),
        gauges: o["gauges"]
            .as_array()?
            .iter()
            .map(|g| g.as_str().unwrap_or("").to_string())
            .collect(),
        dynamic_coefficient: vec("dynamic_coefficient"),
        static_root_stress_ratio: vec("static_root_stress_ratio"),
        dte_rms_um: f(&o["dte_rms_um"]),
        dte_peak_to_peak_um: f(&o["dte_peak_to_peak_um"]),
        dte_mesh_harmonics_um: [0, 1, 2].map(|i| h.get(i).copied().unwrap_or(f64::NAN)),
        mesh_force_factor: f(&o["mesh_force_factor"]),
        min_mesh_force_n: f(&o["min_mesh_force_n"]),
        contact_loss_share: f(&o["contact_loss_share"]),
        bearings,
        newton_iterations_mean: f(&o["newton_iterations_mean"]),
        newton_iterations_max: o["newton_iterations_max"].as_u64().unwrap_or(0) as usize,
        thermal_iterations: o["thermal_iterations"].as_u64().unwrap_or(0) as usize,
        centre_distance_change_um: f(&o["centre_distance_change_um"]),
        steps: o["steps"].as_u64().unwrap_or(0) as usize,
        halvings: o["halvings"].as_u64().unwrap_or(0) as usize,
        wall_time_s: f(&o["wall_time_s"]),
        status: o["status"].as_str().unwrap_or("").to_string(),
        infrastructure_failure: false,
        warnings: o["warnings"]
            .as_array()
            .map(|w| w.iter().filter_map(|x| x.as_str().map(String::from)).collect())
            .unwrap_or_default(),
    })
}

/// The paper's figures per bearing spacing of a paper-study directory: `DIR/figures-E<mm>/`,
/// with the paper's stated values of sub-study `sub` ("spur", "helical") marked.
pub(super) fn paper_figures(dir: &Path, sub: &str) -> Result<()> {
    let (m, lines) = gearsweep::sweep::export::load_lines(dir)?;
    let mut by_spacing: Vec<(f64, Vec<CaseResult>)> = Vec::new();
    for l in &lines {
        let Some(r) = case_result(&l["outputs"]) else { continue };
        match by_spacing.iter_mut().find(|(s, _)| *s == r.spacing_mm) {
            Some((_, v)) => v.push(r),
            None => by_spacing.push((r.spacing_mm, vec![r])),
        }
    }
    for (spacing, mut results) in by_spacing {
        results.sort_by(|a, b| a.speed_rad_s.total_cmp(&b.speed_rad_s));
        let fig = dir.join(format!("figures-E{spacing}"));
        std::fs::create_dir_all(&fig).with_context(|| format!("cannot create {}", fig.display()))?;
        let base = m.sweep(dir)?.base_config();
        let ctx = super::figures::FigureContext {
            mesh_periods: (base.simulation.mesh_periods, base.simulation.output_periods),
            backend: m.backend.clone(),
            paper_marks: paper_marks(sub, spacing),
        };
        super::figures::speed_sweep_figures(&fig, &m.spec.name, &results, spacing, &ctx)
            .map_err(|e| anyhow!("{}: {e}", fig.display()))?;
    }
    Ok(())
}

/// The dry run's memory line: the model measured (or why not) at `--batch-size batch`.
fn print_memory(m: Option<super::dry_run_memory::MemoryModel>, batch: usize) {
    match m {
        Some(m) => println!(
            "  memory: about {:.0} MiB at --batch-size {batch} (measured peak {:.0} MiB of a batch of {} short cases; {:.2} MiB counted per case in flight × {} in flight{}; {:.1} KiB held per finished case until its batch is written)",
            m.estimate(batch) / 1048576.0,
            m.measured / 1048576.0,
            m.k,
            m.per_case / 1048576.0,
            m.in_flight(batch),
            m.threads
                .map_or(" (lockstep: the whole batch)".to_string(), |t| format!(
                    " (cases run alone: one per thread, {t} threads)"
                )),
            m.per_record / 1024.0,
        ),
        None => println!("  memory: not measured (no /proc or no allocator statistics on this system)"),
    }
}
