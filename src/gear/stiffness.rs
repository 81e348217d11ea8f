//! Thin-slice tooth-pair stiffness per unit face width, along the path of contact.
//!
//! Compliances (m²/N, i.e. deflection along the load line per unit line load):
//! - tooth as a cantilever on the generated profile (Weber 1949; Weber & Banaschek
//!   1953, in the integral form of Cornell 1981, J. Mech. Des. 103:447), plane strain
//!   E' = E/(1−ν²):
//!   q_b = ∫ 12 cos²β_L (y_P − y)² / (E' (2x)³) dy,
//!   q_s = ∫ 1.2 cos²β_L / (G 2x) dy,  q_n = ∫ sin²β_L / (E' 2x) dy,
//!   from the root circle to the contact point, β_L = α_c − ψ_c the load angle,
//!   y_P = y_c + x_c tan β_L where the load line meets the centre line;
//! - foundation (fillet and body down to the bore), Sainsot, Velex & Duverger 2004,
//!   J. Mech. Des. 126:748–752, eq. (10) and Table 1:
//!   q_f = cos²β_L/E [L*(u_f/S_f)² + M*(u_f/S_f) + P*(1 + Q* tan²β_L)];
//! - contact, Lundberg 1939 for a line load w over a length l:
//!   q_c = 4(1−ν²)/(πE) [1.8864 + ln(l/(2 b_H))], b_H = √(8 w R_eq (1−ν²)/(πE)),
//!   evaluated at the design line load (a secant value; it is non-linear in w).
//!
//! The pair stiffness k'(s) = 1/(q_1 + q_2 + q_c) is tabulated over the roll
//! distance s from T1 and interpolated. For helical gears each slice is treated as
//! the transverse spur section it cuts (the "staggered spur slices" model). The
//! cantilever integrals of the table come from each profile's cumulated section
//! integrals ([`cantilever_compliance_tabulated`]), so a table on a moved centre
//! distance (the static start's datum iterations) costs no quadrature.

use super::geometry::GearPairGeometry;
use super::tooth::ToothProfile;

/// Table points along the path of contact.
const TABLE: usize = 161;

/// Elastic constants (Pa).
#[derive(Debug, Clone, Copy)]
pub struct Elastic {
    /// Young's modulus E (Pa).
    pub e: f64,
    /// Poisson's ratio ν.
    pub nu: f64,
}

impl Elastic {
    /// Plane-strain modulus E/(1−ν²) (Pa).
    pub fn e_plane_strain(&self) -> f64 {
        self.e / (1.0 - self.nu * self.nu)
    }
    /// Shear modulus E/(2(1+ν)) (Pa).
    pub fn g(&self) -> f64 {
        self.e / (2.0 * (1.0 + self.nu))
    }
}

/// Compliance terms of one tooth loaded at one radius (m²/N).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToothCompliance {
    /// Bending.
    pub bending: f64,
    /// Shear.
    pub shear: f64,
    /// Radial compression.
    pub compression: f64,
    /// Foundation (fillet + body).
    pub foundation: f64,
}

impl ToothCompliance {
    /// Sum of the terms (m²/N).
    pub fn total(&self) -> f64 {
        self.bending + self.shear + self.compression + self.foundation
    }
}

/// Coefficients (A…F) of L*, M*, P*, Q* in Sainsot et al. (2004), Table 1.
const SAINSOT: [[f64; 6]; 4] = [
    [-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045],
    [60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086],
    [-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236],
    [-6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904],
];

/// Sainsot's polynomial X*(h_fi, θ_f) = A/θ_f² + B h_fi² + C h_fi/θ_f + D/θ_f + E h_fi + F.
fn sainsot_poly(c: &[f64; 6], h: f64, theta: f64) -> f64 {
    c[0] / (theta * theta) + c[1] * h * h + c[2] * h / theta + c[3] / theta + c[4] * h + c[5]
}

