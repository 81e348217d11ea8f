//! Checks of the shaft layer (issue 3): the Timoshenko element against its exact
//! properties and closed-form beam frequencies, lumped parts, the assembled paper
//! rig, modal damping and the Campbell diagram. Every test names its source and
//! its tolerance; frequency comparisons collect all mismatches and print them.

use gearsweep::config::{builtin, BuiltinRig, GearBodyModel, RigConfig};
use gearsweep::shaft::campbell::campbell;
use gearsweep::shaft::damping::damping_from_modes;
use gearsweep::shaft::modes::{analyse, generalized_eigen, rig_modes, tooth_critical_speeds, MESH_ENERGY_THRESHOLD};
use gearsweep::shaft::{
    isotropic_bearings, uniform_beam_matrices, HollowSection, Material, ModeKind, ModeReport, Rig, ShaftId,
    TimoshenkoElement, UniformBeam,
};
use nalgebra::{DMatrix, SMatrix};
use std::f64::consts::PI;

fn steel() -> Material {
    Material {
        young_modulus: 2.1e11,
        poisson_ratio: 0.3,
        density: 7800.0,
    }
}

/// The paper's pinion shaft section (Table 2): 70/30 mm.
fn pinion_section() -> HollowSection {
    HollowSection {
        outer_diameter: 0.07,
        inner_diameter: 0.03,
    }
}

/// Assembles `n` equal elements of a uniform beam: (M, K), 6(n+1) DOFs.
fn uniform_beam(beam: &UniformBeam, n: usize) -> (DMatrix<f64>, DMatrix<f64>) {
    uniform_beam_matrices(beam, n)
}

fn sub(a: &DMatrix<f64>, idx: &[usize]) -> DMatrix<f64> {
    DMatrix::from_fn(idx.len(), idx.len(), |r, c| a[(idx[r], idx[c])])
}

/// Elastic circular frequencies (rad/s) of the sub-problem on `idx`, rigid-body modes dropped.
fn elastic_omegas(m: &DMatrix<f64>, k: &DMatrix<f64>, idx: &[usize]) -> Vec<f64> {
    let modes = generalized_eigen(&sub(m, idx), &sub(k, idx)).unwrap();
    let w = modes.omega();
    (0..w.len())
        .filter(|&i| !modes.is_rigid_body(i))
        .map(|i| w[i])
        .collect()
}

/// DOF indices of one type (0..6) on all nodes, optionally dropping some node numbers.
fn dofs(nodes: usize, types: &[usize], drop: &[(usize, usize)]) -> Vec<usize> {
    let mut v = Vec::new();
    for n in 0..nodes {
        for &t in types {
            if !drop.contains(&(n, t)) {
                v.push(6 * n + t);
            }
        }
    }
    v
}

/// Collects relative mismatches above `tol` and fails with the list.
fn compare(label: &str, got: &[f64], want: &[f64], tol: f64) {
    let mut bad = Vec::new();
    for (i, (g, w)) in got.iter().zip(want).enumerate() {
        let r = (g - w) / w;
        if r.abs() > tol {
            bad.push(format!("  mode {}: {g:.4} vs {w:.4} ({:+.3}%)", i + 1, 100.0 * r));
        }
    }
    assert!(got.len() >= want.len(), "{label}: only {} modes", got.len());
    assert!(
        bad.is_empty(),
        "{label}: {} mismatches above {}%:\n{}",
        bad.len(),
        100.0 * tol,
        bad.join("\n")
    );
}

// ---------------------------------------------------------------- one element

