//! The static start (paper eq. 2): [K_S + K̄_M + K_C] X₀ = F_ext + F_b0(X_R, X₀) − K_C X_R
//! with the averaged mesh, the Reynolds bearing forces at zero journal velocity, and
//! the bearing temperatures and viscosities iterated until they change by < 0.01 K.
//!
//! The rigid-body datum X_R is the field of each shaft line through its two journal
//! centres; it updates the centre distance and the misalignments of the mesh, which
//! is rebuilt on it, and X is measured from it.

use super::condensation::{Condensation, Condensed};
use super::model::CaseModel;
use super::DynamicsError;
use crate::bearing::{film_limit, FilmForce, ThermalOptions};
use crate::bearing::{static_equilibrium, thermal_equilibrium, Bearing, EquilibriumOptions};
use crate::gear::MeshModel;
use nalgebra::{DMatrix, DVector, SMatrix, SVector};

/// Torsional datum: a stiffness (N·m/rad) on the brake rotation removing the drive
/// line's free rotation from the static problem (the torques balance exactly).
const TORSIONAL_DATUM: f64 = 1e6;

/// Linear bearing stiffness (N/m) added to K and subtracted again in the nonlinear
/// bearing forces: without bearings each shaft can rock about its coupling, so K_S + K_C
/// alone is singular; the split K + k₀ (condensed) and F_b + k₀ y (nonlinear) is exact.
const BEARING_SPLIT: f64 = 1e8;

/// Newton steps of the condensed static problem.
const MAX_STATIC_NEWTON: usize = 100;

/// The static equilibrium of one case.
#[derive(Debug, Clone)]
pub struct StaticState {
    /// X₀, measured from the datum X_R (m, rad).
    pub x: DVector<f64>,
    /// Rigid-body datum X_R (m, rad).
    pub datum: DVector<f64>,
    /// Journal centres in their bearings, X_R + X₀ at the bearing nodes (m).
    pub journals: [[f64; 2]; 4],
    /// Film forces on the journals (N).
    pub bearing_forces: [[f64; 2]; 4],
    /// Effective temperatures (°C).
    pub temperatures_c: [f64; 4],
    /// Effective viscosities (Pa·s).
    pub viscosities: [f64; 4],
    /// Eccentricity ratios.
    pub eccentricities: [f64; 4],
    /// Minimum film thickness (m).
    pub min_film: [f64; 4],
    /// Thermal ↔ equilibrium iterations.
    pub thermal_iterations: usize,
    /// Centre-distance change from X_R (m).
    pub centre_distance_change: f64,
    /// Misalignments from X_R: deviation and inclination (rad).
    pub misalignment: [f64; 2],
}

/// One cold solver of each bearing's film model (`bearings.*.model`).
fn solvers(bearings: &[Bearing; 4]) -> Result<Vec<Box<dyn FilmForce + Send>>, DynamicsError> {
    bearings.iter().map(|b| Ok(b.film_solver()?)).collect()
}

/// Stiffness (N/m) of the linear supports that stand in for the journal bearings in
/// the first guess of the static problem.
const STIFF_SUPPORT: f64 = 1e9;

/// The linear parts of the condensed static problem: x_lin = K⁻¹ f, the responses Φ
/// to unit forces on the 8 bearing DOFs, their bearing rows G (m/N) and y_lin, the
/// bearing rows of x_lin (m).
#[allow(clippy::type_complexity)]
fn linear_parts(
    k: &Condensed<'_>,
    f: &DVector<f64>,
    bdofs: &[usize; 8],
) -> Result<(DVector<f64>, DMatrix<f64>, SMatrix<f64, 8, 8>, SVector<f64, 8>), DynamicsError> {
    let x_lin = k.solve(f).ok_or(DynamicsError::Singular)?;
    // The bearing DOFs are boundary positions 12..20 of the condensation (see `Static`).
    let bcols: [usize; 8] = std::array::from_fn(|j| 12 + j);
    let phi = k.solve_boundary_units(&bcols).ok_or(DynamicsError::Singular)?;
    let g: SMatrix<f64, 8, 8> = SMatrix::from_fn(|i, j| phi[(bdofs[i], j)]);
    let y_lin: SVector<f64, 8> = SVector::from_fn(|i, _| x_lin[bdofs[i]]);
    Ok((x_lin, phi, g, y_lin))
}

