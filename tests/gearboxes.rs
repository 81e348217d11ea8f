//! Issue 18, real gearboxes: stepped shafts (`shafts.*.sections`), linear main
//! supports, extra linear supports and lumped masses — config contract
//! (docs/gearboxes.md), validation errors naming key/value/rule, and the models.

use gearsweep::config::{from_json_str, BuiltinRig, RigConfig, Support};
use serde_json::{json, Value};

fn spur() -> Value {
    serde_json::from_str(BuiltinRig::PaperSpur.json()).unwrap()
}

fn parse(v: &Value) -> Result<RigConfig, gearsweep::config::ConfigError> {
    from_json_str(&v.to_string())
}

/// The error text of an edited paper config (it must be refused).
fn reject(edit: impl FnOnce(&mut Value)) -> (String, String) {
    let mut v = spur();
    edit(&mut v);
    match parse(&v) {
        Ok(_) => panic!("config accepted"),
        Err(e) => (e.key().to_string(), e.to_string()),
    }
}

/// The paper pinion shaft (70/30 mm, 1280 mm) as two sections of the same tube.
fn two_equal_sections() -> Value {
    json!([
        {"from_mm": 0, "to_mm": 200, "outer_diameter_mm": 70, "inner_diameter_mm": 30},
        {"from_mm": 200, "to_mm": 1280, "outer_diameter_mm": 70, "inner_diameter_mm": 30}
    ])
}

fn stepped(v: &mut Value, sections: Value) {
    let p = v["shafts"]["pinion"].as_object_mut().unwrap();
    p.remove("outer_diameter_mm");
    p.remove("inner_diameter_mm");
    p.insert("sections".into(), sections);
}

fn linear(k: f64, c: f64) -> Value {
    json!({"kind": "linear", "stiffness_n_per_m": [[k, 0.0], [0.0, k]],
           "damping_n_s_per_m": [[c, 0.0], [0.0, c]],
           "axial_stiffness_n_per_m": 5.0e8, "tilting_stiffness_n_m_per_rad": 0.0})
}

#[test]
fn contract_example_parses_and_round_trips() {
    let mut v = spur();
    stepped(&mut v, two_equal_sections());
    v["shafts"]["pinion"]["supports"] = json!([{"kind": "journal"}, linear(1e9, 2e3)]);
    v["shafts"]["pinion"]["extra_supports"] = json!([{"position_mm": 900,
        "stiffness_n_per_m": [[1e8, 0], [0, 1e8]], "damping_n_s_per_m": [[0, 0], [0, 0]],
        "axial_stiffness_n_per_m": 0.0, "tilting_stiffness_n_m_per_rad": 0.0}]);
    v["shafts"]["pinion"]["lumped_masses"] = json!([{"position_mm": 1100, "mass_kg": 12.5,
        "polar_inertia_kg_m2": 0.08, "diametral_inertia_kg_m2": 0.04, "name": "stage 2 pinion"}]);
    let c = parse(&v).unwrap();
    let p = &c.shafts.pinion;
    assert_eq!(p.resolved_sections().len(), 2);
    assert!(matches!(p.supports[0], Support::Journal));
    let Support::Linear(l) = p.supports[1] else {
        panic!("linear")
    };
    assert_eq!(l.stiffness_n_per_m, [[1e9, 0.0], [0.0, 1e9]]);
    assert_eq!(l.axial_stiffness_n_per_m, 5e8);
    assert_eq!(p.lumped_masses[0].name, "stage 2 pinion");
    // Serialising and parsing again gives the same config.
    let again: RigConfig = from_json_str(&serde_json::to_string(&c).unwrap()).unwrap();
    assert_eq!(again, c);
    // A uniform shaft serialises without the new keys (the paper configs' JSON unchanged).
    let paper = gearsweep::config::builtin(BuiltinRig::PaperSpur);
    let text = serde_json::to_string(&paper).unwrap();
    for key in ["sections", "supports", "extra_supports", "lumped_masses", "defaulted"] {
        assert!(!text.contains(key), "{key} in {text}");
    }
}

