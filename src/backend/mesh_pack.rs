//! SI ⇄ f32 packing of the mesh-contact kernel ([`crate::kernels::mesh_contact`]):
//! slices in N/µm and µm, the state in µm and µrad at its quantised reference, and
//! the SI K_M and F_M of a kernel output.

use crate::batch::{MeshAnswer, MeshQuery};
use crate::gear::{Mat12, Vec12};
use crate::kernels::mesh_contact::{upper_index, MeshCase, MeshOut, MeshSlice, UPPER};

/// Grid of the state at which the kernel evaluates a case: 1 nm for translations,
/// 10 nrad for rotations (1 nm at a 0.1 m lever arm). See [`pack`].
pub const STATE_QUANTUM: [f64; 2] = [1e-9, 1e-8];

/// The state X̄ at which a case is evaluated: X rounded to [`STATE_QUANTUM`].
pub fn reference_state(x: &Vec12) -> Vec12 {
    Vec12::from_fn(|i, _| {
        let q = STATE_QUANTUM[usize::from(i % 6 >= 3)];
        (x[i] / q).round() * q
    })
}

/// Packs the cases of a backend call: slices in N/µm and µm, X in µm and µrad, and
/// returns in `refs` the reference state X̄ of each case (see [`answer`]).
///
/// Two things keep f32 from spoiling the Newton iteration of the dynamics:
/// - the kernel evaluates the case at X̄ = X rounded to [`STATE_QUANTUM`], so that
///   the last Newton corrections (< 1 nm) leave its inputs, hence its f32 round-off,
///   unchanged, and the caller sees an exactly linear contact model around X̄;
/// - the rotations of the two gear bodies about their axes (DOFs 5 and 11: shaft
///   wind-up and rigid rotation, 0.1 rad and more, i.e. V·X terms of ~10 mm that
///   cancel to a compression of ~10 µm) are folded into the gap in f64,
///   g' = g − V₅θ̄₁ − V₁₁θ̄₂, and sent as 0: the kernel sees only the small DOFs and
///   δ keeps ~6 digits instead of ~3. Two multiply-adds per slice on the host.
pub fn pack(queries: &[MeshQuery<'_>], cases: &mut Vec<MeshCase>, slices: &mut Vec<MeshSlice>, refs: &mut Vec<Vec12>) {
    cases.clear();
    slices.clear();
    refs.clear();
    for q in queries {
        let first = slices.len() as u32;
        let xr = reference_state(&q.x);
        let (t1, t2) = (xr[5], xr[11]);
        for s in q.slices {
            let v: [f32; 12] = std::array::from_fn(|k| s.v[k] as f32);
            slices.push(MeshSlice {
                v,
                stiffness: (s.stiffness * 1e-6) as f32,
                gap: ((s.gap - s.v[5] * t1 - s.v[11] * t2) * 1e6) as f32,
                reserved: [0.0; 2],
            });
        }
        let x: [f32; 12] = std::array::from_fn(|k| if k == 5 || k == 11 { 0.0 } else { (xr[k] * 1e6) as f32 });
        cases.push(MeshCase {
            first,
            count: q.slices.len() as u32,
            reserved: [0; 2],
            x,
        });
        refs.push(xr);
    }
}

/// The SI answer of one case evaluated at its reference state `xr` ([`pack`]):
/// K_M (N/m, N, N·m/rad), F_M = K_M X̄ − Σ k δ(X̄) V (N, N·m), compressed slices. F_M
/// is returned in this form so that the caller's F_M − K_M X (in f64, same K_M) is
/// −Σ k δ(X̄) V − K_M (X − X̄): the kernel's net contact force to f32 precision,
/// continued linearly (exactly, on the same contact set) over |X − X̄| ≤ ½ quantum,
/// free of the cancellation of the two large terms K_M X and Σ k g V.
pub fn answer(o: &MeshOut, xr: &Vec12) -> MeshAnswer {
    let mut k = Mat12::zeros();
    for t in 0..UPPER {
        let (r, c) = upper_index(t);
        let v = o.k[t] as f64 * 1e6;
        k[(r, c)] = v;
        k[(c, r)] = v;
    }
    let fnet = Vec12::from_fn(|i, _| o.fnet[i] as f64);
    MeshAnswer {
        force: k * xr - fnet,
        stiffness: k,
        active: o.n_active as usize,
    }
}