/// Foundation compliance of Sainsot, Velex & Duverger (2004) (m²/N).
/// `u_f` = y_P − r_f, `s_f` = 2 r_f θ_f, `h_fi` = r_f / r_int, `beta_l` the load angle.
pub fn foundation_compliance(e: f64, u_f: f64, s_f: f64, h_fi: f64, theta_f: f64, beta_l: f64) -> f64 {
    let l = sainsot_poly(&SAINSOT[0], h_fi, theta_f);
    let m = sainsot_poly(&SAINSOT[1], h_fi, theta_f);
    let p = sainsot_poly(&SAINSOT[2], h_fi, theta_f);
    let q = sainsot_poly(&SAINSOT[3], h_fi, theta_f);
    let r = u_f / s_f;
    beta_l.cos().powi(2) / e * (l * r * r + m * r + p * (1.0 + q * beta_l.tan().powi(2)))
}

/// Lundberg's contact compliance (m²/N) for a line load `w` (N/m) over `length` (m)
/// between cylinders of equivalent radius `r_eq` (m), both of the same material.
pub fn lundberg_compliance(el: Elastic, w: f64, length: f64, r_eq: f64) -> f64 {
    let k = (1.0 - el.nu * el.nu) / (std::f64::consts::PI * el.e);
    let b_h = (8.0 * w * r_eq * k).sqrt();
    4.0 * k * (1.8864 + (length / (2.0 * b_h)).ln())
}

/// Bending, shear and compression compliances (m²/N) of a cantilever of half thickness
/// x and height y given by `section(t)` for t from `t0` (root) to `t1` (load point),
/// loaded along a line at angle `beta_l` to the perpendicular of the centre line that
/// meets the centre line at height `y_p` (Weber 1949; Cornell 1981 eqs. 3–5).
/// Trapezoid rule over `intervals` equal intervals of t (the direct quadrature; the
/// pair-stiffness table uses [`cantilever_compliance_tabulated`], and this for its
/// convergence checks).
pub fn cantilever_compliance(
    section: impl Fn(f64) -> (f64, f64),
    t0: f64,
    t1: f64,
    y_p: f64,
    beta_l: f64,
    el: Elastic,
    intervals: usize,
) -> (f64, f64, f64) {
    let (sb, cb) = beta_l.sin_cos();
    let ep = el.e_plane_strain();
    let g = el.g();
    let (mut qb, mut qs, mut qn) = (0.0, 0.0, 0.0);
    let mut prev = section(t0);
    for k in 1..=intervals {
        let t = t0 + (t1 - t0) * k as f64 / intervals as f64;
        let cur = section(t);
        let dy = cur.1 - prev.1;
        let w = cur.0 + prev.0; // full thickness 2x at the interval's midpoint
        let y = 0.5 * (cur.1 + prev.1);
        qb += 12.0 * cb * cb * (y_p - y).powi(2) / (ep * w * w * w) * dy;
        qs += 1.2 * cb * cb / (g * w) * dy;
        qn += sb * sb / (ep * w) * dy;
        prev = cur;
    }
    (qb, qs, qn)
}

/// Bending, shear and compression compliances (m²/N) of the cantilever of `profile`
/// from the root circle to the load radius `rc` (m), the load line at `beta_l` meeting
/// the centre line at height `y_p` (m): Cornell's integrals of
/// [`cantilever_compliance`] written on the profile's cumulated section integrals
/// ([`ToothProfile::section_integrals`], [`crate::gear::tooth::SECTION_INTERVALS`]
/// equal intervals from r_f to r_a, the last one ending at `rc`), with
/// (y_p − y)² = a² − 2aη + η², a = y_p − r_f, η = y − r_f. Same rule as the direct
/// quadrature on a grid that does not depend on `rc`.
pub fn cantilever_compliance_tabulated(
    profile: &ToothProfile,
    rc: f64,
    xy_c: (f64, f64),
    y_p: f64,
    beta_l: f64,
    el: Elastic,
) -> (f64, f64, f64) {
    let (sb, cb) = beta_l.sin_cos();
    let ep = el.e_plane_strain();
    let [s0, s1, s2, s3] = profile.section_integrals(rc, xy_c);
    let a = y_p - profile.rf;
    let qb = 12.0 * cb * cb / ep * (a * a * s0 - 2.0 * a * s1 + s2);
    let qs = 1.2 * cb * cb / el.g() * s3;
    let qn = sb * sb / ep * s3;
    (qb, qs, qn)
}

