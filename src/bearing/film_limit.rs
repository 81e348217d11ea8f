//! The smallest minimum film thickness h_min = c(1 − ε) a static equilibrium may have
//! and still count as hydrodynamic: below it the surface asperities of journal and bush
//! touch (mixed lubrication, wear), which the smooth-surface Reynolds model does not
//! describe, so the case fails with the film thickness as its reason.
//!
//! Default: the film parameter Λ = h_min / √(Rq_j² + Rq_b²) ≥ 3 for full-film
//! lubrication (Hamrock, Schmid & Jacobson, *Fundamentals of Machine Elements*, 3rd ed.,
//! § 8.8: Λ > 3 full film), with the rms roughness of a Gaussian surface Rq = √(π/2) Ra
//! and Ra = 0.4 µm for a ground journal, Ra = 0.8 µm for a fine-bored white-metal bush
//! (ISO 7902-3 asks ground journals Rz ≈ 1–4 µm and bushes of the same order):
//! h_lim = 3 · √(π/2) · √(0.4² + 0.8²) µm = 3.36 µm. It compares with ISO 7902-3
//! (DIN 31652-3) Table 2, 4–5 µm for journal diameters 63–160 mm at sliding speeds
//! below 3 m/s. `bearings.{pinion,gear}.min_film_thickness_um` sets another limit.

/// Ra of a ground steel journal (µm).
pub const JOURNAL_RA_UM: f64 = 0.4;
/// Ra of a fine-bored white-metal bush (µm).
pub const BUSH_RA_UM: f64 = 0.8;
/// Film parameter Λ of full-film lubrication.
pub const FULL_FILM_LAMBDA: f64 = 3.0;

/// Default limit on the static minimum film thickness (µm):
/// Λ · √(π/2) · √(Ra_j² + Ra_b²).
pub fn default_min_film_um() -> f64 {
    FULL_FILM_LAMBDA * (0.5 * std::f64::consts::PI).sqrt() * JOURNAL_RA_UM.hypot(BUSH_RA_UM)
}

/// How the default limit is made, for error messages.
pub fn default_limit_source() -> String {
    format!(
        "default Λ = {FULL_FILM_LAMBDA} on the combined roughness of a ground journal (Ra {JOURNAL_RA_UM} µm) and a bored bush (Ra {BUSH_RA_UM} µm)"
    )
}
