//! Physics checks of the journal-bearing model (issue 4).
//!
//! Contract pinned here: the Rhode–Li Galerkin solver reproduces Ocvirk's short
//! bearing, an independent full 2-D finite-difference Reynolds solution with
//! Reynolds/Christopherson cavitation (written below, itself checked against the
//! Raimondi–Boyd table), the long-bearing trend, the short-bearing squeeze film; its
//! two field solvers give the same LCP solution; equilibrium, thermal loop and errors
//! behave physically. Each test states its source and tolerance; comparison tests
//! collect every mismatch and print the worst before failing.

use gearsweep::bearing::*;
use gearsweep::config::{builtin, BuiltinRig};
use std::f64::consts::PI;

const MU: f64 = 0.01; // Pa·s, arbitrary: the non-dimensional checks do not depend on it
const OMEGA: f64 = 100.0; // rad/s

/// Ocvirk short bearing (half-Sommerfeld): W/(μωRL³/(4c²)) and attitude angle (deg).
/// Source: Ocvirk (1952), NACA TN 2808; Hamrock, Fundamentals of Fluid Film Lubrication, eq. 15.
fn ocvirk(eps: f64) -> (f64, f64) {
    let s = 1.0 - eps * eps;
    (
        eps * (PI * PI * s + 16.0 * eps * eps).sqrt() / (s * s),
        (PI * s.sqrt()).atan2(4.0 * eps).to_degrees(),
    )
}

/// Independent full 2-D finite-difference Reynolds solver (reference): journal at
/// (ε c, 0), feeding line at ambient pressure at the maximum film (θ = π), ambient at
/// z = ±L/2, symmetry at z = 0, Reynolds cavitation by Christopherson's projection in
/// point SOR. Non-dimensional (θ, ζ = z/R) with P = p c²/(6μR²):
/// ∂θ(H³∂θP) + ∂ζ(H³∂ζP) = ω ∂θH. Returns the force on the journal (N).
#[expect(
    clippy::too_many_arguments,
    reason = "a reference solver takes its case flat, like the closed forms"
)]
fn reference_2d(r: f64, l: f64, c: f64, eps: f64, omega: f64, mu: f64, nt: usize, nz: usize) -> [f64; 2] {
    let dt = 2.0 * PI / nt as f64;
    let dz = l / (2.0 * r) / nz as f64;
    let th = |j: f64| PI + j * dt;
    let h: Vec<f64> = (0..nt).map(|j| 1.0 - eps * th(j as f64).cos()).collect();
    let hm: Vec<f64> = (0..nt).map(|j| 1.0 - eps * th(j as f64 + 0.5).cos()).collect();
    let mut p = vec![0.0; nt * (nz + 1)];
    let idx = |j: usize, k: usize| j * (nz + 1) + k;
    let w = 1.95;
    for _sweep in 0..2_000_000 {
        let (mut dmax, mut pmax) = (0.0f64, 0.0f64);
        for j in 1..nt {
            let a = hm[j].powi(3) / (dt * dt);
            let b = hm[j - 1].powi(3) / (dt * dt);
            let cc = h[j].powi(3) / (dz * dz);
            let f = omega * (hm[j] - hm[j - 1]) / dt;
            let jp = if j + 1 == nt { 0 } else { j + 1 };
            for k in 0..nz {
                let up = p[idx(j, k + 1)];
                let dn = if k == 0 { p[idx(j, 1)] } else { p[idx(j, k - 1)] };
                let gs = (a * p[idx(jp, k)] + b * p[idx(j - 1, k)] + cc * (up + dn) - f) / (a + b + 2.0 * cc);
                let old = p[idx(j, k)];
                let new = (old + w * (gs - old)).max(0.0);
                dmax = dmax.max((new - old).abs());
                pmax = pmax.max(new);
                p[idx(j, k)] = new;
            }
        }
        if dmax < 1e-12 * pmax {
            break;
        }
    }
    let (mut fx, mut fy) = (0.0, 0.0);
    for j in 0..nt {
        for k in 0..=nz {
            let wk = if k == 0 || k == nz { 0.5 } else { 1.0 };
            fx += p[idx(j, k)] * th(j as f64).cos() * wk;
            fy += p[idx(j, k)] * th(j as f64).sin() * wk;
        }
    }
    let s = -2.0 * (6.0 * mu * r * r / (c * c)) * r * r * dt * dz;
    [s * fx, s * fy]
}

