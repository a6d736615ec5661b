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
use splash::{KokRenno2009, SplashFit, SplashFunction, SplashTable, SyntheticSplash};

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
/// `Q > 0` exists, by a bracketing root search ([`bracket_root`], Brent's
/// method) on that existence in
/// `[steady.threshold_u_star_min, steady.threshold_u_star_max]` until the
/// bracket is narrower than `steady.threshold_tolerance`. Existence is
/// decided by the replacement capacity at vanishing transport,
/// `Lambda_0(u*) > 1` (see [`crate::driver`]); the bracket ends must have
/// `Lambda_0 <= 1` and `> 1`.
pub fn impact_threshold(problem: &Problem<'_>) -> Result<Threshold, SteadyError> {
    problem.validate()?;
    let c = problem.steady;
    let (lo, hi) = (c.threshold_u_star_min, c.threshold_u_star_max);
    let mut evaluations = Vec::new();
    let eval = |evaluations: &mut Vec<(f64, f64)>, u: f64| -> Result<f64, SteadyError> {
        let l = problem.clean_replacement(u)?;
        evaluations.push((u, l));
        Ok(l)
    };
    let (l_lo, l_hi) = (eval(&mut evaluations, lo)?, eval(&mut evaluations, hi)?);
    if !(l_lo <= 1.0 && l_hi > 1.0) {
        return Err(SteadyError::NoBracket {
            lo,
            hi,
            replacement_lo: l_lo,
            replacement_hi: l_hi,
        });
    }
    let [lo, hi] = bracket_root(
        |u| -> Result<f64, SteadyError> { Ok(eval(&mut evaluations, u)? - 1.0) },
        (lo, l_lo - 1.0),
        (hi, l_hi - 1.0),
        c.threshold_tolerance,
    )?;
    let u = 0.5 * (lo + hi);
    // Least-squares slope of Lambda_0 over u*_it (1 + k step), k = -2..2; the
    // middle point is the evaluation that also gives se(Lambda_0) there.
    let (l_mid, se) = problem.clean_replacement_with_error(u)?;
    let mut pts = Vec::with_capacity(5);
    for k in -2..=2 {
        let x = u * (1.0 + k as f64 * THRESHOLD_SLOPE_STEP);
        let y = if k == 0 {
            evaluations.push((x, l_mid));
            l_mid
        } else {
            eval(&mut evaluations, x)?
        };
        pts.push((x, y));
    }
    let xm = pts.iter().map(|p| p.0).sum::<f64>() / 5.0;
    let ym = pts.iter().map(|p| p.1).sum::<f64>() / 5.0;
    let slope = pts.iter().map(|p| (p.0 - xm) * (p.1 - ym)).sum::<f64>()
        / pts.iter().map(|p| (p.0 - xm).powi(2)).sum::<f64>();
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

/// Brent's method (R. P. Brent, "Algorithms for Minimization without
/// Derivatives", Prentice-Hall 1973, ch. 4, the algorithm `zeroin`) on a
/// function with `f(a) <= 0 < f(b)` at the given ends `(a, f(a))`,
/// `(b, f(b))`: inverse quadratic or linear interpolation where it makes
/// progress, bisection where it does not, so never slower than about
/// bisection and superlinear on a smooth `f`. Returns the final bracket
/// `[x_le, x_gt]` (`f(x_le) <= 0 < f(x_gt)`, in either order on the axis),
/// no wider than `tol` (zeroin's tolerance is the half-width `tol / 2`; the
/// smallest step is `tol / 2`, so the last steps straddle the root), or than
/// `4 eps |x|` if `tol` is below the resolution of `x`.
/// A rough `f` (a Monte Carlo estimate) costs more interpolation failures,
/// never the bracket.
pub fn bracket_root<E>(
    mut f: impl FnMut(f64) -> Result<f64, E>,
    le: (f64, f64),
    gt: (f64, f64),
    tol: f64,
) -> Result<[f64; 2], E> {
    let side = |v: f64| v > 0.0;
    let ((mut a, mut fa), (mut b, mut fb)) = (le, gt);
    let (mut c, mut fc) = (a, fa);
    let (mut d, mut e) = (b - a, b - a);
    loop {
        if side(fb) == side(fc) {
            // c is the other end of the bracket
            (c, fc) = (a, fa);
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            // b is the best estimate
            (a, fa) = (b, fb);
            (b, fb) = (c, fc);
            (c, fc) = (a, fa);
        }
        // zeroin's tolerance: half the bracket width wanted (or the
        // resolution of b, so that every step moves b)
        let tol1 = (0.5 * tol).max(2.0 * f64::EPSILON * b.abs());
        let m = 0.5 * (c - b);
        if m.abs() <= tol1 {
            break;
        }
        if e.abs() >= tol1 && fa.abs() > fb.abs() {
            // interpolation: linear if a == c, else inverse quadratic
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let (qq, r) = (fa / fc, fb / fc);
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol1 * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        (a, fa) = (b, fb);
        b += if d.abs() > tol1 { d } else { tol1.copysign(m) };
        fb = f(b)?;
    }
    Ok(if side(fb) { [c, b] } else { [b, c] })
}
/// Steady states at every `u_stars` \[m/s\], in order (each point parallel inside).
pub fn sweep(problem: &Problem<'_>, u_stars: &[f64]) -> Result<Vec<SteadyState>, SteadyError> {
    u_stars.iter().map(|&u| problem.steady_state(u)).collect()
}

/// The splash table at `steady.table`, cut to its first
/// `steady.table_impacts` impacts per cell when that is > 0.
pub fn read_table(config: &SteadyConfig) -> Result<SplashTable, SteadyError> {
    let table = SplashTable::read_hdf5(&config.table_path())?;
    Ok(match config.table_impacts {
        0 => table,
        k => table.first_impacts(k)?,
    })
}

/// The splash function `steady.splash` selects: the table read from
/// `steady.table`, the illustrative synthetic laws, the published law of
/// Kok & Renno (2009), or the law fitted to the table at `steady.table`
/// (an error saying to run `aeolian table fit` if the file has none; with
/// `steady.table_impacts > 0` the cut table is fitted afresh instead).
pub fn load_splash(
    config: &SteadyConfig,
    physics: &Physics,
) -> Result<Box<dyn SplashFunction>, SteadyError> {
    Ok(match config.splash {
        SplashSource::Table => Box::new(read_table(config)?),
        SplashSource::Synthetic => Box::new(SyntheticSplash::illustrative(physics)),
        SplashSource::Literature => Box::new(KokRenno2009::new(physics)),
        // The stored fit is that of the whole table; cut to its first
        // `table_impacts` impacts per cell, the table is fitted afresh.
        SplashSource::Fit => Box::new(match config.table_impacts {
            0 => SplashFit::load(&config.table_path())?,
            _ => splash::fit_table(&read_table(config)?)?,
        }),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brent's bracket on functions with known roots (`cos x = x` at
    /// 0.739085133215160641..., Abramowitz & Stegun's Dottie number; a cubic
    /// with a root at 0.3 and a step with the jump at 0.3): the root inside,
    /// the bracket within the tolerance, the sign convention kept, and far
    /// fewer evaluations than the ~log2(width / tol) of bisection on the smooth
    /// functions (never many more on the step).
    #[test]
    fn brent_brackets_known_roots_in_few_evaluations() {
        type F = fn(f64) -> f64;
        let dottie = 0.739_085_133_215_160_6;
        // (f, ends, root, most evaluations: None = bisection's + 2)
        let cases: [(F, f64, f64, f64, Option<usize>); 3] = [
            (|x| x - x.cos(), 0.0, 1.5, dottie, Some(7)),
            (|x| (x - 0.3) * (x * x + x + 2.0), 0.0, 1.0, 0.3, Some(7)),
            (|x| if x > 0.3 { 1.0 } else { -1.0 }, 0.05, 1.0, 0.3, None),
        ];
        for (g, a, b, root, max_evals) in cases {
            for tol in [1e-3, 1e-8] {
                let mut n = 0;
                let [le, gt] = bracket_root(
                    |x| -> Result<f64, ()> {
                        n += 1;
                        Ok(g(x))
                    },
                    (a, g(a)),
                    (b, g(b)),
                    tol,
                )
                .unwrap();
                assert!(g(le) <= 0.0 && g(gt) > 0.0, "{le} {gt}");
                assert!((gt - le).abs() <= tol, "{le} {gt} {tol}");
                assert!(
                    le.min(gt) <= root && root <= le.max(gt),
                    "{root}: {le} {gt}"
                );
                let bisection = ((b - a) / tol).log2().ceil() as usize;
                let allowed = max_evals.unwrap_or(bisection + 2);
                assert!(
                    n <= allowed,
                    "{n} evaluations for tol {tol} (bisection: {bisection})"
                );
            }
        }
        // an error of f is passed on
        let r = bracket_root(|_| Err("boom"), (0.0, -1.0), (1.0, 1.0), 1e-3);
        assert_eq!(r, Err("boom"));
    }
}