/// Bearing-DOF displacements (m) with every journal bearing replaced by a linear
/// support of [`STIFF_SUPPORT`]: G already contains the split stiffness k₀, so the
/// rest of it is added. At a linear support it adds nothing (its spring is in K).
fn stiff_support_positions(
    journal: &[bool; 4],
    g: &SMatrix<f64, 8, 8>,
    y_lin: &SVector<f64, 8>,
) -> Result<SVector<f64, 8>, DynamicsError> {
    let kb_of = |i: usize| if journal[i / 2] { STIFF_SUPPORT } else { 0.0 };
    let a = SMatrix::<f64, 8, 8>::identity()
        + g * SMatrix::<f64, 8, 8>::from_diagonal(&SVector::from_fn(|i, _| kb_of(i) - BEARING_SPLIT));
    a.lu().solve(y_lin).ok_or(DynamicsError::Singular)
}

/// Loads (N) on the journals when stiff linear supports carry the shafts: the mesh
/// force, the weights and the couplings together, on the rigid-body datum of zero.
fn stiff_support_loads(
    journal: &[bool; 4],
    k: &Condensed<'_>,
    f: &DVector<f64>,
    bdofs: &[usize; 8],
) -> Result<[[f64; 2]; 4], DynamicsError> {
    let (_, _, g, y_lin) = linear_parts(k, f, bdofs)?;
    let ys = stiff_support_positions(journal, &g, &y_lin)?;
    Ok(std::array::from_fn(|b| {
        [STIFF_SUPPORT * ys[2 * b], STIFF_SUPPORT * ys[2 * b + 1]]
    }))
}

