//! The integrator's per-step algebra: the register-blocked y += A x
//! (`integrator::gemv_acc`) must give bit for bit what nalgebra's gemv gives (the same
//! products summed in the same order), so the stepping results do not move with it.

use gearsweep::dynamics::integrator::gemv_acc;
use nalgebra::{DMatrix, DVector};

/// Deterministic entries of mixed sign and magnitude (a 64-bit LCG).
fn entries(n: usize, seed: u64) -> Vec<f64> {
    let mut s = seed;
    (0..n)
        .map(|_| {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            let u = (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            u * 10f64.powi(((s >> 3) % 9) as i32 - 4)
        })
        .collect()
}

#[test]
fn blocked_gemv_is_bit_identical_to_nalgebra() {
    // Exact (0 ulp): every row block size (16, 8, 4, 1) and its tails, k from 1 to 2m,
    // including the paper rig's m × 2m prediction and m × 20 closing shapes.
    for (n, k) in [
        (1, 1),
        (3, 5),
        (4, 4),
        (7, 20),
        (16, 3),
        (23, 46),
        (37, 20),
        (90, 180),
        (91, 20),
    ] {
        let a = DMatrix::from_vec(n, k, entries(n * k, 7 + n as u64));
        let x = DVector::from_vec(entries(k, 11 + k as u64));
        let y0 = DVector::from_vec(entries(n, 13));
        let mut want = y0.clone();
        want.gemv(1.0, &a, &x, 1.0);
        let mut got = y0.clone();
        gemv_acc(got.as_mut_slice(), a.as_slice(), x.as_slice());
        for i in 0..n {
            assert_eq!(
                got[i].to_bits(),
                want[i].to_bits(),
                "{n} × {k}, row {i}: {} vs {}",
                got[i],
                want[i]
            );
        }
    }
}

#[test]
#[should_panic(expected = "gemv_acc")]
fn blocked_gemv_rejects_mismatched_shapes() {
    let mut y = vec![0.0; 3];
    gemv_acc(&mut y, &[1.0; 7], &[1.0; 2]);
}
