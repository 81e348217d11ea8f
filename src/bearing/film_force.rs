//! What the steady-state bearing functions (static and thermal equilibrium, the
//! inverse problem, linearised K and C) need of a film model: its bearing and the
//! quasi-static film force at a journal position and velocity. The paper's Rhode–Li
//! solver ([`super::ReynoldsSolver`]) and the 2-D mass-conserving film
//! ([`super::MassConservingFilm`]) both provide it, so `gearsweep bearing --model`
//! runs the same equilibrium, thermal loop and coefficients on either.

use super::{Bearing, BearingError, BearingSolution, Journal, MassConservingFilm, ReynoldsSolver, Squeeze};

/// A film model of one plain journal bearing (aligned journal).
pub trait FilmForce {
    /// The bearing solved.
    fn bearing(&self) -> &Bearing;
    /// Film force and integrals with the journal centre at `pos` (m) moving at `vel`
    /// (m/s), journal speed `omega` (rad/s, signed), viscosity `mu` (Pa·s); the squeeze
    /// term quasi-static (steady operation). Warm-starts from the last call.
    fn force(&mut self, pos: [f64; 2], vel: [f64; 2], omega: f64, mu: f64) -> Result<BearingSolution, BearingError>;
    /// A copy with the same warm start (a solver to try things on without moving it).
    fn boxed_clone(&self) -> Box<dyn FilmForce + Send>;
}

impl FilmForce for ReynoldsSolver {
    fn bearing(&self) -> &Bearing {
        ReynoldsSolver::bearing(self)
    }

    fn force(&mut self, pos: [f64; 2], vel: [f64; 2], omega: f64, mu: f64) -> Result<BearingSolution, BearingError> {
        ReynoldsSolver::force(self, pos, vel, omega, mu)
    }

    fn boxed_clone(&self) -> Box<dyn FilmForce + Send> {
        Box::new(self.clone())
    }
}

impl FilmForce for MassConservingFilm {
    fn bearing(&self) -> &Bearing {
        MassConservingFilm::bearing(self)
    }

    /// The mass-conserving field's integrals as a [`BearingSolution`]: the side flow
    /// is the flow leaving the film's edges plus the groove's own edge leakage (all
    /// the oil the bearing passes, which carries the heat in the thermal balance, as
    /// the Rhode–Li solution's side flow does); the smallest film c(1 − ε) at the
    /// journal's direction (aligned journal).
    fn force(&mut self, pos: [f64; 2], vel: [f64; 2], omega: f64, mu: f64) -> Result<BearingSolution, BearingError> {
        let j = Journal {
            pos,
            tilt: [0.0; 2],
            vel,
        };
        let s = self.solve(&j, omega, mu, Squeeze::QuasiStatic)?;
        let c = self.bearing().clearance;
        Ok(BearingSolution {
            force: s.force,
            eccentricity_ratio: s.eccentricity_ratio,
            min_film_thickness: c * (1.0 - s.eccentricity_ratio),
            min_film_angle: pos[1].atan2(pos[0]).rem_euclid(std::f64::consts::TAU),
            max_pressure: s.max_pressure,
            max_pressure_angle: s.max_pressure_angle,
            friction_torque: s.friction_torque,
            friction_power: (s.friction_torque * omega).abs(),
            side_flow: s.side_flow + s.groove_leakage,
            inlet_flow: s.inlet_flow + s.groove_leakage,
            iterations: s.iterations,
        })
    }

    fn boxed_clone(&self) -> Box<dyn FilmForce + Send> {
        Box::new(self.clone())
    }
}
