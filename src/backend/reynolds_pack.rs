//! SI ⇄ f32 packing of the Reynolds kernel ([`crate::kernels::reynolds`]): the slot
//! constants of a bearing, the rate-scaled f32 query of a journal state (with the f64
//! solver's input checks) and the SI force, tangent and solution of a kernel output.

use crate::batch::{BearingAnswer, BearingQuery};
use crate::bearing::film::min_film;
use crate::bearing::{Bearing, BearingError, BearingSolution};
use crate::kernels::reynolds::{ReynoldsOut, ReynoldsQuery, ReynoldsSlot, JACOBIAN, MAX_NODES, STATUS_OK};

/// The slot constants of `bearing` on an `nodes`-node grid, with the same groove
/// rule and checks as [`crate::bearing::ReynoldsSolver::new`].
pub fn slot_of(bearing: &Bearing, nodes: usize) -> Result<ReynoldsSlot, BearingError> {
    if bearing.model != crate::config::FilmModel::RhodeLi {
        return Err(crate::config::ConfigError::invalid(
            "model",
            bearing.model.key(),
            format!(
                "the Reynolds kernel solves the rhode_li film only (bearing `{}`: the batch backend puts a \
                 jfo_2d bearing on the 2-D film kernel)",
                bearing.name
            ),
        )
        .into());
    }
    // The f64 constructor holds the checks (node count, groove leaving ≥ 3 nodes).
    crate::bearing::ReynoldsSolver::new(bearing.clone(), nodes, crate::bearing::Method::ActiveSet)?;
    if nodes > MAX_NODES {
        return Err(crate::config::ConfigError::invalid(
            "nodes",
            nodes,
            format!("the Reynolds kernel supports at most {MAX_NODES} nodes"),
        )
        .into());
    }
    let dtheta = 2.0 * std::f64::consts::PI / nodes as f64;
    let g = (0.5 * bearing.groove_width / dtheta + 1e-9).floor() as u32;
    let r_over_l = bearing.radius / bearing.length;
    Ok(ReynoldsSlot {
        groove_angle: bearing.groove_angle as f32,
        beta: (16.0 / 3.0 * r_over_l * r_over_l) as f32,
        groove: g,
        reserved: 0,
    })
}

/// 6μR²/c² (Pa·s), as [`crate::bearing::ReynoldsSolver::pressure_scale`].
fn pressure_scale(b: &Bearing, mu: f64) -> f64 {
    6.0 * mu * b.radius * b.radius / (b.clearance * b.clearance)
}

fn finite(b: &Bearing, quantity: &'static str, value: f64) -> Result<(), BearingError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(BearingError::NonFinite {
            bearing: b.name.clone(),
            quantity,
            value,
        })
    }
}

/// Checks `q` as the f64 solvers do: finite inputs, μ > 0, ε < 1.
pub fn check(b: &Bearing, q: &BearingQuery) -> Result<(), BearingError> {
    finite(b, "journal position x (m)", q.pos[0])?;
    finite(b, "journal position y (m)", q.pos[1])?;
    finite(b, "journal velocity x (m/s)", q.vel[0])?;
    finite(b, "journal velocity y (m/s)", q.vel[1])?;
    finite(b, "journal speed (rad/s)", q.omega)?;
    finite(b, "viscosity (Pa·s)", q.mu)?;
    if q.mu <= 0.0 {
        return Err(crate::config::ConfigError::invalid("viscosity_pa_s", q.mu, "must be > 0").into());
    }
    let c = b.clearance;
    let (x, y) = (q.pos[0] / c, q.pos[1] / c);
    let eps = x.hypot(y);
    if eps >= 1.0 {
        return Err(BearingError::JournalTouchesBearing {
            bearing: b.name.clone(),
            eccentricity: eps,
        });
    }
    Ok(())
}

/// Checks `q` as the f64 solver does ([`check`]) and builds the rate-scaled kernel
/// query for slot `slot`. Returns the query and the rate scale s (1/s) that
/// multiplies every P̂ back.
pub fn prepare(b: &Bearing, slot: u32, q: &BearingQuery) -> Result<(ReynoldsQuery, f64), BearingError> {
    check(b, q)?;
    let c = b.clearance;
    let (x, y) = (q.pos[0] / c, q.pos[1] / c);
    let (vx, vy) = (q.vel[0] / c, q.vel[1] / c);
    let ps = b.supply_pressure / pressure_scale(b, q.mu);
    let rate = q.omega.abs().max(2.0 * (vx.abs() + vy.abs())).max(ps).max(1e-30);
    Ok((
        ReynoldsQuery {
            x: x as f32,
            y: y as f32,
            vx: (vx / rate) as f32,
            vy: (vy / rate) as f32,
            omega: (q.omega / rate) as f32,
            ps: (ps / rate) as f32,
            slot,
            flags: if q.jacobian { JACOBIAN } else { 0 },
        },
        rate,
    ))
}

