//! Errors of the core.

use thiserror::Error;

/// Why a run stopped by itself.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("diverged at step {step} (t = {time:.6e} s), disc {disc}: {reason}")]
pub struct Divergence {
    /// Step at which it was seen.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Index of the disc concerned.
    pub disc: usize,
    /// What was seen.
    pub reason: String,
}

/// Errors of the core.
#[derive(Clone, Debug, PartialEq, Error)]
pub enum SimError {
    /// A user time step above the critical one.
    #[error(
        "time step {dt:.4e} s is above the critical step {critical:.4e} s \
         (lightest disc against the stiffest contact); use at most {critical:.4e} s"
    )]
    StepAboveCritical {
        /// The step asked for.
        dt: f64,
        /// The critical step.
        critical: f64,
    },
    /// The run diverged.
    #[error(transparent)]
    Diverged(#[from] Divergence),
}
