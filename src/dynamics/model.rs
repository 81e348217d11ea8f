//! One case of the coupled model (paper eq. 1): the assembled rig, its linear
//! matrices, the external forces, the mesh element and the four main supports (journal
//! bearings, or linear supports in the linear part: see [`CaseModel::journal`]).

use super::DynamicsError;
use crate::bearing::{Bearing, Lubricant};
use crate::config::RigConfig;
use crate::gear::MeshModel;
use crate::shaft::{Rig, ShaftId};
use nalgebra::{DMatrix, DVector};

/// Number of nonlinear DOFs: 12 of the mesh element and (u_x, u_y) of four bearings.
pub const NONLINEAR_DOFS: usize = 20;

/// What one case is: a config and the values of the swept parameters.
#[derive(Debug, Clone)]
pub struct CaseSpec {
    /// The rig (its `operating` and `shafts.bearing_spacing_mm` are the case's).
    pub config: RigConfig,
}

impl CaseSpec {
    /// A case of `config` at pinion speed `speed_rad_s`, brake torque `torque_n_m`,
    /// bearing spacing `spacing_mm`.
    pub fn new(config: &RigConfig, speed_rad_s: f64, torque_n_m: f64, spacing_mm: f64) -> Self {
        let mut c = config.clone();
        c.operating.speed_rad_s = speed_rad_s;
        c.operating.torque_n_m = torque_n_m;
        c.shafts.bearing_spacing_mm = spacing_mm;
        CaseSpec { config: c }
    }
}

/// The assembled linear part and the nonlinear elements of one case.
#[derive(Debug, Clone)]
pub struct CaseModel {
    /// The case's config.
    pub config: RigConfig,
    /// Shafts, lumped parts, DOF map.
    pub rig: Rig,
    /// Mesh element (geometry updated from the rigid-body datum X_R after the static start).
    pub mesh: MeshModel,
    /// M = M_S + M_I.
    pub mass: DMatrix<f64>,
    /// K_S + K_C (the mesh and the bearings are nonlinear and kept apart).
    pub stiffness: DMatrix<f64>,
    /// K_C alone (for the −K_C X_R term), with the linear main supports' springs.
    pub stiffness_couplings: DMatrix<f64>,
    /// C (modal damping of the shaft–gear–mesh subsystem, dampers of the linear and
    /// extra supports) + Ω₁ G (gyroscopic).
    pub damping: DMatrix<f64>,
    /// Constant external forces: motor and brake torques, weights (N, N·m).
    pub forces: DVector<f64>,
    /// Global DOFs: 12 of the mesh element, then (u_x, u_y) of bearings 1–4.
    pub nonlinear_dofs: [usize; NONLINEAR_DOFS],
    /// The four bearings (grooves opposite their static loads once known); at a linear
    /// main support a nominal bearing that is never evaluated.
    pub bearings: [Bearing; 4],
    /// Which of supports 1–4 (B1, B2 pinion, B3, B4 gear) are journal bearings
    /// (Reynolds every step). The others are linear bearings (`shafts.*.supports`):
    /// their stiffness is in K_C and their damping in C, like an extra support at the
    /// bearing station; their slot sends no Reynolds query (zero film force and
    /// Jacobian), and the outputs list only the journal bearings.
    pub journal: [bool; 4],
    /// Journal speeds of bearings 1–4 (rad/s, signed).
    pub bearing_speeds: [f64; 4],
    /// Lubricant.
    pub lubricant: Lubricant,
    /// Pinion speed Ω₁ (rad/s).
    pub speed: f64,
    /// Brake torque C_r (N·m).
    pub torque: f64,
}

