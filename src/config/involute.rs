//! Cylindrical gear pair geometry after ISO 21771:2007 (formerly DIN 3960).
//!
//! It lives in the config layer because it is what the config's numbers mean as
//! involute teeth: [`RigConfig::validate`](super::RigConfig::validate) refuses a pair
//! that does not make teeth (undercut, pointed, interfering, ε_α < 1) by computing it,
//! and the mesh physics (`crate::gear`, which re-exports it as `gear::geometry`) builds on it.
//!
//! All quantities are SI (metres, radians) unless a name says otherwise.
//! Sources of the formulas: ISO 21771:2007 §4–5 (reference, base, tip, root
//! diameters; transverse quantities from the normal ones), §5.2 (operating
//! pressure angle from the centre distance), §6 (path of contact, contact
//! ratios); the form-circle (undercut) formula is ISO 21771 §5.5 / DIN 3960 §3.6.

use crate::config::{ConfigError, GearPairConfig};
use std::f64::consts::PI;

/// Involute function inv α = tan α − α.
pub fn inv(alpha: f64) -> f64 {
    alpha.tan() - alpha
}

/// Inverse of the involute function by Newton's method (|error| < 1e-14 rad for α < 80°).
pub fn inv_inverse(value: f64) -> f64 {
    // Starting value from the series inv α ≈ α³/3.
    let mut a = (3.0 * value).cbrt().min(1.3);
    for _ in 0..60 {
        let f = inv(a) - value;
        let df = a.tan().powi(2); // d(inv α)/dα = tan² α
        let step = f / df;
        a -= step;
        if step.abs() < 1e-15 {
            break;
        }
    }
    a
}

/// Geometry of one gear of the pair (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct GearGeometry {
    /// Number of teeth.
    pub teeth: u32,
    /// Profile shift coefficient x.
    pub profile_shift: f64,
    /// Face width b (m).
    pub face_width: f64,
    /// Reference diameter d = z m_t (m).
    pub reference_diameter: f64,
    /// Base diameter d_b = d cos α_t (m).
    pub base_diameter: f64,
    /// Tip diameter d_a = d + 2 m_n (h_a* + x) (m).
    pub tip_diameter: f64,
    /// Root diameter d_f = d − 2 m_n (h_f* − x) (m).
    pub root_diameter: f64,
    /// Operating pitch diameter d_w = 2 a_w z/(z1+z2) (m).
    pub operating_pitch_diameter: f64,
    /// Diameter where the generated involute starts (form circle) (m).
    pub form_diameter: f64,
    /// Normal tooth thickness at the tip circle (m).
    pub tip_thickness_normal: f64,
    /// Bore diameter of the body (m).
    pub bore_diameter: f64,
    /// Generating rack: dedendum (tool addendum) h_fP (m).
    pub rack_dedendum: f64,
    /// Generating rack: tip radius ρ_fP (m).
    pub rack_tip_radius: f64,
}

impl GearGeometry {
    /// Reference radius (m).
    pub fn r(&self) -> f64 {
        0.5 * self.reference_diameter
    }
    /// Base radius (m).
    pub fn rb(&self) -> f64 {
        0.5 * self.base_diameter
    }
    /// Tip radius (m).
    pub fn ra(&self) -> f64 {
        0.5 * self.tip_diameter
    }
    /// Root radius (m).
    pub fn rf(&self) -> f64 {
        0.5 * self.root_diameter
    }
    /// Roll length √(r_a² − r_b²) from the base tangent point to the tip (m).
    pub fn tip_roll_length(&self) -> f64 {
        (self.ra().powi(2) - self.rb().powi(2)).sqrt()
    }
}

/// Geometry of the pair at the operating centre distance (SI units).
#[derive(Debug, Clone, PartialEq)]
pub struct GearPairGeometry {
    /// Normal module m_n (m).
    pub normal_module: f64,
    /// Transverse module m_t = m_n / cos β (m).
    pub transverse_module: f64,
    /// Normal pressure angle α_n (rad).
    pub normal_pressure_angle: f64,
    /// Transverse pressure angle α_t (rad).
    pub transverse_pressure_angle: f64,
    /// Helix angle β (rad).
    pub helix_angle: f64,
    /// Base helix angle β_b (rad), sin β_b = sin β cos α_n.
    pub base_helix_angle: f64,
    /// Operating centre distance a_w (m).
    pub centre_distance: f64,
    /// Centre distance implied by the profile-shift sum (no backlash) (m).
    pub shift_centre_distance: f64,
    /// Operating transverse pressure angle α_wt (rad), cos α_wt = a cos α_t / a_w.
    pub operating_pressure_angle: f64,
    /// Transverse base pitch p_bt = π m_t cos α_t (m).
    pub base_pitch: f64,
    /// Length of the line of action between the base tangent points T1T2 = a_w sin α_wt (m).
    pub line_of_action_length: f64,
    /// Roll distance from T1 where contact starts (gear tip), s_A (m).
    pub contact_start: f64,
    /// Roll distance from T1 where contact ends (pinion tip), s_E (m).
    pub contact_end: f64,
    /// Length of path of contact g_α = s_E − s_A (m).
    pub path_of_contact: f64,
    /// Common face width (m), the faces being centred on each other.
    pub common_face_width: f64,
    /// Transverse contact ratio ε_α = g_α / p_bt.
    pub transverse_contact_ratio: f64,
    /// Overlap ratio ε_β = b sin β / (π m_n).
    pub overlap_ratio: f64,
    /// Pinion (1) and gear (2).
    pub pinion: GearGeometry,
    /// The driven gear.
    pub gear: GearGeometry,
}