/// Solves K x = f + Σ E_b F_b(x_R,b + x_b) for x with the bearings' nonlinear forces,
/// by condensation on the 8 bearing DOFs and Newton. Returns x and the bearing forces.
/// A slot that is not a journal bearing (`journal[b]` false: a linear support, whose
/// spring is in K) has no film force: only the split stiffness is taken back there.
#[allow(clippy::too_many_arguments)]
fn solve_static(
    journal: &[bool; 4],
    k: &Condensed<'_>,
    f: &DVector<f64>,
    bdofs: &[usize; 8],
    datum_b: &SVector<f64, 8>,
    solvers: &mut [Box<dyn FilmForce + Send>],
    omega: &[f64; 4],
    mu: &[f64; 4],
    start: Option<SVector<f64, 8>>,
) -> Result<(DVector<f64>, [[f64; 2]; 4]), DynamicsError> {
    let (x_lin, phi, g, y_lin) = linear_parts(k, f, bdofs)?;
    let mut y = match start {
        Some(s) => s,
        None => {
            // Stiff linear bearings first, then each journal at its own equilibrium.
            let ys = stiff_support_positions(journal, &g, &y_lin)?;
            let mut y0 = ys;
            for b in (0..4).filter(|&b| journal[b]) {
                let load = [STIFF_SUPPORT * ys[2 * b], STIFF_SUPPORT * ys[2 * b + 1]];
                let eq = static_equilibrium(
                    solvers[b].as_mut(),
                    load,
                    omega[b],
                    mu[b],
                    &EquilibriumOptions::default(),
                    None,
                )?;
                y0[2 * b] = eq.position[0] - datum_b[2 * b];
                y0[2 * b + 1] = eq.position[1] - datum_b[2 * b + 1];
            }
            y0
        }
    };
    let mut forces = [[0.0; 2]; 4];
    for it in 0..MAX_STATIC_NEWTON {
        let mut fb = SVector::<f64, 8>::zeros();
        let mut jf = SMatrix::<f64, 8, 8>::zeros();
        for b in 0..4 {
            if !journal[b] {
                // No film: F_b = 0, so only k₀ y of the split remains.
                fb[2 * b] = BEARING_SPLIT * y[2 * b];
                fb[2 * b + 1] = BEARING_SPLIT * y[2 * b + 1];
                jf[(2 * b, 2 * b)] = BEARING_SPLIT;
                jf[(2 * b + 1, 2 * b + 1)] = BEARING_SPLIT;
                continue;
            }
            let pos = [datum_b[2 * b] + y[2 * b], datum_b[2 * b + 1] + y[2 * b + 1]];
            let s = solvers[b].force(pos, [0.0, 0.0], omega[b], mu[b])?;
            let c = solvers[b].bearing().clearance;
            let h = 1e-6 * c;
            for j in 0..2 {
                let mut p = pos;
                p[j] += h;
                let sp = solvers[b].force(p, [0.0, 0.0], omega[b], mu[b])?;
                for i in 0..2 {
                    jf[(2 * b + i, 2 * b + j)] = (sp.force[i] - s.force[i]) / h;
                }
            }
            // Re-solve at the base point to keep the warm start there.
            let s = solvers[b].force(pos, [0.0, 0.0], omega[b], mu[b])?;
            fb[2 * b] = s.force[0] + BEARING_SPLIT * y[2 * b];
            fb[2 * b + 1] = s.force[1] + BEARING_SPLIT * y[2 * b + 1];
            jf[(2 * b, 2 * b)] += BEARING_SPLIT;
            jf[(2 * b + 1, 2 * b + 1)] += BEARING_SPLIT;
            forces[b] = s.force;
        }
        let r = y - y_lin - g * fb;
        let jac = SMatrix::<f64, 8, 8>::identity() - g * jf;
        let mut dy = jac.lu().solve(&(-r)).ok_or(DynamicsError::Singular)?;
        // Converged on the full Newton step, wherever the journals sit inside ε < 1.
        if dy.amax() < 1e-10 {
            y += dy;
            let x = x_lin + phi * fb;
            return Ok((x, forces));
        }
        // Keep every journal inside its clearance: a step whose target lies beyond
        // both 95 % of the clearance and half-way from the journal to the wall is
        // halved until it does not (a guard on the way, never on the answer).
        let mut scale: f64 = 1.0;
        for b in (0..4).filter(|&b| journal[b]) {
            let c = solvers[b].bearing().clearance;
            let now = (datum_b[2 * b] + y[2 * b]).hypot(datum_b[2 * b + 1] + y[2 * b + 1]) / c;
            let limit = 0.95f64.max(now + 0.5 * (1.0 - now));
            for _ in 0..60 {
                let p = [
                    datum_b[2 * b] + y[2 * b] + scale * dy[2 * b],
                    datum_b[2 * b + 1] + y[2 * b + 1] + scale * dy[2 * b + 1],
                ];
                if p[0].hypot(p[1]) / c <= limit {
                    break;
                }
                scale *= 0.5;
            }
        }
        dy *= scale;
        y += dy;
        if it == MAX_STATIC_NEWTON - 1 {
            return Err(DynamicsError::StaticNotConverged { residual: dy.amax() });
        }
    }
    unreachable!("loop returns")
}

/// K_S + K_C condensed onto the 20 nonlinear DOFs (mesh element, then the bearings'
/// (u_x, u_y)) and the brake rotation: shared by every case of the rig (it depends on
/// neither speed nor torque). What the static start adds to K (the averaged mesh
/// K̄_M, the torsional datum and the bearing split stiffness) acts on those DOFs only,
/// so each of its iterations factors a 21 × 21 matrix instead of the full n × n one.
struct Static {
    cond: std::sync::Arc<Condensation>,
}

