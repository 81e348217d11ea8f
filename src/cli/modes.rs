//! `gearsweep modes [CONFIG] [--bearing-stiffness-n-per-m K] [--spacing-mm S] [--count N] [--json]`
//! and the bare-shaft verification form `gearsweep modes --shaft pinion|gear --free-free [--elements N] --json`.

use anyhow::{bail, Result};
use gearsweep::config::RigConfig;
use gearsweep::shaft::campbell::campbell;
use gearsweep::shaft::modes::{generalized_eigen, MESH_ENERGY_THRESHOLD};
use gearsweep::shaft::rig_modes::{rig_modes, RigModes};
use gearsweep::shaft::{uniform_beam_matrices, HollowSection, Material, ModeKind, Rig, UniformBeam};
use serde::Serialize;
use std::f64::consts::TAU;
use std::path::PathBuf;
use std::process::ExitCode;

/// Which shaft for the bare-shaft form.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum ShaftArg {
    Pinion,
    Gear,
}

/// Arguments of `gearsweep modes`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Rig config (JSON); the built-in paper spur rig when left out.
    config: Option<PathBuf>,
    /// Linear isotropic stiffness of each journal bearing (N/m). The default 1e8 N/m
    /// is the order of a plain journal bearing of the paper rig at 1540 N·m
    /// (≈ 3·W/c with W ≈ 2.6 kN per bearing, c = 55–75 µm).
    #[arg(long, default_value_t = 1e8)]
    bearing_stiffness_n_per_m: f64,
    /// Bearing spacing E_p (mm); the config's when left out (640 or 320 in the paper).
    #[arg(long)]
    spacing_mm: Option<f64>,
    /// Number of elastic modes to report.
    #[arg(long, default_value_t = 15)]
    count: usize,
    /// Tooth critical speeds are listed up to this pinion speed (rad/s).
    #[arg(long, default_value_t = 1000.0)]
    max_speed_rad_s: f64,
    /// Write the Campbell diagram (0–700 rad/s, gyroscopic terms) as CSV, SVG and PNG into this folder.
    #[arg(long)]
    campbell: Option<PathBuf>,
    /// Bare-shaft verification: this shaft alone, uniform, no gear body or lumped parts.
    #[arg(long, value_enum, requires = "free_free")]
    shaft: Option<ShaftArg>,
    /// Free-free boundary conditions (with --shaft).
    #[arg(long, requires = "shaft")]
    free_free: bool,
    /// Elements of the bare shaft (with --shaft).
    #[arg(long, default_value_t = 40)]
    elements: usize,
    /// Print JSON instead of a table.
    #[arg(long)]
    json: bool,
}

/// Runs `gearsweep modes`.
pub fn run(a: Args) -> Result<ExitCode> {
    let cfg = super::load_config(a.config.as_deref())?;
    if let Some(s) = a.shaft {
        return bare_shaft(&cfg, s, a.elements, a.count, a.json);
    }
    if !(a.bearing_stiffness_n_per_m.is_finite() && a.bearing_stiffness_n_per_m > 0.0) {
        bail!(
            "--bearing-stiffness-n-per-m must be a positive number of N/m, got {}",
            a.bearing_stiffness_n_per_m
        );
    }
    if a.count == 0 {
        bail!("--count must be ≥ 1");
    }
    let spacing = super::spacing_flag(&cfg, a.spacing_mm)?;
    let z1 = cfg.gears.pinion.teeth;
    let RigModes {
        rig,
        modes,
        all,
        report: out,
    } = rig_modes(&cfg, a.bearing_stiffness_n_per_m, spacing, a.count, a.max_speed_rad_s)?;
    let (torque, normal_stiffness) = (
        out.mesh_stiffness.torque_n_m,
        out.mesh_stiffness.normal_stiffness_n_per_m,
    );
    if let Some(dir) = &a.campbell {
        let shares: Vec<f64> = all.iter().map(|m| m.mesh_energy_share).collect();
        write_campbell(&rig, &modes, &shares, dir, &cfg, spacing, z1)?;
    }
    if a.json {
        super::print_json(&out)?;
    } else {
        println!(
            "{} — modes at E_p = {} mm, bearings {:.3e} N/m, mesh K̄_M at {} N·m (normal stiffness {:.3e} N/m), {} DOFs, {} rigid-body mode(s)",
            out.name, spacing, a.bearing_stiffness_n_per_m, torque, normal_stiffness, out.dofs, out.rigid_body_modes
        );
        println!(
            "{:>4}{:>12}  {:<10}{:>8}{:>9}{:>7}{:>9}",
            "#", "f (Hz)", "kind", "mesh", "pinion", "gear", "ω₁ crit"
        );
        for (i, m) in out.modes.iter().enumerate() {
            println!(
                "{:>4}{:>12.2}  {:<10}{:>8.3}{:>9.2}{:>7.2}{:>9.1}",
                i + 1,
                m.frequency_hz,
                format!("{:?}", m.kind).to_lowercase(),
                m.mesh_energy_share,
                m.shaft_energy_share.pinion,
                m.shaft_energy_share.gear,
                TAU * m.frequency_hz / z1 as f64
            );
        }
        println!(
            "tooth critical speeds (mesh-energy share ≥ {}): {:?} rad/s",
            MESH_ENERGY_THRESHOLD,
            out.tooth_critical_speeds_rad_s
                .iter()
                .map(|w| (w * 10.0).round() / 10.0)
                .collect::<Vec<_>>()
        );
    }
    Ok(ExitCode::SUCCESS)
}

