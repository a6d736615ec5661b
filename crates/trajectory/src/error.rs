//! Errors of the trajectory stage.

use aeolian_core::ConfigError;

/// Why a trajectory (or an ensemble) could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrajectoryError {
    /// A function argument outside its allowed range; names the argument.
    #[error("invalid argument `{name}`: {value} (allowed: {allowed})")]
    InvalidArgument {
        /// Name of the argument, e.g. `u_star`, `liftoff speed`, `liftoff angle`.
        name: String,
        /// The offending value, as text.
        value: String,
        /// The allowed range, in words.
        allowed: String,
    },
    /// An invalid config value (`trajectory.*` or `physics.*`).
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The integrator took `trajectory.max_steps` steps without landing.
    #[error(
        "no landing after {steps} steps (t = {time} s, z = {height} m); raise trajectory.max_steps"
    )]
    StepLimit {
        steps: usize,
        time: f64,
        height: f64,
    },
    /// The adaptive step fell below the floating-point resolution of the time.
    #[error(
        "step size underflow at t = {time} s (h = {step} s): the equation of motion is too stiff"
    )]
    StepUnderflow { time: f64, step: f64 },
    /// The state became NaN or infinite.
    #[error("non-finite state at t = {time} s")]
    NonFinite { time: f64 },
    /// Turbulent fluctuations are switched on but no random generator was given.
    #[error(
        "trajectory.turbulence = \"random_walk\" needs a random stream: use fly_with(.., noise: Some(..)) or fly_ensemble"
    )]
    TurbulenceNeedsRng,
    /// Turbulent fluctuations need the local friction velocity, which this wind profile does not provide.
    #[error("trajectory.turbulence is on but the wind profile gives no friction velocity")]
    TurbulenceNeedsFrictionVelocity,
    /// One sample of an ensemble failed (the inner error is part of the
    /// message, not a separate source, so that `{:#}` does not print it twice).
    #[error("lift-off sample {index}: {error}")]
    Sample {
        index: usize,
        error: Box<TrajectoryError>,
    },
}

impl TrajectoryError {
    /// Shorthand for [`TrajectoryError::InvalidArgument`].
    pub fn invalid(name: &str, value: impl std::fmt::Display, allowed: &str) -> Self {
        Self::InvalidArgument {
            name: name.to_string(),
            value: value.to_string(),
            allowed: allowed.to_string(),
        }
    }
}

/// `v` finite and `> 0`, else an error naming `name`.
pub(crate) fn check_positive(name: &str, v: f64) -> Result<(), TrajectoryError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(TrajectoryError::invalid(name, v, "finite and > 0"))
    }
}

/// `v` finite and `>= 0`, else an error naming `name`.
pub(crate) fn check_non_negative(name: &str, v: f64) -> Result<(), TrajectoryError> {
    if v.is_finite() && v >= 0.0 {
        Ok(())
    } else {
        Err(TrajectoryError::invalid(name, v, "finite and >= 0"))
    }
}

/// `v` finite, else an error naming `name`.
pub(crate) fn check_finite(name: &str, v: f64) -> Result<(), TrajectoryError> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(TrajectoryError::invalid(name, v, "finite"))
    }
}