impl Static {
    fn new(model: &CaseModel) -> Result<Self, DynamicsError> {
        let brake = model.rig.machine_dof(crate::shaft::ShaftId::Gear);
        let mut boundary = model.nonlinear_dofs.to_vec();
        debug_assert!(!boundary.contains(&brake));
        boundary.push(brake);
        Ok(Static {
            cond: Condensation::shared(&model.stiffness, &boundary)?,
        })
    }

    /// K_S + K_C + K̄_M with the torsional datum and the bearing split stiffness, factored.
    fn factor(&self, kbar: &SMatrix<f64, 12, 12>) -> Condensed<'_> {
        let nb = self.cond.boundary.len();
        let mut delta = DMatrix::zeros(nb, nb);
        for a in 0..12 {
            for b in 0..12 {
                delta[(a, b)] += kbar[(a, b)];
            }
        }
        delta[(nb - 1, nb - 1)] += TORSIONAL_DATUM;
        for d in 12..20 {
            delta[(d, d)] += BEARING_SPLIT;
        }
        self.cond.factor(&delta)
    }
}

/// Right-hand side of the static problem on the datum `datum_x` (m, rad): the external
/// forces less K_C X_R, plus the averaged mesh force `fbar` (N) on the mesh DOFs.
fn static_rhs(model: &CaseModel, datum_x: &DVector<f64>, fbar: &SVector<f64, 12>) -> DVector<f64> {
    let mut f = model.forces.clone() - &model.stiffness_couplings * datum_x;
    for (i, d) in model.rig.mesh_dofs().iter().enumerate() {
        f[*d] += fbar[i];
    }
    f
}

/// Puts the groove of every journal bearing opposite its load `loads[b]` (N, on the
/// journal).
fn place_grooves(model: &mut CaseModel, loads: &[[f64; 2]; 4]) {
    let journal = model.journal;
    for (b, bearing) in model.bearings.iter_mut().enumerate().filter(|(b, _)| journal[*b]) {
        bearing.groove_angle = loads[b][1].atan2(loads[b][0]) + std::f64::consts::PI;
    }
}

/// Rigid-body datum X_R of both shafts from the absolute journal centres.
fn datum(model: &CaseModel, journals: &[[f64; 2]; 4]) -> (DVector<f64>, [[f64; 4]; 2]) {
    let n = model.dofs();
    let mut xr = DVector::zeros(n);
    let mut lines = [[0.0; 4]; 2];
    for (s, shaft) in model.rig.shafts.iter().enumerate() {
        let (p1, p2) = (journals[2 * s], journals[2 * s + 1]);
        // The line through both journal centres, at the bearings' axial positions
        // z1 < z2 measured from the gear mid-plane (±E_p when symmetric).
        let (z1, z2) = (
            shaft.node_z[shaft.bearing_nodes[0]],
            shaft.node_z[shaft.bearing_nodes[1]],
        );
        let sx = (p2[0] - p1[0]) / (z2 - z1);
        let sy = (p2[1] - p1[1]) / (z2 - z1);
        let zm = 0.5 * (z1 + z2);
        let x0 = 0.5 * (p1[0] + p2[0]) - sx * zm;
        let y0 = 0.5 * (p1[1] + p2[1]) - sy * zm;
        lines[s] = [x0, y0, sx, sy];
        for (i, z) in shaft.node_z.iter().enumerate() {
            let d = shaft.node_dofs(i);
            xr[d[0]] = x0 + sx * z;
            xr[d[1]] = y0 + sy * z;
            // u = θ × z ẑ: u_x = θ_y z, u_y = −θ_x z.
            xr[d[3]] = -sy;
            xr[d[4]] = sx;
        }
    }
    (xr, lines)
}

