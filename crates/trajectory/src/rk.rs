//! The Dormand-Prince 5(4) embedded Runge-Kutta pair with its dense output.
//!
//! J. R. Dormand & P. J. Prince, "A family of embedded Runge-Kutta formulae",
//! J. Comput. Appl. Math. 6, 19-26 (1980); coefficients, error estimate,
//! step-size control and the 4th-order continuous extension as in Hairer,
//! Nørsett & Wanner, "Solving Ordinary Differential Equations I" (2nd ed.
//! 1993), section II.5-II.6 (their code DOPRI5). The scheme has the FSAL
//! property: the last stage of an accepted step is the first of the next.

/// Dimension of the state `[x, z, v_x, v_z, J_x/m, J_z/m]` (position \[m\],
/// velocity \[m/s\], accumulated drag impulse per unit grain mass \[m/s\]).
pub const N: usize = 6;

/// A state or a derivative.
pub type Vector = [f64; N];

// Nodes c_i (1/5, 3/10, 4/5, 8/9, 1, 1) are not needed: the equation of
// motion is autonomous.
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// error coefficients b - b_hat
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// dense output (Hairer's DOPRI5 "d" coefficients)
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// Safety factor of the step-size controller.
pub const SAFETY: f64 = 0.9;
/// Largest step growth per accepted step.
pub const MAX_GROWTH: f64 = 10.0;
/// Largest step reduction per rejected step.
pub const MIN_SHRINK: f64 = 0.2;

/// One attempted step from `y0` (with `k1 = f(y0)`) of size `h`.
#[derive(Debug, Clone)]
pub struct Step {
    pub h: f64,
    pub y0: Vector,
    pub y1: Vector,
    pub k: [Vector; 7],
    /// RMS of the error estimate scaled by `atol + rtol max(|y0|, |y1|)`;
    /// the step is accepted when `err <= 1`.
    pub err: f64,
}

#[inline]
fn axpy(y: &Vector, h: f64, terms: &[(f64, &Vector)]) -> Vector {
    let mut out = *y;
    for i in 0..N {
        let mut s = 0.0;
        for &(c, k) in terms {
            s += c * k[i];
        }
        out[i] += h * s;
    }
    out
}

