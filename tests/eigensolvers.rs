//! Accuracy of the modal analysis's generalised eigenproblem K φ = λ M φ
//! (src/shaft/modes.rs, mass form: M = L Lᵀ, nalgebra's `SymmetricEigen` of
//! L⁻¹ K L⁻ᵀ, φ = L⁻ᵀ Y), which the rig's modes, its modal damping and the
//! Craig–Bampton fixed-interface modes rest on. The reference is independent of the
//! solver's rounding: each shape's Rayleigh quotient φᵀKφ / φᵀMφ evaluated in twice the
//! working precision (its own error is second order in the shape's).
//!
//! Measured with it (2026-12-24, issue 26): faer 0.24's divide-and-conquer EVD on the
//! same L⁻¹ K L⁻ᵀ is 1e-3 off on the rig's 90 Hz mode and 1.2e-6 off on the interior's
//! 593 Hz cluster, so it does not replace nalgebra here (docs/PERFORMANCE.md).

use gearsweep::config::{builtin, BuiltinRig};
use gearsweep::dynamics::condensation::submatrix;
use gearsweep::dynamics::{CaseModel, CaseSpec};
use gearsweep::gear::mesh::averaged_stiffness_matrix;
use gearsweep::shaft::modes::generalized_eigen;
use gearsweep::shaft::{isotropic_bearings, Modes, Rig};
use nalgebra::DMatrix;

fn sub(a: &DMatrix<f64>, idx: &[usize]) -> DMatrix<f64> {
    submatrix(a, idx, idx)
}

/// x · y with the error-free transformations TwoProduct (by FMA) and TwoSum: the
/// result as if summed in twice the working precision (Ogita, Rump & Oishi 2005,
/// "Accurate sum and dot product", Algorithm Dot2).
fn dot2(x: &[f64], y: &[f64]) -> f64 {
    let (mut s, mut c) = (0.0f64, 0.0f64);
    for (&a, &b) in x.iter().zip(y) {
        let p = a * b;
        let pe = a.mul_add(b, -p);
        let t = s + p;
        let z = t - s;
        c += ((s - (t - z)) + (p - z)) + pe;
        s = t;
    }
    s + c
}

/// A pencil (M, K) held by rows (the columns of its transposes), so that each
/// Rayleigh quotient reads contiguous rows without copying them.
struct Pencil {
    mt: DMatrix<f64>,
    kt: DMatrix<f64>,
}

impl Pencil {
    fn new(m: &DMatrix<f64>, k: &DMatrix<f64>) -> Self {
        Pencil {
            mt: m.transpose(),
            kt: k.transpose(),
        }
    }

    /// The Rayleigh quotient φᵀ K φ / φᵀ M φ in twice the working precision ([`dot2`]):
    /// an eigenvalue independent of the solver's rounding (its own error is second
    /// order in the shape's), where K φ in plain f64 on a stiff pencil loses ε‖K‖‖φ‖ to
    /// cancellation.
    fn rayleigh(&self, phi: &[f64]) -> f64 {
        let n = phi.len();
        let (kt, mt) = (self.kt.as_slice(), self.mt.as_slice());
        let kp: Vec<f64> = (0..n).map(|i| dot2(&kt[i * n..(i + 1) * n], phi)).collect();
        let mp: Vec<f64> = (0..n).map(|i| dot2(&mt[i * n..(i + 1) * n], phi)).collect();
        dot2(phi, &kp) / dot2(phi, &mp)
    }
}

/// Over the modes `range`: the largest |λ / (φᵀKφ/φᵀMφ) − 1| and the mode it is at,
/// and the largest entry of |Φᵀ M Φ − I|.
fn residuals(m: &DMatrix<f64>, k: &DMatrix<f64>, modes: &Modes, range: std::ops::Range<usize>) -> (f64, usize, f64) {
    let (pencil, n) = (Pencil::new(m, k), m.nrows());
    let shape = |j: usize| &modes.shapes.as_slice()[j * n..(j + 1) * n];
    let (worst, at) = range
        .clone()
        .map(|j| ((modes.eigenvalues[j] / pencil.rayleigh(shape(j)) - 1.0).abs(), j))
        .fold((0.0, range.start), |a, b| if b.0 > a.0 { b } else { a });
    let phi = modes.shapes.columns(range.start, range.len()).clone_owned();
    let g = phi.transpose() * (m * &phi) - DMatrix::<f64>::identity(range.len(), range.len());
    (worst, at, g.amax())
}

/// The paper spur rig's interior (every DOF but the 20 nonlinear ones: the
/// fixed-interface problem of the Craig–Bampton reduction). Over the modes the
/// reduction can keep (below 12 kHz, above the largest cut-off of a 50–700 rad/s sweep,
/// max(4 f_mesh, 6 kHz)): each eigenvalue within 1e-9 of its shape's Rayleigh quotient
/// (measured 6.3e-11) and Φᵀ M Φ = I within 1e-9.
#[test]
fn the_fixed_interface_modes_are_resolved_to_rounding() {
    let c = builtin(BuiltinRig::PaperSpur);
    let spec = CaseSpec::new(&c, 550.0, 1540.0, c.shafts.bearing_spacing_mm);
    let model = CaseModel::new(&spec).unwrap();
    let interior: Vec<usize> = (0..model.dofs())
        .filter(|d| !model.nonlinear_dofs.contains(d))
        .collect();
    let (mii, kii) = (sub(&model.mass, &interior), sub(&model.stiffness, &interior));
    let cut = (2.0 * std::f64::consts::PI * 12_000.0f64).powi(2);
    let modes = generalized_eigen(&mii, &kii).unwrap();
    let r = modes.eigenvalues.iter().take_while(|&&l| l <= cut).count();
    assert!(r >= 60, "only {r} modes below 12 kHz");
    let (res, at, orth) = residuals(&mii, &kii, &modes, 0..r);
    assert!(res < 1e-9, "Rayleigh quotient departure {res:.2e} at mode {at} of {r}");
    assert!(orth < 1e-9, "|ΦᵀMΦ − I| = {orth:.2e}");
}

/// The paper spur rig's full pencil (344 DOFs, one rigid-body mode: the free rotation
/// of the drive line) on isotropic bearings of 10⁸ N/m, as `gearsweep modes`: the mass
/// form's eigenvalue of every elastic mode within 1e-9 of its shape's Rayleigh quotient
/// in twice the working precision (measured 1.3e-10, at the lowest modes; ≤ 3e-13 above
/// 1 kHz), mass-orthonormal within 1e-9 — the accuracy the modal damping and the
/// reported modes rest on.
#[test]
fn the_mass_form_resolves_every_mode_of_the_rig() {
    let cfg = builtin(BuiltinRig::PaperSpur);
    let rig = Rig::with_spacing(&cfg, 640.0).unwrap();
    let kbar = averaged_stiffness_matrix(&cfg, cfg.operating.torque_n_m).unwrap();
    let k = rig.modal_stiffness(&kbar, &isotropic_bearings(1e8));
    let modes = generalized_eigen(&rig.mass, &k).unwrap();
    assert_eq!(modes.rigid_body_count(), 1);
    let (res, at, orth) = residuals(&rig.mass, &k, &modes, 1..modes.eigenvalues.len());
    assert!(res < 1e-9, "mode {at}: departure {res:.2e}");
    assert!(orth < 1e-9, "|ΦᵀMΦ − I| = {orth:.2e}");
}
