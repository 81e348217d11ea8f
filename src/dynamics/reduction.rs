//! Craig–Bampton reduction on the nonlinear DOFs for the time integration.
//!
//! The 20 DOFs where the nonlinear forces act (mesh element, bearings) stay physical;
//! the interior is represented by its static constraint modes Ψ = −K_ii⁻¹ K_ib, the
//! fixed-interface normal modes of (K_ii, M_ii) below a cut-off frequency, and one
//! static residual vector K_ii⁻¹ F_i for the constant interior loads (torques,
//! weights, −K_C X_R), so the static solution of the constant loads is represented
//! exactly (Craig & Bampton 1968; the residual vector after Dickens & Wilson).
//! With T the basis, the reduced matrices are Tᵀ M T, Tᵀ K T, Tᵀ C T and the
//! forces Tᵀ F. Per time step the integrator then works on 20 + r + 1 unknowns
//! instead of the full model's hundreds.

use super::condensation::{submatrix, Condensation};
use super::model::{CaseModel, NONLINEAR_DOFS};
use super::DynamicsError;
use crate::shaft::modes::generalized_eigen;
use nalgebra::{DMatrix, DVector};

/// The reduced linear system of one case.
#[derive(Debug, Clone)]
pub struct Reduced {
    /// Basis T (n × m): columns 0..20 are the constraint modes of the nonlinear DOFs.
    pub basis: DMatrix<f64>,
    /// Tᵀ M T.
    pub mass: DMatrix<f64>,
    /// Tᵀ (K_S + K_C) T.
    pub stiffness: DMatrix<f64>,
    /// Tᵀ (C + Ω₁G) T.
    pub damping: DMatrix<f64>,
    /// Tᵀ (F_ext − K_C X_R).
    pub forces: DVector<f64>,
    /// Fixed-interface modes kept.
    pub modes: usize,
}

impl Reduced {
    /// Reduces `model` keeping the fixed-interface modes up to `cutoff_hz`, with the
    /// constant load `constant` (full size) for the residual vector.
    pub fn new(model: &CaseModel, constant: &DVector<f64>, cutoff_hz: f64) -> Result<Self, DynamicsError> {
        let n = model.dofs();
        let b: Vec<usize> = model.nonlinear_dofs.to_vec();
        // K_ii's factor and Ψ = −K_ii⁻¹ K_ib depend on neither speed nor torque: shared.
        let cond = Condensation::shared(&model.stiffness, &b)?;
        let interior = &cond.interior;
        let ni = interior.len();
        let kii = submatrix(&model.stiffness, interior, interior);
        let mii = submatrix(&model.mass, interior, interior);
        let (chol, psi) = (&cond.chol, &cond.psi);
        // The modes of (M_ii, K_ii) do not depend on the speed: shared across a sweep.
        let modes = super::shared_setup::interface_modes()
            .get_or_compute(super::shared_setup::Key::new(&[&mii, &kii], &[]), || {
                generalized_eigen(&mii, &kii)
            })?;
        let cutoff = (2.0 * std::f64::consts::PI * cutoff_hz).powi(2);
        let r = modes
            .eigenvalues
            .iter()
            .take_while(|&&l| l <= cutoff)
            .count()
            .max(1)
            .min(ni);
        let fi = DVector::from_fn(ni, |i, _| constant[interior[i]]);
        let resid = chol.solve(&fi);
        let m_cols = NONLINEAR_DOFS + r + 1;
        let mut t = DMatrix::zeros(n, m_cols);
        for (j, &d) in b.iter().enumerate() {
            t[(d, j)] = 1.0;
        }
        for (ii, &d) in interior.iter().enumerate() {
            for j in 0..NONLINEAR_DOFS {
                t[(d, j)] = psi[(ii, j)];
            }
            for j in 0..r {
                t[(d, NONLINEAR_DOFS + j)] = modes.shapes[(ii, j)];
            }
            t[(d, m_cols - 1)] = resid[ii];
        }
        // Scale the residual vector to unit mass norm (conditioning).
        let col = t.column(m_cols - 1).clone_owned();
        let norm = (col.transpose() * &model.mass * &col)[(0, 0)].sqrt();
        if norm > 0.0 {
            t.column_mut(m_cols - 1).scale_mut(1.0 / norm);
        }
        let tt = t.transpose();
        Ok(Reduced {
            mass: &tt * &model.mass * &t,
            stiffness: &tt * &model.stiffness * &t,
            damping: &tt * &model.damping * &t,
            forces: &tt * constant,
            basis: t,
            modes: r,
        })
    }

    /// Size of the reduced system.
    pub fn size(&self) -> usize {
        self.mass.nrows()
    }

    /// Frees the basis T (n × m) once the initial state is projected: time stepping
    /// works on the reduced coordinates alone. [`Reduced::project`] needs it.
    pub fn release_basis(&mut self) {
        self.basis = DMatrix::zeros(0, 0);
    }

    /// Reduced coordinates of a full displacement x: the nonlinear DOFs exactly, the
    /// rest by mass-weighted least squares.
    pub fn project(&self, model: &CaseModel, x: &DVector<f64>) -> Result<DVector<f64>, DynamicsError> {
        let rhs = self.basis.transpose() * (&model.mass * x);
        let q = self.mass.clone().lu().solve(&rhs).ok_or(DynamicsError::Singular)?;
        let mut q = q;
        for (j, &d) in model.nonlinear_dofs.iter().enumerate() {
            q[j] = x[d];
        }
        Ok(q)
    }
}