/// Attempt one Dormand-Prince step of size `h` from `y0`, `k1 = f(y0)`.
#[inline]
pub fn attempt(
    f: &mut impl FnMut(&Vector) -> Vector,
    y0: &Vector,
    k1: &Vector,
    h: f64,
    rtol: f64,
    atol: f64,
) -> Step {
    let k2 = f(&axpy(y0, h, &[(A21, k1)]));
    let k3 = f(&axpy(y0, h, &[(A31, k1), (A32, &k2)]));
    let k4 = f(&axpy(y0, h, &[(A41, k1), (A42, &k2), (A43, &k3)]));
    let k5 = f(&axpy(
        y0,
        h,
        &[(A51, k1), (A52, &k2), (A53, &k3), (A54, &k4)],
    ));
    let k6 = f(&axpy(
        y0,
        h,
        &[(A61, k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
    ));
    let y1 = axpy(
        y0,
        h,
        &[(A71, k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
    );
    let k7 = f(&y1);
    let mut sum = 0.0;
    for i in 0..N {
        let e = h * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
        let sc = atol + rtol * y0[i].abs().max(y1[i].abs());
        sum += (e / sc) * (e / sc);
    }
    Step {
        h,
        y0: *y0,
        y1,
        k: [*k1, k2, k3, k4, k5, k6, k7],
        err: (sum / N as f64).sqrt(),
    }
}

/// Factor by which to multiply `h` after a step with scaled error `err`:
/// `0.9 err^(-1/5)`, limited to `[0.2, 10]` (Hairer et al. II.4).
#[inline]
pub fn step_factor(err: f64) -> f64 {
    if err == 0.0 {
        MAX_GROWTH
    } else {
        (SAFETY * err.powf(-0.2)).clamp(MIN_SHRINK, MAX_GROWTH)
    }
}

/// Step-size control with Gustafsson's predictive term (K. Gustafsson, ACM
/// TOMS 20, 496-517, 1994; as in Hairer & Wanner's RADAU5): after an accepted
/// step the new size is the smaller of the classical `0.9 err^(-1/5) h` and
/// `0.9 (h/h_prev) (err_prev/err)^(1/5) err^(-1/5) h`, which follows a trend of
/// shrinking steps (a grain descending towards the bed) without a rejection at
/// every other step.
#[derive(Debug, Clone, Copy, Default)]
pub struct Controller {
    /// Previous accepted step and its `max(err, 1e-2)^(1/5)`.
    prev: Option<(f64, f64)>,
}

/// Floor of the remembered error of the predictive controller (RADAU5's `1e-2`).
const PREDICTIVE_ERR_FLOOR: f64 = 1e-2;
/// `PREDICTIVE_ERR_FLOOR^(1/5) = 10^(-2/5)` (tested).
const PREDICTIVE_ERR_FLOOR_FIFTH_ROOT: f64 = 0.398_107_170_553_497_25;

impl Controller {
    /// Next step size after an accepted step `h` with error `err`; no growth
    /// right after a rejection.
    pub fn accepted(&mut self, h: f64, err: f64, after_rejection: bool) -> f64 {
        // one power per step: q = err^(1/5), as exp(ln(err) / 5) (the
        // platform's exp and ln take half the time of its pow)
        let q = (err.max(1e-10).ln() * 0.2).exp();
        let mut fac = (SAFETY / q).clamp(MIN_SHRINK, MAX_GROWTH);
        if let Some((h_prev, q_prev)) = self.prev {
            let pred = (SAFETY * (h / h_prev) * q_prev / (q * q)).clamp(MIN_SHRINK, MAX_GROWTH);
            fac = fac.min(pred);
        }
        if after_rejection {
            fac = fac.min(1.0);
        }
        let q_floor = if err >= PREDICTIVE_ERR_FLOOR {
            q
        } else {
            PREDICTIVE_ERR_FLOOR_FIFTH_ROOT
        };
        self.prev = Some((h, q_floor));
        h * fac
    }
}

/// Hairer et al.'s starting step (II.4, algorithm "HINIT") for `y0`, `f0 = f(y0)`.
pub fn initial_step(
    f: &mut impl FnMut(&Vector) -> Vector,
    y0: &Vector,
    f0: &Vector,
    rtol: f64,
    atol: f64,
) -> f64 {
    let norm = |v: &Vector| {
        let mut s = 0.0;
        for i in 0..N {
            let sc = atol + rtol * y0[i].abs();
            s += (v[i] / sc).powi(2);
        }
        (s / N as f64).sqrt()
    };
    let (d0, d1) = (norm(y0), norm(f0));
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let y1 = axpy(y0, h0, &[(1.0, f0)]);
    let f1 = f(&y1);
    let mut diff = [0.0; N];
    for i in 0..N {
        diff[i] = f1[i] - f0[i];
    }
    let d2 = norm(&diff) / h0;
    let m = d1.max(d2);
    let h1 = if m <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / m).powf(0.2)
    };
    (100.0 * h0).min(h1)
}

/// A Newton step in `theta` (units of the step) below which [`Dense::root_from`]
/// stops: with `|g''/g'|` of order 1 to 100 on a step, the error left is
/// below `1e-16`, the resolution of `theta`.
pub const NEWTON_CONVERGED: f64 = 1e-9;

/// The dense output of an accepted step, in power form
/// `y(t0 + theta h) = c0 + c1 theta + c2 theta^2 + c3 theta^3 + c4 theta^4`,
/// `theta` in `[0, 1]`: Hairer's 4th-order continuous extension of DOPRI5
/// (it matches `y` and `h f` at both ends of the step).
#[derive(Debug, Clone)]
pub struct Dense {
    pub h: f64,
    c: [Vector; 5],
}

impl Dense {
    pub fn new(s: &Step) -> Self {
        let [k1, _, k3, k4, k5, k6, k7] = &s.k;
        let h = s.h;
        let mut c = [[0.0; N]; 5];
        for i in 0..N {
            let r1 = s.y0[i];
            let r2 = s.y1[i] - s.y0[i];
            let r3 = h * k1[i] - r2;
            let r4 = r2 - h * k7[i] - r3;
            let r5 =
                h * (D1 * k1[i] + D3 * k3[i] + D4 * k4[i] + D5 * k5[i] + D6 * k6[i] + D7 * k7[i]);
            c[0][i] = r1;
            c[1][i] = r2 + r3;
            c[2][i] = r4 + r5 - r3;
            c[3][i] = -(r4 + 2.0 * r5);
            c[4][i] = r5;
        }
        Self { h, c }
    }

    /// Component `i` at `theta`.
    #[inline]
    pub fn value(&self, i: usize, th: f64) -> f64 {
        let c = &self.c;
        c[0][i] + th * (c[1][i] + th * (c[2][i] + th * (c[3][i] + th * c[4][i])))
    }

    /// `d/dtheta` of component `i` at `theta`.
    #[inline]
    pub fn slope(&self, i: usize, th: f64) -> f64 {
        let c = &self.c;
        c[1][i] + th * (2.0 * c[2][i] + th * (3.0 * c[3][i] + th * 4.0 * c[4][i]))
    }

    /// The whole state at `theta`.
    pub fn state(&self, th: f64) -> Vector {
        let mut y = [0.0; N];
        for (i, v) in y.iter_mut().enumerate() {
            *v = self.value(i, th);
        }
        y
    }

    /// The `theta` in `[lo, hi]` where `g(theta) = 0`, for `g` with a sign change
    /// on the bracket and derivative `dg`: Newton's method safeguarded by
    /// bisection, from the bracket's midpoint, to the resolution of `f64`.
    pub fn root(g: impl Fn(f64) -> f64, dg: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
        Self::root_from(g, dg, lo, hi, 0.5 * (lo + hi))
    }

    /// [`Dense::root`] from the first guess `start` in `(lo, hi)` (the
    /// midpoint if it is not inside). Besides the `f64` resolution of the
    /// bracket or of the iterate, the iteration stops after a Newton step
    /// smaller than [`NEWTON_CONVERGED`]: Newton converges quadratically,
    /// so the error left after it is of order that step squared times
    /// `|g''/g'|`, below the resolution of `theta`.
    pub fn root_from(
        g: impl Fn(f64) -> f64,
        dg: impl Fn(f64) -> f64,
        lo: f64,
        hi: f64,
        start: f64,
    ) -> f64 {
        let glo = g(lo);
        Self::root_known(g, dg, lo, hi, glo, start)
    }

    /// [`Dense::root_from`] with `g(lo)` known.
    fn root_known(
        g: impl Fn(f64) -> f64,
        dg: impl Fn(f64) -> f64,
        mut lo: f64,
        mut hi: f64,
        glo: f64,
        start: f64,
    ) -> f64 {
        if glo == 0.0 {
            return lo;
        }
        let rising = glo < 0.0;
        let mut th = if start > lo && start < hi {
            start
        } else {
            0.5 * (lo + hi)
        };
        for _ in 0..100 {
            let v = g(th);
            if v == 0.0 {
                return th;
            }
            if (v < 0.0) == rising {
                lo = th
            } else {
                hi = th
            }
            let d = dg(th);
            let newton = th - v / d;
            let next = if d != 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            let step = (next - th).abs();
            if step <= 4.0 * f64::EPSILON * th.abs().max(f64::MIN_POSITIVE)
                || hi - lo <= f64::EPSILON
                || (next == newton && step <= NEWTON_CONVERGED)
            {
                return next;
            }
            th = next;
        }
        th
    }

    /// `theta` in `[lo, hi]` where component `i` equals `target` (sign change
    /// assumed), from the linear interpolation of the component between the
    /// bracket's ends (within a fraction of the bracket of the root on a
    /// monotone piece of a step, so that Newton needs two or three iterations).
    pub fn crossing(&self, i: usize, target: f64, lo: f64, hi: f64) -> f64 {
        self.crossing_between(i, target, (lo, self.value(i, lo)), (hi, self.value(i, hi)))
    }

    /// [`Dense::crossing`] with the component's values at the ends known,
    /// `(lo, y_i(lo))` and `(hi, y_i(hi))` (the profile tally knows them: the
    /// previous edge crossed, the end of the piece).
    pub fn crossing_between(&self, i: usize, target: f64, lo: (f64, f64), hi: (f64, f64)) -> f64 {
        let (glo, ghi) = (lo.1 - target, hi.1 - target);
        let start = lo.0 + (hi.0 - lo.0) * glo / (glo - ghi);
        Self::root_known(
            |t| self.value(i, t) - target,
            |t| self.slope(i, t),
            lo.0,
            hi.0,
            glo,
            start,
        )
    }

    /// `theta` in `[lo, hi]` where component `i` is extremal (its slope changes sign).
    pub fn extremum(&self, i: usize, lo: f64, hi: f64) -> f64 {
        let c = &self.c;
        let curv = |t: f64| 2.0 * c[2][i] + t * (6.0 * c[3][i] + t * 12.0 * c[4][i]);
        Self::root(|t| self.slope(i, t), curv, lo, hi)
    }

    /// First root in `(0, 1]` of component `i` for a step that starts exactly at
    /// zero (`c0 = 0`, slope > 0) and ends below: the root of `value / theta`.
    pub fn root_after_zero_start(&self, i: usize) -> f64 {
        let c = &self.c;
        let g = |t: f64| c[1][i] + t * (c[2][i] + t * (c[3][i] + t * c[4][i]));
        let dg = |t: f64| c[2][i] + t * (2.0 * c[3][i] + t * 3.0 * c[4][i]);
        Self::root(g, dg, 0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// y' = -y (all components) over [0, 1]: global error well below the tolerance
    /// scale, and the dense output agrees with exp(-t) inside steps.
    #[test]
    fn exponential_decay_is_accurate() {
        let mut f = |y: &Vector| {
            let mut d = [0.0; N];
            for i in 0..N {
                d[i] = -y[i];
            }
            d
        };
        let (rtol, atol) = (1e-10, 1e-12);
        let mut y = [1.0; N];
        let mut k1 = f(&y);
        let mut h = initial_step(&mut f, &y, &k1, rtol, atol);
        let mut t = 0.0;
        let mut worst_dense: f64 = 0.0;
        while t < 1.0 {
            let hh = h.min(1.0 - t);
            let s = attempt(&mut f, &y, &k1, hh, rtol, atol);
            if s.err <= 1.0 {
                let d = Dense::new(&s);
                for j in 1..10 {
                    let th = j as f64 / 10.0;
                    worst_dense = worst_dense.max((d.value(0, th) - (-(t + th * hh)).exp()).abs());
                }
                t += hh;
                y = s.y1;
                k1 = s.k[6];
            }
            h = hh * step_factor(s.err);
        }
        assert!((y[0] - (-1.0f64).exp()).abs() < 1e-9, "{}", y[0]);
        assert!(worst_dense < 1e-9, "{worst_dense}");
    }

    #[test]
    fn controller_constants() {
        assert!(
            (PREDICTIVE_ERR_FLOOR.powf(0.2) / PREDICTIVE_ERR_FLOOR_FIFTH_ROOT - 1.0).abs() < 1e-15
        );
        // the classical factor 0.9 err^(-1/5) on the first step, e.g. err = 1/32 -> 1.8
        let mut c = Controller::default();
        assert!((c.accepted(1.0, 1.0 / 32.0, false) - 1.8).abs() < 1e-14);
    }

    /// Crossings of a quartic with known roots, from the interpolated start:
    /// `(t - 0.3)(t + 2)(t^2 + 1) = t^4 + 1.7 t^3 + 0.4 t^2 + 1.7 t - 0.6`
    /// crosses 0 at 0.3 only in [0, 1]; its value there plus an offset is
    /// crossed where the shifted quartic vanishes (checked by a bisection to
    /// the last bit, independent of the Newton iteration).
    #[test]
    fn crossings_of_a_quartic_are_exact() {
        let q = [-0.6, 1.7, 0.4, 1.7, 1.0];
        let mut c = [[0.0; N]; 5];
        for (j, v) in q.iter().enumerate() {
            c[j][1] = *v;
        }
        let d = Dense { h: 1.0, c };
        let th = d.crossing(1, 0.0, 0.0, 1.0);
        assert!((th - 0.3).abs() <= 2.0 * f64::EPSILON, "{th}");
        let f = |t: f64| -0.6 + t * (1.7 + t * (0.4 + t * (1.7 + t)));
        for target in [-0.55, -0.3, 0.1, 1.0, 3.5] {
            let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
            while hi - lo > f64::EPSILON {
                let m = 0.5 * (lo + hi);
                if f(m) < target { lo = m } else { hi = m }
            }
            let th = d.crossing(1, target, 0.0, 1.0);
            assert!(
                (th - lo).abs() <= 4.0 * f64::EPSILON,
                "{target}: {th} vs {lo}"
            );
        }
    }

    /// The 5th-order solution integrates a quartic exactly; the dense output
    /// interpolates a cubic in t exactly.
    #[test]
    fn polynomials_and_roots() {
        // y0' = 1, y1' = y0 => y1 = t^2/2; y2' = y1 => t^3/6
        let mut f = |y: &Vector| [1.0, y[0], y[1], 0.0, 0.0, 0.0];
        let y0 = [0.0; N];
        let k1 = f(&y0);
        let s = attempt(&mut f, &y0, &k1, 2.0, 1e-8, 1e-8);
        assert!((s.y1[2] - 8.0 / 6.0).abs() < 1e-14);
        let d = Dense::new(&s);
        for j in 0..=8 {
            let th = j as f64 / 8.0;
            let t = 2.0 * th;
            assert!((d.value(2, th) - t * t * t / 6.0).abs() < 1e-13);
        }
        // t^2/2 = 0.5 at t = 1, i.e. theta = 0.5
        let th = d.crossing(1, 0.5, 0.0, 1.0);
        assert!((th - 0.5).abs() < 1e-15, "{th}");
    }
}
