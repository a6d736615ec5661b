//! Weighted nonlinear least squares (Levenberg-Marquardt on nalgebra).
//!
//! Minimises `chi^2 = sum_i ((y_i - f(p, x_i)) / sigma_i)^2` over the free
//! parameters, from several starting points (the best is kept), with a
//! central-difference Jacobian. The parameter covariance is
//! `(A^T A)^-1`, `A_ij = (d f_i / d p_j) / sigma_i`, at the minimum: the
//! linearised (Jacobian) covariance, not scaled by `chi^2 / dof` (which is
//! reported beside it). A small hand-written solver rather than the
//! `levenberg-marquardt` crate, whose releases are built on an older
//! nalgebra than the workspace's 0.35 (two nalgebras in one build).

use nalgebra::{DMatrix, DVector};

use super::forms::Condition;

/// One cell statistic: its condition, value and standard error.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub x: Condition,
    pub y: f64,
    pub sigma: f64,
    /// Both the law and the cell put the value at 0 (or a probability at 1)
    /// within half a count ([`super::uncertainty::HALF_COUNT`]), so that the
    /// standard error is a floor: the point's expected share of `chi^2` is
    /// well below 1 (a law below its onset and a cell without events agree
    /// exactly), so it enters the fit but is not counted as a degree of
    /// freedom.
    pub floored: bool,
}

impl Point {
    /// A point whose standard error is not a floor.
    pub fn new(x: Condition, y: f64, sigma: f64) -> Self {
        Self {
            x,
            y,
            sigma,
            floored: false,
        }
    }
}

/// The result of a fit.
#[derive(Debug, Clone, PartialEq)]
pub struct LsqFit {
    /// All parameters (fixed ones at their starting value).
    pub params: Vec<f64>,
    /// Covariance of all parameters (rows and columns of fixed ones zero).
    pub covariance: DMatrix<f64>,
    /// `chi^2` at the minimum.
    pub chi2: f64,
    /// Degrees of freedom: points whose error is not a floor, minus free
    /// parameters.
    pub dof: usize,
}

/// Iterations of Levenberg-Marquardt per start.
const MAX_ITERATIONS: usize = 500;
/// Initial damping, and its factor on a rejected (accepted) step.
const INITIAL_DAMPING: f64 = 1e-3;
const DAMPING_FACTOR: f64 = 10.0;
/// Damping beyond which no step lowers `chi^2` any more (converged).
const MAX_DAMPING: f64 = 1e12;
/// Relative decrease of `chi^2` below which the iteration has converged.
const CHI2_RTOL: f64 = 1e-12;
/// Relative step of the central-difference derivative, and its floor.
const DIFF_STEP: f64 = 1e-6;
const DIFF_FLOOR: f64 = 1e-8;

fn chi2(model: &dyn Fn(&[f64], &Condition) -> f64, pts: &[Point], p: &[f64]) -> f64 {
    pts.iter()
        .map(|q| ((q.y - model(p, &q.x)) / q.sigma).powi(2))
        .sum()
}

/// `A` (points x free parameters) and `b = (y - f) / sigma` at `p`.
fn linearise(
    model: &dyn Fn(&[f64], &Condition) -> f64,
    pts: &[Point],
    p: &[f64],
    free: &[usize],
) -> (DMatrix<f64>, DVector<f64>) {
    let mut a = DMatrix::zeros(pts.len(), free.len());
    let b = DVector::from_iterator(
        pts.len(),
        pts.iter().map(|q| (q.y - model(p, &q.x)) / q.sigma),
    );
    let mut pp = p.to_vec();
    for (col, &j) in free.iter().enumerate() {
        let h = DIFF_STEP * p[j].abs().max(DIFF_FLOOR / DIFF_STEP);
        for (i, q) in pts.iter().enumerate() {
            pp[j] = p[j] + h;
            let up = model(&pp, &q.x);
            pp[j] = p[j] - h;
            let down = model(&pp, &q.x);
            a[(i, col)] = (up - down) / (2.0 * h) / q.sigma;
        }
        pp[j] = p[j];
    }
    (a, b)
}

