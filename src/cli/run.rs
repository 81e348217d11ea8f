//! `gearsweep run [CONFIG] --speed-rad-s W [--torque-n-m T] [--spacing-mm S] [--json] [--history FILE.csv]`.

use anyhow::{Context, Result};
use gearsweep::dynamics::{run_case, CaseSpec, RunOptions};
use std::io::Write;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `gearsweep run`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Rig config (JSON); the built-in paper spur rig when left out.
    config: Option<PathBuf>,
    /// Pinion speed Ω₁ (rad/s); the config's operating speed by default.
    #[arg(long = "speed-rad-s", allow_negative_numbers = true)]
    speed_rad_s: Option<f64>,
    /// Brake torque C_r (N·m); the config's by default.
    #[arg(long = "torque-n-m", allow_negative_numbers = true)]
    torque_n_m: Option<f64>,
    /// Bearing spacing E_p (mm); the config's by default.
    #[arg(long = "spacing-mm", allow_negative_numbers = true)]
    spacing_mm: Option<f64>,
    /// Mesh periods simulated (overrides simulation.mesh_periods; the output window
    /// keeps its share).
    #[arg(long = "mesh-periods")]
    mesh_periods: Option<usize>,
    #[command(flatten)]
    backend: super::backend::BackendArgs,
    /// Write the time history of the output window as CSV.
    #[arg(long)]
    history: Option<PathBuf>,
    /// Print JSON instead of a summary.
    #[arg(long)]
    json: bool,
}

/// Runs `gearsweep run`.
pub fn run(a: Args) -> Result<ExitCode> {
    let mut cfg = super::load_config_quiet(a.config.as_deref())?;
    if let Some(n) = a.mesh_periods {
        cfg.simulation.set_mesh_periods(n);
    }
    let speed = a.speed_rad_s.unwrap_or(cfg.operating.speed_rad_s);
    let torque = a.torque_n_m.unwrap_or(cfg.operating.torque_n_m);
    let spacing = super::spacing_flag(&cfg, a.spacing_mm)?;
    let (mut backend, why) = a.backend.build_for_rig(&cfg)?;
    let spec = CaseSpec::new(&cfg, speed, torque, spacing);
    super::validate_with_flags(
        &spec.config,
        &[
            ("operating.speed_rad_s", "--speed-rad-s", a.speed_rad_s.is_some()),
            ("operating.torque_n_m", "--torque-n-m", a.torque_n_m.is_some()),
            ("shafts.bearing_spacing_mm", "--spacing-mm", a.spacing_mm.is_some()),
        ],
    )?;
    // The null-coefficient warning comes from the run itself (which gauges did not mesh).
    for w in spec.config.plausibility_warnings() {
        if !w.contains("null dynamic coefficients") {
            eprintln!("warning: {w}");
        }
    }
    let (r, hist) = run_case(
        &spec,
        backend.as_mut(),
        &RunOptions {
            history: a.history.is_some(),
            ..RunOptions::default()
        },
    );
    if let Some(path) = &a.history {
        let mut f = std::fs::File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
        let mut head = String::from("time_s,mesh_position,dte_um,mesh_force_n");
        for g in &r.gauges {
            head += &format!(",r_{g}");
        }
        // The journal bearings of the result (B1–B4; a linear support has no columns).
        for b in &r.bearings {
            let b = b.name.to_lowercase();
            head += &format!(",{b}_x_um,{b}_y_um");
        }
        writeln!(f, "{head}")?;
        for h in &hist {
            let mut line = format!("{},{},{},{}", h.time_s, h.mesh_position, h.dte_um, h.mesh_force_n);
            for v in h.root_stress_ratio.iter().chain(&h.journals_um) {
                line += &format!(",{v}");
            }
            writeln!(f, "{line}")?;
        }
    }
    let ok = r.status == "ok";
    for w in &r.warnings {
        eprintln!("warning: {w}");
    }
    if a.json {
        let mut v = serde_json::to_value(&r)?;
        if let Some(m) = v.as_object_mut() {
            m.insert("backend".into(), serde_json::Value::String(backend.name()));
            if a.backend.backend == "auto" {
                // Which backend auto chose and why (the default output keeps its keys).
                m.insert("backend_choice".into(), serde_json::Value::String(why));
            }
        }
        super::print_json(&v)?;
    } else {
        println!(
            "{} at {speed} rad/s, {torque} N·m, E_p = {spacing} mm: {}",
            cfg.name, r.status
        );
        println!("  backend: {}", backend.name());
        for (g, v) in r.gauges.iter().zip(&r.dynamic_coefficient) {
            if v.is_finite() {
                println!("  dynamic coefficient {g}: {v:.4}");
            } else {
                println!(
                    "  dynamic coefficient {g}: null (its tooth did not mesh in the output window: see the warning)"
                );
            }
        }
        println!(
            "  DTE rms {:.3} um, p2p {:.3} um; mesh force factor {:.3}",
            r.dte_rms_um, r.dte_peak_to_peak_um, r.mesh_force_factor
        );
        println!(
            "  min mesh force {:.0} N; contact loss share {:.4}{}",
            r.min_mesh_force_n,
            r.contact_loss_share,
            if r.contact_loss_share > 0.0 {
                " (the teeth separated: see the warning)"
            } else {
                ""
            }
        );
        for b in &r.bearings {
            println!(
                "  {}: eps {:.3}, attitude {:.1} deg, T {:.1} C, mu {:.4} Pa s, F {:.0} N at {:.1} deg to the base plane, h_min {:.1} um, orbit {:.2} um",
                b.name, b.eccentricity_ratio, b.attitude_angle_deg, b.temperature_c, b.viscosity_pa_s, b.force_n,
                b.force_angle_to_base_plane_deg, b.min_film_thickness_um, b.orbit_radius_um
            );
        }
        println!(
            "  Newton iterations mean {:.2} (max {}), {} step halvings, wall {:.2} s",
            r.newton_iterations_mean, r.newton_iterations_max, r.halvings, r.wall_time_s
        );
    }
    Ok(if ok { ExitCode::SUCCESS } else { ExitCode::from(1) })
}