impl GearPairGeometry {
    /// Total contact ratio ε_γ = ε_α + ε_β.
    pub fn total_contact_ratio(&self) -> f64 {
        self.transverse_contact_ratio + self.overlap_ratio
    }

    /// Computes the pair geometry from a config, checking undercut, pointed teeth,
    /// interference and the contact ratio. Errors name the config key.
    pub fn from_config(c: &GearPairConfig) -> Result<Self, ConfigError> {
        let mn = c.normal_module_mm * 1e-3;
        let an = c.normal_pressure_angle_deg.to_radians();
        let beta = c.helix_angle_deg.to_radians();
        let mt = mn / beta.cos();
        let at = (an.tan() / beta.cos()).atan();
        let beta_b = (beta.sin() * an.cos()).asin();
        let z1 = c.pinion.teeth as f64;
        let z2 = c.gear.teeth as f64;
        let a_ref = 0.5 * mt * (z1 + z2);
        // Operating pressure angle from the given centre distance (ISO 21771 eq. 5.2).
        let aw = c.centre_distance_mm * 1e-3;
        let cos_awt = a_ref * at.cos() / aw;
        if cos_awt.is_nan() || cos_awt.abs() >= 1.0 {
            return Err(ConfigError::invalid(
                "gears.centre_distance_mm",
                c.centre_distance_mm,
                format!("no operating pressure angle: a·cos α_t/a_w = {cos_awt:.4} must lie in (−1, 1)"),
            ));
        }
        let awt = cos_awt.acos();
        // Centre distance implied by the shift sum (zero-backlash mesh, ISO 21771 eq. 5.6).
        let inv_wt0 = inv(at) + 2.0 * (c.pinion.profile_shift + c.gear.profile_shift) * an.tan() / (z1 + z2);
        let awt0 = inv_inverse(inv_wt0);
        let a_shift = a_ref * at.cos() / awt0.cos();

        let frame = PairFrame {
            mn,
            mt,
            an,
            at,
            beta,
            aw,
            z_sum: z1 + z2,
        };
        let pinion = one_gear(&c.pinion, "pinion", &frame)?;
        let gear = one_gear(&c.gear, "gear", &frame)?;

        // Path of contact along the line of action (ISO 21771 §6.1).
        let t1t2 = aw * awt.sin();
        let s_end = pinion.tip_roll_length();
        let s_start = t1t2 - gear.tip_roll_length();
        // Interference: contact must stay on the generated involutes of both gears.
        let s_form1 = ((0.5 * pinion.form_diameter).powi(2) - pinion.rb().powi(2))
            .max(0.0)
            .sqrt();
        let s_form2 = t1t2 - ((0.5 * gear.form_diameter).powi(2) - gear.rb().powi(2)).max(0.0).sqrt();
        if s_start < s_form1 - 1e-9 {
            return Err(ConfigError::invalid(
                "gears.gear.addendum_coefficient",
                c.gear.addendum_coefficient,
                format!(
                    "tip interference: the gear tip reaches the pinion below its form circle (start of contact {:.3} mm < form roll length {:.3} mm)",
                    s_start * 1e3,
                    s_form1 * 1e3
                ),
            ));
        }
        if s_end > s_form2 + 1e-9 {
            return Err(ConfigError::invalid(
                "gears.pinion.addendum_coefficient",
                c.pinion.addendum_coefficient,
                format!(
                    "tip interference: the pinion tip reaches the gear below its form circle (end of contact {:.3} mm > {:.3} mm)",
                    s_end * 1e3,
                    s_form2 * 1e3
                ),
            ));
        }
        let g_alpha = s_end - s_start;
        let pbt = PI * mt * at.cos();
        let eps_a = g_alpha / pbt;
        let b = pinion.face_width.min(gear.face_width);
        let eps_b = b * beta.sin() / (PI * mn);
        if eps_a < 1.0 {
            return Err(ConfigError::invalid(
                "gears.centre_distance_mm",
                c.centre_distance_mm,
                format!("transverse contact ratio ε_α = {eps_a:.4} must be ≥ 1 (teeth would lose contact)"),
            ));
        }
        Ok(GearPairGeometry {
            normal_module: mn,
            transverse_module: mt,
            normal_pressure_angle: an,
            transverse_pressure_angle: at,
            helix_angle: beta,
            base_helix_angle: beta_b,
            centre_distance: aw,
            shift_centre_distance: a_shift,
            operating_pressure_angle: awt,
            base_pitch: pbt,
            line_of_action_length: t1t2,
            contact_start: s_start,
            contact_end: s_end,
            path_of_contact: g_alpha,
            common_face_width: b,
            transverse_contact_ratio: eps_a,
            overlap_ratio: eps_b,
            pinion,
            gear,
        })
    }
}