/// Levenberg-Marquardt from one start; returns the parameters and `chi^2`.
fn minimise(
    model: &dyn Fn(&[f64], &Condition) -> f64,
    pts: &[Point],
    start: &[f64],
    free: &[usize],
) -> (Vec<f64>, f64) {
    let mut p = start.to_vec();
    let mut c = chi2(model, pts, &p);
    if !c.is_finite() {
        return (p, f64::INFINITY);
    }
    let mut lambda = INITIAL_DAMPING;
    for _ in 0..MAX_ITERATIONS {
        let (a, b) = linearise(model, pts, &p, free);
        let ata = a.transpose() * &a;
        let atb = a.transpose() * b;
        let mut improved = false;
        while lambda <= MAX_DAMPING {
            let mut m = ata.clone();
            for k in 0..free.len() {
                m[(k, k)] += lambda * ata[(k, k)].max(f64::MIN_POSITIVE);
            }
            let Some(step) = m.cholesky().map(|ch| ch.solve(&atb)) else {
                lambda *= DAMPING_FACTOR;
                continue;
            };
            let mut q = p.clone();
            for (k, &j) in free.iter().enumerate() {
                q[j] += step[k];
            }
            let cq = chi2(model, pts, &q);
            if cq.is_finite() && cq < c {
                let done = c - cq <= CHI2_RTOL * c.max(f64::MIN_POSITIVE);
                p = q;
                c = cq;
                lambda = (lambda / DAMPING_FACTOR).max(f64::MIN_POSITIVE);
                improved = !done;
                break;
            }
            lambda *= DAMPING_FACTOR;
        }
        if !improved {
            break;
        }
    }
    (p, c)
}