/// Runs the static start of `model` and rebuilds its mesh on the datum X_R.
pub fn static_start(model: &mut CaseModel) -> Result<StaticState, DynamicsError> {
    let n = model.dofs();
    let bdofs: [usize; 8] = std::array::from_fn(|i| model.nonlinear_dofs[12 + i]);
    let omega = model.bearing_speeds;
    let base_cfg = model.config.clone();
    let mut mu = [model
        .lubricant
        .dynamic_viscosity(base_cfg.lubricant.supply_temperature_c); 4];
    let mut temps = [base_cfg.lubricant.supply_temperature_c; 4];
    let mut datum_x = DVector::zeros(n);
    let mut lines = [[0.0; 4]; 2];
    let stat = Static::new(model)?;
    let mut start: Option<SVector<f64, 8>> = None;
    let mut thermal_iterations = 0;
    let mut grooves_set = false;
    {
        // Provisional grooves opposite the loads of stiff linear supports: the mesh
        // force and the weights together. Opposite the mesh force alone, a lightly
        // loaded gear bearing whose load the weight turns (c0043-like cases at ≈ 130 N·m)
        // has its groove in the loaded zone, where the film force direction jumps
        // with the journal angle and no first guess converges.
        let (kbar, fbar) = model.mesh.averaged_matrices(64).map_err(crate::Error::from)?;
        let k = stat.factor(&kbar);
        let f = static_rhs(model, &datum_x, &fbar);
        let loads = stiff_support_loads(&model.journal, &k, &f, &bdofs)?;
        place_grooves(model, &loads);
    }
    let mut sol = solvers(&model.bearings)?;
    for _ in 0..40 {
        // Linear system with the averaged mesh on the current datum.
        let (kbar, fbar) = model.mesh.averaged_matrices(64).map_err(crate::Error::from)?;
        let k = stat.factor(&kbar);
        let f = static_rhs(model, &datum_x, &fbar);
        let datum_b: SVector<f64, 8> = SVector::from_fn(|i, _| datum_x[bdofs[i]]);
        let (x, forces) = solve_static(&model.journal, &k, &f, &bdofs, &datum_b, &mut sol, &omega, &mu, start)?;
        let journals: [[f64; 2]; 4] = std::array::from_fn(|b| {
            [
                datum_b[2 * b] + x[bdofs[2 * b]],
                datum_b[2 * b + 1] + x[bdofs[2 * b + 1]],
            ]
        });

        if !grooves_set {
            // Grooves opposite the actual static loads, then solve again from the
            // journals found. Not from the stiff supports' first guess: where the
            // shafts' compliance shares the load out differently (a light pinion
            // bearing, B1 at 125 N·m with c = 175 µm), that guess loads the journal
            // towards its new groove, where the film force turns abruptly.
            grooves_set = true;
            // The load on the journal is −(film force); the groove sits opposite it.
            let loads = forces.map(|f| [-f[0], -f[1]]);
            place_grooves(model, &loads);
            sol = solvers(&model.bearings)?;
            start = Some(SVector::from_fn(|i, _| journals[i / 2][i % 2] - datum_b[i]));
            continue;
        }
        // Thermal equilibrium of each bearing under its load.
        let mut change: f64 = 0.0;
        for b in (0..4).filter(|&b| model.journal[b]) {
            let (chi, supply) = model.thermal_inputs(b);
            let load = [-forces[b][0], -forces[b][1]];
            let mut s = sol[b].boxed_clone();
            let te = thermal_equilibrium(
                s.as_mut(),
                &model.lubricant,
                supply,
                chi,
                load,
                omega[b],
                &ThermalOptions::default(),
            )?;
            change = change.max((te.temperature_c - temps[b]).abs());
            temps[b] = te.temperature_c;
            mu[b] = te.viscosity_pa_s;
        }
        thermal_iterations += 1;
        // Datum from the journal centres; rebuild the mesh on it.
        let (new_datum, new_lines) = datum(model, &journals);
        let datum_change = (&new_datum - &datum_x).amax();
        datum_x = new_datum;
        lines = new_lines;
        let mut cfg = base_cfg.clone();
        cfg.gears.centre_distance_mm += (lines[1][0] - lines[0][0]) * 1e3;
        cfg.gears.misalignment.deviation_mrad += (lines[1][2] - lines[0][2]) * 1e3;
        cfg.gears.misalignment.inclination_mrad += (lines[1][3] - lines[0][3]) * 1e3;
        model.mesh = MeshModel::new(&cfg, model.torque).map_err(crate::Error::from)?;
        // X is now measured from the new datum.
        start = Some(SVector::from_fn(|i, _| journals[i / 2][i % 2] - datum_x[bdofs[i]]));
        if change < 0.01 && datum_change < 1e-9 {
            break;
        }
    }
    // Final solve on the converged datum and viscosities.
    let (kbar, fbar) = model.mesh.averaged_matrices(64).map_err(crate::Error::from)?;
    let k = stat.factor(&kbar);
    let f = static_rhs(model, &datum_x, &fbar);
    let datum_b: SVector<f64, 8> = SVector::from_fn(|i, _| datum_x[bdofs[i]]);
    let (x, forces) = solve_static(&model.journal, &k, &f, &bdofs, &datum_b, &mut sol, &omega, &mu, start)?;
    let journals: [[f64; 2]; 4] = std::array::from_fn(|b| {
        [
            datum_b[2 * b] + x[bdofs[2 * b]],
            datum_b[2 * b + 1] + x[bdofs[2 * b + 1]],
        ]
    });
    // A linear support has no film: ε 0 and an infinite film (never limiting).
    let mut eccentricities = [0.0; 4];
    let mut min_film = [f64::INFINITY; 4];
    for b in (0..4).filter(|&b| model.journal[b]) {
        let s = sol[b].force(journals[b], [0.0, 0.0], omega[b], mu[b])?;
        eccentricities[b] = s.eccentricity_ratio;
        min_film[b] = s.min_film_thickness;
    }
    check_film(model, &eccentricities, &min_film)?;
    Ok(StaticState {
        x,
        datum: datum_x,
        journals,
        bearing_forces: forces,
        temperatures_c: temps,
        viscosities: mu,
        eccentricities,
        min_film,
        thermal_iterations,
        centre_distance_change: lines[1][0] - lines[0][0],
        misalignment: [lines[1][2] - lines[0][2], lines[1][3] - lines[0][3]],
    })
}