#[test]
fn journal_data_is_optional_for_a_shaft_on_linear_supports() {
    let mut v = spur();
    v["shafts"]["gear"]["supports"] = json!([linear(5e8, 0.0), linear(5e8, 0.0)]);
    v["bearings"].as_object_mut().unwrap().remove("gear");
    let c = parse(&v).unwrap();
    assert!(c.bearings.gear.is_none());
    // ... but required when one support is a journal bearing.
    let (key, msg) = reject(|v| {
        v["shafts"]["gear"]["supports"] = json!([linear(5e8, 0.0), {"kind": "journal"}]);
        v["bearings"].as_object_mut().unwrap().remove("gear");
    });
    assert_eq!(key, "bearings.gear");
    assert!(msg.contains("shafts.gear.supports[1] is a journal bearing"), "{msg}");
}

#[test]
fn section_rules_name_key_value_and_rule() {
    // Both forms at once.
    let (key, msg) = reject(|v| {
        stepped(v, two_equal_sections());
        v["shafts"]["pinion"]["outer_diameter_mm"] = 70.0.into();
    });
    assert_eq!(key, "shafts.pinion.outer_diameter_mm");
    assert!(msg.contains("not both"), "{msg}");
    // Neither form.
    let (key, _) = reject(|v| {
        v["shafts"]["pinion"]
            .as_object_mut()
            .unwrap()
            .remove("outer_diameter_mm");
    });
    assert_eq!(key, "shafts.pinion.outer_diameter_mm");
    // A gap.
    let (key, msg) = reject(|v| {
        let mut s = two_equal_sections();
        s[1]["from_mm"] = 210.into();
        stepped(v, s);
    });
    assert_eq!(key, "shafts.pinion.sections[1].from_mm");
    assert!(msg.contains("= 210") && msg.contains("contiguous"), "{msg}");
    // An overlap.
    let (key, _) = reject(|v| {
        let mut s = two_equal_sections();
        s[1]["from_mm"] = 190.into();
        stepped(v, s);
    });
    assert_eq!(key, "shafts.pinion.sections[1].from_mm");
    // Not covering the shaft.
    let (key, msg) = reject(|v| {
        let mut s = two_equal_sections();
        s[1]["to_mm"] = 1200.into();
        stepped(v, s);
    });
    assert_eq!(key, "shafts.pinion.sections[1].to_mm");
    assert!(msg.contains("length_mm (1280)"), "{msg}");
    let (key, _) = reject(|v| {
        let mut s = two_equal_sections();
        s[0]["from_mm"] = 5.into();
        stepped(v, s);
    });
    assert_eq!(key, "shafts.pinion.sections[0].from_mm");
    // Bore not below the outer diameter.
    let (key, msg) = reject(|v| {
        let mut s = two_equal_sections();
        s[1]["inner_diameter_mm"] = 70.into();
        stepped(v, s);
    });
    assert_eq!(key, "shafts.pinion.sections[1].inner_diameter_mm");
    assert!(msg.contains("must be < outer_diameter_mm (70)"), "{msg}");
    // Journal diameter far from the section under the bearing (bearings at 0 and 1280 mm).
    let (key, msg) = reject(|v| {
        let mut s = two_equal_sections();
        s[0]["outer_diameter_mm"] = 40.into();
        stepped(v, s);
    });
    assert_eq!(key, "bearings.pinion.diameter_mm");
    assert!(msg.contains("40 mm at 0 mm"), "{msg}");
}

#[test]
fn support_rules_name_key_value_and_rule() {
    let (key, msg) = reject(|v| {
        v["shafts"]["pinion"]["supports"] = json!([{"kind": "journal"}, linear(0.0, 0.0)]);
    });
    assert_eq!(key, "shafts.pinion.supports[1].stiffness_n_per_m[0][0]");
    assert!(msg.contains("must be > 0"), "{msg}");
    let (key, _) = reject(|v| {
        v["shafts"]["pinion"]["supports"] = json!([{"kind": "journal"}, linear(1e9, -1.0)]);
    });
    assert_eq!(key, "shafts.pinion.supports[1].damping_n_s_per_m[0][0]");
    let (key, msg) = reject(|v| {
        v["shafts"]["pinion"]["supports"] = json!([{"kind": "roller"}, {"kind": "journal"}]);
    });
    assert!(key.starts_with("shafts.pinion.supports"), "{key}");
    assert!(msg.contains("roller"), "{msg}");
    let (key, _) = reject(|v| {
        v["shafts"]["gear"]["extra_supports"] =
            json!([{"position_mm": 1500, "stiffness_n_per_m": [[1e8, 0], [0, 1e8]]}]);
    });
    assert_eq!(key, "shafts.gear.extra_supports[0].position_mm");
    let (key, _) = reject(|v| {
        v["shafts"]["gear"]["lumped_masses"] = json!([{"position_mm": 100, "mass_kg": -1}]);
    });
    assert_eq!(key, "shafts.gear.lumped_masses[0].mass_kg");
}

