//! Fits of computed `Q(u*)` to the transport laws continuum and Earth-system
//! models use, so that the result can be taken as a parameterization:
//!
//! * Duran, Claudin & Andreotti (2011) / Kok et al. (2012):
//!   `Q = C (rho_f/g) u*t (u*^2 - u*t^2)` with `C` and `u*t` free
//!   ([`fit_duran_kok`]);
//! * Bagnold (1941): `Q = C sqrt(D/D_ref) (rho_f/g) u*^3` with `C` free
//!   ([`fit_bagnold`]).
//!
//! Weighted least squares with weights `1 / sigma_Q^2` (the points' standard
//! errors). For the Duran-Kok law `C` is linear for a given `u*t`, so `u*t` is
//! found by minimizing the profiled chi-square (a scan, then golden-section
//! refinement, inside `(0, min u*)`); the covariance of `(C, u*t)` is
//! `(J^T W J)^-1` at the optimum, scaled by `max(1, chi^2/dof)` (Birge) so
//! that a law that does not describe the points within their errors reports
//! its misfit as uncertainty. `chi^2/dof` is reported.

use aeolian_core::Physics;
use serde::Serialize;

use crate::laws::REFERENCE_DIAMETER;

/// Scan points of the profiled chi-square over `u*t` before the golden-section refinement.
const SCAN_POINTS: usize = 400;
/// Golden-section iterations (the bracket shrinks by 0.618 per iteration).
const GOLDEN_ITERATIONS: usize = 100;

/// One point of a `Q(u*)` curve: friction velocity \[m/s\], transport rate
/// \[kg/m/s\] and its standard error \[kg/m/s\].
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct QPoint {
    pub u_star: f64,
    pub q: f64,
    pub q_error: f64,
}

/// A fitted law.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LawFit {
    /// The law, e.g. `"Duran et al. 2011 / Kok et al. 2012"`.
    pub law: String,
    /// Its formula.
    pub formula: String,
    /// The dimensionless coefficient `C` and its standard error.
    pub c: f64,
    pub c_error: f64,
    /// The threshold `u*t` \[m/s\] and its standard error (NaN for laws without one).
    pub u_star_t: f64,
    pub u_star_t_error: f64,
    /// Correlation of `C` and `u*t` (NaN without a threshold).
    pub correlation: f64,
    /// `chi^2 / dof` of the fit (NaN with no degree of freedom).
    pub chi2_per_dof: f64,
    /// Points fitted.
    pub points: usize,
    /// The fitted `u*t` is at the upper end of its range, the lowest `u*`
    /// with transport (the law vanishes at `u*t`, so it cannot lie above a
    /// point with `Q > 0`): the points fall off towards the threshold faster
    /// than the law, the optimum is a constrained one and `u_star_t_error`
    /// (from the curvature) does not describe it. Always false for laws
    /// without a threshold.
    pub at_bound: bool,
}

/// A fitted `u*t` within this relative distance of the lowest `u*` with
/// transport counts as at that bound ([`LawFit::at_bound`]); the scan's
/// resolution is `1 / SCAN_POINTS`, the golden section's end far finer.
const AT_BOUND_RELATIVE: f64 = 1e-6;

fn weight(p: &QPoint) -> f64 {
    if p.q_error.is_finite() && p.q_error > 0.0 {
        1.0 / (p.q_error * p.q_error)
    } else {
        1.0
    }
}

/// `(rho_f/g) u*t (u*^2 - u*t^2)` (0 below the threshold).
fn duran_kok_shape(p: &Physics, u: f64, ut: f64) -> f64 {
    if u <= ut {
        0.0
    } else {
        p.fluid_density / p.gravity * ut * (u * u - ut * ut)
    }
}

/// `C(u*t)` minimizing chi-square for a given `u*t`, and that chi-square.
fn profiled(p: &Physics, pts: &[QPoint], ut: f64) -> (f64, f64) {
    let (mut fq, mut ff) = (0.0, 0.0);
    for x in pts {
        let f = duran_kok_shape(p, x.u_star, ut);
        fq += weight(x) * f * x.q;
        ff += weight(x) * f * f;
    }
    let c = if ff > 0.0 { fq / ff } else { 0.0 };
    let chi2 = pts
        .iter()
        .map(|x| weight(x) * (x.q - c * duran_kok_shape(p, x.u_star, ut)).powi(2))
        .sum();
    (c, chi2)
}

