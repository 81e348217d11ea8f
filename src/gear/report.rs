//! The pair summary of `gearsweep geometry --json`: ISO 21771 geometry, contact
//! ratios and the model's mean mesh stiffness beside ISO 6336-1 c_γα (the JSON keys
//! are a contract; lengths in mm, angles in degrees, stiffnesses in N/(mm·µm)).

use super::iso6336::iso6336_stiffness;
use super::{quasi_static_analysis, GearGeometry, GearPairGeometry};
use crate::config::RigConfig;
use serde::Serialize;

/// One gear of the pair (mm).
#[derive(Debug, Clone, Serialize)]
pub struct GearReport {
    pub teeth: u32,
    pub reference_diameter_mm: f64,
    pub base_diameter_mm: f64,
    pub tip_diameter_mm: f64,
    pub root_diameter_mm: f64,
    pub operating_pitch_diameter_mm: f64,
    pub form_diameter_mm: f64,
    pub tip_thickness_normal_mm: f64,
}

impl From<&GearGeometry> for GearReport {
    fn from(g: &GearGeometry) -> Self {
        GearReport {
            teeth: g.teeth,
            reference_diameter_mm: g.reference_diameter * 1e3,
            base_diameter_mm: g.base_diameter * 1e3,
            tip_diameter_mm: g.tip_diameter * 1e3,
            root_diameter_mm: g.root_diameter * 1e3,
            operating_pitch_diameter_mm: g.operating_pitch_diameter * 1e3,
            form_diameter_mm: g.form_diameter * 1e3,
            tip_thickness_normal_mm: g.tip_thickness_normal * 1e3,
        }
    }
}

/// The gear pair: geometry (mm, degrees), contact ratios, mean mesh stiffness of the
/// thin-slice model at the config's torque (64 positions) and ISO 6336-1 method B
/// c_γα and c′ (N/(mm·µm)).
#[derive(Debug, Clone, Serialize)]
pub struct GeometryReport {
    pub name: String,
    pub pinion: GearReport,
    pub gear: GearReport,
    pub transverse_module_mm: f64,
    pub transverse_pressure_angle_deg: f64,
    pub operating_pressure_angle_deg: f64,
    pub centre_distance_mm: f64,
    pub shift_centre_distance_mm: f64,
    pub base_pitch_mm: f64,
    pub path_of_contact_mm: f64,
    pub transverse_contact_ratio: f64,
    pub overlap_ratio: f64,
    pub total_contact_ratio: f64,
    pub base_helix_angle_deg: f64,
    pub mean_mesh_stiffness_n_per_mm_um: f64,
    pub iso6336_c_gamma_n_per_mm_um: f64,
    pub iso6336_c_single_n_per_mm_um: f64,
    pub mesh_to_iso_ratio: f64,
}

/// Computes the pair summary of `cfg` (`gearsweep geometry`).
pub fn geometry_report(cfg: &RigConfig) -> crate::Result<GeometryReport> {
    let g = GearPairGeometry::from_config(&cfg.gears)?;
    let torque = cfg.operating.torque_n_m;
    let qs = quasi_static_analysis(cfg, torque, 64)?;
    let f_t = torque / (0.5 * g.gear.reference_diameter);
    let dedenda = [
        cfg.gears.pinion.dedendum_coefficient,
        cfg.gears.gear.dedendum_coefficient,
    ];
    let iso = iso6336_stiffness(&g, dedenda, f_t);
    Ok(GeometryReport {
        name: cfg.name.clone(),
        pinion: (&g.pinion).into(),
        gear: (&g.gear).into(),
        transverse_module_mm: g.transverse_module * 1e3,
        transverse_pressure_angle_deg: g.transverse_pressure_angle.to_degrees(),
        operating_pressure_angle_deg: g.operating_pressure_angle.to_degrees(),
        centre_distance_mm: g.centre_distance * 1e3,
        shift_centre_distance_mm: g.shift_centre_distance * 1e3,
        base_pitch_mm: g.base_pitch * 1e3,
        path_of_contact_mm: g.path_of_contact * 1e3,
        transverse_contact_ratio: g.transverse_contact_ratio,
        overlap_ratio: g.overlap_ratio,
        total_contact_ratio: g.total_contact_ratio(),
        base_helix_angle_deg: g.base_helix_angle.to_degrees(),
        mean_mesh_stiffness_n_per_mm_um: qs.mean_mesh_stiffness_n_per_mm_um,
        iso6336_c_gamma_n_per_mm_um: iso.c_gamma_alpha,
        iso6336_c_single_n_per_mm_um: iso.c_single,
        mesh_to_iso_ratio: qs.mean_mesh_stiffness_n_per_mm_um / iso.c_gamma_alpha,
    })
}