/// The pair's quantities one gear's geometry needs (SI: m, rad).
#[derive(Clone, Copy)]
struct PairFrame {
    /// Normal module.
    mn: f64,
    /// Transverse module.
    mt: f64,
    /// Normal pressure angle.
    an: f64,
    /// Transverse pressure angle.
    at: f64,
    /// Helix angle at the reference diameter.
    beta: f64,
    /// Operating centre distance.
    aw: f64,
    /// z₁ + z₂.
    z_sum: f64,
}

/// One gear's circles, form diameter and tip thickness (ISO 21771 §5.4–5.5), with the
/// undercut, pointed-tooth, root and bore checks naming `gears.{key}.…`.
fn one_gear(g: &crate::config::GearConfig, key: &str, f: &PairFrame) -> Result<GearGeometry, ConfigError> {
    let PairFrame {
        mn,
        mt,
        an,
        at,
        beta,
        aw,
        z_sum,
    } = *f;
    let z = g.teeth as f64;
    let d = z * mt;
    let db = d * at.cos();
    let da = d + 2.0 * mn * (g.addendum_coefficient + g.profile_shift);
    let df = d - 2.0 * mn * (g.dedendum_coefficient - g.profile_shift);
    let h_fp = g.dedendum_coefficient * mn;
    let rho_fp = g.rack_tip_radius_coefficient * mn;
    // Form circle: end of the generated involute (ISO 21771 §5.5). A negative
    // bracket means the rack's straight flank reaches below the interference point: undercut.
    let bracket = d * at.sin() - 2.0 * (h_fp - g.profile_shift * mn - rho_fp * (1.0 - an.sin())) / at.sin();
    if bracket < 0.0 {
        return Err(ConfigError::invalid(
            format!("gears.{key}.profile_shift"),
            g.profile_shift,
            format!(
                "undercut: the generating rack cuts below the base circle (form-circle term {:.3} mm < 0); raise the profile shift or the number of teeth",
                bracket * 1e3
            ),
        ));
    }
    let d_ff = (db * db + bracket * bracket).sqrt();
    // Tip thickness (ISO 21771 §5.4): s_at = d_a (s_t/d + inv α_t − inv α_at).
    let st = mt * (0.5 * PI + 2.0 * g.profile_shift * an.tan());
    let aat = (db / da).acos();
    let sat = da * (st / d + inv(at) - inv(aat));
    let beta_a = (beta.tan() * da / d).atan();
    let san = sat * beta_a.cos();
    if san <= 0.0 {
        return Err(ConfigError::invalid(
            format!("gears.{key}.addendum_coefficient"),
            g.addendum_coefficient,
            format!("pointed teeth: normal tip thickness {:.3} mm must be > 0", san * 1e3),
        ));
    }
    if df <= 0.0 {
        return Err(ConfigError::invalid(
            format!("gears.{key}.dedendum_coefficient"),
            g.dedendum_coefficient,
            "root diameter must be positive",
        ));
    }
    let bore = g.bore_diameter_mm * 1e-3;
    if bore >= df {
        return Err(ConfigError::invalid(
            format!("gears.{key}.bore_diameter_mm"),
            g.bore_diameter_mm,
            format!("bore must be smaller than the root diameter {:.3} mm", df * 1e3),
        ));
    }
    Ok(GearGeometry {
        teeth: g.teeth,
        profile_shift: g.profile_shift,
        face_width: g.face_width_mm * 1e-3,
        reference_diameter: d,
        base_diameter: db,
        tip_diameter: da,
        root_diameter: df,
        operating_pitch_diameter: 2.0 * aw * z / z_sum,
        form_diameter: d_ff,
        tip_thickness_normal: san,
        bore_diameter: bore,
        rack_dedendum: h_fp,
        rack_tip_radius: rho_fp,
    })
}