#[test]
fn implausible_values_warn() {
    let mut v = spur();
    v["shafts"]["gear"]["lumped_masses"] =
        json!([{"position_mm": 100, "mass_kg": 10, "polar_inertia_kg_m2": 0.1, "diametral_inertia_kg_m2": 0.01}]);
    v["shafts"]["gear"]["extra_supports"] = json!([{"position_mm": 1300, "stiffness_n_per_m": [[1e4, 0], [0, 1e4]]}]);
    let w = parse(&v).unwrap().plausibility_warnings();
    assert!(
        w.iter()
            .any(|x| x.contains("lumped_masses[0].diametral_inertia_kg_m2 = 0.01")),
        "{w:?}"
    );
    assert!(
        w.iter()
            .any(|x| x.contains("extra_supports[0].stiffness_n_per_m[0][0] = 10000")),
        "{w:?}"
    );
    // A stepped shaft whose section under a journal differs from the journal diameter: a warning.
    let mut v = spur();
    let mut s = two_equal_sections();
    s[0]["outer_diameter_mm"] = 72.into();
    stepped(&mut v, s);
    let w = parse(&v).unwrap().plausibility_warnings();
    assert!(
        w.iter()
            .any(|x| x.starts_with("bearings.pinion.diameter_mm = 70: differs")),
        "{w:?}"
    );
    // The paper config: none of these.
    let w = gearsweep::config::builtin(BuiltinRig::PaperSpur).plausibility_warnings();
    assert!(w.is_empty(), "{w:?}");
}

// ---------------------------------------------------------------------------
// Stepped shafts and point parts against an independent transfer-matrix solution.
// ---------------------------------------------------------------------------

use gearsweep::shaft::{generalized_eigen, HollowSection, Material, Rig};
use nalgebra::{DMatrix, SMatrix};

/// A point part of the transfer-matrix beam: at `z` (m from the left end), a mass
/// (kg), a diametral inertia (kg·m²), a lateral spring to ground (N/m).
#[derive(Clone, Copy)]
struct Point {
    z: f64,
    mass: f64,
    inertia: f64,
    spring: f64,
}

/// Planar Timoshenko beam (rotary inertia and shear, κ of Hutchinson as in the model)
/// made of uniform segments `(length m, section)`, with point parts. Transfer-matrix
/// method (Pestel & Leckie 1963): state s = [w, ψ, M/EI₀, V/EI₀] with
///   w' = ψ + V/(κGA), ψ' = M/EI, M' = −V − ρIω²ψ, V' = −ρAω²w,
/// the field matrix of a segment exp(A ℓ) exact for the uniform segment, point
/// matrices ΔV = (k − mω²) w, ΔM = −Jω² ψ. Independent of the finite elements.
struct TransferBeam {
    segments: Vec<(f64, HollowSection)>,
    points: Vec<Point>,
    material: Material,
}

type M4 = SMatrix<f64, 4, 4>;

impl TransferBeam {
    const EI0: f64 = 1e5;

    fn field(&self, len: f64, s: &HollowSection, w: f64) -> M4 {
        let mat = self.material;
        let (e, g, rho) = (mat.young_modulus, mat.shear_modulus(), mat.density);
        let (a, i) = (s.area(), s.second_moment());
        let kga = s.shear_coefficient(mat.poisson_ratio) * g * a;
        let mut m = M4::zeros();
        m[(0, 1)] = 1.0;
        m[(0, 3)] = Self::EI0 / kga;
        m[(1, 2)] = Self::EI0 / (e * i);
        m[(2, 3)] = -1.0;
        m[(2, 1)] = -rho * i * w * w / Self::EI0;
        m[(3, 0)] = -rho * a * w * w / Self::EI0;
        (m * len).exp()
    }

    fn point(p: &Point, w: f64) -> M4 {
        let mut m = M4::identity();
        m[(3, 0)] = (p.spring - p.mass * w * w) / Self::EI0;
        m[(2, 1)] = -p.inertia * w * w / Self::EI0;
        m
    }