impl CaseModel {
    /// Assembles the case: rig matrices, modal damping at the averaged mesh, torques
    /// and weights, bearings (grooves provisionally opposite the mesh-force reaction).
    pub fn new(spec: &CaseSpec) -> Result<Self, DynamicsError> {
        let cfg = &spec.config;
        cfg.validate().map_err(crate::Error::from)?;
        let speed = cfg.operating.speed_rad_s;
        let torque = cfg.operating.torque_n_m;
        if speed <= 0.0 {
            return Err(DynamicsError::Input {
                key: "operating.speed_rad_s".into(),
                value: speed,
                rule: "the dynamic run needs a pinion speed > 0".into(),
            });
        }
        let rig = Rig::from_config(cfg)?;
        // The mesh at the rigid datum depends on gears, material and torque only: shared
        // (keyed by the exact text of those inputs; uncached if they do not serialise).
        let build = || {
            let mesh = MeshModel::new(cfg, torque).map_err(crate::Error::from)?;
            let (kbar, fbar) = mesh.averaged_matrices(64).map_err(crate::Error::from)?;
            Ok::<_, DynamicsError>((mesh, kbar, fbar))
        };
        let at_datum = match serde_json::to_string(&(&cfg.gears, &cfg.material)) {
            Ok(inputs) => {
                let mut key = super::shared_setup::Digest::default();
                key.text(&inputs);
                key.word(torque.to_bits());
                super::shared_setup::mesh_at_datum().get_or_compute(key.key(), build)?
            }
            Err(_) => std::sync::Arc::new(build()?),
        };
        let (mesh, kbar) = (at_datum.0.clone(), at_datum.1);
        let n = rig.dof_count();
        let zeta = cfg.simulation.modal_damping_ratio;
        // C of (M, K_S + K̄_M + K_C, ζ) does not depend on the speed: shared across a sweep.
        let ksub = rig.subsystem_stiffness(&kbar);
        let modal = super::shared_setup::modal_damping()
            .get_or_compute(super::shared_setup::Key::new(&[&rig.mass, &ksub], &[zeta]), || {
                crate::shaft::damping::modal_damping(&rig.mass, &ksub, zeta)
            })
            .map_err(crate::Error::from)?;
        drop(ksub);
        let mut damping = (*modal).clone();
        damping += &rig.gyroscopic * speed;
        // Dampers of the extra linear supports (to ground), beside the modal damping.
        for e in rig.shafts.iter().flat_map(|s| &s.extra_supports) {
            e.add_damping(&mut damping);
        }
        // Linear main supports: ground springs in K_C and dampers in C, as the extra
        // supports (not in the modal subsystem above: they stand where journal bearings
        // would, which are not in it either).
        let mut stiffness_couplings = rig.stiffness_couplings.clone();
        for l in rig.shafts.iter().flat_map(|s| s.main_supports.iter().flatten()) {
            l.add_stiffness(&mut stiffness_couplings);
            l.add_damping(&mut damping);
        }
        let journal: [bool; 4] = std::array::from_fn(|b| rig.shafts[b / 2].main_supports[b % 2].is_none());
        let stiffness = &rig.stiffness_shafts + &stiffness_couplings;

        // External forces: motor torque T1 = C_r z1/z2 (+z), brake torque +C_r on the
        // gear line (it turns towards −z), weights −g M 1_y.
        let mut forces = DVector::zeros(n);
        let [z1, z2] = rig.teeth;
        forces[rig.machine_dof(ShaftId::Pinion)] += torque * z1 as f64 / z2 as f64;
        forces[rig.machine_dof(ShaftId::Gear)] += torque;
        let mut ones_y = DVector::zeros(n);
        for s in &rig.shafts {
            for i in 0..s.node_z.len() {
                ones_y[s.node_dofs(i)[1]] = 1.0;
            }
        }
        forces -= &rig.mass * ones_y * cfg.simulation.gravity_m_s2;

        let mesh_dofs = rig.mesh_dofs();
        let bdofs = rig.bearing_node_dofs();
        let nonlinear_dofs: [usize; NONLINEAR_DOFS] = std::array::from_fn(|i| {
            if i < 12 {
                mesh_dofs[i]
            } else {
                bdofs[(i - 12) / 2][(i - 12) % 2]
            }
        });

        // Provisional grooves: opposite the reaction of the mesh force (pinion bearings
        // carry −F along d, gear bearings +F along d), refined after the static start.
        let a = mesh.geometry.operating_pressure_angle;
        let d = [a.sin(), a.cos()];
        let make = |i: usize, load: [f64; 2]| -> Result<Bearing, DynamicsError> {
            let angle = load[1].atan2(load[0]) + std::f64::consts::PI;
            if !journal[i] {
                // Never evaluated: any valid geometry (D 100 mm, L 50 mm, c 100 µm).
                return Ok(Bearing::new(
                    format!("{} (linear support)", bearing_name(i)),
                    0.1,
                    0.05,
                    1e-4,
                    angle,
                    0.0,
                    0.0,
                )?);
            }
            let bc = cfg.bearings.journal(i / 2);
            Ok(Bearing::from_config(bearing_name(i), bc, angle)?)
        };
        let bearings = [
            make(0, [-d[0], -d[1]])?,
            make(1, [-d[0], -d[1]])?,
            make(2, [d[0], d[1]])?,
            make(3, [d[0], d[1]])?,
        ];
        let gear_speed = -speed * z1 as f64 / z2 as f64;
        let lubricant = Lubricant::from_config(&cfg.lubricant)?;
        Ok(CaseModel {
            config: cfg.clone(),
            stiffness_couplings,
            mass: rig.mass.clone(),
            rig,
            mesh,
            stiffness,
            damping,
            forces,
            nonlinear_dofs,
            bearings,
            journal,
            bearing_speeds: [speed, speed, gear_speed, gear_speed],
            lubricant,
            speed,
            torque,
        })
    }

    /// Number of DOFs.
    pub fn dofs(&self) -> usize {
        self.forces.len()
    }

    /// Frees the full model's dense n × n matrices (M, K_S + K_C, K_C, C + Ω₁G here and
    /// M, K_S, K_C, G of the rig: 8 n² × 8 bytes, ≈ 7.6 MB at n = 344) once the reduced
    /// system is built; time stepping needs only the reduced matrices, the mesh, the
    /// bearings and the DOF maps. The matrices are 0 × 0 afterwards (and
    /// `rig.dof_count()` is 0); [`CaseModel::dofs`] still answers.
    pub fn release_full_matrices(&mut self) {
        let empty = || DMatrix::zeros(0, 0);
        for m in [
            &mut self.mass,
            &mut self.stiffness,
            &mut self.stiffness_couplings,
            &mut self.damping,
            &mut self.rig.mass,
            &mut self.rig.stiffness_shafts,
            &mut self.rig.stiffness_couplings,
            &mut self.rig.gyroscopic,
        ] {
            *m = empty();
        }
    }

    /// The journal-bearing slots (0–3) in order: those the backend evaluates.
    pub fn journal_slots(&self) -> impl Iterator<Item = usize> + '_ {
        (0..4).filter(|&b| self.journal[b])
    }

    /// Mesh period (s).
    pub fn mesh_period(&self) -> f64 {
        2.0 * std::f64::consts::PI / (self.rig.teeth[0] as f64 * self.speed)
    }

    /// Heat share and supply temperature of bearing `i`.
    pub fn thermal_inputs(&self, i: usize) -> (f64, f64) {
        let bc = self.config.bearings.journal(i / 2);
        (bc.heat_to_oil_fraction, self.config.lubricant.supply_temperature_c)
    }
}

/// Output name of bearing `i` (0-based): 1 and 2 on the pinion shaft, 3 and 4 on the gear shaft.
pub fn bearing_name(i: usize) -> String {
    format!("B{}", i + 1)
}
