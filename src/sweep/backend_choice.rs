//! The `--backend` choice of sweeps: its spelling on the command line and the one call
//! that builds it through the backend's factory.

use super::SweepError;
use crate::backend::Backend;

pub use crate::backend::BackendChoice;

impl std::str::FromStr for BackendChoice {
    type Err = SweepError;
    fn from_str(s: &str) -> Result<Self, SweepError> {
        match s {
            "cpu" => Ok(BackendChoice::Cpu),
            "gpu" => Ok(BackendChoice::Gpu),
            "auto" => Ok(BackendChoice::Auto),
            other => Err(SweepError::Backend {
                name: other.to_string(),
                reason: "choose cpu, gpu or auto".into(),
            }),
        }
    }
}

/// Builds the backend for `choice` through [`crate::backend::build_backend`] (the
/// one factory), the adapter from `GEARSWEEP_ADAPTER`; errors as [`SweepError::Backend`].
pub fn make_backend(choice: BackendChoice) -> Result<Box<dyn Backend>, SweepError> {
    crate::backend::build_backend(choice, None).map_err(|e| SweepError::Backend {
        name: "gpu".into(),
        reason: e.to_string(),
    })
}

/// [`make_backend`] with the factory's sentence saying which backend it chose and why
/// ([`crate::backend::build_backend_explained`]).
pub fn make_backend_explained(choice: BackendChoice) -> Result<(Box<dyn Backend>, String), SweepError> {
    crate::backend::build_backend_explained(choice, None).map_err(|e| SweepError::Backend {
        name: "gpu".into(),
        reason: e.to_string(),
    })
}

/// [`make_backend`] that says on stderr, for `auto`, which backend it chose and why
/// (calibrations and optimisations: once per run).
pub fn make_backend_logged(choice: BackendChoice) -> Result<Box<dyn Backend>, SweepError> {
    let (b, why) = make_backend_explained(choice)?;
    if choice == BackendChoice::Auto {
        eprintln!("backend {why}");
    }
    Ok(b)
}

/// [`make_backend_explained`] for the rig `cfg` ([`BackendChoice::for_rig`]): a rig
/// with a `jfo_2d` bearing runs on the CPU, `auto` saying so and `gpu` refused as
/// [`SweepError::Backend`] naming the key.
pub fn make_backend_for_rig(
    choice: BackendChoice,
    cfg: &crate::config::RigConfig,
) -> Result<(Box<dyn Backend>, String), SweepError> {
    let (chosen, film_why) = choice.for_rig(cfg).map_err(|reason| SweepError::Backend {
        name: "gpu".into(),
        reason,
    })?;
    let (b, why) = make_backend_explained(chosen)?;
    Ok((b, film_why.unwrap_or(why)))
}

/// [`make_backend_for_rig`] that says on stderr, for `auto`, which backend it chose
/// and why (calibrations and optimisations: once per run).
pub fn make_backend_for_rig_logged(
    choice: BackendChoice,
    cfg: &crate::config::RigConfig,
) -> Result<Box<dyn Backend>, SweepError> {
    let (b, why) = make_backend_for_rig(choice, cfg)?;
    if choice == BackendChoice::Auto {
        eprintln!("backend {why}");
    }
    Ok(b)
}