    /// Transfer matrix from the left end to the right end at ω (rad/s).
    fn total(&self, w: f64) -> M4 {
        let mut t = M4::identity();
        let mut z = 0.0;
        let mut points = self.points.clone();
        points.sort_by(|a, b| a.z.total_cmp(&b.z));
        let mut next = 0;
        for (len, s) in &self.segments {
            let end = z + len;
            let mut at = z;
            while next < points.len() && points[next].z <= end + 1e-12 {
                let p = points[next];
                t = Self::point(&p, w) * self.field(p.z - at, s, w) * t;
                at = p.z;
                next += 1;
            }
            t = self.field(end - at, s, w) * t;
            z = end;
        }
        t
    }

    /// Frequency determinant: free ends (M = V = 0 at both ends) or simply supported
    /// ends (w = M = 0 at both ends).
    fn det(&self, w: f64, free: bool) -> f64 {
        let t = self.total(w);
        let (rows, cols) = if free { ([2, 3], [0, 1]) } else { ([0, 2], [1, 3]) };
        t[(rows[0], cols[0])] * t[(rows[1], cols[1])] - t[(rows[0], cols[1])] * t[(rows[1], cols[0])]
    }

    /// The first `n` natural frequencies (Hz) above 1 Hz: sign changes of the
    /// determinant on a 0.5 Hz grid, refined by bisection to 1e-9 relative.
    fn frequencies_hz(&self, n: usize, free: bool) -> Vec<f64> {
        let tau = std::f64::consts::TAU;
        let mut out = Vec::new();
        let mut f0 = 1.0;
        let mut d0 = self.det(tau * f0, free);
        while out.len() < n && f0 < 20_000.0 {
            let f1 = f0 + 0.5;
            let d1 = self.det(tau * f1, free);
            if d0.signum() != d1.signum() {
                let (mut a, mut b, mut da) = (f0, f1, d0);
                while (b - a) > 1e-9 * b {
                    let c = 0.5 * (a + b);
                    let dc = self.det(tau * c, free);
                    if dc.signum() == da.signum() {
                        a = c;
                        da = dc;
                    } else {
                        b = c;
                    }
                }
                out.push(0.5 * (a + b));
            }
            f0 = f1;
            d0 = d1;
        }
        out
    }
}

/// A paper spur config whose pinion shaft is stepped (4 sections; the steps at 300,
/// 470 and 900 mm fall on no other node) with a rigid-disk gear body, so the shaft's
/// elements are the bare stepped tube.
fn stepped_rig_config(elements_per_span: usize) -> Value {
    let mut v = spur();
    stepped(
        &mut v,
        json!([
            {"from_mm": 0, "to_mm": 300, "outer_diameter_mm": 70, "inner_diameter_mm": 30},
            {"from_mm": 300, "to_mm": 470, "outer_diameter_mm": 100, "inner_diameter_mm": 30},
            {"from_mm": 470, "to_mm": 900, "outer_diameter_mm": 85, "inner_diameter_mm": 20},
            {"from_mm": 900, "to_mm": 1280, "outer_diameter_mm": 70, "inner_diameter_mm": 30}
        ]),
    );
    v["shafts"]["gear_body"] = "rigid_disk".into();
    v["shafts"]["elements_per_span"] = elements_per_span.into();
    v
}

fn section(od_mm: f64, id_mm: f64) -> HollowSection {
    HollowSection {
        outer_diameter: od_mm * 1e-3,
        inner_diameter: id_mm * 1e-3,
    }
}

/// The transfer-matrix twin of [`stepped_rig_config`]'s pinion shaft.
fn stepped_transfer_beam(cfg: &RigConfig) -> TransferBeam {
    TransferBeam {
        segments: cfg
            .shafts
            .pinion
            .resolved_sections()
            .iter()
            .map(|s| {
                (
                    (s.to_mm - s.from_mm) * 1e-3,
                    section(s.outer_diameter_mm, s.inner_diameter_mm),
                )
            })
            .collect(),
        points: Vec::new(),
        material: Material::from_config(&cfg.material),
    }
}