fn write_campbell(
    rig: &Rig,
    modes: &gearsweep::shaft::Modes,
    mesh_shares: &[f64],
    dir: &std::path::Path,
    cfg: &RigConfig,
    spacing: f64,
    z1: u32,
) -> Result<()> {
    std::fs::create_dir_all(dir)?;
    let speeds: Vec<f64> = (0..=70).map(|i| 10.0 * i as f64).collect();
    // Lines up to 1.15× the mesh frequency at 700 rad/s.
    let fmax = 1.15 * z1 as f64 * 700.0 / TAU;
    let w = modes.omega();
    let lines = (0..w.len())
        .filter(|&i| !modes.is_rigid_body(i) && w[i] / TAU < fmax)
        .count()
        + 2;
    let mut cb = campbell(rig, modes, &speeds, lines, lines + 30);
    cb.mesh_energy_share = mesh_shares.iter().take(lines).copied().collect();
    let stem = format!("campbell-{}-{}mm", cfg.name, spacing);
    let title = format!("{}: Campbell diagram, E_p = {} mm", cfg.name, spacing);
    cb.write_csv(&dir.join(format!("{stem}.csv")))?;
    cb.write_plot(&dir.join(format!("{stem}.svg")), &title)?;
    cb.write_plot(&dir.join(format!("{stem}.png")), &title)?;
    eprintln!("wrote {}/{stem}.{{csv,svg,png}}", dir.display());
    Ok(())
}

#[derive(Serialize)]
struct Compared {
    fe_hz: f64,
    closed_form_hz: f64,
    error_percent: f64,
}

#[derive(Serialize)]
struct BendingCompared {
    fe_hz: f64,
    timoshenko_hz: f64,
    euler_bernoulli_hz: f64,
    error_percent: f64,
}

#[derive(Serialize)]
struct ShaftOut {
    shaft: &'static str,
    boundary: &'static str,
    elements: usize,
    length_mm: f64,
    outer_diameter_mm: f64,
    inner_diameter_mm: f64,
    shear_coefficient: f64,
    rigid_body_modes: usize,
    frequencies_hz: Vec<f64>,
    kinds: Vec<ModeKind>,
    bending: Vec<BendingCompared>,
    axial: Vec<Compared>,
    torsional: Vec<Compared>,
}