/// Fails the case when a static minimum film thickness lies below its bearing's limit
/// (`bearings.{pinion,gear}.min_film_thickness_um`, default `bearing::film_limit`),
/// naming the bearing furthest below its limit.
fn check_film(model: &CaseModel, eccentricities: &[f64; 4], min_film: &[f64; 4]) -> Result<(), DynamicsError> {
    let mut worst: Option<(f64, DynamicsError)> = None;
    for b in (0..4).filter(|&b| model.journal[b]) {
        let side = if b < 2 { "pinion" } else { "gear" };
        let bc = model.config.bearings.journal(b / 2);
        let (limit_um, source_note) = match bc.min_film_thickness_um {
            Some(h) => (h, "set in the config".to_string()),
            None => (film_limit::default_min_film_um(), film_limit::default_limit_source()),
        };
        let h_um = min_film[b] * 1e6;
        let ratio = h_um / limit_um;
        if ratio < 1.0 && worst.as_ref().is_none_or(|(r, _)| ratio < *r) {
            let e = DynamicsError::FilmTooThin {
                bearing: model.bearings[b].name.clone(),
                h_min_um: h_um,
                limit_um,
                key: format!("bearings.{side}.min_film_thickness_um"),
                source_note,
                eccentricity: eccentricities[b],
            };
            worst = Some((ratio, e));
        }
    }
    worst.map_or(Ok(()), |(_, e)| Err(e))
}