/// (M, K) of the pinion shaft's elements alone in the x–z plane (u_x, θ_y per node),
/// free ends, plus the given point parts at nodes: `(node, mass, inertia, spring)`.
fn planar_pinion(rig: &Rig, points: &[(usize, f64, f64, f64)]) -> (DMatrix<f64>, DMatrix<f64>) {
    let sh = &rig.shafts[0];
    let n = 2 * sh.node_z.len();
    let (mut m, mut k) = (DMatrix::zeros(n, n), DMatrix::zeros(n, n));
    let local = [0, 4, 6, 10];
    for (e, el) in sh.elements.iter().enumerate() {
        let (ke, me) = (el.stiffness(), el.mass());
        for a in 0..4 {
            for b in 0..4 {
                k[(2 * e + a, 2 * e + b)] += ke[(local[a], local[b])];
                m[(2 * e + a, 2 * e + b)] += me[(local[a], local[b])];
            }
        }
    }
    for &(node, mass, inertia, spring) in points {
        m[(2 * node, 2 * node)] += mass;
        m[(2 * node + 1, 2 * node + 1)] += inertia;
        k[(2 * node, 2 * node)] += spring;
    }
    (m, k)
}

/// Elastic frequencies (Hz) of (M, K), rigid-body modes left out.
fn fe_frequencies(m: &DMatrix<f64>, k: &DMatrix<f64>, n: usize) -> Vec<f64> {
    let modes = generalized_eigen(m, k).unwrap();
    let w = modes.omega();
    (0..w.len())
        .filter(|&i| !modes.is_rigid_body(i))
        .take(n)
        .map(|i| w[i] / std::f64::consts::TAU)
        .collect()
}

fn assert_close(what: &str, fe: &[f64], exact: &[f64], tol: f64) {
    assert_eq!(fe.len(), exact.len(), "{what}: {fe:?} vs {exact:?}");
    for (j, (a, b)) in fe.iter().zip(exact).enumerate() {
        assert!(
            ((a - b) / b).abs() < tol,
            "{what} mode {}: FE {a:.4} Hz vs transfer matrix {b:.4} Hz ({:.2e} relative, tolerance {tol:e})",
            j + 1,
            (a - b) / b
        );
    }
}

#[test]
fn stepped_shaft_mesh_puts_nodes_at_the_steps() {
    let cfg = parse(&stepped_rig_config(4)).unwrap();
    let rig = Rig::from_config(&cfg).unwrap();
    let sh = &rig.shafts[0];
    let gp = cfg.shafts.pinion.gear_position_mm;
    for step in [300.0, 470.0, 900.0] {
        let z = (step - gp) * 1e-3;
        assert!(
            sh.node_z.iter().any(|x| (x - z).abs() < 1e-12),
            "no node at the step {step} mm"
        );
    }
    // Each element lies inside one section and carries its diameters.
    for (w, el) in sh.node_z.windows(2).zip(&sh.elements) {
        let mid_mm = 0.5 * (w[0] + w[1]) * 1e3 + gp;
        let s = cfg.shafts.pinion.section_at(mid_mm);
        assert_eq!(el.stiffness_section, section(s.outer_diameter_mm, s.inner_diameter_mm));
        assert!(w[0] * 1e3 + gp >= s.from_mm - 1e-9 && w[1] * 1e3 + gp <= s.to_mm + 1e-9);
    }
}

#[test]
fn stepped_free_free_and_simply_supported_beams_match_the_transfer_matrix() {
    // Source: transfer-matrix solution of the same Timoshenko stepped beam (above).
    // Tolerance 2e-4 on the first three bending frequencies: the FE error of this mesh
    // (24 elements in the longest span) is below 5e-5 by a run at 48 per span, so
    // 2e-4 leaves room without hiding a wrong section (a section off by 1 mm in
    // diameter moves a frequency by ≥ 3e-3).
    let cfg = parse(&stepped_rig_config(24)).unwrap();
    let rig = Rig::from_config(&cfg).unwrap();
    let tm = stepped_transfer_beam(&cfg);
    let (m, k) = planar_pinion(&rig, &[]);
    let fe = fe_frequencies(&m, &k, 3);
    let exact = tm.frequencies_hz(3, true);
    assert_close("free-free stepped", &fe, &exact, 2e-4);
    // Simply supported at both ends (w = 0 at the end nodes): penalty-free, by
    // removing the two u_x DOFs.
    let last = 2 * (rig.shafts[0].node_z.len() - 1);
    let keep: Vec<usize> = (0..m.nrows()).filter(|&i| i != 0 && i != last).collect();
    let sub = |a: &DMatrix<f64>| DMatrix::from_fn(keep.len(), keep.len(), |i, j| a[(keep[i], keep[j])]);
    let fe = fe_frequencies(&sub(&m), &sub(&k), 3);
    let exact = tm.frequencies_hz(3, false);
    assert_close("simply supported stepped", &fe, &exact, 2e-4);
}