fn bare_shaft(cfg: &RigConfig, which: ShaftArg, elements: usize, count: usize, json: bool) -> Result<ExitCode> {
    if !(1..=2000).contains(&elements) {
        bail!("--elements must lie in [1, 2000], got {elements}");
    }
    let (name, sc) = match which {
        ShaftArg::Pinion => ("pinion", &cfg.shafts.pinion),
        ShaftArg::Gear => ("gear", &cfg.shafts.gear),
    };
    let (Some(outer_mm), Some(inner_mm)) = (sc.outer_diameter_mm, sc.inner_diameter_mm) else {
        bail!("the bare-shaft check compares a uniform shaft with closed forms: shafts.{name} is stepped (sections)");
    };
    let section = HollowSection {
        outer_diameter: outer_mm * 1e-3,
        inner_diameter: inner_mm * 1e-3,
    };
    let material = Material::from_config(&cfg.material);
    let beam = UniformBeam {
        length: sc.length_mm * 1e-3,
        section,
        material,
    };
    let (m, k) = uniform_beam_matrices(&beam, elements);
    let d = m.nrows();
    let modes = generalized_eigen(&m, &k)?;
    let w = modes.omega();
    // Kind by kinetic-energy share per DOF type.
    let kind = |i: usize| -> ModeKind {
        let phi = modes.shapes.column(i);
        let mphi = &m * phi;
        let mut s = [0.0; 3];
        for dof in 0..d {
            s[match dof % 6 {
                2 => 2,
                5 => 1,
                _ => 0,
            }] += phi[dof] * mphi[dof];
        }
        let t: f64 = s.iter().sum();
        if modes.is_rigid_body(i) {
            ModeKind::RigidBody
        } else if s[0] / t > 0.5 {
            ModeKind::Bending
        } else if s[1] / t > 0.5 {
            ModeKind::Torsional
        } else {
            ModeKind::Axial
        }
    };
    let kinds: Vec<ModeKind> = (0..w.len()).map(kind).collect();
    let pick = |kd: ModeKind| -> Vec<f64> { (0..w.len()).filter(|&i| kinds[i] == kd).map(|i| w[i] / TAU).collect() };
    let bend = pick(ModeKind::Bending);
    let tim = beam.timoshenko_free_free(4);
    let pct = |a: f64, b: f64| 100.0 * (a - b) / b;
    // Bending modes come in equal pairs (x–z and y–z planes).
    let bending = (0..4)
        .filter(|&j| 2 * j < bend.len() && j < tim.len())
        .map(|j| BendingCompared {
            fe_hz: bend[2 * j],
            timoshenko_hz: tim[j] / TAU,
            euler_bernoulli_hz: beam.euler_bernoulli_free_free(j + 1) / TAU,
            error_percent: pct(bend[2 * j], tim[j] / TAU),
        })
        .collect();
    let cmp = |fe: Vec<f64>, f: &dyn Fn(usize) -> f64| -> Vec<Compared> {
        fe.iter()
            .take(4)
            .enumerate()
            .map(|(j, &x)| Compared {
                fe_hz: x,
                closed_form_hz: f(j + 1) / TAU,
                error_percent: pct(x, f(j + 1) / TAU),
            })
            .collect()
    };
    let elastic: Vec<usize> = (0..w.len()).filter(|&i| !modes.is_rigid_body(i)).take(count).collect();
    let out = ShaftOut {
        shaft: name,
        boundary: "free-free",
        elements,
        length_mm: sc.length_mm,
        outer_diameter_mm: outer_mm,
        inner_diameter_mm: inner_mm,
        shear_coefficient: section.shear_coefficient(material.poisson_ratio),
        rigid_body_modes: modes.rigid_body_count(),
        frequencies_hz: elastic.iter().map(|&i| w[i] / TAU).collect(),
        kinds: elastic.iter().map(|&i| kinds[i]).collect(),
        bending,
        axial: cmp(pick(ModeKind::Axial), &|n| beam.axial_free_free(n)),
        torsional: cmp(pick(ModeKind::Torsional), &|n| beam.torsional_free_free(n)),
    };
    if json {
        super::print_json(&out)?;
    } else {
        println!(
            "{name} shaft alone, free-free, {elements} elements, {} rigid-body modes (κ = {:.4}, Hutchinson 2001)",
            out.rigid_body_modes, out.shear_coefficient
        );
        println!("{:<12}{:>12}{:>16}{:>10}", "mode", "FE (Hz)", "closed (Hz)", "err (%)");
        for (j, b) in out.bending.iter().enumerate() {
            println!(
                "{:<12}{:>12.3}{:>16.3}{:>10.4}",
                format!("bending {}", j + 1),
                b.fe_hz,
                b.timoshenko_hz,
                b.error_percent
            );
        }
        for (label, v) in [("axial", &out.axial), ("torsion", &out.torsional)] {
            for (j, c) in v.iter().enumerate() {
                println!(
                    "{:<12}{:>12.3}{:>16.3}{:>10.4}",
                    format!("{label} {}", j + 1),
                    c.fe_hz,
                    c.closed_form_hz,
                    c.error_percent
                );
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
