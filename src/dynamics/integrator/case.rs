//! One case of a lockstep batch: its state (the reduced system, the steppers, the
//! Newmark state, the Newton state of the current step, the output accumulators) and
//! its set-up from the static start (eq. 2).

use super::newmark::{BearingJacobian, Stepper, M20, V20};
use crate::dynamics::model::{CaseModel, CaseSpec};
use crate::dynamics::newton_lu::NewtonLu;
use crate::dynamics::reduction::Reduced;
use crate::dynamics::results::HistoryRow;
use crate::dynamics::static_start::{static_start, StaticState};
use crate::dynamics::DynamicsError;
use crate::gear::root_stress::RootSection;
use crate::gear::{analysis, Slice, Vec12};
use nalgebra::DVector;

/// Run settings beyond the config.
#[derive(Debug, Clone, Default)]
pub struct RunOptions {
    /// Record a time history of the output window.
    pub history: bool,
    /// Wall-time limit of one case (s): a case still running after this long of its
    /// own time fails with [`DynamicsError::CaseTimeout`] (checked once per time step;
    /// in a lockstep batch its own time is its set-up, its share of each step and its
    /// own step-halving retries: [`super::run_batch`]).
    pub case_timeout_s: Option<f64>,
    /// The reference Newton path: bearing Jacobians refreshed at every step's first
    /// iteration and a constant-velocity predictor (no reuse across steps), for
    /// checking the default path against it.
    pub reference_newton: bool,
    /// Halves of a lockstep batch that ping-pong on two threads (the host integrating
    /// one while the device evaluates the other's Newton iteration; results
    /// bit-identical): `None` (the default) two where the backend gives a second
    /// instance on its device ([`crate::backend::Backend::split`]: the GPU's, the
    /// twins', the simulated device), else one; `Some(1)` always one lockstep;
    /// `Some(2)` (or more: two) two where the backend can.
    pub pipeline_halves: Option<usize>,
}

/// Output accumulators over the window.
#[derive(Debug, Clone, Default)]
pub(super) struct Accum {
    pub(super) r_max: Vec<f64>,
    /// Whether each gauge's tooth was in the zone of contact at some recorded step.
    pub(super) gauge_seen: Vec<bool>,
    pub(super) dte: Vec<f64>,
    pub(super) mesh_force_max: f64,
    /// Smallest total mesh force of the window (N); None before the first recorded step.
    pub(super) mesh_force_min: Option<f64>,
    /// Recorded steps with zero total mesh force (contact loss).
    pub(super) contact_lost_steps: usize,
    pub(super) min_film: [f64; 4],
    pub(super) orbit: [f64; 4],
    pub(super) max_pressure: [f64; 4],
    pub(super) newton_total: usize,
    pub(super) newton_max: usize,
    pub(super) steps: usize,
    /// Step halvings of the steps that needed them (a step done as four quarter steps
    /// counts 2).
    pub(super) halvings: usize,
    pub(super) history: Vec<HistoryRow>,
}