/// Long (infinite) bearing with Reynolds conditions, 1-D PSOR of (H³P')' = ωH' with
/// P = 0 at the maximum film: load per unit length (N/m) for the journal at (εc, 0).
fn long_bearing_load_per_length(r: f64, c: f64, eps: f64, omega: f64, mu: f64, nt: usize) -> f64 {
    let dt = 2.0 * PI / nt as f64;
    let th = |j: f64| PI + j * dt;
    let hm: Vec<f64> = (0..nt).map(|j| 1.0 - eps * th(j as f64 + 0.5).cos()).collect();
    let mut p = vec![0.0; nt];
    for _ in 0..10_000_000 {
        let (mut dmax, mut pmax) = (0.0f64, 0.0f64);
        for j in 1..nt {
            let a = hm[j].powi(3);
            let b = hm[j - 1].powi(3);
            let jp = if j + 1 == nt { 0 } else { j + 1 };
            let gs = (a * p[jp] + b * p[j - 1] - omega * (hm[j] - hm[j - 1]) * dt) / (a + b);
            let new = (p[j] + 1.97 * (gs - p[j])).max(0.0);
            dmax = dmax.max((new - p[j]).abs());
            pmax = pmax.max(new);
            p[j] = new;
        }
        if dmax < 1e-13 * pmax {
            break;
        }
    }
    let (mut fx, mut fy) = (0.0, 0.0);
    for (j, pj) in p.iter().enumerate() {
        fx += pj * th(j as f64).cos();
        fy += pj * th(j as f64).sin();
    }
    (6.0 * mu * r * r / (c * c)) * r * dt * fx.hypot(fy)
}

/// A bearing D = 0.1 m, given L/D, c = 100 µm, fed at ambient by a line at θ = π
/// (the maximum film for a journal displaced along +x), as in Raimondi–Boyd.
fn rb_solver(ld: f64, nodes: usize) -> ReynoldsSolver {
    let b = Bearing::new("test", 0.1, 0.1 * ld, 1e-4, PI, 0.0, 0.0).unwrap();
    ReynoldsSolver::new(b, nodes, Method::ActiveSet).unwrap()
}

fn paper_bearing(pinion: bool) -> Bearing {
    let cfg = builtin(BuiltinRig::PaperSpur);
    let (name, bc) = if pinion {
        ("pinion bearing", cfg.bearings.journal(0))
    } else {
        ("gear bearing", cfg.bearings.journal(1))
    };
    Bearing::from_config(name, bc, PI / 2.0).unwrap() // load along −y, groove at +y
}

fn report(name: &str, mut bad: Vec<(f64, String)>) {
    bad.sort_by(|a, b| b.0.partial_cmp(&a.0).unwrap());
    if !bad.is_empty() {
        for (_, m) in bad.iter().take(8) {
            eprintln!("{name}: {m}");
        }
        panic!("{name}: {} mismatches", bad.len());
    }
}

/// Source: Ocvirk's closed form (above). Tolerance: the 3 % on load and attitude
/// for ε = 0.1…0.8 at L/D = 0.1 on the default grid; at ε = 0.9 the finite length shows:
/// the deficit must be 5–8 % (issue: "about 7 %").
#[test]
fn short_bearing_limit_matches_ocvirk() {
    let ld = 0.1;
    let mut s = rb_solver(ld, DEFAULT_NODES);
    let (r, l, c) = (0.05, 0.01, 1e-4);
    let mut bad = Vec::new();
    for eps in [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9] {
        let sol = s.force([eps * c, 0.0], [0.0; 2], OMEGA, MU).unwrap();
        let w = sol.force[0].hypot(sol.force[1]) / (MU * OMEGA * r * l * l * l / (4.0 * c * c));
        let att = 180.0 - sol.force[1].atan2(sol.force[0]).to_degrees().abs();
        let (wo, ao) = ocvirk(eps);
        let (ew, ea) = (w / wo - 1.0, att / ao - 1.0);
        println!("ε {eps}: load/Ocvirk − 1 = {ew:+.4}, attitude {att:.3}° vs {ao:.3}°");
        if eps < 0.85 {
            if ew.abs() > 0.03 || ea.abs() > 0.03 {
                bad.push((
                    ew.abs().max(ea.abs()),
                    format!("ε {eps}: load {ew:+.4}, attitude {ea:+.4}"),
                ));
            }
        } else if !(-0.08..=-0.05).contains(&ew) || ea.abs() > 0.08 {
            bad.push((
                ew.abs(),
                format!("ε {eps}: load {ew:+.4} (want −5…−8 %), attitude {ea:+.4}"),
            ));
        }
    }
    report("Ocvirk", bad);
}

