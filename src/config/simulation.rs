//! Serde types of the simulation settings (time integration, bearing and mesh
//! stiffness models).

use serde::{Deserialize, Serialize};

/// Time integration settings (defaults from the paper).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct SimulationConfig {
    /// Mesh periods simulated.
    #[serde(default = "default_mesh_periods")]
    pub mesh_periods: usize,
    /// Time steps per mesh period.
    #[serde(default = "default_steps_per_period")]
    pub steps_per_mesh_period: usize,
    /// Mesh periods at the end kept for outputs.
    #[serde(default = "default_output_periods")]
    pub output_periods: usize,
    /// Modal damping factor of the shaft–gear–mesh subsystem.
    #[serde(default = "default_damping")]
    pub modal_damping_ratio: f64,
    /// Cut-off of the fixed-interface modes kept by the Craig–Bampton reduction of the
    /// time integration (Hz); by default max(4 × mesh frequency, 6 kHz).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modal_cutoff_hz: Option<f64>,
    /// Gravity along −y (m/s²); 9.81 by default, 0 removes the weights.
    #[serde(default = "default_gravity")]
    pub gravity_m_s2: f64,
    /// Bearing forces in the time integration.
    #[serde(default)]
    pub bearing_model: BearingModel,
    /// Stiffness of the `linear` bearing model (N/m, per direction).
    #[serde(default = "default_linear_bearing")]
    pub linear_bearing_stiffness_n_per_m: f64,
    /// Mesh stiffness in the time integration.
    #[serde(default)]
    pub mesh_model: MeshStiffnessModel,
    /// Newton iterations allowed per time step (at every step size) before the step is
    /// retried as two half steps (up to three halvings; a case that cannot complete a
    /// step then fails). 30 by default; at least 2, because a step converges only once
    /// a second iteration confirms the mesh contact set.
    #[serde(default = "default_max_newton")]
    pub max_newton_iterations: usize,
}

fn default_max_newton() -> usize {
    30
}

fn default_gravity() -> f64 {
    9.81
}
fn default_linear_bearing() -> f64 {
    1e10
}

/// Bearing forces of the dynamic run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum BearingModel {
    /// Full nonlinear film forces at every Newton iteration, from each bearing's film
    /// model (`bearings.<shaft>.model`: Rhode–Li, the paper's, by default; or the 2-D
    /// mass-conserving film).
    #[default]
    Reynolds,
    /// Linear springs of `linear_bearing_stiffness_n_per_m` about the static journal
    /// positions, carrying the static loads (for verification: "rigid" bearings).
    Linear,
}

/// Mesh stiffness of the dynamic run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema, Default)]
#[serde(rename_all = "snake_case")]
pub enum MeshStiffnessModel {
    /// Thin slices with the time-varying contact (the paper's).
    #[default]
    ThinSlice,
    /// The same slices scaled at every instant so that the total mesh stiffness equals
    /// its mean over a period (no parametric excitation; for verification).
    ConstantStiffness,
}

fn default_mesh_periods() -> usize {
    128
}
fn default_steps_per_period() -> usize {
    64
}
fn default_output_periods() -> usize {
    64
}
fn default_damping() -> f64 {
    0.04
}

impl SimulationConfig {
    /// Output periods that keep the output window's share when the run is shortened or
    /// lengthened to `mesh_periods` (at least 1, at most `mesh_periods`).
    pub fn output_periods_for(&self, mesh_periods: usize) -> usize {
        let share = self.output_periods as f64 / self.mesh_periods as f64;
        ((mesh_periods as f64 * share).round() as usize).clamp(1, mesh_periods.max(1))
    }

    /// Sets the run length to `mesh_periods`, the output window keeping its share.
    pub fn set_mesh_periods(&mut self, mesh_periods: usize) {
        self.output_periods = self.output_periods_for(mesh_periods);
        self.mesh_periods = mesh_periods;
    }
}

impl Default for SimulationConfig {
    fn default() -> Self {
        SimulationConfig {
            mesh_periods: default_mesh_periods(),
            steps_per_mesh_period: default_steps_per_period(),
            output_periods: default_output_periods(),
            modal_damping_ratio: default_damping(),
            modal_cutoff_hz: None,
            gravity_m_s2: default_gravity(),
            bearing_model: BearingModel::default(),
            linear_bearing_stiffness_n_per_m: default_linear_bearing(),
            mesh_model: MeshStiffnessModel::default(),
            max_newton_iterations: default_max_newton(),
        }
    }
}