/// One case marching through time.
pub(super) struct CaseRun {
    pub(super) model: CaseModel,
    pub(super) stat: StaticState,
    pub(super) sys: Reduced,
    pub(super) stepper: Stepper,
    pub(super) halved: Vec<Stepper>,
    pub(super) x: DVector<f64>,
    pub(super) v: DVector<f64>,
    pub(super) a: DVector<f64>,
    pub(super) scratch: DVector<f64>,
    /// The prediction's [w_M; w_C] (2m): w_M = a₀X + (4/dt)V + A (m/s²), w_C = a₁X + V (m/s).
    pub(super) w: DVector<f64>,
    pub(super) rhs: DVector<f64>,
    pub(super) datum_b: [f64; 8],
    pub(super) step: usize,
    pub(super) time: f64,
    // Newton state of the current step.
    pub(super) y_lin: V20,
    pub(super) y: V20,
    pub(super) y_prev: V20,
    pub(super) f: V20,
    pub(super) jf: M20,
    /// LU of the Newton matrix I − G ∂f/∂y of the last iteration (step level `jac_level`).
    pub(super) newton_lu: NewtonLu,
    pub(super) jac_level: u32,
    pub(super) last_dy: V20,
    pub(super) slices: Vec<Slice>,
    /// The mesh contact set of the previous Newton iteration (count, signature), the
    /// previous step's last at a step's first iteration; `None` before the case's
    /// first iteration and at the first of a halving level.
    pub(super) active_prev: Option<(usize, u32)>,
    pub(super) iterations: usize,
    /// Newton iterations allowed per step (`simulation.max_newton_iterations`).
    pub(super) max_newton: usize,
    pub(super) converged: bool,
    pub(super) failed: Option<DynamicsError>,
    // Outputs.
    pub(super) section: RootSection,
    pub(super) gauges: Vec<(i64, usize)>,
    pub(super) v_ref: Vec12,
    pub(super) window_start: usize,
    pub(super) total_steps: usize,
    pub(super) acc: Accum,
    pub(super) record_history: bool,
    pub(super) static_r: Vec<f64>,
    /// Linear bearings (stiffness, N/m) instead of Reynolds forces.
    pub(super) linear_bearings: Option<f64>,
    /// Constant total mesh stiffness (N/m along the line of action) instead of the time-varying one.
    pub(super) constant_mesh: Option<f64>,
    /// Bearing Jacobians (∂F/∂x, ∂F/∂v) of the last refresh.
    pub(super) bearing_jac: [BearingJacobian; 4],
    /// Steps since `bearing_jac` was computed (0: in the current step).
    pub(super) jac_age: usize,
    /// Newton iteration of the current step that refreshed `bearing_jac` (when `jac_age` is 0).
    pub(super) jac_iter: usize,
    /// Refresh the bearing Jacobians at the current step's first iteration.
    pub(super) jac_due: bool,
    /// Scaled size of the current step's first Newton correction (m).
    pub(super) first_size: f64,
    /// Scaled size of the last Newton correction (m).
    pub(super) last_size: f64,
    /// f at the last converged state, linearised from its last evaluation.
    pub(super) f_conv: V20,
    /// [`RunOptions::reference_newton`].
    pub(super) reference_newton: bool,
}

