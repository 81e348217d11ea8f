//! LU factorisation with partial pivoting of the Newton matrix J = I − G ∂f/∂y on the
//! nonlinear DOFs (20 × 20, column-major, fixed size): the right-looking elimination
//! on contiguous columns, in place and without allocation, for the per-iteration
//! update of the time integrator (nalgebra's generic LU costs several times the
//! ≈ n³/3 multiply-adds on a fixed size this small).

/// Size of the Newton system (the nonlinear DOFs).
pub const N: usize = super::model::NONLINEAR_DOFS;

/// P J = L U of one N × N matrix: L unit lower and U upper in `lu`, column-major;
/// `perm[k]` the row swapped with row k at elimination step k.
#[derive(Debug, Clone)]
pub struct NewtonLu {
    lu: [f64; N * N],
    perm: [usize; N],
}

impl Default for NewtonLu {
    /// The factorisation of the identity.
    fn default() -> Self {
        let mut lu = [0.0; N * N];
        for k in 0..N {
            lu[k * N + k] = 1.0;
        }
        NewtonLu {
            lu,
            perm: std::array::from_fn(|k| k),
        }
    }
}

impl NewtonLu {
    /// Factorises the column-major matrix `a` (N × N). Returns false, and leaves a
    /// factorisation that `solve` refuses, when a pivot is zero or not finite.
    pub fn factor(&mut self, a: &[f64]) -> bool {
        assert_eq!(a.len(), N * N);
        let lu = &mut self.lu;
        lu.copy_from_slice(a);
        for k in 0..N {
            // Pivot: the largest |a_ik| of column k on and below the diagonal.
            let col = &lu[k * N..(k + 1) * N];
            let mut p = k;
            for i in k + 1..N {
                if col[i].abs() > col[p].abs() {
                    p = i;
                }
            }
            self.perm[k] = p;
            let pivot = col[p];
            if pivot == 0.0 || !pivot.is_finite() {
                self.perm[k] = usize::MAX;
                return false;
            }
            if p != k {
                for j in 0..N {
                    lu.swap(j * N + k, j * N + p);
                }
            }
            // Multipliers l_ik = a_ik / a_kk below the diagonal, and zero on and above
            // it, so that the update below runs over whole columns (fixed length N,
            // vectorised; a_ij − 0·a_kj = a_ij leaves the finished rows unchanged).
            let inv = 1.0 / pivot;
            let mut l = [0.0; N];
            for i in k + 1..N {
                let v = lu[k * N + i] * inv;
                lu[k * N + i] = v;
                l[i] = v;
            }
            // Rank-1 update of the trailing columns: a_ij −= l_ik a_kj.
            for colj in lu[(k + 1) * N..].chunks_exact_mut(N) {
                let colj: &mut [f64; N] = colj.try_into().expect("N entries");
                let akj = colj[k];
                if akj != 0.0 {
                    for (x, &li) in colj.iter_mut().zip(&l) {
                        *x -= li * akj;
                    }
                }
            }
        }
        true
    }

    /// Solves J x = b in place (`b` becomes x). Returns false when the factorisation
    /// failed.
    pub fn solve(&self, b: &mut [f64; N]) -> bool {
        if self.perm.contains(&usize::MAX) {
            return false;
        }
        let lu = &self.lu;
        // P b: the row swaps of the elimination in their order (the stored L is that
        // of the fully permuted matrix).
        for k in 0..N {
            b.swap(k, self.perm[k]);
        }
        // Forward: L z = P b, column after column.
        for k in 0..N {
            let bk = b[k];
            if bk != 0.0 {
                for (x, &l) in b[k + 1..].iter_mut().zip(&lu[k * N + k + 1..(k + 1) * N]) {
                    *x -= l * bk;
                }
            }
        }
        // Backward: U x = z, column after column.
        for k in (0..N).rev() {
            b[k] /= lu[k * N + k];
            let bk = b[k];
            for (x, &u) in b[..k].iter_mut().zip(&lu[k * N..k * N + k]) {
                *x -= u * bk;
            }
        }
        true
    }
}
