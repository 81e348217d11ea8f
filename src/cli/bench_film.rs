//! `gearsweep bench --films`: bearing fields per second of each film model on the CPU
//! backend (the 2-D film has no kernel yet), on batches of the paper spur rig's four
//! bearings.
//!
//! Rows `{backend, film, batch_size, fields_per_s, tangent_fields_per_s, cpu_threads}`:
//! - `fields_per_s`: warm fields (no Jacobian) through `Backend::bearings`, the journal
//!   moved by 0.1 % of the clearance between calls (a Newton iteration), with a squeeze
//!   velocity, as `gearsweep bench`'s Reynolds rows;
//! - `tangent_fields_per_s`: fields with the Jacobian (`jacobian: true`: the Rhode–Li
//!   analytic tangent; the 2-D film's central differences, eight more fields), per
//!   query.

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
            });
        }
    }
    Ok(rows)
}