/// Source: Raimondi & Boyd (1958), ASLE Trans. 1, full 360° bearing, L/D = 1 (table as
/// reproduced in Shigley's Mechanical Engineering Design, ch. 12): checks the 2-D
/// reference itself. Tolerance: 2 % on S, 1° on the attitude angle (table digits).
#[test]
fn reference_2d_reproduces_raimondi_boyd() {
    let (r, l, c) = (0.05, 0.1, 1e-4);
    let mut bad = Vec::new();
    for (eps, s_rb, phi_rb) in [
        (0.2, 0.631, 74.02),
        (0.4, 0.264, 63.1),
        (0.6, 0.121, 50.58),
        (0.8, 0.0446, 36.24),
        (0.9, 0.0188, 26.45),
    ] {
        let f = reference_2d(r, l, c, eps, OMEGA, MU, 360, 20);
        let w = f[0].hypot(f[1]);
        let s = MU * OMEGA / (2.0 * PI) / (w / (l * 2.0 * r)) * (r / c) * (r / c);
        let phi = 180.0 - f[1].atan2(f[0]).to_degrees().abs();
        println!("ε {eps}: S {s:.4} (RB {s_rb}), φ {phi:.2}° (RB {phi_rb}°)");
        if (s / s_rb - 1.0).abs() > 0.02 || (phi - phi_rb).abs() > 1.0 {
            bad.push((
                (s / s_rb - 1.0).abs(),
                format!("ε {eps}: S {s:.4} vs {s_rb}, φ {phi:.2} vs {phi_rb}"),
            ));
        }
    }
    report("Raimondi–Boyd", bad);
}

/// Source: the 2-D reference above (360 × 20 half-length nodes; the Rhode–Li solver on
/// the same 360-node circumferential grid so that the comparison measures the model,
/// not the grid). Tolerance (issue): load within 3 %, attitude angle within 1°, for
/// L/D = 0.25, 0.5, 0.75, 1 and ε = 0.2…0.9.
#[test]
fn finite_length_matches_2d_reference() {
    let (r, c) = (0.05, 1e-4);
    let mut bad = Vec::new();
    let mut worst = (0.0f64, 0.0f64);
    for ld in [0.25, 0.5, 0.75, 1.0] {
        let mut s = rb_solver(ld, 360);
        for eps in [0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9] {
            let f2 = reference_2d(r, ld * 0.1, c, eps, OMEGA, MU, 360, 20);
            let f1 = s.force([eps * c, 0.0], [0.0; 2], OMEGA, MU).unwrap().force;
            let ew = f1[0].hypot(f1[1]) / f2[0].hypot(f2[1]) - 1.0;
            let ea = (f1[1].atan2(f1[0]) - f2[1].atan2(f2[0])).to_degrees();
            worst = (worst.0.max(ew.abs()), worst.1.max(ea.abs()));
            println!("L/D {ld} ε {eps}: load RL/2-D − 1 = {ew:+.4}, Δattitude {ea:+.3}°");
            if ew.abs() > 0.03 || ea.abs() > 1.0 {
                bad.push((ew.abs(), format!("L/D {ld} ε {eps}: load {ew:+.4}, attitude {ea:+.3}°")));
            }
        }
    }
    println!("worst: load {:.4}, attitude {:.3}°", worst.0, worst.1);
    report("Rhode–Li vs 2-D", bad);
}

/// Source: long-bearing limit (Sommerfeld geometry with Reynolds conditions, 1-D solver
/// above) and the Galerkin algebra (module doc of reynolds.rs: the Rhode–Li limit is
/// 5/6 of it). Checks: the load per unit length at fixed ε rises monotonically with L/D
/// in both the 2-D reference and Rhode–Li; the 2-D reference approaches the long value
/// (≥ 90 % at L/D = 16: the end leakage decays only like D/L, 25 % at L/D = 4); Rhode–Li tends to
/// 5/6 of it (within 2 % at L/D = 32).
#[test]
fn long_bearing_trend() {
    let (r, c) = (0.05, 1e-4);
    for eps in [0.4, 0.7] {
        let w_long = long_bearing_load_per_length(r, c, eps, OMEGA, MU, 360);
        let mut prev_rl = 0.0;
        let mut prev_2d = 0.0;
        for ld in [0.1, 0.25, 0.5, 0.75, 1.0, 2.0, 4.0, 8.0, 16.0] {
            let l = ld * 0.1;
            let mut s = rb_solver(ld, 360);
            let f1 = s.force([eps * c, 0.0], [0.0; 2], OMEGA, MU).unwrap().force;
            let rl = f1[0].hypot(f1[1]) / l / w_long;
            let f2 = reference_2d(r, l, c, eps, OMEGA, MU, 360, 20);
            let d2 = f2[0].hypot(f2[1]) / l / w_long;
            println!("ε {eps} L/D {ld}: W/(L·W'_long) Rhode–Li {rl:.4}, 2-D {d2:.4}");
            assert!(rl > prev_rl && d2 > prev_2d, "not monotone at ε {eps}, L/D {ld}");
            prev_rl = rl;
            prev_2d = d2;
        }
        assert!(prev_2d > 0.90 && prev_2d < 1.0, "2-D at L/D 16: {prev_2d}");
        let mut s = rb_solver(32.0, 360);
        let f1 = s.force([eps * c, 0.0], [0.0; 2], OMEGA, MU).unwrap().force;
        let rl = f1[0].hypot(f1[1]) / 3.2 / w_long;
        println!("ε {eps} L/D 32: Rhode–Li {rl:.4} (limit 5/6 = 0.8333)");
        assert!((rl / (5.0 / 6.0) - 1.0).abs() < 0.02, "Rhode–Li long limit {rl}");
    }
}