/// Weber–Banaschek cantilever and Sainsot foundation compliances of a tooth of
/// `profile` loaded at radius `rc` (m), with body bore radius `r_int` (m); the
/// cantilever terms by [`cantilever_compliance_tabulated`].
pub fn tooth_compliance(profile: &ToothProfile, el: Elastic, rc: f64, r_int: f64) -> ToothCompliance {
    let (xc, yc) = profile.xy(rc);
    let alpha_c = (profile.rb / rc).min(1.0).acos();
    let beta_l = alpha_c - profile.psi(rc);
    let y_p = yc + xc * beta_l.tan();
    let (qb, qs, qn) = cantilever_compliance_tabulated(profile, rc, (xc, yc), y_p, beta_l, el);
    let theta_f = profile.root_half_angle();
    let s_f = 2.0 * profile.rf * theta_f;
    let qf = foundation_compliance(el.e, y_p - profile.rf, s_f, profile.rf / r_int, theta_f, beta_l);
    ToothCompliance {
        bending: qb,
        shear: qs,
        compression: qn,
        foundation: qf,
    }
}

/// Tooth-pair stiffness per unit face width k'(s) (N/m²) tabulated along the path of contact.
#[derive(Debug, Clone)]
pub struct PairStiffness {
    s0: f64,
    s1: f64,
    k: Vec<f64>,
    /// Contact compliance used (at the design line load), per table point (m²/N).
    pub contact: Vec<f64>,
}

impl PairStiffness {
    /// Tabulates k'(s) over [s_A, s_E] for the design transverse line load `w` (N/m).
    pub fn new(pair: &GearPairGeometry, p1: &ToothProfile, p2: &ToothProfile, el: Elastic, w: f64) -> Self {
        let (s0, s1) = (pair.contact_start, pair.contact_end);
        let lt = pair.line_of_action_length;
        let r_int1 = 0.5 * pair.pinion.bore_diameter;
        let r_int2 = 0.5 * pair.gear.bore_diameter;
        let mut k = Vec::with_capacity(TABLE);
        let mut contact = Vec::with_capacity(TABLE);
        for i in 0..TABLE {
            let s = s0 + (s1 - s0) * i as f64 / (TABLE - 1) as f64;
            let rc1 = (p1.rb.powi(2) + s * s).sqrt();
            let rc2 = (p2.rb.powi(2) + (lt - s).powi(2)).sqrt();
            let q1 = tooth_compliance(p1, el, rc1, r_int1).total();
            let q2 = tooth_compliance(p2, el, rc2, r_int2).total();
            let r_eq = s * (lt - s) / lt;
            let qc = lundberg_compliance(el, w, pair.common_face_width, r_eq);
            contact.push(qc);
            k.push(1.0 / (q1 + q2 + qc));
        }
        PairStiffness { s0, s1, k, contact }
    }

    /// k'(s) (N/m²) by linear interpolation; 0 outside the path of contact.
    pub fn at(&self, s: f64) -> f64 {
        if s < self.s0 || s > self.s1 {
            return 0.0;
        }
        let f = (s - self.s0) / (self.s1 - self.s0) * (TABLE - 1) as f64;
        let i = (f.floor() as usize).min(TABLE - 2);
        let t = f - i as f64;
        self.k[i] * (1.0 - t) + self.k[i + 1] * t
    }
}
