//! Statistics behind the seed figures: standardised variables, histograms,
//! empirical CDFs and Kolmogorov-Smirnov distances against the paper's
//! reference shapes (fig. 7), and the extent of the disturbed bed (fig. 2).

use dem::experiments::impact::Trace;

/// `sqrt(3)`: the half-width, in standard deviations, of a uniform law.
const SQRT_3: f64 = 1.732_050_807_568_877_2;

/// Early disturbance: a bed grain counts as disturbed when, within
/// [`EARLY_WINDOW`] of the impact, it has moved at least this far from where
/// it sat \[D\] (a tenth of a diameter: far more than the elastic
/// compression under the impact, ~1e-3 D).
pub const DISTURBED_DISPLACEMENT: f64 = 0.1;
/// Time after the impactor's straight path reaches the surface within which
/// the early disturbance is measured \[sqrt(D/g)\] (0.4 D/u* at tau* = 0.03;
/// at V = 80 sqrt(gD) the impactor would cover 4 D in it).
pub const EARLY_WINDOW: f64 = 0.05;
/// Final disturbance: a grain has left its pocket when it has moved this far
/// by the end of the run \[D\] (the mobility experiment's criterion).
pub const POCKET_DISPLACEMENT: f64 = 0.5;

/// Sample mean and unbiased standard deviation; `None` for fewer than two
/// values or zero spread.
pub fn mean_std(x: &[f64]) -> Option<(f64, f64)> {
    if x.len() < 2 {
        return None;
    }
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1.0);
    (var > 0.0).then(|| (m, var.sqrt()))
}

/// The standardised variable `xi = (x - <x>) / sigma_x` of every sample
/// (the paper's "variables normalised by the mean and the variance").
pub fn standardize(x: &[f64]) -> Option<Vec<f64>> {
    let (m, s) = mean_std(x)?;
    Some(x.iter().map(|v| (v - m) / s).collect())
}

/// PDF of the standardised exponential law: `f(xi) = exp(-(xi + 1))` for
/// `xi >= -1` (an exponential of mean `m` has standard deviation `m`).
pub fn exponential_pdf(xi: f64) -> f64 {
    if xi < -1.0 { 0.0 } else { (-(xi + 1.0)).exp() }
}

/// CDF of the standardised exponential law, `1 - exp(-(xi + 1))`.
pub fn exponential_cdf(xi: f64) -> f64 {
    if xi < -1.0 {
        0.0
    } else {
        1.0 - (-(xi + 1.0)).exp()
    }
}

/// PDF of the standardised uniform law: `1 / (2 sqrt 3)` on `|xi| <= sqrt 3`.
pub fn uniform_pdf(xi: f64) -> f64 {
    if xi.abs() <= SQRT_3 {
        0.5 / SQRT_3
    } else {
        0.0
    }
}

/// CDF of the standardised uniform law, `(xi + sqrt 3) / (2 sqrt 3)` clamped to \[0, 1\].
pub fn uniform_cdf(xi: f64) -> f64 {
    ((xi + SQRT_3) / (2.0 * SQRT_3)).clamp(0.0, 1.0)
}

/// Kolmogorov-Smirnov distance `sup |F_n(x) - F(x)|` of the samples
/// `sorted` (ascending) from the CDF `cdf`.
pub fn ks_distance(sorted: &[f64], cdf: impl Fn(f64) -> f64) -> f64 {
    let n = sorted.len() as f64;
    sorted
        .iter()
        .enumerate()
        .map(|(i, &x)| {
            let f = cdf(x);
            ((i + 1) as f64 / n - f).max(f - i as f64 / n)
        })
        .fold(f64::NAN, f64::max)
}

/// Density histogram of `x` on `bins` equal bins of `[lo, hi]`: bin centres
/// and `count / (n width)` with `n` all samples (samples outside the range
/// count in `n`, so the density integrates to the fraction inside).
pub fn histogram(x: &[f64], lo: f64, hi: f64, bins: usize) -> (Vec<f64>, Vec<f64>) {
    let w = (hi - lo) / bins as f64;
    let mut c = vec![0usize; bins];
    for &v in x {
        if v >= lo && v < hi {
            c[(((v - lo) / w) as usize).min(bins - 1)] += 1;
        }
    }
    let n = x.len().max(1) as f64;
    let centres = (0..bins).map(|k| lo + (k as f64 + 0.5) * w).collect();
    let dens = c.iter().map(|&k| k as f64 / (n * w)).collect();
    (centres, dens)
}