/// Fit `Q = C (rho_f/g) u*t (u*^2 - u*t^2)` to `points` (those with `Q > 0`;
/// at least two). `None` if fewer than two points have transport.
pub fn fit_duran_kok(physics: &Physics, points: &[QPoint]) -> Option<LawFit> {
    let pts: Vec<QPoint> = points
        .iter()
        .copied()
        .filter(|x| x.q > 0.0 && x.q.is_finite() && x.u_star > 0.0)
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let u_min = pts.iter().map(|x| x.u_star).fold(f64::INFINITY, f64::min);
    let chi = |ut: f64| profiled(physics, &pts, ut).1;
    // Scan, then golden section around the best scan point.
    let top = u_min * (1.0 - 1e-9);
    let grid = |k: usize| top * k as f64 / SCAN_POINTS as f64;
    let best = (1..SCAN_POINTS)
        .min_by(|&a, &b| chi(grid(a)).total_cmp(&chi(grid(b))))
        .expect("scan points");
    let (mut a, mut b) = (grid(best - 1).max(1e-12), grid(best + 1));
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut x1, mut x2) = (b - g * (b - a), a + g * (b - a));
    let (mut f1, mut f2) = (chi(x1), chi(x2));
    for _ in 0..GOLDEN_ITERATIONS {
        if f1 < f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = chi(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = chi(x2);
        }
    }
    let ut = 0.5 * (a + b);
    let (c, chi2) = profiled(physics, &pts, ut);
    // Jacobian of Q = C k ut (u^2 - ut^2): dQ/dC = k ut (u^2 - ut^2), dQ/dut = C k (u^2 - 3 ut^2).
    let k = physics.fluid_density / physics.gravity;
    let (mut a11, mut a12, mut a22) = (0.0, 0.0, 0.0);
    for x in &pts {
        let w = weight(x);
        let jc = duran_kok_shape(physics, x.u_star, ut);
        let jt = c * k * (x.u_star * x.u_star - 3.0 * ut * ut);
        a11 += w * jc * jc;
        a12 += w * jc * jt;
        a22 += w * jt * jt;
    }
    let dof = pts.len() as f64 - 2.0;
    let chi2_per_dof = if dof > 0.0 { chi2 / dof } else { f64::NAN };
    let scale = if chi2_per_dof.is_finite() {
        chi2_per_dof.max(1.0)
    } else {
        1.0
    };
    let det = a11 * a22 - a12 * a12;
    let (vc, vt, cov) = (a22 / det * scale, a11 / det * scale, -a12 / det * scale);
    Some(LawFit {
        law: "Duran et al. 2011 / Kok et al. 2012".into(),
        formula: "Q = C (rho_f/g) u*t (u*^2 - u*t^2)".into(),
        c,
        c_error: vc.sqrt(),
        u_star_t: ut,
        u_star_t_error: vt.sqrt(),
        correlation: cov / (vc * vt).sqrt(),
        chi2_per_dof,
        points: pts.len(),
        at_bound: ut > u_min * (1.0 - AT_BOUND_RELATIVE),
    })
}