/// Source: short-bearing squeeze film, p = (6μ ḣ/h³)(z² − L²/4) on the half where the
/// film closes (p < 0 clipped): F = μRL³ė/c³ ∫_{−π/2}^{π/2} cos²ψ/(1−ε cos ψ)³ dψ,
/// opposing the motion (integral by Simpson's rule, 20 000 panels). The closed form is
/// the L/D → 0 limit; at L/D = 0.1 the finite length already costs 3 % at ε = 0.8 (as
/// in the Ocvirk check), so Rhode–Li is run at L/D = 0.05, ω = 0, on a 360-node grid.
/// Tolerance: 2 % on the force, direction within 0.5°.
#[test]
fn pure_squeeze_matches_short_bearing_closed_form() {
    let (r, l, c) = (0.05, 0.005, 1e-4);
    let b = Bearing::new("squeeze", 0.1, l, c, PI / 2.0, 0.0, 0.0).unwrap();
    let mut s = ReynoldsSolver::new(b, 360, Method::ActiveSet).unwrap();
    let v = 1e-3; // m/s, journal moving along −y
    let mut bad = Vec::new();
    for eps in [0.0, 0.2, 0.4, 0.6, 0.8] {
        let n = 20_000;
        let hstep = PI / n as f64;
        let f = |psi: f64| psi.cos().powi(2) / (1.0 - eps * psi.cos()).powi(3);
        let mut integral = f(-PI / 2.0) + f(PI / 2.0);
        for i in 1..n {
            integral += f(-PI / 2.0 + i as f64 * hstep) * if i % 2 == 1 { 4.0 } else { 2.0 };
        }
        integral *= hstep / 3.0;
        let closed = MU * r * l * l * l * v / (c * c * c) * integral;
        let sol = s.force([0.0, -eps * c], [0.0, -v], 0.0, MU).unwrap();
        let e = sol.force[1] / closed - 1.0;
        let dir = sol.force[0].atan2(sol.force[1]).to_degrees();
        println!("ε {eps}: squeeze force / closed form − 1 = {e:+.4}, direction off +y {dir:+.4}°");
        if e.abs() > 0.02 || dir.abs() > 0.5 {
            bad.push((e.abs(), format!("ε {eps}: {e:+.4}, direction {dir:+.3}°")));
        }
    }
    report("squeeze", bad);
}

/// Source: grid convergence (the same solver on 1440 nodes as the converged value).
/// Tolerance: the 1 % on the force vector at the default grid, paper bearings
/// with their 30° groove at supply pressure, ε = 0.1…0.9, journal along the
/// load-carrying direction. Also shows the convergence table.
#[test]
fn grid_convergence_of_the_force() {
    let mut bad = Vec::new();
    for pinion in [true, false] {
        let b = paper_bearing(pinion);
        let mut fine = ReynoldsSolver::new(b.clone(), 1440, Method::ActiveSet).unwrap();
        for eps in [0.1, 0.3, 0.5, 0.7, 0.8, 0.9] {
            let e = at_eccentricity(&mut fine, eps, -PI / 2.0, 300.0, 0.02).unwrap();
            let f_ref = e.solution.force;
            let mut line = format!("{} ε {eps}:", b.name);
            for nodes in [36, 48, 72, 96, 144, 288] {
                let mut s = ReynoldsSolver::new(b.clone(), nodes, Method::ActiveSet).unwrap();
                let f = s.force(e.position, [0.0; 2], 300.0, 0.02).unwrap().force;
                let err = (f[0] - f_ref[0]).hypot(f[1] - f_ref[1]) / f_ref[0].hypot(f_ref[1]);
                line += &format!(" N={nodes}: {err:.4}");
                if nodes == DEFAULT_NODES && err > 0.01 {
                    bad.push((err, format!("{} ε {eps}: default grid error {err:.4}", b.name)));
                }
            }
            println!("{line}");
        }
    }
    report("grid convergence", bad);
}

