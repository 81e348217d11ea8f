//! SI ⇄ f32 packing of the 2-D film kernel ([`crate::kernels::film2d`]): the slot
//! constants of a bearing on its grid, the rate-scaled query of a journal state and
//! the SI force of a kernel output.

use crate::bearing::{Bearing, BearingError, MassConservingFilm};
use crate::kernels::film2d::MAX_FILM_THETA;
pub use crate::kernels::film2d::{
    cold_fields, film2d_twin, FilmOut, FilmQuery, FilmSlot, FILM_NO_STORE, FILM_OK, MAX_FILM_NODES,
};

/// Sweeps allowed per solve: a cold field on the default grid needs a few hundred.
pub const FILM_MAX_SWEEPS: u32 = 20_000;
/// Convergence: the largest change of P̂ (rate-scaled, O(0.1) on the paper's
/// bearings) or of s in one sweep.
pub const FILM_TOLERANCE: f32 = 1e-6;
/// Over-relaxation of the pressurised nodes (≈ the optimum of red–black SOR on the
/// default 72 × 21 grid of an L/D ≈ 0.7 bearing).
pub const FILM_SOR: f32 = 1.7;

/// The slot constants of `bearing` on `n × m` nodes, with the f64 film's grid rules
/// and checks ([`MassConservingFilm::new`]) and the kernel's size limits.
pub fn slot_of(bearing: &Bearing, n: usize, m: usize) -> Result<FilmSlot, BearingError> {
    MassConservingFilm::new(bearing.clone(), n, m)?;
    if n > MAX_FILM_THETA || n * m > MAX_FILM_NODES {
        return Err(crate::config::ConfigError::invalid(
            "film_grid",
            format!("{n} × {m}"),
            format!("the film kernel holds at most {MAX_FILM_THETA} circumferential and {MAX_FILM_NODES} nodes in all"),
        )
        .into());
    }
    let dth = 2.0 * std::f64::consts::PI / n as f64;
    let g = (0.5 * bearing.groove_width / dth + 1e-9).floor() as u32;
    Ok(FilmSlot {
        groove_angle: bearing.groove_angle as f32,
        dz: (bearing.length / bearing.radius / (m - 1) as f64) as f32,
        nodes: n as u32,
        axial: m as u32,
        groove: g,
        max_sweeps: FILM_MAX_SWEEPS,
        tol: FILM_TOLERANCE,
        sor: FILM_SOR,
    })
}

/// The rate-scaled query of slot `slot` for the journal at `pos` (m) moving at `vel`
/// (m/s), speed `omega` (rad/s), viscosity `mu` (Pa·s), and the rate scale s (1/s).
pub fn query_of(bearing: &Bearing, slot: u32, pos: [f64; 2], vel: [f64; 2], omega: f64, mu: f64) -> (FilmQuery, f64) {
    let c = bearing.clearance;
    let (vx, vy) = (vel[0] / c, vel[1] / c);
    let ps = bearing.supply_pressure / pressure_scale(bearing, mu);
    let s = omega.abs().max(2.0 * (vx.abs() + vy.abs())).max(ps).max(1e-30);
    let q = FilmQuery {
        ex: (pos[0] / c) as f32,
        ey: (pos[1] / c) as f32,
        vx: (vx / s) as f32,
        vy: (vy / s) as f32,
        omega: (omega / s) as f32,
        supply: (ps / s) as f32,
        slot,
        flags: 0,
    };
    (q, s)
}

/// 6μR²/c² (Pa·s), as [`MassConservingFilm::pressure_scale`].
pub fn pressure_scale(bearing: &Bearing, mu: f64) -> f64 {
    6.0 * mu * bearing.radius * bearing.radius / (bearing.clearance * bearing.clearance)
}

/// The film force on the journal (N) of output `o` of a field of `nodes`
/// circumferential nodes at rate scale `s`, as the f64 film integrates it.
pub fn force_of(o: &FilmOut, bearing: &Bearing, nodes: usize, mu: f64, s: f64) -> [f64; 2] {
    let dth = 2.0 * std::f64::consts::PI / nodes as f64;
    let k = -pressure_scale(bearing, mu) * s * bearing.radius * bearing.radius * dth;
    [k * o.fx as f64, k * o.fy as f64]
}