/// Extent of the bed disturbed by one traced impact.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Disturbance {
    /// Bed grains that moved at least [`DISTURBED_DISPLACEMENT`].
    pub moved: usize,
    /// Span along the bed of the disturbed grains' initial centres \[D\].
    pub width: f64,
    /// Depth of the deepest disturbed grain's initial centre below the
    /// undisturbed surface \[D\].
    pub depth: f64,
}

/// Minimal-image difference along a periodic axis of length `l`.
pub fn wrap(dx: f64, l: f64) -> f64 {
    dx - (dx / l).round() * l
}

/// Positions of grain `i` over the trace, `(x, z)` \[m\], with x unwrapped
/// across the periodic boundary (successive minimal-image differences) and
/// shifted so that the first point's x is `wrap(x0 - aim_x)`.
pub fn path<const D: usize>(tr: &Trace, i: usize, period_x: f64, aim_x: f64) -> Vec<(f64, f64)> {
    let n = tr.n_grains;
    let at = |k: usize, a: usize| tr.positions[(k * n + i) * D + a];
    let mut out = Vec::with_capacity(tr.times.len());
    let mut x = wrap(at(0, 0) - aim_x, period_x);
    let mut prev = at(0, 0);
    for k in 0..tr.times.len() {
        let xr = at(k, 0);
        x += wrap(xr - prev, period_x);
        prev = xr;
        out.push((x, at(k, D - 1)));
    }
    out
}

/// The disturbance of the bed grains (`fixed` ones skipped) in a trace: a
/// grain is disturbed if its largest displacement from its first snapshot,
/// over the snapshots at times `<= t_max` \[s\], reaches `threshold` \[D\]
/// times `d` \[m\].
#[allow(clippy::too_many_arguments)]
pub fn disturbance<const D: usize>(
    tr: &Trace,
    fixed: &[bool],
    period_x: f64,
    aim_x: f64,
    surface: f64,
    d: f64,
    threshold: f64,
    t_max: f64,
) -> Disturbance {
    let k_max = tr.times.partition_point(|&t| t <= t_max).max(1);
    let mut xs = vec![];
    let mut depth = 0.0f64;
    for (i, &f) in fixed.iter().enumerate() {
        if f {
            continue;
        }
        let p = path::<D>(tr, i, period_x, aim_x);
        let (x0, z0) = p[0];
        let far = p[..k_max]
            .iter()
            .any(|&(x, z)| (x - x0).hypot(z - z0) >= threshold * d);
        if far {
            xs.push(x0);
            depth = depth.max((surface - z0) / d);
        }
    }
    let width = if xs.is_empty() {
        0.0
    } else {
        let lo = xs.iter().cloned().fold(f64::INFINITY, f64::min);
        let hi = xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        (hi - lo) / d
    };
    Disturbance {
        moved: xs.len(),
        width,
        depth,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reference_laws_are_standardised() {
        // mean 0 and variance 1 by quadrature
        for f in [exponential_pdf as fn(f64) -> f64, uniform_pdf] {
            let h = 1e-4;
            let (mut m0, mut m1, mut m2) = (0.0, 0.0, 0.0);
            let mut x = -5.0;
            while x < 30.0 {
                let p = f(x + 0.5 * h) * h;
                m0 += p;
                m1 += p * (x + 0.5 * h);
                m2 += p * (x + 0.5 * h).powi(2);
                x += h;
            }
            assert!((m0 - 1.0).abs() < 1e-3 && m1.abs() < 1e-3 && (m2 - 1.0).abs() < 1e-3);
        }
        assert!((exponential_cdf(0.0) - (1.0 - (-1f64).exp())).abs() < 1e-15);
        assert_eq!(uniform_cdf(0.0), 0.5);
    }

    #[test]
    fn ks_of_a_perfect_sample_is_small() {
        let n = 1000;
        let x: Vec<f64> = (0..n)
            .map(|i| (i as f64 + 0.5) / n as f64 * 2.0 * SQRT_3 - SQRT_3)
            .collect();
        assert!(ks_distance(&x, uniform_cdf) <= 0.5 / n as f64 + 1e-12);
        assert!(ks_distance(&x, exponential_cdf) > 0.1);
    }

    #[test]
    fn histogram_integrates_to_one() {
        let x: Vec<f64> = (0..100).map(|i| i as f64 / 100.0).collect();
        let (_, d) = histogram(&x, 0.0, 1.0, 10);
        assert!((d.iter().sum::<f64>() * 0.1 - 1.0).abs() < 1e-12);
    }
}