/// Fit Bagnold's `Q = C sqrt(D/D_ref) (rho_f/g) u*^3` (linear in `C`) to the
/// points with `Q > 0`; `None` without any.
pub fn fit_bagnold(physics: &Physics, points: &[QPoint]) -> Option<LawFit> {
    let pts: Vec<QPoint> = points
        .iter()
        .copied()
        .filter(|x| x.q > 0.0 && x.q.is_finite())
        .collect();
    if pts.is_empty() {
        return None;
    }
    let shape = |u: f64| {
        (physics.diameter / REFERENCE_DIAMETER).sqrt() * physics.fluid_density / physics.gravity
            * u.powi(3)
    };
    let fq: f64 = pts.iter().map(|x| weight(x) * shape(x.u_star) * x.q).sum();
    let ff: f64 = pts
        .iter()
        .map(|x| weight(x) * shape(x.u_star).powi(2))
        .sum();
    let c = fq / ff;
    let chi2: f64 = pts
        .iter()
        .map(|x| weight(x) * (x.q - c * shape(x.u_star)).powi(2))
        .sum();
    let dof = pts.len() as f64 - 1.0;
    let chi2_per_dof = if dof > 0.0 { chi2 / dof } else { f64::NAN };
    let scale = if chi2_per_dof.is_finite() {
        chi2_per_dof.max(1.0)
    } else {
        1.0
    };
    Some(LawFit {
        law: "Bagnold 1941".into(),
        formula: "Q = C sqrt(D/250um) (rho_f/g) u*^3".into(),
        c,
        c_error: (scale / ff).sqrt(),
        u_star_t: f64::NAN,
        u_star_t_error: f64::NAN,
        correlation: f64::NAN,
        chi2_per_dof,
        points: pts.len(),
        at_bound: false,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points computed from the formula itself (not from the fitting code).
    fn exact(c: f64, ut: f64, rel_error: f64) -> Vec<QPoint> {
        let rg = 1.225 / 9.81;
        [0.25, 0.3, 0.35, 0.4, 0.5, 0.6]
            .iter()
            .map(|&u: &f64| {
                let q = c * rg * ut * (u * u - ut * ut);
                QPoint {
                    u_star: u,
                    q,
                    q_error: rel_error * q,
                }
            })
            .collect()
    }

    #[test]
    fn duran_kok_fit_recovers_exact_parameters() {
        let p = Physics::default();
        let f = fit_duran_kok(&p, &exact(5.0, 0.2, 0.02)).unwrap();
        assert!((f.c - 5.0).abs() < 1e-6, "{f:?}");
        assert!((f.u_star_t - 0.2).abs() < 1e-7, "{f:?}");
        assert!(f.chi2_per_dof < 1e-10, "{f:?}");
        assert!(f.c_error > 0.0 && f.u_star_t_error > 0.0);
        assert_eq!(f.points, 6);
        // Zero-transport points are left out; one point is not enough.
        let mut pts = exact(5.0, 0.2, 0.02);
        pts.insert(
            0,
            QPoint {
                u_star: 0.1,
                q: 0.0,
                q_error: f64::NAN,
            },
        );
        let g = fit_duran_kok(&p, &pts).unwrap();
        assert!((g.u_star_t - 0.2).abs() < 1e-7 && g.points == 6);
        assert!(!f.at_bound && !g.at_bound);
        assert!(fit_duran_kok(&p, &pts[..2]).is_none());
    }

    /// Points of the law with `u*t = 0.24` plus one at `u* = 0.22` with a
    /// little, poorly known transport: the precise points want `u*t = 0.24`,
    /// which the law cannot have with transport at 0.22, so the best `u*t`
    /// is pressed against that point's `u*` and the fit says so.
    #[test]
    fn a_threshold_pressed_against_the_lowest_point_is_flagged() {
        let p = Physics::default();
        let mut pts = exact(5.0, 0.24, 0.02);
        pts.insert(
            0,
            QPoint {
                u_star: 0.22,
                q: 1e-5,
                q_error: 1e-3,
            },
        );
        let f = fit_duran_kok(&p, &pts).unwrap();
        assert!(f.at_bound, "{f:?}");
        assert!((f.u_star_t - 0.22).abs() < 1e-6, "{f:?}");
    }

    /// With Gaussian noise of the stated errors, the stated uncertainties
    /// cover the truth (within 3 sigma in at least 95 % of 200 trials) and
    /// chi^2/dof averages about 1.
    #[test]
    fn duran_kok_uncertainties_cover_the_truth() {
        use rand_distr::{Distribution, StandardNormal};
        let p = Physics::default();
        let mut rng = aeolian_core::rng::stream(9, &[]);
        let (mut miss_c, mut miss_t, mut chi) = (0, 0, 0.0);
        let trials = 200;
        for _ in 0..trials {
            let pts: Vec<QPoint> = exact(4.0, 0.18, 0.05)
                .into_iter()
                .map(|x| {
                    let z: f64 = StandardNormal.sample(&mut rng);
                    QPoint {
                        q: x.q + z * x.q_error,
                        ..x
                    }
                })
                .collect();
            let f = fit_duran_kok(&p, &pts).unwrap();
            miss_c += usize::from((f.c - 4.0).abs() > 3.0 * f.c_error);
            miss_t += usize::from((f.u_star_t - 0.18).abs() > 3.0 * f.u_star_t_error);
            chi += f.chi2_per_dof / trials as f64;
        }
        assert!(miss_c < 10 && miss_t < 10, "{miss_c} {miss_t}");
        assert!(chi > 0.6 && chi < 1.5, "{chi}");
    }

    #[test]
    fn bagnold_fit_recovers_its_coefficient() {
        let p = Physics::default();
        let rg = 1.225 / 9.81;
        let pts: Vec<QPoint> = [0.2, 0.4, 0.6]
            .iter()
            .map(|&u: &f64| QPoint {
                u_star: u,
                q: 1.8 * rg * u.powi(3),
                q_error: 1e-4,
            })
            .collect();
        let f = fit_bagnold(&p, &pts).unwrap();
        assert!((f.c - 1.8).abs() < 1e-12, "{f:?}");
        assert!(f.u_star_t.is_nan());
    }
}
