//! Coupled dynamics of the paper (eq. 1) from the static start (eq. 2): Newmark
//! (average acceleration) + Newton–Raphson on the nonlinear bearing and mesh forces,
//! for a batch of independent cases marching in lockstep through a [`Backend`].
//!
//! [`Backend`]: crate::backend::Backend

pub mod condensation;
pub mod integrator;
pub mod model;
pub mod newton_lu;
pub mod reduction;
pub mod results;
pub mod setup_cache;
pub mod shared_setup;
pub mod stage_clock;
pub mod static_start;

pub use integrator::{hold_case, output_window_bytes, run_batch, run_case, HeldCase, RunOptions};
pub use model::{CaseModel, CaseSpec};
pub use results::{BearingResult, CaseResult, HistoryRow, CONTACT_LOSS_WARNING};
pub use static_start::{static_start, StaticState};

use thiserror::Error;

/// Why a case failed. A failed case leaves its batch; the others go on.
#[derive(Debug, Error)]
pub enum DynamicsError {
    /// A run parameter is impossible.
    #[error("`{key}` = {value}: {rule}")]
    Input {
        /// Key or flag.
        key: String,
        /// Value given.
        value: f64,
        /// The rule.
        rule: String,
    },
    /// Building the model failed.
    #[error(transparent)]
    Model(#[from] crate::Error),
    /// A bearing failed (journal touching its bearing, …).
    #[error(transparent)]
    Bearing(#[from] crate::bearing::BearingError),
    /// The effective matrix could not be factorised.
    #[error("singular effective matrix")]
    Singular,
    /// The static start did not converge.
    #[error("static equilibrium did not converge (last step {residual:.3e} m)")]
    StaticNotConverged {
        /// Last Newton step (m).
        residual: f64,
    },
    /// The static equilibrium exists but its film is thinner than the roughness allows
    /// (mixed lubrication, outside the Reynolds model): `bearing::film_limit`.
    #[error("bearing `{bearing}`: film too thin: h_min = {h_min_um:.2} µm below the limit {limit_um:.2} µm (key {key}; {source_note}) at the static equilibrium, ε = {eccentricity:.4}")]
    FilmTooThin {
        /// Name of the bearing.
        bearing: String,
        /// Static minimum film thickness c(1 − ε) (µm).
        h_min_um: f64,
        /// The limit (µm).
        limit_um: f64,
        /// Config key that sets the limit.
        key: String,
        /// Where the limit comes from (the default's roughness, or "set in the config").
        source_note: String,
        /// Static eccentricity ratio.
        eccentricity: f64,
    },
    /// Newton–Raphson did not converge within its iterations, even after step halving.
    #[error("Newton diverged at step {step} (t = {time_s:.6} s): last correction {residual:.3e} m")]
    NewtonDiverged {
        /// Time step index.
        step: usize,
        /// Time (s).
        time_s: f64,
        /// Last scaled correction (m).
        residual: f64,
    },
    /// The run stopped before its last step without another reason (a defect: every
    /// failing step names its reason).
    #[error("only {steps} of {total} time steps completed")]
    Incomplete {
        /// Steps completed.
        steps: usize,
        /// Steps of the run.
        total: usize,
    },
    /// A NaN or infinity appeared in the state.
    #[error("non-finite state at step {step}")]
    NonFinite {
        /// Time step index.
        step: usize,
    },
    /// The backend failed as a whole while the case ran ([`Backend::failure`]: a lost
    /// device, a submission or read-back that failed): the machine, not the case.
    ///
    /// [`Backend::failure`]: crate::backend::Backend::failure
    #[error("backend {backend} failed: {message} (the machine's failure, not the case's)")]
    BackendFailed {
        /// The backend's name (with its adapter).
        backend: String,
        /// What failed.
        message: String,
    },
    /// The case ran longer than its wall-time limit (`--case-timeout-s`).
    #[error("exceeded the per-case wall-time limit of {limit_s} s (--case-timeout-s) at step {step} of {steps}")]
    CaseTimeout {
        /// The limit (s).
        limit_s: f64,
        /// Time step reached.
        step: usize,
        /// Time steps of the case.
        steps: usize,
    },
}

impl DynamicsError {
    /// Whether the machine failed rather than the case: the backend could not
    /// evaluate (device lost, read-back failed). Such a case is worth a rerun.
    pub fn is_infrastructure(&self) -> bool {
        matches!(
            self,
            DynamicsError::Bearing(crate::bearing::BearingError::Backend { .. }) | DynamicsError::BackendFailed { .. }
        )
    }
}

impl From<crate::shaft::ShaftError> for DynamicsError {
    fn from(e: crate::shaft::ShaftError) -> Self {
        DynamicsError::Model(e.into())
    }
}