/// Exact properties of one element (source: the element's definition; tolerance
/// 1e-12 relative, round-off): K symmetric PSD with exactly 6 zero eigenvalues,
/// M symmetric positive definite, rigid translation gives the element mass ρAL,
/// rigid spin the polar inertia ρJL, rigid tilt about the centre the diametral
/// inertia ρAL³/12 + ρIL, and the gyroscopic matrix is skew with tilt–tilt
/// coupling equal to ρJL (H = I_p Ω for a rigid body).
#[test]
fn element_exact_properties() {
    for (len, sec) in [
        (0.2, pinion_section()),
        (
            0.01,
            HollowSection {
                outer_diameter: 0.6155,
                inner_diameter: 0.03,
            },
        ),
    ] {
        let e = TimoshenkoElement::uniform(len, sec, steel());
        let (k, m, g) = (e.stiffness(), e.mass(), e.gyroscopic());
        let kn = k.norm();
        assert!((k - k.transpose()).norm() <= 1e-14 * kn, "K not symmetric");
        assert!((m - m.transpose()).norm() <= 1e-14 * m.norm(), "M not symmetric");
        assert!((g + g.transpose()).norm() <= 1e-14 * g.norm(), "G not skew");
        let ev = k.symmetric_eigenvalues();
        let kmax = ev.max();
        let zero = ev.iter().filter(|&&l| l.abs() <= 1e-10 * kmax).count();
        assert_eq!(zero, 6, "K must have exactly 6 rigid-body modes, eigenvalues {ev:?}");
        assert!(ev.iter().all(|&l| l >= -1e-10 * kmax), "K not PSD");
        assert!(m.symmetric_eigenvalues().min() > 0.0, "M not positive definite");

        let rigid = |f: &dyn Fn(f64) -> [f64; 6]| {
            let mut q = SMatrix::<f64, 12, 1>::zeros();
            for (n, z) in [(0usize, -0.5 * len), (1, 0.5 * len)] {
                for (d, v) in f(z).iter().enumerate() {
                    q[6 * n + d] = *v;
                }
            }
            q
        };
        let tx = rigid(&|_| [1.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        let tz = rigid(&|_| [0.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
        let spin = rigid(&|_| [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
        // rotation about y: θ_y = 1, u_x = z; about x: θ_x = 1, u_y = −z
        let rot_y = rigid(&|z| [z, 0.0, 0.0, 0.0, 1.0, 0.0]);
        let rot_x = rigid(&|z| [0.0, -z, 0.0, 1.0, 0.0, 0.0]);
        let rho = steel().density;
        let mass = rho * sec.area() * len;
        let ip = rho * sec.polar_moment() * len;
        let id = mass * len * len / 12.0 + rho * sec.second_moment() * len;
        let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() <= 1e-12 * b.abs(), "{what}: {a} vs {b}");
        close((tx.transpose() * m * tx)[0], mass, "mass (u_x)");
        close((tz.transpose() * m * tz)[0], mass, "mass (u_z)");
        close((spin.transpose() * m * spin)[0], ip, "polar inertia");
        close((rot_y.transpose() * m * rot_y)[0], id, "diametral inertia (y)");
        close((rot_x.transpose() * m * rot_x)[0], id, "diametral inertia (x)");
        close((rot_x.transpose() * g * rot_y)[0], ip, "gyroscopic tilt coupling");
        for q in [tx, tz, spin, rot_x, rot_y] {
            assert!(
                (k * q).norm() <= 1e-9 * kn * q.norm(),
                "rigid motion strains the element"
            );
        }
    }
}

/// Shear coefficient of a hollow circle, Hutchinson (2001): reduces to his solid
/// circle 6(1+ν)²/(7+12ν+4ν²) and thin tube (1+ν)/(2+ν) (exact, 1e-12 / 1e-8).
/// Cowper (1966) gives lower values (solid 6(1+ν)/(7+6ν), thin 2(1+ν)/(4+3ν)): at
/// ν = 0.3 the gap runs from 4.4% (solid) to 6.5% (thin tube); checked to stay in
/// [0, 7%] over 0 ≤ d/D ≤ 0.95.
#[test]
fn hollow_circle_shear_coefficient() {
    let nu = 0.3;
    let solid = HollowSection {
        outer_diameter: 1.0,
        inner_diameter: 0.0,
    };
    let k_solid = 6.0 * (1.0f64 + nu).powi(2) / (7.0 + 12.0 * nu + 4.0 * nu * nu);
    assert!((solid.shear_coefficient(nu) - k_solid).abs() < 1e-12);
    assert!((solid.shear_coefficient_cowper(nu) - 6.0 * (1.0 + nu) / (7.0 + 6.0 * nu)).abs() < 1e-12);
    let thin = HollowSection {
        outer_diameter: 1.0,
        inner_diameter: 1.0 - 1e-9,
    };
    assert!((thin.shear_coefficient(nu) - (1.0 + nu) / (2.0 + nu)).abs() < 1e-8);
    assert!((thin.shear_coefficient_cowper(nu) - 2.0 * (1.0 + nu) / (4.0 + 3.0 * nu)).abs() < 1e-8);
    for i in 0..20 {
        let s = HollowSection {
            outer_diameter: 1.0,
            inner_diameter: 0.05 * i as f64,
        };
        let (h, c) = (s.shear_coefficient(nu), s.shear_coefficient_cowper(nu));
        assert!(
            (0.0..0.07).contains(&(h / c - 1.0)),
            "d/D = {}: Hutchinson {h}, Cowper {c}",
            s.inner_diameter
        );
    }
}

// ------------------------------------------------- uniform beam, closed forms

fn pinion_beam() -> UniformBeam {
    UniformBeam {
        length: 1.28,
        section: pinion_section(),
        material: steel(),
    }
}

/// A stubby beam (L/D = 5) where shear and rotary inertia matter (Timoshenko ≠ Euler–Bernoulli).
fn stubby_beam() -> UniformBeam {
    UniformBeam {
        length: 0.35,
        section: pinion_section(),
        material: steel(),
    }
}

/// Simply supported in both planes: u_x, u_y fixed at both ends (x–z plane DOFs).
fn ss_plane_x(nodes: usize) -> Vec<usize> {
    dofs(nodes, &[0, 4], &[(0, 0), (nodes - 1, 0)])
}

/// Same for the y–z plane (checks the θ_x sign convention).
fn ss_plane_y(nodes: usize) -> Vec<usize> {
    dofs(nodes, &[1, 3], &[(0, 1), (nodes - 1, 1)])
}

/// Simply supported uniform hollow beam, first four bending modes in both planes vs
/// the exact Timoshenko frequency equation (Han, Benaroya & Wei 1999, §5):
/// within 0.5% with 40 elements, for L/D = 18 (the paper's pinion shaft) and L/D = 5.
#[test]
fn simply_supported_bending_vs_timoshenko() {
    for beam in [pinion_beam(), stubby_beam()] {
        let n = 40;
        let (m, k) = uniform_beam(&beam, n);
        let want: Vec<f64> = (1..=4).map(|i| beam.timoshenko_simply_supported(i)).collect();
        compare("SS x–z", &elastic_omegas(&m, &k, &ss_plane_x(n + 1))[..4], &want, 0.005);
        compare("SS y–z", &elastic_omegas(&m, &k, &ss_plane_y(n + 1))[..4], &want, 0.005);
    }
    // Sanity of the reference: shear and rotary inertia lower mode n below
    // Euler–Bernoulli by ≈ (k r_g)²(1 + E/κG)/2, k = nπ/L, r_g² = (D² + d²)/16: for
    // the stubby beam's mode 4 that is > 10%, for the pinion shaft's mode 1 < 1%.
    let (s, p) = (stubby_beam(), pinion_beam());
    assert!(s.timoshenko_simply_supported(4) < 0.9 * s.euler_bernoulli_simply_supported(4));
    assert!(p.timoshenko_simply_supported(1) > 0.99 * p.euler_bernoulli_simply_supported(1));
}

/// Free-free uniform hollow beam, first four bending modes vs the exact Timoshenko
/// free-free frequency equation (Han, Benaroya & Wei 1999): within 0.5% with 40
/// elements, both L/D = 18 and L/D = 5; exactly 2 rigid-body modes per plane.
#[test]
fn free_free_bending_vs_timoshenko() {
    for beam in [pinion_beam(), stubby_beam()] {
        let n = 40;
        let (m, k) = uniform_beam(&beam, n);
        let idx = dofs(n + 1, &[0, 4], &[]);
        let modes = generalized_eigen(&sub(&m, &idx), &sub(&k, &idx)).unwrap();
        assert_eq!(modes.rigid_body_count(), 2);
        let want = beam.timoshenko_free_free(4);
        assert_eq!(want.len(), 4);
        compare("FF x–z", &elastic_omegas(&m, &k, &idx)[..4], &want, 0.005);
        compare(
            "FF y–z",
            &elastic_omegas(&m, &k, &dofs(n + 1, &[1, 3], &[]))[..4],
            &want,
            0.005,
        );
    }
}

/// A slender beam (L/D = 100) approaches Euler–Bernoulli: free-free (cos βL cosh βL = 1)
/// and simply supported (βL = nπ), Blevins (1979) table 8-1, first four modes within
/// 0.5% with 40 elements; the closed-form Timoshenko values lie below EB and within
/// 0.5% of it (expected gap ≈ (βr_g)²(1 + E/κG)/2 = 0.28% for mode 4).
#[test]
fn slender_beam_approaches_euler_bernoulli() {
    let beam = UniformBeam {
        length: 7.0,
        section: pinion_section(),
        material: steel(),
    };
    let n = 40;
    let (m, k) = uniform_beam(&beam, n);
    let eb_ff: Vec<f64> = (1..=4).map(|i| beam.euler_bernoulli_free_free(i)).collect();
    let eb_ss: Vec<f64> = (1..=4).map(|i| beam.euler_bernoulli_simply_supported(i)).collect();
    compare(
        "FF vs EB",
        &elastic_omegas(&m, &k, &dofs(n + 1, &[0, 4], &[]))[..4],
        &eb_ff,
        0.005,
    );
    compare(
        "SS vs EB",
        &elastic_omegas(&m, &k, &ss_plane_x(n + 1))[..4],
        &eb_ss,
        0.005,
    );
    let t_ff = beam.timoshenko_free_free(4);
    compare("Timoshenko FF closed form vs EB", &t_ff, &eb_ff, 0.005);
    assert!(
        t_ff.iter().zip(&eb_ff).all(|(t, e)| t < e),
        "Timoshenko must lie below EB"
    );
}

/// Axial and torsional free-free modes vs ω_n = nπ/L·√(E/ρ) and nπ/L·√(G/ρ)
/// (Blevins 1979, table 8-16): first four within 0.2% with 80 linear elements
/// (consistent-mass bar error ≈ (nπ/N)²/24 = 0.1% for n = 4).
#[test]
fn axial_and_torsional_free_free() {
    let beam = pinion_beam();
    let n = 80;
    let (m, k) = uniform_beam(&beam, n);
    let ax: Vec<f64> = (1..=4).map(|i| beam.axial_free_free(i)).collect();
    let to: Vec<f64> = (1..=4).map(|i| beam.torsional_free_free(i)).collect();
    compare(
        "axial",
        &elastic_omegas(&m, &k, &dofs(n + 1, &[2], &[]))[..4],
        &ax,
        0.002,
    );
    compare(
        "torsion",
        &elastic_omegas(&m, &k, &dofs(n + 1, &[5], &[]))[..4],
        &to,
        0.002,
    );
}

/// Convergence with the element count (free-free bending, L/D = 18, vs the exact
/// Timoshenko values): the error of each of the first four modes falls at every
/// doubling of 4 → 8 → 16 → 32 elements, by at least 3.5× per doubling in the
/// asymptotic range, and is below 0.2% at 32. The rate is O(h²), not the O(h⁴) of
/// Euler–Bernoulli Hermite elements: the element's interpolation is the exact static
/// one, with constant shear strain along the element, so the shear strain of a
/// vibrating beam is approximated to O(h) and the eigenvalues to O(h²).
#[test]
fn convergence_with_element_count() {
    let beam = pinion_beam();
    let want = beam.timoshenko_free_free(4);
    let mut errs: Vec<Vec<f64>> = Vec::new();
    for n in [4, 8, 16, 32] {
        let (m, k) = uniform_beam(&beam, n);
        let w = elastic_omegas(&m, &k, &dofs(n + 1, &[0, 4], &[]));
        errs.push((0..4).map(|i| (w[i] - want[i]).abs() / want[i]).collect());
        println!(
            "{n:>3} elements: errors {:?}",
            errs.last()
                .unwrap()
                .iter()
                .map(|e| format!("{:.2e}", e))
                .collect::<Vec<_>>()
        );
    }
    for mode in 0..4 {
        for j in 1..errs.len() {
            assert!(
                errs[j][mode] < errs[j - 1][mode],
                "mode {} error did not fall",
                mode + 1
            );
        }
        assert!(
            errs[2][mode] / errs[3][mode] > 3.5,
            "mode {} 16→32 ratio {}",
            mode + 1,
            errs[2][mode] / errs[3][mode]
        );
        assert!(
            errs[3][mode] < 2e-3,
            "mode {} error {} at 32 elements",
            mode + 1,
            errs[3][mode]
        );
    }
}

// ------------------------------------------------------------ the paper's rig

/// Test-only stand-in for the averaged mesh matrix K̄_M: a constant-stiffness spur
/// mesh of k = 6e8 N/m (ISO 6336 c_γα ≈ 15 N/(mm·µm) × 40 mm) along the line of action
/// n = (sin α_wt, cos α_wt, 0) at the pitch point, split into two springs k/2 at
/// z = ±b/(2√3) (the two-point Gauss rule of a uniform load, which gives the uniform
/// distribution's tilting stiffness). V = [n, r₁×n, −n, −(r₂×n)].
fn constant_mesh(cfg: &RigConfig, k: f64) -> SMatrix<f64, 12, 12> {
    let geo = gearsweep::gear::GearPairGeometry::from_config(&cfg.gears).unwrap();
    let a = geo.operating_pressure_angle;
    let n = nalgebra::Vector3::new(a.sin(), a.cos(), 0.0);
    let rw1 = geo.centre_distance * geo.pinion.teeth as f64 / (geo.pinion.teeth + geo.gear.teeth) as f64;
    let b = geo.common_face_width;
    let mut out = SMatrix::<f64, 12, 12>::zeros();
    for z in [-b / (2.0 * 3f64.sqrt()), b / (2.0 * 3f64.sqrt())] {
        let r1 = nalgebra::Vector3::new(rw1, 0.0, z);
        let r2 = nalgebra::Vector3::new(rw1 - geo.centre_distance, 0.0, z);
        let (c1, c2) = (r1.cross(&n), r2.cross(&n));
        let v = SMatrix::<f64, 12, 1>::from_column_slice(&[
            n.x, n.y, n.z, c1.x, c1.y, c1.z, -n.x, -n.y, -n.z, -c2.x, -c2.y, -c2.z,
        ]);
        out += v * v.transpose() * (0.5 * k);
    }
    out
}

const TEST_MESH_K: f64 = 6e8;
const TEST_BEARING_K: f64 = 1e8;

fn paper(spacing_mm: f64) -> (RigConfig, Rig) {
    let cfg = builtin(BuiltinRig::PaperSpur);
    let rig = Rig::with_spacing(&cfg, spacing_mm).unwrap();
    (cfg, rig)
}

fn modes_of(cfg: &RigConfig, rig: &Rig) -> (Vec<ModeReport>, usize) {
    rig_modes(
        rig,
        &constant_mesh(cfg, TEST_MESH_K),
        &isotropic_bearings(TEST_BEARING_K),
    )
    .unwrap()
}

/// Mass bookkeeping of the assembled rig (exact up to round-off, 1e-10): each
/// shaft line's u_x rigid translation carries ρ·A·L of the shaft plus the gear body
/// (root-diameter stiffness, reference-diameter mass over the face width).
#[test]
fn rig_mass_bookkeeping() {
    let (cfg, rig) = paper(640.0);
    let geo = gearsweep::gear::GearPairGeometry::from_config(&cfg.gears).unwrap();
    let rho = cfg.material.density_kg_m3;
    for (id, sc, g) in [
        (ShaftId::Pinion, &cfg.shafts.pinion, &geo.pinion),
        (ShaftId::Gear, &cfg.shafts.gear, &geo.gear),
    ] {
        let (d, di) = (
            sc.outer_diameter_mm.unwrap() * 1e-3,
            sc.inner_diameter_mm.unwrap() * 1e-3,
        );
        let shaft = rho * PI / 4.0 * (d * d - di * di) * sc.length_mm * 1e-3;
        let body = rho * PI / 4.0 * (g.reference_diameter.powi(2) - d * d) * g.face_width;
        let got = rig.shaft_mass(id);
        assert!(
            (got - shaft - body).abs() < 1e-10 * got,
            "{id:?}: {got} vs {}",
            shaft + body
        );
    }
    // Weight: the y-forces sum to −(m_pinion + m_gear)·g, no x or axial load.
    let w = rig.weight_forces(9.81);
    let total = rig.shaft_mass(ShaftId::Pinion) + rig.shaft_mass(ShaftId::Gear);
    let sum = |d: usize| -> f64 { (0..rig.dof_count() - 2).filter(|i| i % 6 == d).map(|i| w[i]).sum() };
    assert!((sum(1) + 9.81 * total).abs() < 1e-9 * total);
    assert!(sum(0).abs() < 1e-12 && sum(2).abs() < 1e-12);
    // The rigid-disk gear body carries the same mass.
    let mut c2 = cfg.clone();
    c2.shafts.gear_body = GearBodyModel::RigidDisk;
    let r2 = Rig::from_config(&c2).unwrap();
    for id in ShaftId::BOTH {
        assert!((r2.shaft_mass(id) - rig.shaft_mass(id)).abs() < 1e-9 * rig.shaft_mass(id));
    }
}

/// DOF numbering contract shared with the mesh and bearing layers.
#[test]
fn dof_numbering_contract() {
    let (_, rig) = paper(640.0);
    let p = rig.shaft(ShaftId::Pinion);
    let g = rig.shaft(ShaftId::Gear);
    assert_eq!(p.first_dof, 0);
    assert_eq!(g.first_dof, p.dof_count());
    assert_eq!(rig.dof_count(), p.dof_count() + g.dof_count() + 2);
    assert_eq!(p.node_z[p.gear_node], 0.0);
    assert_eq!(g.node_z[g.gear_node], 0.0);
    let md = rig.mesh_dofs();
    assert_eq!(md[..6], rig.gear_node_dofs(ShaftId::Pinion));
    assert_eq!(md[6..], rig.gear_node_dofs(ShaftId::Gear));
    let b = rig.bearing_node_dofs();
    for (i, (sh, z)) in [(p, -0.64), (p, 0.64), (g, -0.64), (g, 0.64)].iter().enumerate() {
        assert_eq!(b[i], sh.node_dofs(sh.node_at(*z)));
        assert!((sh.node_z[sh.node_at(*z)] - z).abs() < 1e-12);
    }
    // Both couplings sit at their shaft's z = −E_p end (docs/paper-rig.md: the gear shaft's
    // extra 135 mm is its free, slip-ring end).
    assert!((g.node_z[g.coupling_node] + 0.64).abs() < 1e-12);
    assert!((g.node_z.last().unwrap() - 0.775).abs() < 1e-12);
    assert_eq!(rig.machine_dof(ShaftId::Pinion), rig.dof_count() - 2);
    assert_eq!(rig.machine_dof(ShaftId::Gear), rig.dof_count() - 1);
    assert!((g.spin_ratio + 26.0 / 157.0).abs() < 1e-15);
    // The paper's coarse mesh: 5 elements per shaft.
    let mut cfg = builtin(BuiltinRig::PaperSpur);
    cfg.shafts.elements_per_shaft = Some(5);
    let r5 = Rig::from_config(&cfg).unwrap();
    assert_eq!(r5.shaft(ShaftId::Pinion).elements.len(), 5);
    assert_eq!(r5.shaft(ShaftId::Gear).elements.len(), 5);
    // At 320 mm a gear body of shaft elements needs 6 spans; with rigid-disk gear
    // bodies (no face-end nodes) the paper's 5 elements fit at both spacings.
    let err = Rig::with_spacing(&cfg, 320.0).unwrap_err().to_string();
    assert!(err.contains("at least 6"), "{err}");
    let mut disk = cfg.clone();
    disk.shafts.gear_body = GearBodyModel::RigidDisk;
    for spacing in [640.0, 320.0] {
        let r = Rig::with_spacing(&disk, spacing).unwrap();
        assert_eq!(r.shaft(ShaftId::Pinion).elements.len(), 5);
        assert_eq!(r.shaft(ShaftId::Gear).elements.len(), 5);
    }
    cfg.shafts.elements_per_shaft = Some(3);
    let err = Rig::from_config(&cfg).unwrap_err().to_string();
    assert!(err.contains("shafts.elements_per_shaft"), "{err}");
}

/// The rig with linear bearings has exactly one rigid-body mode (the free rotation
/// of the drive line through the mesh), and the default mesh is converged: with the
/// averaged thin-slice K̄_M and 1e8 N/m bearings, the first 15 elastic frequencies
/// and every tooth critical speed below 1000 rad/s of a 2× finer mesh are matched
/// within 0.5% (the convergence target), at both spacings.
#[test]
fn rig_modes_converged_and_one_rigid_body_mode() {
    let cfg = builtin(BuiltinRig::PaperSpur);
    assert_eq!(cfg.shafts.elements_per_span, 12);
    let kbar = gearsweep::gear::mesh::averaged_stiffness_matrix(&cfg, cfg.operating.torque_n_m).unwrap();
    let bearings = isotropic_bearings(TEST_BEARING_K);
    for spacing in [640.0, 320.0] {
        let rig = Rig::with_spacing(&cfg, spacing).unwrap();
        let (a, rigid) = rig_modes(&rig, &kbar, &bearings).unwrap();
        assert_eq!(rigid, 1, "spacing {spacing}");
        let mut fine = cfg.clone();
        fine.shafts.elements_per_span *= 2;
        let (b, _) = rig_modes(&Rig::with_spacing(&fine, spacing).unwrap(), &kbar, &bearings).unwrap();
        let fa: Vec<f64> = a.iter().take(15).map(|r| r.frequency_hz).collect();
        let fb: Vec<f64> = b.iter().take(15).map(|r| r.frequency_hz).collect();
        compare(&format!("rig {spacing} mm, default vs 2× mesh"), &fa, &fb, 0.005);
        let crit = |r: &[ModeReport]| -> Vec<f64> {
            tooth_critical_speeds(r, 26, MESH_ENERGY_THRESHOLD)
                .into_iter()
                .filter(|w| *w < 1000.0)
                .collect()
        };
        let (ca, cb) = (crit(&a), crit(&b));
        assert!(!cb.is_empty());
        let nearest: Vec<f64> = cb
            .iter()
            .map(|w| {
                *ca.iter()
                    .min_by(|x, y| (*x - w).abs().total_cmp(&(*y - w).abs()))
                    .unwrap()
            })
            .collect();
        compare(
            &format!("tooth critical speeds {spacing} mm, default vs 2× mesh"),
            &nearest,
            &cb,
            0.005,
        );
    }
}

fn print_modes(label: &str, r: &[ModeReport]) {
    println!("{label}");
    for (i, m) in r.iter().take(15).enumerate() {
        println!(
            "{:>3} {:>9.2} Hz {:>10?} mesh {:.3} pinion {:.2} gear {:.2}",
            i + 1,
            m.frequency_hz,
            m.kind,
            m.mesh_energy_share,
            m.shaft_energy_share.pinion,
            m.shaft_energy_share.gear
        );
    }
}

/// Bearing spacing 640 → 320 mm: the low shaft-bending modes rise (issue 3; a
/// shorter span between bearings is stiffer). Asserted on the first two modes of
/// kind "bending" (strictly, by more than 5%). The mesh-energy modes and tooth
/// critical speeds are printed for the report (test-only constant mesh spring).
#[test]
fn spacing_raises_low_bending_modes() {
    let (cfg, r640) = paper(640.0);
    let (_, r320) = paper(320.0);
    let (a, _) = modes_of(&cfg, &r640);
    let (b, _) = modes_of(&cfg, &r320);
    print_modes("640 mm", &a);
    print_modes("320 mm", &b);
    let bend = |r: &[ModeReport]| -> Vec<f64> {
        r.iter()
            .filter(|m| m.kind == ModeKind::Bending)
            .map(|m| m.frequency_hz)
            .take(2)
            .collect()
    };
    let (ba, bb) = (bend(&a), bend(&b));
    assert_eq!(ba.len(), 2);
    for i in 0..2 {
        assert!(
            bb[i] > 1.05 * ba[i],
            "bending mode {}: {} Hz at 640 mm, {} Hz at 320 mm",
            i + 1,
            ba[i],
            bb[i]
        );
    }
    println!(
        "tooth critical speeds 640: {:?}",
        tooth_critical_speeds(&a, 26, MESH_ENERGY_THRESHOLD)
    );
    println!(
        "tooth critical speeds 320: {:?}",
        tooth_critical_speeds(&b, 26, MESH_ENERGY_THRESHOLD)
    );
}

/// Energy shares are partitions (sum to 1 within 1e-9) and the mesh share lies in
/// [0, 1]; a rig without mesh coupling has zero mesh share and decoupled shafts.
#[test]
fn energy_shares_are_partitions() {
    let (cfg, rig) = paper(640.0);
    let (r, _) = modes_of(&cfg, &rig);
    for m in &r {
        let d = m.dof_energy_share;
        assert!((d.bending + d.torsional + d.axial - 1.0).abs() < 1e-9);
        assert!((m.shaft_energy_share.pinion + m.shaft_energy_share.gear - 1.0).abs() < 1e-9);
        assert!((-1e-9..=1.0 + 1e-9).contains(&m.mesh_energy_share));
    }
    let zero = SMatrix::<f64, 12, 12>::zeros();
    let k = rig.modal_stiffness(&zero, &isotropic_bearings(TEST_BEARING_K));
    let modes = generalized_eigen(&rig.mass, &k).unwrap();
    // Without the mesh both drive lines rotate freely: two rigid-body modes.
    assert_eq!(modes.rigid_body_count(), 2);
    for m in analyse(&rig, &modes, &k, &rig.mesh_stiffness_global(&zero)) {
        assert_eq!(m.mesh_energy_share, 0.0);
        let s = m.shaft_energy_share;
        assert!(s.pinion.min(s.gear) < 1e-6, "uncoupled shafts share a mode: {s:?}");
    }
}

/// Modal damping C = M Φ diag(2ζω) Φᵀ M: Φᵀ C Φ = diag(2ζω) on elastic modes and 0
/// on rigid-body ones (relative 1e-8 of the largest 2ζω), C symmetric.
#[test]
fn modal_damping_is_diagonal_in_modes() {
    let (cfg, rig) = paper(640.0);
    let kbar = constant_mesh(&cfg, TEST_MESH_K);
    let k = rig.subsystem_stiffness(&kbar);
    let modes = generalized_eigen(&rig.mass, &k).unwrap();
    let zeta = 0.04;
    let c = damping_from_modes(&rig.mass, &modes, zeta);
    let direct = rig.damping_matrix(&kbar, zeta).unwrap();
    assert!((&c - &direct).norm() <= 1e-9 * c.norm());
    assert!((&c - c.transpose()).norm() <= 1e-12 * c.norm());
    let w = modes.omega();
    let scale = 2.0 * zeta * w.iter().copied().fold(0.0, f64::max);
    let modal = modes.shapes.transpose() * &c * &modes.shapes;
    let n = w.len();
    let mut worst: f64 = 0.0;
    for i in 0..n {
        for j in 0..n {
            let want = if i == j && !modes.is_rigid_body(i) {
                2.0 * zeta * w[i]
            } else {
                0.0
            };
            worst = worst.max((modal[(i, j)] - want).abs() / scale);
        }
    }
    assert!(worst < 1e-8, "worst modal mismatch {worst}");
    // Without the journal bearings the subsystem has more rigid-body modes (torsion
    // plus the lateral rocking of the shafts about their couplings).
    assert!(modes.rigid_body_count() >= 2, "{}", modes.rigid_body_count());
}

/// Campbell diagram: at Ω = 0 the reduced-basis frequencies equal the undamped modes
/// (relative 1e-8); with speed, a gear-dominated pair of tilting modes splits into
/// backward and forward whirl (the gear's I_p Ω term), and the rig's G is skew.
#[test]
fn campbell_rest_and_gyroscopic_split() {
    let (cfg, rig) = paper(640.0);
    let g = &rig.gyroscopic;
    assert!((g + g.transpose()).norm() <= 1e-12 * g.norm());
    let kbar = constant_mesh(&cfg, TEST_MESH_K);
    let k = rig.modal_stiffness(&kbar, &isotropic_bearings(TEST_BEARING_K));
    let modes = generalized_eigen(&rig.mass, &k).unwrap();
    let cb = campbell(&rig, &modes, &[0.0, 700.0], 20, 60);
    let w = modes.omega();
    let elastic: Vec<f64> = (0..w.len())
        .filter(|&i| !modes.is_rigid_body(i))
        .map(|i| w[i] / (2.0 * PI))
        .collect();
    compare("Campbell at rest", &cb.frequencies_hz[0], &elastic[..20], 1e-8);
    let shift: f64 = cb.frequencies_hz[0]
        .iter()
        .zip(&cb.frequencies_hz[1])
        .map(|(a, b)| ((b - a) / a).abs())
        .fold(0.0, f64::max);
    assert!(shift > 1e-3, "no gyroscopic effect at 700 rad/s (max shift {shift})");
}

// ------------------------------------------- with the real averaged mesh K̄_M

/// Both paper configs at both spacings with the gear layer's averaged thin-slice
/// mesh matrix at 1540 N·m and 1e8 N/m bearings: one rigid-body mode, the low
/// bending modes rise 640 → 320 mm (> 5%), and at least one mesh-energy mode gives a
/// tooth critical speed inside the paper's 50–700 rad/s. Printed for the report.
#[test]
fn paper_rigs_with_averaged_mesh() {
    for rig_kind in [BuiltinRig::PaperSpur, BuiltinRig::PaperHelical] {
        let cfg = builtin(rig_kind);
        let kbar = gearsweep::gear::mesh::averaged_stiffness_matrix(&cfg, cfg.operating.torque_n_m).unwrap();
        assert!((kbar - kbar.transpose()).norm() <= 1e-9 * kbar.norm());
        let mut bend = Vec::new();
        for spacing in [640.0, 320.0] {
            let rig = Rig::with_spacing(&cfg, spacing).unwrap();
            let (r, rigid) = rig_modes(&rig, &kbar, &isotropic_bearings(TEST_BEARING_K)).unwrap();
            assert_eq!(rigid, 1);
            print_modes(&format!("{} {spacing} mm (averaged K̄_M)", cfg.name), &r);
            let crit = tooth_critical_speeds(&r, cfg.gears.pinion.teeth, MESH_ENERGY_THRESHOLD);
            println!("tooth critical speeds: {crit:?}");
            assert!(crit.iter().any(|w| (50.0..=700.0).contains(w)), "{crit:?}");
            bend.push(
                r.iter()
                    .filter(|m| m.kind == ModeKind::Bending)
                    .map(|m| m.frequency_hz)
                    .take(2)
                    .collect::<Vec<_>>(),
            );
        }
        for i in 0..2 {
            assert!(
                bend[1][i] > 1.05 * bend[0][i],
                "{}: bending {} {:?}",
                cfg.name,
                i + 1,
                bend
            );
        }
    }
}

/// The CLI contract of issue 3: `gearsweep modes --json` keys and ascending
/// frequencies, the bare-shaft form within 0.5% of the closed forms at 40 elements,
/// and the Campbell files written.
#[test]
fn cli_modes_contract() {
    let exe = env!("CARGO_BIN_EXE_gearsweep");
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("campbell-test");
    let out = std::process::Command::new(exe)
        .args(["modes", "--spacing-mm", "320", "--count", "15", "--json", "--campbell"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let f: Vec<f64> = v["frequencies_hz"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(f.len(), 15);
    assert!(f.windows(2).all(|w| w[0] <= w[1]));
    let m = &v["modes"][0];
    for key in ["frequency_hz", "kind", "mesh_energy_share", "shaft_energy_share"] {
        assert!(!m[key].is_null(), "missing modes[].{key}");
    }
    assert!(m["shaft_energy_share"]["pinion"].is_f64() && m["shaft_energy_share"]["gear"].is_f64());
    assert!(v["tooth_critical_speeds_rad_s"].is_array());
    for ext in ["csv", "svg", "png"] {
        let p = dir.join(format!("campbell-paper-spur-320mm.{ext}"));
        assert!(
            std::fs::metadata(&p).map(|m| m.len() > 100).unwrap_or(false),
            "{} missing",
            p.display()
        );
    }
    for shaft in ["pinion", "gear"] {
        let out = std::process::Command::new(exe)
            .args(["modes", "--shaft", shaft, "--free-free", "--elements", "40", "--json"])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(v["rigid_body_modes"], 6);
        for group in ["bending", "axial", "torsional"] {
            let list = v[group].as_array().unwrap();
            assert_eq!(list.len(), 4, "{shaft} {group}");
            for c in list {
                assert!(c["error_percent"].as_f64().unwrap().abs() < 0.5, "{shaft} {group}: {c}");
            }
        }
    }
}