fn check_status(b: &Bearing, o: &ReynoldsOut) -> Result<(), BearingError> {
    let ok = o.status == STATUS_OK && o.force.iter().chain(&o.dforce).all(|v| v.is_finite());
    if ok {
        Ok(())
    } else {
        Err(BearingError::SolverNotConverged {
            bearing: b.name.clone(),
            method: "active set (f32 kernel, PCR)",
            iterations: o.iterations as usize,
            change: if o.status == STATUS_OK {
                f64::NAN
            } else {
                o.flips as f64
            },
        })
    }
}

/// The SI answer of one field: force (N), ∂F/∂x (N/m), ∂F/∂v (N·s/m), ε, h_min (m),
/// peak pressure (Pa); `rate` is the scale returned by [`prepare`].
pub fn answer(
    b: &Bearing,
    nodes: usize,
    q: &BearingQuery,
    rate: f64,
    o: &ReynoldsOut,
) -> Result<BearingAnswer, BearingError> {
    check_status(b, o)?;
    let (r, l, c) = (b.radius, b.length, b.clearance);
    let dt = 2.0 * std::f64::consts::PI / nodes as f64;
    let scale = pressure_scale(b, q.mu);
    let fscale = -(2.0 * l / 3.0) * r * scale * dt * rate;
    let mut a = BearingAnswer {
        force: [fscale * o.force[0] as f64, fscale * o.force[1] as f64],
        eccentricity_ratio: (q.pos[0].hypot(q.pos[1]) / c).min(1.0 - 1e-300),
        min_film_thickness: min_film(q.pos, c).0,
        max_pressure: o.pmax as f64 * scale * rate,
        iterations: o.iterations as usize + usize::from(q.jacobian),
        ..Default::default()
    };
    if q.jacobian {
        for j in 0..2 {
            for i in 0..2 {
                // dP/dx = s·dP̂/dX / c; dP/dv = dP̂/dV̂ / c.
                a.dfdx[i][j] = fscale * o.dforce[2 * j + i] as f64 / c;
                a.dfdv[i][j] = fscale / rate * o.dforce[4 + 2 * j + i] as f64 / c;
            }
        }
    }
    Ok(a)
}

/// The full SI solution of one field (friction and flows too), for comparison with
/// [`crate::bearing::ReynoldsSolver::force`]; same formulas as its integration.
pub fn solution(
    b: &Bearing,
    slot: &ReynoldsSlot,
    nodes: usize,
    q: &BearingQuery,
    rate: f64,
    o: &ReynoldsOut,
) -> Result<BearingSolution, BearingError> {
    let a = answer(b, nodes, q, rate, o)?;
    let (r, l, c) = (b.radius, b.length, b.clearance);
    let dt = 2.0 * std::f64::consts::PI / nodes as f64;
    let mu = q.mu;
    let omega = q.omega;
    let eps = a.eccentricity_ratio;
    let couette = 2.0 * std::f64::consts::PI * mu * omega * r * r * r * l / (c * (1.0 - eps * eps).sqrt());
    let poiseuille = 2.0 * mu * l * r * r * r / c * o.grad as f64 * rate;
    let torque = couette + poiseuille;
    let (hmin, hang) = min_film(q.pos, c);
    let angle = |i: f64| (slot.groove_angle as f64 + i * dt).rem_euclid(2.0 * std::f64::consts::PI);
    Ok(BearingSolution {
        force: a.force,
        eccentricity_ratio: eps,
        min_film_thickness: hmin,
        min_film_angle: hang,
        max_pressure: a.max_pressure,
        max_pressure_angle: angle(o.imax as f64),
        friction_torque: torque,
        friction_power: (torque * omega).abs(),
        side_flow: 4.0 * r * r * r * c / l * o.side as f64 * rate * dt,
        inlet_flow: l * r * c * o.inlet as f64 * rate,
        iterations: o.iterations as usize,
    })
}