/// Source: both solvers solve the same discrete LCP (reynolds.rs module doc), whose
/// solution is unique (M-matrix). Tolerance: fields equal to 1e-9 of the peak; the
/// discrete equation holds to 1e-10 (relative to max |r|) where P > 0, its residual is
/// ≥ −1e-10 where P = 0, P ≥ 0 everywhere. Squeeze velocities included.
#[test]
fn solvers_agree_and_field_is_a_complementarity_solution() {
    let b = paper_bearing(true);
    let c = b.clearance;
    let mut fast = ReynoldsSolver::with_defaults(b.clone()).unwrap();
    let mut sor = ReynoldsSolver::new(b, DEFAULT_NODES, Method::sor()).unwrap();
    let cases = [
        ([0.3 * c, -0.5 * c], [0.0, 0.0], 300.0),
        ([0.1 * c, -0.85 * c], [0.01, 0.02], 550.0),
        ([-0.2 * c, 0.6 * c], [-0.05, 0.0], -300.0),
        ([0.0, -0.4 * c], [0.0, -0.03], 0.0),
    ];
    let mut bad = Vec::new();
    for (pos, vel, om) in cases {
        let a = fast.force(pos, vel, om, 0.03).unwrap();
        let (res, lam, pmin) = fast.complementarity_residual();
        let s = sor.force(pos, vel, om, 0.03).unwrap();
        let pa = fast.field();
        let ps = sor.field();
        let peak = pa.iter().cloned().fold(0.0, f64::max);
        let diff = pa.iter().zip(ps).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max) / peak;
        println!(
            "pos {pos:?} vel {vel:?} ω {om}: field diff {diff:.2e}, residual {res:.1e}, min λ {lam:.1e}, min P {pmin:.1e}, \
             active-set solves {}, SOR sweeps {}",
            a.iterations, s.iterations
        );
        let df = (a.force[0] - s.force[0]).hypot(a.force[1] - s.force[1]) / a.force[0].hypot(a.force[1]);
        if diff > 1e-9 || df > 1e-9 || res > 1e-10 || lam < -1e-10 || pmin < 0.0 {
            bad.push((
                diff,
                format!("{pos:?}: diff {diff:.2e}, force {df:.2e}, res {res:.1e}, λ {lam:.1e}"),
            ));
        }
    }
    report("solvers", bad);
}

/// Source: the issue (1e-9 relative force) and the classic equilibrium locus
/// (Raimondi–Boyd: ε falls as S rises). Paper pinion bearing, μ = 0.03 Pa·s.
#[test]
fn equilibrium_locus_trends() {
    let b = paper_bearing(true);
    let mut s = ReynoldsSolver::with_defaults(b).unwrap();
    let opts = EquilibriumOptions::default();
    let eq = |s: &mut ReynoldsSolver, w: f64, om: f64| {
        let e = static_equilibrium(s, [0.0, -w], om, 0.03, &opts, None).unwrap();
        let f = s.force(e.position, [0.0; 2], om, 0.03).unwrap().force;
        let res = (f[0]).hypot(f[1] - w) / w;
        assert!(res <= 1e-9, "residual {res:.2e} at W {w}, ω {om}");
        println!(
            "W {w} N, ω {om}: ε {:.4}, attitude {:.2}°, S {:.4}, Newton {} ({} solves)",
            e.eccentricity_ratio,
            e.attitude_angle.to_degrees(),
            e.sommerfeld_number,
            e.newton_iterations,
            e.field_solves
        );
        e
    };
    let mut prev = 1.0;
    for om in [50.0, 100.0, 300.0, 700.0, 2000.0] {
        let e = eq(&mut s, 2610.0, om);
        assert!(e.eccentricity_ratio < prev, "ε must fall as speed rises");
        assert!(e.attitude_angle > 0.0);
        prev = e.eccentricity_ratio;
    }
    let mut prev = 0.0;
    for w in [500.0, 2610.0, 10_000.0, 40_000.0] {
        let e = eq(&mut s, w, 300.0);
        assert!(e.eccentricity_ratio > prev, "ε must rise with load");
        prev = e.eccentricity_ratio;
    }
    let e = eq(&mut s, 10.0, 3000.0);
    assert!(
        e.sommerfeld_number > 100.0 && e.eccentricity_ratio < 0.01,
        "high S: ε {}",
        e.eccentricity_ratio
    );
    // Negative speed mirrors the locus.
    let ep = eq(&mut s, 2610.0, 300.0);
    let en = eq(&mut s, 2610.0, -300.0);
    assert!((ep.position[0] + en.position[0]).abs() < 1e-6 * ep.position[1].abs());
    assert!((ep.position[1] - en.position[1]).abs() < 1e-6 * ep.position[1].abs());
}

