//! `gearsweep bench --films`: bearing fields per second of each film model on the CPU
//! backend, and of the 2-D film's kernel (its twin and the GPU adapter), on batches of
//! the paper spur rig's four bearings.
//!
//! Rows `{backend, film, batch_size, fields_per_s, tangent_fields_per_s, cpu_threads}`:
//! - `fields_per_s`: warm fields (no Jacobian) through `Backend::bearings`, the journal
//!   moved by 0.1 % of the clearance between calls (a Newton iteration), with a squeeze
//!   velocity, as `gearsweep bench`'s Reynolds rows;
//! - `tangent_fields_per_s`: fields with the Jacobian (`jacobian: true`: the Rhode–Li
//!   analytic tangent; the 2-D film's central differences, eight more fields), per
//!   query;
//! - the 2-D film's kernel (`shaders/film2d.wgsl`) too: rows `twin` (its f32 CPU twin,
//!   one thread) and `gpu` (the adapter, software included, when there is one), warm
//!   fields of the same journal states (no tangent: null), plus the mean sweeps per
//!   field.

use anyhow::Result;
use gearsweep::backend::{Backend, BearingAnswer, BearingQuery, CpuBackend};
use gearsweep::bearing::{Bearing, BearingError};
use gearsweep::config::{FilmModel, DEFAULT_FILM_GRID};
use std::time::Instant;

/// One row of `gearsweep bench --films`.
#[derive(Debug, serde::Serialize)]
pub struct FilmRow {
    backend: String,
    film: &'static str,
    batch_size: usize,
    fields_per_s: f64,
    tangent_fields_per_s: f64,
    cpu_threads: usize,
    /// Kernel rows: mean red–black sweeps per warm field (null on the CPU backend).
    sweeps_per_field: Option<f64>,
}

/// Seconds per repetition of `f` over at least `min_time` s (at least two repetitions).
fn timed(min_time: f64, mut f: impl FnMut(usize)) -> f64 {
    f(0);
    let t0 = Instant::now();
    let mut reps = 0;
    while reps < 2 || t0.elapsed().as_secs_f64() < min_time {
        reps += 1;
        f(reps);
    }
    t0.elapsed().as_secs_f64() / reps as f64
}

/// The rows for both film models at each batch size (`sizes`, in cases of 4 bearings).
pub fn film_rows(sizes: &[usize], min_time: f64) -> Result<Vec<FilmRow>> {
    let cfg = gearsweep::config::builtin(gearsweep::config::BuiltinRig::PaperSpur);
    let spec = gearsweep::dynamics::CaseSpec::new(
        &cfg,
        cfg.operating.speed_rad_s,
        cfg.operating.torque_n_m,
        cfg.shafts.bearing_spacing_mm,
    );
    let model = gearsweep::dynamics::CaseModel::new(&spec)?;
    let omega = cfg.operating.speed_rad_s;
    let mut rows = Vec::new();
    for film in [FilmModel::RhodeLi, FilmModel::Jfo2d] {
        for &n in sizes {
            let bearings: Vec<Bearing> = (0..4 * n)
                .map(|i| model.bearings[i % 4].clone().with_model(film, DEFAULT_FILM_GRID))
                .collect();
            let mut b = CpuBackend::new();
            b.set_bearings(&bearings)?;
            let query = |i: usize, rep: usize, jacobian: bool| {
                let c = bearings[i].clearance;
                let a = 1.3 + 0.001 * (i % 97) as f64;
                let e = 0.3 + 0.2 * ((i % 13) as f64 / 13.0) + 1e-3 * (rep % 2) as f64;
                BearingQuery {
                    pos: [e * c * a.cos(), -e * c * a.sin()],
                    vel: [1e-3 * c * omega, -2e-3 * c * omega],
                    omega,
                    mu: 0.02,
                    jacobian,
                }
            };
            let slots: Vec<usize> = (0..4 * n).collect();
            let mut out: Vec<Result<BearingAnswer, BearingError>> =
                (0..4 * n).map(|_| Ok(BearingAnswer::default())).collect();
            let mut rate = |jacobian: bool| -> Result<f64> {
                let t = timed(min_time, |rep| {
                    let q: Vec<BearingQuery> = (0..4 * n).map(|i| query(i, rep, jacobian)).collect();
                    b.bearings(&slots, &q, &mut out);
                });
                if let Some(e) = out.iter().find_map(|o| o.as_ref().err()) {
                    anyhow::bail!("{} film, batch {n}: {e}", film.key());
                }
                Ok((4 * n) as f64 / t)
            };
            let fields_per_s = rate(false)?;
            let tangent_fields_per_s = rate(true)?;
            eprintln!(
                "cpu {:>8} batch {n:>5}: {fields_per_s:>12.0} fields/s, {tangent_fields_per_s:>10.0} with tangent",
                film.key()
            );
            rows.push(FilmRow {
                backend: b.name(),
                film: film.key(),
                batch_size: n,
                fields_per_s,
                tangent_fields_per_s,
                cpu_threads: rayon::current_num_threads(),
                sweeps_per_field: None,
            });
        }
    }
    let base: Vec<Bearing> = model.bearings.to_vec();
    rows.extend(kernel_rows(&base, omega, sizes, min_time)?);
    Ok(rows)
}

