//! The film model of a rig's journal bearings (`bearings.<shaft>.model`, issue 29):
//! `rhode_li` (the paper's, the default) or `jfo_2d` (the 2-D mass-conserving film of
//! src/bearing/film2d) in the static start, the time integration and the CLI.
//!
//! The film itself is checked against closed forms and published tables in
//! tests/film2d.rs; here the checks are that the rig's static start and dynamics solve
//! the model the config names, on the bearing-level functions' own terms.

mod common;
#[path = "common/jfo.rs"]
mod jfo;
#[path = "common/sweepdir.rs"]
mod sweepdir;

use common::gearsweep;
use gearsweep::bearing::{thermal_equilibrium, FilmForce, MassConservingFilm, Method, ReynoldsSolver, ThermalOptions};
use gearsweep::config::{builtin, BuiltinRig, FilmGrid, FilmModel, RigConfig};
use gearsweep::dynamics::{static_start, CaseModel, CaseSpec, StaticState};

/// The paper's spur rig with both shafts' bearings on `model`.
fn rig(model: FilmModel) -> RigConfig {
    let mut c = builtin(BuiltinRig::PaperSpur);
    for b in [&mut c.bearings.pinion, &mut c.bearings.gear] {
        b.as_mut().expect("the paper rig has journal bearings").model = model;
    }
    c.validate().unwrap();
    c
}

fn static_state(cfg: &RigConfig) -> (CaseModel, StaticState) {
    let spec = CaseSpec::new(
        cfg,
        cfg.operating.speed_rad_s,
        cfg.operating.torque_n_m,
        cfg.shafts.bearing_spacing_mm,
    );
    let mut model = CaseModel::new(&spec).unwrap();
    let s = static_start(&mut model).unwrap();
    (model, s)
}

/// The static start on the `jfo_2d` film is each bearing's film equilibrium: a fresh
/// (cold) 2-D film of the same bearing at the journal position, speed and viscosity
/// the static start found carries the static start's bearing force (tolerance 2·10⁻⁵
/// of it: the static start's Newton stops at a step below 10⁻¹⁰ m and reports the
/// forces of its last iterate, and a film stiffness of ≈ 10⁸ N/m moves the force by
/// ≈ 0.01 N, 4·10⁻⁶ of the paper's bearing loads, over such a step; the Rhode–Li film at
/// the same position is > 1 % off, asserted), and the bearing-level thermal
/// equilibrium of that film under that load gives the static start's temperature
/// (within 0.02 K: the static start stops when the temperatures change by < 0.01 K).
/// And the model is in use: the Rhode–Li static start of the same rig puts the pinion
/// journals at an ε ≥ 0.02 larger (0.32 against 0.29 at 550 rad/s, the two models'
/// difference that docs/bearing-2d.md explains).
#[test]
fn the_static_start_on_the_jfo_2d_film_is_each_films_equilibrium() {
    let (model, st) = static_state(&rig(FilmModel::Jfo2d));
    let (_, rl) = static_state(&rig(FilmModel::RhodeLi));
    for b in 0..4 {
        let bearing = model.bearings[b].clone();
        assert_eq!(bearing.model, FilmModel::Jfo2d, "bearing {b}");
        let mut film = MassConservingFilm::new(bearing.clone(), 72, 21).unwrap();
        let omega = model.bearing_speeds[b];
        let s = FilmForce::force(&mut film, st.journals[b], [0.0; 2], omega, st.viscosities[b]).unwrap();
        let f = st.bearing_forces[b];
        let err = (s.force[0] - f[0]).hypot(s.force[1] - f[1]) / f[0].hypot(f[1]);
        assert!(
            err < 2e-5,
            "bearing {b}: film force {:?} vs static start {f:?} ({err:e})",
            s.force
        );
        let mut rl = ReynoldsSolver::new(bearing.clone(), 72, Method::ActiveSet).unwrap();
        let r = rl.force(st.journals[b], [0.0; 2], omega, st.viscosities[b]).unwrap();
        let off = (r.force[0] - f[0]).hypot(r.force[1] - f[1]) / f[0].hypot(f[1]);
        assert!(off > 0.01, "bearing {b}: the Rhode–Li film is only {off:e} off");

        let (chi, supply) = model.thermal_inputs(b);
        let mut film = MassConservingFilm::new(bearing, 72, 21).unwrap();
        let te = thermal_equilibrium(
            &mut film,
            &model.lubricant,
            supply,
            chi,
            [-f[0], -f[1]],
            omega,
            &ThermalOptions::default(),
        )
        .unwrap();
        assert!(
            (te.temperature_c - st.temperatures_c[b]).abs() < 0.02,
            "bearing {b}: thermal equilibrium {} °C vs static start {} °C",
            te.temperature_c,
            st.temperatures_c[b]
        );
    }
    for b in 0..2 {
        assert!(
            rl.eccentricities[b] - st.eccentricities[b] >= 0.02,
            "bearing {b}: ε Rhode–Li {} vs JFO {}",
            rl.eccentricities[b],
            st.eccentricities[b]
        );
    }
}