/// Source: a small load increment δW moves the equilibrium by K⁻¹δW (definition of the
/// linear stiffness). Tolerance: 1 % of the displacement. Damping: Cxy = Cyx within 2 %
/// of the norm (symmetric for a cavitated short-type film, Lund 1987).
#[test]
fn stiffness_predicts_equilibrium_shift() {
    let b = paper_bearing(false);
    let mut s = ReynoldsSolver::with_defaults(b).unwrap();
    let opts = EquilibriumOptions::default();
    let (w, om, mu) = (2610.0, 300.0 * 26.0 / 157.0, 0.03);
    let e0 = static_equilibrium(&mut s, [0.0, -w], om, mu, &opts, None).unwrap();
    let k = linear_coefficients(&mut s, e0.position, om, mu).unwrap();
    println!("K {:?}\nC {:?}", k.stiffness, k.damping);
    let dw = [5.0, -3.0];
    let e1 = static_equilibrium(&mut s, [dw[0], -w + dw[1]], om, mu, &opts, Some(e0.position)).unwrap();
    let kk = k.stiffness;
    let det = kk[0][0] * kk[1][1] - kk[0][1] * kk[1][0];
    let pred = [
        (kk[1][1] * dw[0] - kk[0][1] * dw[1]) / det,
        (-kk[1][0] * dw[0] + kk[0][0] * dw[1]) / det,
    ];
    let got = [e1.position[0] - e0.position[0], e1.position[1] - e0.position[1]];
    let err = (pred[0] - got[0]).hypot(pred[1] - got[1]) / got[0].hypot(got[1]);
    println!("shift predicted {pred:?}, found {got:?}, error {err:.4}");
    assert!(err < 0.01);
    let c = k.damping;
    let cn = (c[0][0].powi(2) + c[1][1].powi(2)).sqrt();
    assert!((c[0][1] - c[1][0]).abs() < 0.02 * cn, "C not symmetric: {c:?}");
    assert!(c[0][0] > 0.0 && c[1][1] > 0.0 && kk[0][0] * kk[1][1] > 0.0);
}

/// Source: the Walther fit passes through its data points (ASTM D341), so the law must
/// return ν40 and ν100 (tolerance 1e-9 relative); density at 15 °C is ρ15.
#[test]
fn lubricant_reproduces_its_data() {
    let cfg = builtin(BuiltinRig::PaperSpur);
    let lub = Lubricant::from_config(&cfg.lubricant).unwrap();
    let n40 = lub.kinematic_viscosity(40.0) * 1e6;
    let n100 = lub.kinematic_viscosity(100.0) * 1e6;
    println!(
        "ν40 {n40}, ν100 {n100}, μ(44.85 °C) {} Pa·s",
        lub.dynamic_viscosity(44.85)
    );
    assert!((n40 / 100.0 - 1.0).abs() < 1e-9);
    assert!((n100 / 11.384 - 1.0).abs() < 1e-9);
    assert!((lub.density(15.0) - 880.0).abs() < 1e-9);
    let vg = Lubricant::iso_vg(100).unwrap();
    assert!((vg.kinematic_viscosity(40.0) * 1e6 - 100.0).abs() < 1e-7);
    assert!(lub.kinematic_viscosity(60.0) < lub.kinematic_viscosity(50.0));
}

/// Source: the global heat balance (thermal.rs): more shear power at higher speed, so
/// the effective temperature rises with speed; converged to 0.01 K (the issue).
#[test]
fn thermal_temperature_rises_with_speed() {
    let cfg = builtin(BuiltinRig::PaperSpur);
    let lub = Lubricant::from_config(&cfg.lubricant).unwrap();
    for pinion in [true, false] {
        let b = paper_bearing(pinion);
        let mut s = ReynoldsSolver::with_defaults(b).unwrap();
        let mut prev = cfg.lubricant.supply_temperature_c;
        for om1 in [100.0, 300.0, 550.0, 700.0] {
            let om = if pinion { om1 } else { -om1 * 26.0 / 157.0 };
            let t =
                thermal_equilibrium(&mut s, &lub, 44.85, 0.8, [0.0, -2610.0], om, &ThermalOptions::default()).unwrap();
            let again = heat_balance(&t.equilibrium.solution, 44.85, 0.8, t.density_kg_m3, lub.specific_heat);
            println!(
                "{} ω {om:.1}: T {:.3} °C, μ {:.5} Pa·s, ε {:.4}, iterations {}",
                s.bearing().name,
                t.temperature_c,
                t.viscosity_pa_s,
                t.equilibrium.eccentricity_ratio,
                t.iterations
            );
            assert!((again.effective_c - t.temperature_c).abs() < 0.01);
            assert!(t.temperature_c > prev, "temperature must rise with speed");
            prev = t.temperature_c;
        }
    }
}

