//! Thresholds and sweeps.
//!
//! **Uncertainty of the impact threshold.** `u*_it` is where the clean
//! replacement capacity `Lambda_0(u*)` crosses 1. The trajectory sampling
//! makes `Lambda_0` uncertain by its standard error `se(Lambda_0)` (of order
//! `1/sqrt(steady.samples)`), which moves the crossing by
//! `se(u*_it) = se(Lambda_0) / |d Lambda_0 / d u*|` (first order), reported as
//! [`Threshold::u_star_error`].

use aeolian_core::Physics;
use serde::Serialize;
use splash::{KokRenno2009, SplashFunction, SplashTable, SyntheticSplash};

use crate::config::{SplashSource, SteadyConfig};
use crate::driver::Problem;
use crate::error::SteadyError;
use crate::output::SteadyState;

/// Fluid (static) threshold `u*_ft = sqrt(theta_c (s - 1) g D)` \[m/s\]: the
/// friction velocity whose Shields number is the critical Shields number
/// `theta_c` at which the bed starts to move without impacts (the DEM
/// mobility experiment's result, `steady.critical_shields`).
pub fn fluid_threshold(physics: &Physics, critical_shields: f64) -> f64 {
    physics.u_star_of_shields(critical_shields)
}

/// The impact threshold and how it was found.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Threshold {
    /// `u*_it` \[m/s\]: midpoint of the final bracket.
    pub u_star: f64,
    /// Final bracket `[lo, hi]` \[m/s\]: no sustained saltation at `lo`, a
    /// steady state at `hi`.
    pub bracket: [f64; 2],
    /// Shields number of `u*_it` \[-\].
    pub shields: f64,
    /// Every evaluation `(u* [m/s], clean replacement capacity [-])`, in order.
    pub evaluations: Vec<(f64, f64)>,
    /// Standard error of `u*_it` from the trajectory sampling \[m/s\]:
    /// `se(Lambda_0) / |d Lambda_0 / d u*|` at `u*_it` (module docs).
    pub u_star_error: f64,
    /// `d Lambda_0 / d u*` at `u*_it` (least-squares line through five
    /// points `u*_it (1 + k THRESHOLD_SLOPE_STEP)`, `k = -2..2`) \[s/m\] and
    /// `se(Lambda_0)` there \[-\].
    pub replacement_slope: f64,
    pub replacement_error: f64,
}

/// Relative step of the five points `u*_it (1 + k step)`, `k = -2..2`,
/// through which a least-squares line gives `d Lambda_0 / d u*` at the
/// threshold (5 %: a +-10 % baseline, wide against the Monte Carlo roughness
/// of `Lambda_0(u*)`, narrow against its curvature).
pub const THRESHOLD_SLOPE_STEP: f64 = 0.05;

/// Impact threshold `u*_it`: the lowest `u*` at which a steady state with
/// `Q > 0` exists, by bisection on that existence in
/// `[steady.threshold_u_star_min, steady.threshold_u_star_max]` to
/// `steady.threshold_tolerance`. Existence is decided by the replacement
/// capacity at vanishing transport, `Lambda_0(u*) > 1` (see
/// [`crate::driver`]); the bracket ends must have `Lambda_0 < 1` and `> 1`.
pub fn impact_threshold(problem: &Problem<'_>) -> Result<Threshold, SteadyError> {
    problem.validate()?;
    let c = problem.steady;
    let (mut lo, mut hi) = (c.threshold_u_star_min, c.threshold_u_star_max);
    let mut evaluations = Vec::new();
    let mut eval = |u: f64| -> Result<f64, SteadyError> {
        let l = problem.clean_replacement(u)?;
        evaluations.push((u, l));
        Ok(l)
    };
    let (l_lo, l_hi) = (eval(lo)?, eval(hi)?);
    if !(l_lo <= 1.0 && l_hi > 1.0) {
        return Err(SteadyError::NoBracket {
            lo,
            hi,
            replacement_lo: l_lo,
            replacement_hi: l_hi,
        });
    }
    while hi - lo > c.threshold_tolerance {
        let mid = 0.5 * (lo + hi);
        if eval(mid)? > 1.0 { hi = mid } else { lo = mid }
    }
    let u = 0.5 * (lo + hi);
    // Least-squares slope of Lambda_0 over u*_it (1 + k step), k = -2..2.
    let mut pts = Vec::with_capacity(5);
    for k in -2..=2 {
        let x = u * (1.0 + k as f64 * THRESHOLD_SLOPE_STEP);
        pts.push((x, eval(x)?));
    }
    let xm = pts.iter().map(|p| p.0).sum::<f64>() / 5.0;
    let ym = pts.iter().map(|p| p.1).sum::<f64>() / 5.0;
    let slope = pts.iter().map(|p| (p.0 - xm) * (p.1 - ym)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - xm).powi(2)).sum::<f64>();
    let (_, se) = problem.clean_replacement_with_error(u)?;
    Ok(Threshold {
        u_star: u,
        bracket: [lo, hi],
        shields: problem.physics.shields(u),
        evaluations,
        u_star_error: se / slope.abs(),
        replacement_slope: slope,
        replacement_error: se,
    })
}

/// Steady states at every `u_stars` \[m/s\], in order (each point parallel inside).
pub fn sweep(problem: &Problem<'_>, u_stars: &[f64]) -> Result<Vec<SteadyState>, SteadyError> {
    u_stars.iter().map(|&u| problem.steady_state(u)).collect()
}

/// The splash table at `steady.table`, cut to its first
/// `steady.table_impacts` impacts per cell when that is > 0.
pub fn read_table(config: &SteadyConfig) -> Result<SplashTable, SteadyError> {
    let table = SplashTable::read_hdf5(std::path::Path::new(&config.table))?;
    Ok(match config.table_impacts {
        0 => table,
        k => table.first_impacts(k)?,
    })
}

/// The splash function `steady.splash` selects: the table read from
/// `steady.table`, the illustrative synthetic laws, or the published law of
/// Kok & Renno (2009).
pub fn load_splash(
    config: &SteadyConfig,
    physics: &Physics,
) -> Result<Box<dyn SplashFunction>, SteadyError> {
    Ok(match config.splash {
        SplashSource::Table => Box::new(read_table(config)?),
        SplashSource::Synthetic => Box::new(SyntheticSplash::illustrative(physics)),
        SplashSource::Literature => Box::new(KokRenno2009::new(physics)),
    })
}
