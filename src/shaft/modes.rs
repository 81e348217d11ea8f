//! Modal analysis: the generalised symmetric eigenproblem K φ = ω² M φ solved by
//! Cholesky (M = L Lᵀ) and the symmetric eigen-decomposition of L⁻¹ K L⁻ᵀ
//! (nalgebra `SymmetricEigen`), mass-normalised shapes, and per-mode energy
//! bookkeeping: kinetic-energy shares per DOF type (bending, torsion, axial) and
//! per shaft, and the share of modal strain energy stored in the mesh.

use super::assembly::{Rig, ShaftId};
use super::ShaftError;
use nalgebra::DMatrix;
use serde::Serialize;

/// Relative eigenvalue below which a mode counts as a rigid-body mode:
/// λ ≤ `RIGID_BODY_TOLERANCE`·λ_max, i.e. ω ≤ 10⁻⁶ ω_max. Round-off of the
/// decomposition leaves |λ| ≈ 10⁻¹⁶ λ_max on a true zero; the lowest elastic mode
/// of the paper rig sits near 10⁻⁸ λ_max.
pub const RIGID_BODY_TOLERANCE: f64 = 1e-12;

/// Share of kinetic energy above which a mode is named after one DOF type.
pub const DOMINANT_SHARE: f64 = 0.8;

/// Share of modal strain energy in the mesh above which a mode is a "mesh-energy"
/// mode that makes a tooth critical speed.
pub const MESH_ENERGY_THRESHOLD: f64 = 0.1;

/// Eigenvalues and mass-normalised mode shapes.
#[derive(Debug, Clone)]
pub struct Modes {
    /// Eigenvalues λ = ω² (rad²/s²), ascending (rigid-body ones ≈ 0).
    pub eigenvalues: Vec<f64>,
    /// Mode shapes as columns, φᵀ M φ = 1.
    pub shapes: DMatrix<f64>,
}

impl Modes {
    /// Circular frequencies ω = √max(λ, 0) (rad/s).
    pub fn omega(&self) -> Vec<f64> {
        self.eigenvalues.iter().map(|l| l.max(0.0).sqrt()).collect()
    }

    /// Whether mode i is a rigid-body mode (see [`RIGID_BODY_TOLERANCE`]).
    pub fn is_rigid_body(&self, i: usize) -> bool {
        let lmax = self.eigenvalues.last().copied().unwrap_or(0.0).abs();
        self.eigenvalues[i] <= RIGID_BODY_TOLERANCE * lmax
    }

    /// Number of rigid-body modes.
    pub fn rigid_body_count(&self) -> usize {
        (0..self.eigenvalues.len()).filter(|&i| self.is_rigid_body(i)).count()
    }
}

/// Solves K φ = ω² M φ for symmetric K (positive semi-definite) and symmetric
/// positive definite M. Both are symmetrised first ((A + Aᵀ)/2).
pub fn generalized_eigen(m: &DMatrix<f64>, k: &DMatrix<f64>) -> Result<Modes, ShaftError> {
    let n = m.nrows();
    if m.ncols() != n || k.nrows() != n || k.ncols() != n {
        return Err(ShaftError::Dimensions {
            mass: (m.nrows(), m.ncols()),
            stiffness: (k.nrows(), k.ncols()),
        });
    }
    let ms = (m + m.transpose()) * 0.5;
    let ks = (k + k.transpose()) * 0.5;
    let chol = ms.cholesky().ok_or(ShaftError::MassNotPositiveDefinite { dofs: n })?;
    let l = chol.l();
    // A = L⁻¹ K L⁻ᵀ
    let x = l
        .solve_lower_triangular(&ks)
        .ok_or(ShaftError::MassNotPositiveDefinite { dofs: n })?;
    let a = l
        .solve_lower_triangular(&x.transpose())
        .ok_or(ShaftError::MassNotPositiveDefinite { dofs: n })?;
    let a = (&a + a.transpose()) * 0.5;
    let eig = a.symmetric_eigen();
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&i, &j| eig.eigenvalues[i].total_cmp(&eig.eigenvalues[j]));
    let eigenvalues = order.iter().map(|&i| eig.eigenvalues[i]).collect();
    let mut y = DMatrix::zeros(n, n);
    for (c, &i) in order.iter().enumerate() {
        y.set_column(c, &eig.eigenvectors.column(i));
    }
    // φ = L⁻ᵀ y
    let shapes = l
        .transpose()
        .solve_upper_triangular(&y)
        .ok_or(ShaftError::MassNotPositiveDefinite { dofs: n })?;
    Ok(Modes { eigenvalues, shapes })
}

/// What a mode mostly moves.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ModeKind {
    /// Zero frequency (free rotation of the drive line).
    RigidBody,
    /// ≥ 80% of the kinetic energy in θ_z and the machine rotations.
    Torsional,
    /// ≥ 80% in u_x, u_y, θ_x, θ_y.
    Bending,
    /// ≥ 80% in u_z.
    Axial,
    /// No DOF type dominates.
    Coupled,
}