/// Source: the bad-input rules.
#[test]
fn bad_input_is_a_typed_error() {
    let b = paper_bearing(true);
    let c = b.clearance;
    let mut s = ReynoldsSolver::with_defaults(b).unwrap();
    match s.force([0.0, -c], [0.0; 2], 300.0, 0.03) {
        Err(BearingError::JournalTouchesBearing { bearing, eccentricity }) => {
            assert_eq!(bearing, "pinion bearing");
            assert!(eccentricity >= 1.0);
        }
        other => panic!("expected JournalTouchesBearing, got {other:?}"),
    }
    let msg = s
        .force([0.8 * c, -0.8 * c], [0.0; 2], 300.0, 0.03)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("journal touches the bearing") && msg.contains("pinion bearing"),
        "{msg}"
    );
    assert!(matches!(
        s.force([f64::NAN, 0.0], [0.0; 2], 1.0, 0.03),
        Err(BearingError::NonFinite { .. })
    ));
    // L/D > 1 warns; L/D ≤ 1 does not.
    assert!(!Bearing::new("long", 0.05, 0.06, 5e-5, 0.0, 0.0, 0.0)
        .unwrap()
        .warnings()
        .is_empty());
    assert!(Bearing::new("ok", 0.05, 0.05, 5e-5, 0.0, 0.0, 0.0)
        .unwrap()
        .warnings()
        .is_empty());
    // Zero or negative sizes are config errors naming the key.
    for (d, l, cl, key) in [
        (0.0, 0.05, 5e-5, "diameter_mm"),
        (0.05, -0.01, 5e-5, "length_mm"),
        (0.05, 0.05, 0.0, "radial_clearance_um"),
    ] {
        match Bearing::new("bad", d, l, cl, 0.0, 0.0, 0.0) {
            Err(BearingError::Config(e)) => assert!(e.key().contains(key), "{e}"),
            other => panic!("expected a config error for {key}, got {other:?}"),
        }
    }
    let mut cfg = builtin(BuiltinRig::PaperSpur);
    cfg.bearings.gear.as_mut().unwrap().radial_clearance_um = -5.0;
    assert_eq!(cfg.validate().unwrap_err().key(), "bearings.gear.radial_clearance_um");
    // A static load without rotation cannot be carried.
    assert!(matches!(
        static_equilibrium(&mut s, [0.0, -1000.0], 0.0, 0.03, &EquilibriumOptions::default(), None),
        Err(BearingError::NoRotation { .. })
    ));
}

#[test]
fn thermal_runaway_is_a_typed_error() {
    // A 4 µm clearance on the paper's 70 mm pinion journal at 700 rad/s under 2.6 kN
    // shears the film so hard that the global heat balance asks for several hundred °C:
    // the loop must stop with `ThermalRunaway` naming the bearing, never a negative
    // viscosity or a NaN.
    use gearsweep::bearing::{thermal_equilibrium, Bearing, BearingError, Lubricant, ReynoldsSolver, ThermalOptions};
    let b = Bearing::new(
        "B1",
        0.070,
        0.050,
        4e-6,
        std::f64::consts::FRAC_PI_2,
        30f64.to_radians(),
        1e5,
    )
    .unwrap();
    let mut s = ReynoldsSolver::with_defaults(b).unwrap();
    let lub = Lubricant::iso_vg(100).unwrap();
    match thermal_equilibrium(
        &mut s,
        &lub,
        44.85,
        0.8,
        [0.0, -2610.0],
        700.0,
        &ThermalOptions::default(),
    ) {
        Err(BearingError::ThermalRunaway {
            bearing, temperature_c, ..
        }) => {
            assert_eq!(bearing, "B1");
            assert!(temperature_c > 200.0);
        }
        other => panic!("expected a thermal runaway, got {other:?}"),
    }
}