/// Fit `model` to `pts` over the parameters flagged in `free`, starting from
/// each of `starts` (the lowest `chi^2` wins; ties: the first). Errors (as
/// text, for the caller to name the quantity): fewer points than free
/// parameters plus one, a non-positive or non-finite standard error, no
/// start with a finite `chi^2`, or parameters the points do not determine
/// (a singular normal matrix).
pub fn fit(
    model: &dyn Fn(&[f64], &Condition) -> f64,
    pts: &[Point],
    starts: &[Vec<f64>],
    free: &[bool],
    names: &[&str],
) -> Result<LsqFit, String> {
    let idx: Vec<usize> = (0..free.len()).filter(|&j| free[j]).collect();
    let counted = pts.iter().filter(|q| !q.floored).count();
    if counted <= idx.len() {
        return Err(format!(
            "{counted} cells (with an error above the floor) for {} free parameters: at least {} are needed",
            idx.len(),
            idx.len() + 1
        ));
    }
    if let Some(q) = pts
        .iter()
        .find(|q| !(q.sigma > 0.0 && q.sigma.is_finite() && q.y.is_finite()))
    {
        return Err(format!(
            "cell at V = {}, alpha = {}, tau* = {} has value {} with standard error {}",
            q.x.speed, q.x.angle_deg, q.x.shields, q.y, q.sigma
        ));
    }
    let (p, c) = starts.iter().map(|s| minimise(model, pts, s, &idx)).fold(
        (Vec::new(), f64::INFINITY),
        |best, r| {
            if r.1 < best.1 { r } else { best }
        },
    );
    if !c.is_finite() {
        return Err("no starting point gives a finite chi-square".into());
    }
    let (a, _) = linearise(model, pts, &p, &idx);
    let inv = (a.transpose() * &a)
        .try_inverse()
        .filter(|m| (0..idx.len()).all(|k| m[(k, k)].is_finite() && m[(k, k)] > 0.0));
    let Some(inv) = inv else {
        let which: Vec<&str> = idx.iter().map(|&j| names[j]).collect();
        return Err(format!(
            "the cells do not determine the parameters {which:?} (singular normal matrix)"
        ));
    };
    let n = free.len();
    let mut covariance = DMatrix::zeros(n, n);
    for (r, &i) in idx.iter().enumerate() {
        for (s, &j) in idx.iter().enumerate() {
            covariance[(i, j)] = inv[(r, s)];
        }
    }
    Ok(LsqFit {
        params: p,
        covariance,
        chi2: c,
        dof: counted - idx.len(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(speed: f64) -> Condition {
        Condition {
            speed,
            angle_deg: 0.0,
            shields: 0.0,
        }
    }

    /// A straight line through exact points: the textbook closed form
    /// (slope, intercept and their covariance from the normal equations).
    #[test]
    fn straight_line_matches_the_normal_equations() {
        let xs = [1.0, 2.0, 3.0, 4.0, 5.0];
        let ys = [2.9, 5.1, 7.0, 9.2, 10.9];
        let sigma = 0.2;
        let pts: Vec<Point> = xs
            .iter()
            .zip(ys)
            .map(|(&x, y)| Point::new(at(x), y, sigma))
            .collect();
        let line = |p: &[f64], x: &Condition| p[0] + p[1] * x.speed;
        let f = fit(&line, &pts, &[vec![0.0, 0.0]], &[true, true], &["b", "m"]).unwrap();
        // S = 25 (1/sigma^2 = 25 per point): S = 125, Sx = 375, Sxx = 1375,
        // Sy = 25*35.1 = 877.5, Sxy = 25*(2.9+10.2+21+36.8+54.5) = 25*125.4
        let (s, sx, sxx, sy, sxy) = (125.0, 375.0, 1375.0, 877.5, 25.0 * 125.4);
        let det = s * sxx - sx * sx;
        let m = (s * sxy - sx * sy) / det;
        let b = (sxx * sy - sx * sxy) / det;
        assert!((f.params[1] - m).abs() < 1e-8, "{:?}", f.params);
        assert!((f.params[0] - b).abs() < 1e-8);
        assert!((f.covariance[(1, 1)] - s / det).abs() < 1e-8);
        assert!((f.covariance[(0, 0)] - sxx / det).abs() < 1e-8);
        assert_eq!(f.dof, 3);
    }

    #[test]
    fn a_fixed_parameter_stays_and_has_no_variance() {
        let pts: Vec<Point> = (1..6)
            .map(|k| Point::new(at(k as f64), 3.0 * k as f64, 1.0))
            .collect();
        let line = |p: &[f64], x: &Condition| p[0] + p[1] * x.speed;
        let f = fit(&line, &pts, &[vec![0.0, 1.0]], &[false, true], &["b", "m"]).unwrap();
        assert_eq!(f.params[0], 0.0);
        assert!((f.params[1] - 3.0).abs() < 1e-9);
        assert_eq!(f.covariance[(0, 0)], 0.0);
        assert_eq!(f.dof, 4);
    }

    #[test]
    fn undetermined_parameters_and_bad_errors_are_refused() {
        let pts: Vec<Point> = (0..4).map(|_| Point::new(at(2.0), 1.0, 0.1)).collect();
        let line = |p: &[f64], x: &Condition| p[0] + p[1] * x.speed;
        let e = fit(&line, &pts, &[vec![0.0, 0.0]], &[true, true], &["b", "m"]).unwrap_err();
        assert!(e.contains("do not determine"), "{e}");
        let mut bad = pts.clone();
        bad[1].sigma = 0.0;
        let e = fit(&line, &bad, &[vec![0.0, 0.0]], &[true, false], &["b", "m"]).unwrap_err();
        assert!(e.contains("standard error 0"), "{e}");
        let e = fit(
            &line,
            &pts[..2],
            &[vec![0.0, 0.0]],
            &[true, true],
            &["b", "m"],
        )
        .unwrap_err();
        assert!(e.contains("at least 3"), "{e}");
    }
}