/// The 2-D film kernel's rows: its twin, and the GPU when an adapter opens.
fn kernel_rows(base: &[Bearing], omega: f64, sizes: &[usize], min_time: f64) -> Result<Vec<FilmRow>> {
    use gearsweep::backend::film_pack::{cold_fields, film2d_twin, query_of, slot_of, FilmOut, FILM_OK};
    let (n_theta, n_axial) = (DEFAULT_FILM_GRID.circumferential, DEFAULT_FILM_GRID.axial);
    let mut gpu = match gearsweep::gpu::GpuContext::new(&gearsweep::gpu::AdapterChoice::any())
        .and_then(gearsweep::gpu::FilmKernel::new)
    {
        Ok(k) => Some(k),
        Err(e) => {
            eprintln!("film kernel: no GPU row: {e}");
            None
        }
    };
    let mut rows = Vec::new();
    for &n in sizes {
        let bearings: Vec<&Bearing> = (0..4 * n).map(|i| &base[i % 4]).collect();
        let slots = bearings
            .iter()
            .map(|b| slot_of(b, n_theta, n_axial))
            .collect::<Result<Vec<_>, _>>()?;
        let queries = |rep: usize| {
            bearings
                .iter()
                .enumerate()
                .map(|(i, b)| {
                    let c = b.clearance;
                    let a = 1.3 + 0.001 * (i % 97) as f64;
                    let e = 0.3 + 0.2 * ((i % 13) as f64 / 13.0) + 1e-3 * (rep % 2) as f64;
                    let pos = [e * c * a.cos(), -e * c * a.sin()];
                    query_of(b, i as u32, pos, [1e-3 * c * omega, -2e-3 * c * omega], omega, 0.02).0
                })
                .collect::<Vec<_>>()
        };
        let mut fields = cold_fields(slots.len());
        let mut out = vec![FilmOut::default(); slots.len()];
        let mut sweeps = 0u64;
        let mut calls = 0u64;
        let t = timed(min_time, |rep| {
            film2d_twin(&slots, &queries(rep), &mut fields, &mut out);
            if rep > 0 {
                sweeps += out.iter().map(|o| o.sweeps as u64).sum::<u64>();
                calls += 1;
            }
        });
        if out.iter().any(|o| o.status != FILM_OK) {
            anyhow::bail!("film kernel twin, batch {n}: a field did not converge");
        }
        let per_field = sweeps as f64 / (calls.max(1) * slots.len() as u64) as f64;
        eprintln!(
            "twin jfo_2d batch {n:>5}: {:>12.0} fields/s, {per_field:.0} sweeps per field",
            (4 * n) as f64 / t
        );
        rows.push(FilmRow {
            backend: "twin (f32, 1 thread)".into(),
            film: "jfo_2d",
            batch_size: n,
            fields_per_s: (4 * n) as f64 / t,
            tangent_fields_per_s: f64::NAN,
            cpu_threads: 1,
            sweeps_per_field: Some(per_field),
        });
        if let Some(k) = gpu.as_mut() {
            k.set_slots(&slots)?;
            let (mut sweeps, mut calls, mut failed) = (0u64, 0u64, None);
            let t = timed(min_time, |rep| match k.solve(&queries(rep)) {
                Ok(o) => {
                    if rep > 0 {
                        sweeps += o.iter().map(|o| o.sweeps as u64).sum::<u64>();
                        calls += 1;
                    }
                }
                Err(e) => failed = Some(e),
            });
            if let Some(e) = failed {
                anyhow::bail!("film kernel on {}: {e}", k.name());
            }
            let per_field = sweeps as f64 / (calls.max(1) * slots.len() as u64) as f64;
            eprintln!(
                "{} jfo_2d batch {n:>5}: {:>12.0} fields/s, {per_field:.0} sweeps per field",
                k.name(),
                (4 * n) as f64 / t
            );
            rows.push(FilmRow {
                backend: k.name(),
                film: "jfo_2d",
                batch_size: n,
                fields_per_s: (4 * n) as f64 / t,
                tangent_fields_per_s: f64::NAN,
                cpu_threads: 0,
                sweeps_per_field: Some(per_field),
            });
        }
    }
    Ok(rows)
}