#[test]
fn analytic_tangent_matches_central_differences() {
    // ReynoldsSolver::tangent (∂P/∂q on the converged cavitated set, one four-column
    // Thomas solve) against central differences of the force itself, paper bearings,
    // ε 0.3–0.8 at several attitudes, with squeeze. Reference: central differences at
    // h = 1e-6 c in position and 1e-6 c·ω in velocity; their truncation error is
    // O(h²) ≈ 1e-12 relative and the force is piecewise smooth (the cavitated set
    // changes only at isolated positions), so the two must agree to 1e-6 of the
    // largest entry (round-off of the differences: 1e-16 / 1e-6 = 1e-10 relative).
    let mut bad = Vec::new();
    for pinion in [true, false] {
        let b = paper_bearing(pinion);
        let c = b.clearance;
        let mut s = ReynoldsSolver::with_defaults(b.clone()).unwrap();
        let mut fd = ReynoldsSolver::with_defaults(b).unwrap();
        for (eps, ang, sq) in [(0.3, -1.2, 0.0), (0.6, -1.6, 0.05), (0.8, -2.0, -0.1), (0.5, 0.4, 0.2)] {
            let pos = [eps * c * f64::cos(ang), eps * c * f64::sin(ang)];
            let vel = [sq * c * OMEGA, -0.5 * sq * c * OMEGA];
            s.force(pos, vel, OMEGA, MU).unwrap();
            let (dfdx, dfdv) = s.tangent(OMEGA, MU).expect("active-set solver");
            let (hx, hv) = (1e-6 * c, 1e-6 * c * OMEGA);
            let mut num = ([[0.0; 2]; 2], [[0.0; 2]; 2]);
            for j in 0..2 {
                let (mut pp, mut pm, mut vp, mut vm) = (pos, pos, vel, vel);
                pp[j] += hx;
                pm[j] -= hx;
                vp[j] += hv;
                vm[j] -= hv;
                let (fp, fm) = (
                    fd.force(pp, vel, OMEGA, MU).unwrap(),
                    fd.force(pm, vel, OMEGA, MU).unwrap(),
                );
                let (gp, gm) = (
                    fd.force(pos, vp, OMEGA, MU).unwrap(),
                    fd.force(pos, vm, OMEGA, MU).unwrap(),
                );
                for i in 0..2 {
                    num.0[i][j] = (fp.force[i] - fm.force[i]) / (2.0 * hx);
                    num.1[i][j] = (gp.force[i] - gm.force[i]) / (2.0 * hv);
                }
            }
            for (name, a, n) in [("dF/dx", dfdx, num.0), ("dF/dv", dfdv, num.1)] {
                let scale = n.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
                for i in 0..2 {
                    for j in 0..2 {
                        let e = (a[i][j] - n[i][j]).abs() / scale;
                        if e > 1e-6 {
                            bad.push((
                                e,
                                format!("pinion {pinion} eps {eps} {name}[{i}][{j}]: {} vs {}", a[i][j], n[i][j]),
                            ));
                        }
                    }
                }
            }
        }
    }
    report("analytic tangent", bad);
}

#[test]
fn tangent_after_a_warm_start_equals_a_cold_one() {
    // The tangent reuses the factorisation (pivots, c') of the force solve's last Thomas
    // solve. After a warm start whose cavitated set had to change (the journal jumped
    // from the other side of the bearing, several active-set steps), the last solve is
    // on the converged set, which a cold solver reaches as well: the converged field is
    // the same arithmetic on the same rows, so field, force and tangent must be equal to
    // the last bit. Reference: a fresh solver at the same point (exact equality; the
    // active-set method ends at the exact LCP solution, module doc of reynolds.rs).
    let b = paper_bearing(true);
    let c = b.clearance;
    for (eps, ang, sq) in [(0.6, -1.6, 0.05), (0.8, 0.9, -0.1), (0.4, 2.8, 0.2)] {
        let pos = [eps * c * f64::cos(ang), eps * c * f64::sin(ang)];
        let vel = [sq * c * OMEGA, -0.5 * sq * c * OMEGA];
        let mut warm = ReynoldsSolver::with_defaults(b.clone()).unwrap();
        let far = warm.force([-pos[1], pos[0]], [-vel[1], vel[0]], OMEGA, MU).unwrap();
        let sw = warm.force(pos, vel, OMEGA, MU).unwrap();
        assert!(
            far.iterations >= 2 && sw.iterations >= 2,
            "the cavitated set must change in both solves (got {} and {} Thomas solves)",
            far.iterations,
            sw.iterations
        );
        let tw = warm.tangent(OMEGA, MU).unwrap();
        let mut cold = ReynoldsSolver::with_defaults(b.clone()).unwrap();
        let sc = cold.force(pos, vel, OMEGA, MU).unwrap();
        let tc = cold.tangent(OMEGA, MU).unwrap();
        assert_eq!(warm.field(), cold.field(), "field at eps {eps}");
        assert_eq!(sw.force, sc.force, "force at eps {eps}");
        assert_eq!(tw, tc, "tangent at eps {eps}");
    }
}