/// A short run on the `jfo_2d` film (CPU backend, 2 mesh periods): it completes, and
/// its journals move about the static equilibrium on a small orbit: the smallest
/// dynamic film lies within the orbit's radius (+ 0.01 µm) of the static one, as it
/// must for an orbit about the static position (geometry, no tolerance of the model).
#[test]
fn a_rig_runs_on_the_jfo_2d_film() {
    let dir = std::env::temp_dir().join(format!("gearsweep-jfo-run-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cfg = dir.join("jfo.json");
    std::fs::write(&cfg, serde_json::to_string(&rig(FilmModel::Jfo2d)).unwrap()).unwrap();
    let (code, out, err) = gearsweep(&["run", cfg.to_str().unwrap(), "--mesh-periods", "2", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["status"], "ok", "{out}");
    for b in v["bearings"].as_array().unwrap() {
        let stat = b["min_film_thickness_um"].as_f64().unwrap();
        let dynamic = b["dynamic_min_film_thickness_um"].as_f64().unwrap();
        let orbit = b["orbit_radius_um"].as_f64().unwrap();
        assert!(
            (stat - dynamic).abs() <= orbit + 0.01,
            "{}: static h_min {stat} µm, dynamic {dynamic} µm, orbit radius {orbit} µm",
            b["name"]
        );
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// The backend choice on the 2-D film: the film kernel holds a field of at most 128
/// circumferential and 1664 nodes in all, so a `jfo_2d` rig on a finer `film_grid`
/// (144 × 21 here) runs on the CPU: `--backend auto` takes the CPU and says why
/// (stderr and `backend_choice`, naming the key and the grid), `--backend gpu` is
/// refused naming them. On the default grid the film is no reason: auto says only what
/// it says of any rig (on a machine without a hardware adapter: the software ones).
#[test]
fn the_backend_choice_follows_the_film_grid() {
    let dir = std::env::temp_dir().join(format!("gearsweep-jfo-backend-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut fine = rig(FilmModel::Jfo2d);
    fine.bearings.pinion.as_mut().unwrap().film_grid = Some(FilmGrid {
        circumferential: 144,
        axial: 21,
    });
    fine.validate().unwrap();
    let cfg = dir.join("fine.json");
    std::fs::write(&cfg, serde_json::to_string(&fine).unwrap()).unwrap();
    let c = cfg.to_str().unwrap();
    let (code, out, err) = gearsweep(&["run", c, "--mesh-periods", "1", "--json", "--backend", "auto"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["backend"].as_str().unwrap().starts_with("cpu"), "{out}");
    let why = v["backend_choice"].as_str().unwrap();
    assert!(
        why.contains("auto chose cpu") && why.contains("bearings.pinion.film_grid = 144 × 21"),
        "{why}"
    );
    assert!(err.contains("auto chose cpu"), "{err}");
    let (code, _, err) = gearsweep(&["run", c, "--mesh-periods", "1", "--backend", "gpu"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("bearings.pinion.film_grid = 144 × 21") && err.contains("1664 nodes"),
        "{err}"
    );
    let (_, why) = gearsweep::backend::BackendChoice::Auto
        .for_rig(&rig(FilmModel::Jfo2d))
        .unwrap();
    assert_eq!(why, None, "the default grid fits the kernel");
    std::fs::remove_dir_all(&dir).ok();
}

/// Config errors name the key, the value and the limit: a grid with the `rhode_li`
/// model, a grid outside [8, 720] × [3, 201].
#[test]
fn film_grid_errors_name_the_key_and_the_limit() {
    let mut c = rig(FilmModel::RhodeLi);
    c.bearings.pinion.as_mut().unwrap().film_grid = Some(FilmGrid {
        circumferential: 96,
        axial: 21,
    });
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.contains("bearings.pinion.film_grid") && e.contains("96 × 21") && e.contains("only the jfo_2d film"),
        "{e}"
    );
    let mut c = rig(FilmModel::Jfo2d);
    c.bearings.gear.as_mut().unwrap().film_grid = Some(FilmGrid {
        circumferential: 72,
        axial: 2,
    });
    let e = c.validate().unwrap_err().to_string();
    assert!(
        e.contains("bearings.gear.film_grid.axial") && e.contains('2') && e.contains("[3, 201]"),
        "{e}"
    );
    let text = serde_json::to_string(&rig(FilmModel::RhodeLi)).unwrap();
    assert!(!text.contains("\"model\""), "the default model is not written out");
    let bad = text.replacen("\"diameter_mm\"", "\"model\": \"reynolds\", \"diameter_mm\"", 1);
    let e = gearsweep::config::from_json_str(&bad).unwrap_err().to_string();
    assert!(
        e.contains("model") && e.contains("rhode_li") && e.contains("jfo_2d"),
        "{e}"
    );
}

/// The batch backend solves the `jfo_2d` film on its kernel (the CPU twin here; the
/// device against the twin in tests/film2d_kernel.rs): the rig's four bearings at the
/// static start's journal positions, moving at 0.02 c·ω along ±x and y, three Newton-like
/// calls each moving the journal by 10⁻³ c (warm starts), the last with the Jacobian.
/// Against the CPU backend's f64 film on the same calls:
/// - the force within 3·10⁻⁴ of its size (the kernel's tolerance against the f64
///   solver, tests/film2d_kernel.rs: 2·10⁻⁴ on a fresh field, here warm and moving);
/// - ∂F/∂x and ∂F/∂v within 2 % of each matrix's largest entry (the kernel's central
///   differences step 10⁻³ c, the f64 film's 10⁻⁴ c; the O(Δ²) truncation at 10⁻³ c is
///   ≈ 10⁻⁶, so the rest is the f32 fields' convergence, 10⁻⁵ of the force over a
///   10⁻³ step);
/// - one film slot per bearing and per call a first dispatch of 4 fields, a second of
///   32 perturbed ones (8 per Jacobian).
#[test]
fn the_batch_backend_solves_the_jfo_2d_film_on_its_kernel() {
    use gearsweep::backend::{Backend, BearingQuery, CpuBackend, TwinBackend};
    let (model, st) = static_state(&rig(FilmModel::Jfo2d));
    let mut twin = TwinBackend::new();
    let mut cpu = CpuBackend::new();
    twin.set_bearings(&model.bearings).unwrap();
    cpu.set_bearings(&model.bearings).unwrap();
    let slots: Vec<usize> = (0..4).collect();
    for call in 0..3 {
        let queries: Vec<BearingQuery> = (0..4)
            .map(|b| {
                let c = model.bearings[b].clearance;
                let omega = model.bearing_speeds[b];
                let sign = if b % 2 == 0 { 1.0 } else { -1.0 };
                let mut pos = st.journals[b];
                pos[0] += 1e-3 * c * call as f64;
                BearingQuery {
                    pos,
                    vel: [sign * 0.02 * c * omega, 0.02 * c * omega],
                    omega,
                    mu: st.viscosities[b],
                    jacobian: call == 2,
                }
            })
            .collect();
        let mut a: Vec<_> = (0..4).map(|_| Ok(Default::default())).collect();
        let mut r: Vec<_> = (0..4).map(|_| Ok(Default::default())).collect();
        twin.bearings(&slots, &queries, &mut a);
        cpu.bearings(&slots, &queries, &mut r);
        let batch = twin.batch();
        assert_eq!(batch.film_first, 4, "call {call}");
        assert_eq!(batch.film_queries.len(), if call == 2 { 36 } else { 4 }, "call {call}");
        assert!(batch.queries.is_empty(), "no Reynolds field for a jfo_2d bearing");
        for b in 0..4 {
            let (k, f) = (a[b].as_ref().unwrap(), r[b].as_ref().unwrap());
            let size = f.force[0].hypot(f.force[1]);
            let err = (k.force[0] - f.force[0]).hypot(k.force[1] - f.force[1]) / size;
            assert!(
                err < 3e-4,
                "call {call}, bearing {b}: kernel {:?} vs f64 {:?} ({err:e})",
                k.force,
                f.force
            );
            if call < 2 {
                continue;
            }
            for (what, km, fm) in [("dF/dx", k.dfdx, f.dfdx), ("dF/dv", k.dfdv, f.dfdv)] {
                let big = fm.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
                for i in 0..2 {
                    for j in 0..2 {
                        let d = (km[i][j] - fm[i][j]).abs() / big;
                        assert!(
                            d < 0.02,
                            "bearing {b} {what}[{i}][{j}]: kernel {km:?} vs f64 {fm:?} ({d:e})"
                        );
                    }
                }
            }
        }
    }
}

/// A batch of `jfo_2d` cases in lockstep on the batch backend (the film kernel's CPU
/// twin; the GPU in tests/film2d_kernel.rs) gives the CPU backend's results: two cases
/// (300 and 550 rad/s) complete on both, and their dynamic coefficients, DTE rms and
/// journal eccentricities agree within 10⁻⁴ relative (the coefficients measured ≤ 3·10⁻⁶; tests/gpu.rs's
/// whole run holds the Rhode–Li kernel to 10⁻³). The bearing forces differ by ≤ 2·10⁻⁴ of
/// themselves (the test above), through bearings ≈ 20× stiffer than the shafts at the
/// mesh (docs/paper-results.md), so the mesh responses move far less; the Newton
/// iteration converges on the kernel's f32 fields within the rig's iteration limit.
#[test]
fn a_jfo_2d_batch_runs_on_the_batch_backend_as_on_the_cpu() {
    use gearsweep::backend::{CpuBackend, TwinBackend};
    use gearsweep::dynamics::run_batch;
    let specs = jfo::cases(&[300.0, 550.0]);
    let twin = run_batch(&specs, &mut TwinBackend::new(), &Default::default());
    let cpu = run_batch(&specs, &mut CpuBackend::new(), &Default::default());
    let mut bad = Vec::new();
    let mut check = |what: String, x: f64, y: f64| {
        if (x - y).abs() > 1e-4 * y.abs() {
            bad.push(format!("{what}: twin {x} vs cpu {y}"));
        }
    };
    for (i, ((a, _), (b, _))) in twin.iter().zip(&cpu).enumerate() {
        assert_eq!((a.status.as_str(), b.status.as_str()), ("ok", "ok"), "case {i}");
        for (k, (x, y)) in a.dynamic_coefficient.iter().zip(&b.dynamic_coefficient).enumerate() {
            assert!(*y > 0.1, "case {i} gauge {k}: coefficient {y} (gauge not loaded?)");
            check(format!("case {i} gauge {k}"), *x, *y);
        }
        check(format!("case {i} DTE rms"), a.dte_rms_um, b.dte_rms_um);
        for (k, (x, y)) in a.bearings.iter().zip(&b.bearings).enumerate() {
            check(
                format!("case {i} bearing {k} ε"),
                x.eccentricity_ratio,
                y.eccentricity_ratio,
            );
        }
        eprintln!(
            "case {i}: twin {:?} Newton {:.2} / cpu {:?} Newton {:.2}",
            a.dynamic_coefficient, a.newton_iterations_mean, b.dynamic_coefficient, b.newton_iterations_mean
        );
    }
    assert!(bad.is_empty(), "{bad:#?}");
}

/// The twins behind a device's binding limit of `cap` bytes, recording the most film
/// slots declared at once.
struct Capped {
    inner: gearsweep::kernels::TwinKernels,
    cap: u64,
    most_film_slots: usize,
}

impl gearsweep::gpu::KernelExecutor for Capped {
    fn name(&self) -> String {
        "capped twins (test)".into()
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
        self.most_film_slots = self.most_film_slots.max(slots.len());
        self.inner.set_film_slots(slots);
        Ok(())
    }
    fn fields(&mut self) -> Result<Vec<f32>, gearsweep::gpu::GpuError> {
        Ok(self.inner.fields()?)
    }
    fn run(&mut self, batch: &mut gearsweep::kernels::KernelBatch) -> Result<(), gearsweep::gpu::GpuError> {
        Ok(self.inner.run(batch)?)
    }
    fn max_binding_bytes(&self) -> u64 {
        self.cap
    }
}

/// A batch of `jfo_2d` cases beyond a device's binding limit runs as several batches
/// that fit: behind a limit of one case's film fields (4 bearings × 13 KiB), two cases
/// run one at a time (the executor never holds more than 4 film slots) and give the
/// numbers of the two in one lockstep batch on the uncapped twins, bit for bit (each
/// case's answers come from its own slots alone).
#[test]
fn a_jfo_2d_batch_beyond_the_binding_limit_runs_in_parts() {
    use gearsweep::backend::film_batch::FILM_FIELD_BYTES;
    use gearsweep::backend::{Backend, BatchBackend, TwinBackend};
    use gearsweep::dynamics::{run_batch, RunOptions};
    let specs = jfo::cases(&[300.0, 550.0]);
    let mut capped = BatchBackend::with_executor(Capped {
        inner: gearsweep::kernels::TwinKernels::new(),
        cap: 4 * FILM_FIELD_BYTES,
        most_film_slots: 0,
    });
    assert_eq!(capped.max_cases(&specs[0].config), Some(1));
    let one = RunOptions {
        pipeline_halves: Some(1),
        ..Default::default()
    };
    let mut parts = run_batch(&specs, &mut capped, &one);
    let mut whole = run_batch(&specs, &mut TwinBackend::new(), &one);
    assert_eq!(capped.executor().most_film_slots, 4, "one case at a time");
    for (i, ((a, _), (b, _))) in parts.iter_mut().zip(whole.iter_mut()).enumerate() {
        a.wall_time_s = 0.0;
        b.wall_time_s = 0.0;
        assert_eq!(a.status, "ok", "case {i}");
        assert_eq!(a, b, "case {i}");
    }
}

/// A sweep compares the film models case by case: a `choices` axis over
/// `bearings.pinion.model` and one over `bearings.gear.model` (4 cases, `--backend
/// auto`). Each case records the names it ran; the
/// pinion bearing's ε follows the pinion axis and the gear bearing's the gear axis (the
/// two models' ε differ by ≥ 0.02 at 550 rad/s on both shafts, tests above and
/// docs/bearing-2d.md); the CSV export carries the names. A name the config does not
/// know is refused naming `axes[i].choices[j]`; numbers on a name key of the config
/// (`simulation.bearing_model`) point to `choices`.
#[test]
fn a_sweep_compares_the_film_models_case_by_case() {
    use serde_json::json;
    use sweepdir::{err, records, sweep, tiny_spec, tmp, write_spec};
    let dir = tmp("film-choices");
    let spec = tiny_spec(
        json!([{"path": "bearings.pinion.model", "choices": ["rhode_li", "jfo_2d"]},
               {"path": "bearings.gear.model", "choices": ["rhode_li", "jfo_2d"]}]),
        json!({"type": "grid"}),
    );
    let f = write_spec(&dir, "s.json", &spec);
    let out = dir.join("out");
    let o = sweep(&f, &out, &["--backend", "auto"]);
    assert!(o.status.success(), "{}", err(&o));
    assert!(err(&o).contains("auto chose"), "{}", err(&o));
    let recs = records(&out);
    assert_eq!(recs.len(), 4);
    let mut eps = std::collections::BTreeMap::new();
    for r in &recs {
        assert_eq!(r["status"], "ok", "{r}");
        let key = (
            r["inputs"]["bearings.pinion.model"].as_str().unwrap().to_string(),
            r["inputs"]["bearings.gear.model"].as_str().unwrap().to_string(),
        );
        let b = &r["outputs"]["bearings"];
        eps.insert(
            key,
            (
                b[0]["eccentricity_ratio"].as_f64().unwrap(),
                b[2]["eccentricity_ratio"].as_f64().unwrap(),
            ),
        );
    }
    let (rl, jfo) = ("rhode_li".to_string(), "jfo_2d".to_string());
    for g in [&rl, &jfo] {
        let d = eps[&(rl.clone(), g.clone())].0 - eps[&(jfo.clone(), g.clone())].0;
        assert!(d >= 0.02, "B1 with gear {g}: ε Rhode–Li − JFO = {d}");
    }
    for p in [&rl, &jfo] {
        let d = eps[&(p.clone(), rl.clone())].1 - eps[&(p.clone(), jfo.clone())].1;
        assert!(d >= 0.02, "B3 with pinion {p}: ε Rhode–Li − JFO = {d}");
    }
    let csv = dir.join("r.csv");
    let (code, _, e) = gearsweep(&["export", out.to_str().unwrap(), "--csv", "--out", csv.to_str().unwrap()]);
    assert_eq!(code, 0, "{e}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let head: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let col = head
        .iter()
        .position(|h| *h == "bearings.pinion.model")
        .expect("a model column");
    let names: Vec<&str> = text.lines().skip(1).map(|l| l.split(',').nth(col).unwrap()).collect();
    assert_eq!(names, ["rhode_li", "rhode_li", "jfo_2d", "jfo_2d"], "{text}");

    let bad = tiny_spec(
        json!([{"path": "bearings.pinion.model", "choices": ["rhode_li", "reynolds"]}]),
        json!({"type": "grid"}),
    );
    let o = sweep(&write_spec(&dir, "bad.json", &bad), &dir.join("bad"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(
        err(&o).contains("axes[0].choices[1]") && err(&o).contains("reynolds"),
        "{}",
        err(&o)
    );
    let numbers = tiny_spec(
        json!([{"path": "simulation.bearing_model", "values": [0, 1]}]),
        json!({"type": "grid"}),
    );
    let o = sweep(&write_spec(&dir, "num.json", &numbers), &dir.join("num"), &[]);
    assert_eq!(o.status.code(), Some(2), "{}", err(&o));
    assert!(err(&o).contains("sweep a name with `choices`"), "{}", err(&o));
}

/// `gearsweep bench --films` measures both film models on the CPU backend (one row per
/// model and batch size, every rate positive and finite) and the 2-D film's kernel on
/// its twin and, where an adapter opens (lavapipe in CI), on the GPU, with the sweeps
/// per field (a behaviour check; the figures are in docs/bearing-2d.md and
/// docs/PERFORMANCE.md).
#[test]
fn bench_films_gives_a_row_per_model_and_kernel() {
    let (code, out, err) = gearsweep(&["bench", "--films", "--sizes", "1", "--min-time-s", "0", "--json"]);
    assert_eq!(code, 0, "{err}");
    let rows: Vec<serde_json::Value> = serde_json::from_str(&out).unwrap();
    let cpu: Vec<&str> = rows
        .iter()
        .filter(|r| r["backend"].as_str().unwrap().starts_with("cpu"))
        .map(|r| r["film"].as_str().unwrap())
        .collect();
    assert_eq!(cpu, ["rhode_li", "jfo_2d"], "{out}");
    for r in rows
        .iter()
        .filter(|r| r["backend"].as_str().unwrap().starts_with("cpu"))
    {
        for k in ["fields_per_s", "tangent_fields_per_s"] {
            let x = r[k].as_f64().unwrap();
            assert!(x.is_finite() && x > 0.0, "{k} = {x}: {r}");
        }
    }
    let kernel: Vec<&serde_json::Value> = rows.iter().filter(|r| r["sweeps_per_field"].is_number()).collect();
    assert!(
        kernel
            .iter()
            .any(|r| r["backend"].as_str().unwrap().starts_with("twin")),
        "{out}"
    );
    for r in kernel {
        assert_eq!(r["film"], "jfo_2d");
        assert!(r["fields_per_s"].as_f64().unwrap() > 0.0, "{r}");
        assert!(r["sweeps_per_field"].as_f64().unwrap() >= 1.0, "{r}");
    }
}