impl CaseRun {
    pub(super) fn new(spec: &CaseSpec, opts: &RunOptions) -> Result<Self, DynamicsError> {
        let mut model = CaseModel::new(spec)?;
        let stat = static_start(&mut model)?;
        let sim = model.config.simulation.clone();
        let dt = model.mesh_period() / sim.steps_per_mesh_period as f64;
        let total_steps = sim.mesh_periods * sim.steps_per_mesh_period;
        let window_start = (sim.mesh_periods - sim.output_periods) * sim.steps_per_mesh_period;
        let constant = &model.forces - &model.stiffness_couplings * &stat.datum;
        let f_mesh = model.rig.teeth[0] as f64 * model.speed / (2.0 * std::f64::consts::PI);
        let cutoff = sim.modal_cutoff_hz.unwrap_or((4.0 * f_mesh).max(6000.0));
        let mut sys = Reduced::new(&model, &constant, cutoff)?;
        let stepper = Stepper::new(&sys, dt)?;
        let n = sys.size();
        let x = sys.project(&model, &stat.x)?;
        let bdofs: [usize; 8] = std::array::from_fn(|i| model.nonlinear_dofs[12 + i]);
        let datum_b: [f64; 8] = std::array::from_fn(|i| stat.datum[bdofs[i]]);
        let geo = &model.mesh.geometry;
        let section = RootSection::new(&model.mesh.profiles[0], 0.5 * geo.pinion.operating_pitch_diameter);
        let b = geo.common_face_width;
        let gauges = model
            .config
            .gears
            .gauges
            .iter()
            .map(|g| {
                let j = (((g.position_mm * 1e-3 + 0.5 * b) / model.mesh.slice_width()).floor() as usize)
                    .min(model.mesh.slices - 1);
                (g.tooth as i64, j)
            })
            .collect::<Vec<_>>();
        let s_pitch = geo.pinion.rb() * geo.operating_pressure_angle.tan();
        let v_ref = model.mesh.structure_vector(s_pitch, 0.0) / geo.base_helix_angle.cos();
        let qs = analysis::analyse(&model.mesh, &model.config, 64).map_err(crate::Error::from)?;
        let static_r = qs.max_root_stress_ratio.clone();
        let linear_bearings = match sim.bearing_model {
            crate::config::BearingModel::Reynolds => None,
            crate::config::BearingModel::Linear => Some(sim.linear_bearing_stiffness_n_per_m),
        };
        let constant_mesh = match sim.mesh_model {
            crate::config::MeshStiffnessModel::ThinSlice => None,
            crate::config::MeshStiffnessModel::ConstantStiffness => Some(qs.mean_mesh_stiffness_n_per_m),
        };
        // Initial acceleration from the equilibrium of eq. (1) at t = 0 with the actual mesh.
        let slices = model.mesh.slices_at(0.0);
        let ym = Vec12::from_fn(|i, _| x[i]);
        let (km, fm, _) = crate::gear::MeshModel::contact_matrices(&slices, &ym);
        let mut r = &sys.forces - &sys.stiffness * &x;
        let fmesh = fm - km * ym;
        for i in 0..12 {
            r[i] += fmesh[i];
        }
        for b in 0..4 {
            r[12 + 2 * b] += stat.bearing_forces[b][0];
            r[13 + 2 * b] += stat.bearing_forces[b][1];
        }
        let a = sys.mass.clone().lu().solve(&r).ok_or(DynamicsError::Singular)?;
        let ngauges = gauges.len();
        // From here on the case steps on the reduced system alone.
        model.release_full_matrices();
        sys.release_basis();
        Ok(CaseRun {
            stepper,
            halved: Vec::new(),
            v: DVector::zeros(n),
            scratch: DVector::zeros(n),
            w: DVector::zeros(2 * n),
            rhs: DVector::zeros(n),
            a,
            x,
            datum_b,
            step: 0,
            time: 0.0,
            y_lin: V20::zeros(),
            y: V20::zeros(),
            y_prev: V20::zeros(),
            f: V20::zeros(),
            jf: M20::zeros(),
            newton_lu: NewtonLu::default(),
            jac_level: u32::MAX,
            last_dy: V20::zeros(),
            slices: Vec::new(),
            active_prev: None,
            iterations: 0,
            max_newton: sim.max_newton_iterations,
            converged: false,
            failed: None,
            section,
            gauges,
            v_ref,
            window_start,
            total_steps,
            acc: Accum {
                r_max: vec![0.0; ngauges],
                gauge_seen: vec![false; ngauges],
                min_film: [f64::INFINITY; 4],
                ..Default::default()
            },
            record_history: opts.history,
            static_r,
            linear_bearings,
            constant_mesh,
            bearing_jac: [([[0.0; 2]; 2], [[0.0; 2]; 2]); 4],
            jac_age: 0,
            jac_iter: 0,
            jac_due: true,
            first_size: 0.0,
            last_size: 0.0,
            f_conv: V20::zeros(),
            reference_newton: opts.reference_newton,
            model,
            stat,
            sys,
        })
    }

    pub(super) fn running(&self) -> bool {
        self.failed.is_none() && self.step < self.total_steps
    }

    /// Whether the current step was started but not completed by the lockstep Newton
    /// loop (no convergence, or an iteration failed): it is then retried with halved
    /// steps.
    pub(super) fn step_pending(&self) -> bool {
        self.step < self.total_steps && (self.failed.is_some() || !self.converged)
    }
}