/// Kinetic-energy shares of a mode per DOF type (sum 1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DofTypeShares {
    /// u_x, u_y, θ_x, θ_y.
    pub bending: f64,
    /// θ_z and the machine rotations.
    pub torsional: f64,
    /// u_z.
    pub axial: f64,
}

/// Kinetic-energy shares of a mode per shaft (machine DOFs go with their shaft).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShaftShares {
    /// Pinion shaft and motor.
    pub pinion: f64,
    /// Gear shaft and brake.
    pub gear: f64,
}

/// One analysed mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModeReport {
    /// Natural frequency (Hz).
    pub frequency_hz: f64,
    /// Classification by kinetic-energy share.
    pub kind: ModeKind,
    /// φᵀ K̄_M φ / φᵀ K φ: the share of modal strain energy in the mesh.
    pub mesh_energy_share: f64,
    /// Kinetic-energy share per shaft.
    pub shaft_energy_share: ShaftShares,
    /// Kinetic-energy share per DOF type.
    pub dof_energy_share: DofTypeShares,
}

/// Energy bookkeeping of every mode of a rig. `k_total` is the stiffness the modes
/// were computed with and `k_mesh` its mesh part (global size).
pub fn analyse(rig: &Rig, modes: &Modes, k_total: &DMatrix<f64>, k_mesh: &DMatrix<f64>) -> Vec<ModeReport> {
    let n = rig.dof_count();
    // DOF type of every global DOF: 0 bending, 1 torsion, 2 axial.
    let kind_of = |d: usize| -> usize {
        if d >= n - 2 {
            return 1;
        }
        match d % 6 {
            2 => 2,
            5 => 1,
            _ => 0,
        }
    };
    let shaft_of: Vec<ShaftId> = (0..n).map(|d| rig.shaft_of_dof(d)).collect();
    (0..modes.eigenvalues.len())
        .map(|i| {
            let phi = modes.shapes.column(i);
            let mphi = &rig.mass * phi;
            let mut by_type = [0.0; 3];
            let mut by_shaft = [0.0; 2];
            for d in 0..n {
                let e = phi[d] * mphi[d];
                by_type[kind_of(d)] += e;
                by_shaft[(shaft_of[d] == ShaftId::Gear) as usize] += e;
            }
            let tot: f64 = by_type.iter().sum();
            let by_type = by_type.map(|v| v / tot);
            let by_shaft = by_shaft.map(|v| v / tot);
            let strain = phi.dot(&(k_total * phi));
            let mesh = phi.dot(&(k_mesh * phi));
            let kind = if modes.is_rigid_body(i) {
                ModeKind::RigidBody
            } else if by_type[0] >= DOMINANT_SHARE {
                ModeKind::Bending
            } else if by_type[1] >= DOMINANT_SHARE {
                ModeKind::Torsional
            } else if by_type[2] >= DOMINANT_SHARE {
                ModeKind::Axial
            } else {
                ModeKind::Coupled
            };
            ModeReport {
                frequency_hz: modes.eigenvalues[i].max(0.0).sqrt() / std::f64::consts::TAU,
                kind,
                mesh_energy_share: if strain > 0.0 && kind != ModeKind::RigidBody {
                    mesh / strain
                } else {
                    0.0
                },
                shaft_energy_share: ShaftShares {
                    pinion: by_shaft[0],
                    gear: by_shaft[1],
                },
                dof_energy_share: DofTypeShares {
                    bending: by_type[0],
                    torsional: by_type[1],
                    axial: by_type[2],
                },
            }
        })
        .collect()
}

/// Tooth critical speeds (pinion rad/s): ω₁ = 2π f / z₁ for every mode whose mesh
/// energy share is at least `threshold`, ascending.
pub fn tooth_critical_speeds(reports: &[ModeReport], pinion_teeth: u32, threshold: f64) -> Vec<f64> {
    let mut v: Vec<f64> = reports
        .iter()
        .filter(|r| r.kind != ModeKind::RigidBody && r.mesh_energy_share >= threshold)
        .map(|r| std::f64::consts::TAU * r.frequency_hz / pinion_teeth as f64)
        .collect();
    v.sort_by(f64::total_cmp);
    v
}

/// Modes of the rig with linear bearings: solves (M, K_S + K_C + K̄_M + K_b) and
/// returns the elastic modes' reports (rigid-body modes left out) and the number of
/// rigid-body modes.
pub fn rig_modes(
    rig: &Rig,
    kbar: &nalgebra::SMatrix<f64, 12, 12>,
    bearings: &[super::assembly::BearingStiffness; 4],
) -> Result<(Vec<ModeReport>, usize), ShaftError> {
    let k = rig.modal_stiffness(kbar, bearings);
    let km = rig.mesh_stiffness_global(kbar);
    let modes = generalized_eigen(&rig.mass, &k)?;
    let reports = analyse(rig, &modes, &k, &km);
    let rigid = modes.rigid_body_count();
    Ok((
        reports.into_iter().filter(|r| r.kind != ModeKind::RigidBody).collect(),
        rigid,
    ))
}
