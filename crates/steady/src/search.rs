//! The search for the bed stress fraction `T` at which a fixed lift-off
//! population replaces itself, `Lambda(T) = 1` (stage 2 of the driver,
//! [`crate::driver`]), as a pure function of a probe `T -> Lambda(T) - 1`, so
//! that it is testable without a wind.
//!
//! The probe solves the wind at a trial `T` to a given momentum tolerance
//! (an *inexact* solve) and returns `Lambda - 1` and the momentum residual
//! reached, or that no wind exists at that `T` (*unattainable*: the rate of
//! the wind iteration runs away, [`crate::driver::RUNAWAY_RATE_FACTOR`]), or
//! that the wind solve failed.
//!
//! **Bracketed secant.** A secant in `x = ln(1 - T)`, its step limited to
//! [`MAX_SECANT_STEP`], inside the bracket `[T_lo, T_hi]` known so far
//! (`Lambda > 1` at `T_lo`, `< 1` or unattainable at `T_hi`; `T_lo = 0`, the
//! clean wind, initially), falling back to reducing `1 - T` fourfold (no
//! upper end yet) or to geometric bisection of `1 - T`. The wind is solved to
//! a tenth of the current `|Lambda - 1|` before `T` moves, and a step is only
//! taken when `|Lambda - 1|` exceeds the momentum tolerance used.
//!
//! **Why lower ends are verified (the wide table's "second branch").** The
//! sign test assumes that a momentum residual `r` changes `Lambda` by at most
//! about `r`. Near the largest bed stress a population can carry, its
//! *attainability edge* `T_max` (above it the wind iteration's rate runs away
//! or the iteration stalls), that fails. On the wide table (32 impacts per
//! cell on a 6-layer bed, `configs/table_wide.toml`; no longer shipped,
//! data/README.md; the test now runs on the default table) the
//! clean-stage population (bred in the log-law wind: impacts at 2.2 to
//! 3.2 m/s, 6 deg) is the first coupled generation's; held fixed, its
//! `Lambda(T)` decreases monotonically (u* = 0.45 m/s: `Lambda - 1` = +0.65,
//! +0.43, +0.22, +0.03 at `T` = 0.973, 0.984, 0.992, 0.996) and reaches 1
//! only within about 1e-3 of `T_max ~ 0.9966`, or not at all (u* = 0.6 m/s
//! with 8 or 16 impacts per cell: `Lambda = 1.10` to `1.16` at `T = 0.9976`,
//! no wind at `0.9978`). At u* = 0.45 `T = 0.996434` gave `Lambda - 1 = +0.0255`
//! after one wind iterate with residual `8.6e-3`, but `-0.0160` with the wind
//! converged at the same `T` (an error of five times the residual); this
//! false lower end was approached from above by unattainable trials and by
//! attained ones at `Lambda - 1 ~ -0.016` until `T_lo = T_hi` to six digits,
//! and the search spent its 60 wind solves there: NotConverged in generation
//! 0, with the last trial's state reported (1 - T = 0.36 %, Q three times its
//! neighbours', 35 deg saltation impacts) -- the "second branch". The
//! apparent jump of `Lambda` across 1 is the edge, not a discontinuity of the
//! splash: beyond it there is no wind, and the last iterate of a runaway wind
//! solve has `Lambda - 1 ~ -0.33`. Hence:
//! * An *unattainable* trial (or, above an attained lower end, a wind solve
//!   that does not settle within `steady.max_iterations`) becomes the upper
//!   end, and the lower end, unless already verified, is *verified*: its
//!   wind solved to `steady.momentum_tolerance`.
//! * A bracket narrower than [`COLLAPSED_BRACKET`] in `x` with `|Lambda - 1|`
//!   above the tolerance also verifies the lower end (a continuous `Lambda`
//!   with the slopes traced, 0.3 to 0.5 per unit `x`, changes by far less
//!   than the tolerance across it).
//! * Verified `Lambda <= 1`, or no wind: the lower end was false. It becomes
//!   the upper end, the lower end falls back to the previous one (the lower
//!   ends only fall back, so this ends), and the loose wind tolerance of this
//!   search is cut by [`LOOSE_REDUCTION`] (its winds misjudged the sign here).
//! * Verified `Lambda > 1` within [`EDGE_RESOLUTION`] of an unattainable
//!   upper end (or of a collapsed one): the population replaces itself more
//!   than once per impact up to the largest stress it can carry,
//!   [`Search::NoRoot`]. The driver then takes that state as an intermediate
//!   generation: the population is not stationary anyway, and the offspring
//!   of its impacts in the weakened wind are the next population (slower:
//!   on the wide table the next generation's root is at `1 - T` of 1 to 3 %,
//!   the saltation branch). In the final generation it is NotConverged.
//!
//! None of this is reached on the default config (no trial there is
//! unattainable and no bracket collapses): its results are unchanged, bit for
//! bit.
//!
//! **A population below the threshold.** The lower end `T = 0` starts with
//! the clean stage's `Lambda_0 > 1`, which is another population's from the
//! second generation on. Just above the impact threshold a generation's
//! population can replace itself less than once per impact even in the clean
//! wind (the 3D wide table at u* = 0.15 m/s, its `u*_it` 0.148 m/s:
//! `Lambda = 0.976` at `T -> 0` in generation 1, se 0.026); the search then
//! bisected `1 - T` onto 1 until it ran out of wind solves. Once every trial
//! has `Lambda < 1` down to `T_hi` within [`EDGE_RESOLUTION`] of 0, `T = 0` is
//! probed for this population: `Lambda(0) < 1` ends the search as
//! [`Search::Subcritical`] (the driver goes on from that state in an
//! intermediate generation, as after [`Search::NoRoot`], and reports the
//! point NotConverged, saying why, in the final one); `Lambda(0) = 1` within
//! tolerance is the root `T = 0`; otherwise the search goes on.
//!
//! **Which root.** A growing saltation layer starts from the clean state
//! (`T = 0`, `Lambda > 1`) and its grain-borne stress rises while each
//! impact more than replaces itself, until `Lambda` first falls to 1: the
//! dynamically reachable steady state is the *smallest* root (where `Lambda`
//! crosses 1 upwards with `T` the state is unstable). The lower bracket end
//! only ever comes from trials with `Lambda > 1` (verified when it matters),
//! steps upwards are bounded by [`MAX_SECANT_STEP`] and, once an upper end is
//! known, the search never leaves the bracket: starting below the roots it
//! returns the first sign change met in steps of at most `ln 2` in `x`, i.e.
//! the smallest root unless `Lambda` dips below 1 and back within one step
//! (`returns_the_smallest_of_two_roots`). A full scan from `T = 0` in every
//! generation is not done: it would cost some ten wind solves per generation
//! and change the default run, and every `Lambda(T)` traced for a fixed
//! population (wide table, u* = 0.4 to 0.6 m/s, 8, 16 and all impacts per
//! cell) decreases monotonically over the attainable `T`: the wide table's
//! second branch was not a second root but the attainability edge of the
//! first generation (above).

/// Largest step of the secant for the bed stress fraction in `x = ln(1 - T)`:
/// `ln 2`, at most a halving or doubling of the bed fluid stress `1 - T` per
/// trial. Two close trials whose `Lambda - 1` differ by less than their Monte
/// Carlo and wind-iteration errors give a secant that points far away (issue
/// 9: at u* = 0.5 m/s a jump from `T = 0.980` to `0.998`, an unattainable
/// stress whose wind solve ran away over 28 ensembles, a third of the point).
pub const MAX_SECANT_STEP: f64 = std::f64::consts::LN_2;
/// Fraction of the current `|Lambda - 1|` to which the wind is converged
/// before the next step in `T` (inexact solves).
pub const WIND_TOLERANCE_FRACTION: f64 = 0.1;
/// Width of the bracket in `x = ln(1 - T)` below which it is *collapsed*: a
/// continuous `Lambda` changes by far less than the tolerances across it, so
/// if `|Lambda - 1|` still exceeds the tolerance the lower end is verified
/// (module docs).
pub const COLLAPSED_BRACKET: f64 = 1e-5;
/// Width of the bracket in `x = ln(1 - T)` below which a verified lower end
/// below an unattainable upper end is the *attainability edge* of the
/// population (1 % of the bed fluid stress): [`Search::NoRoot`].
pub const EDGE_RESOLUTION: f64 = 1e-2;

/// Factor on the loosest wind tolerance of a search each time a lower
/// bracket end proves false (module docs).
pub const LOOSE_REDUCTION: f64 = 0.1;

/// What the probe found at a trial `T`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Probe {
    /// The wind converged to the tolerance asked for: `Lambda - 1` and the
    /// momentum residual reached.
    Value { f: f64, momentum: f64 },
    /// No wind carries this bed stress (too much).
    Unattainable,
    /// The wind solve ran out of iterations.
    Failed,
}

/// Tolerances of one search.
#[derive(Debug, Clone, Copy)]
pub struct Tolerances {
    /// `|Lambda - 1|` of a root.
    pub replacement: f64,
    /// Momentum residual of the wind at a root.
    pub momentum: f64,
    /// Loosest momentum tolerance of a wind solve (the first trials').
    pub loose: f64,
    /// Momentum tolerance of the wind that verifies a lower bracket end (at
    /// most `momentum`).
    pub verify: f64,
}

/// How a search ended. The probe's last evaluation is the state meant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Search {
    /// `|Lambda - 1|` and the momentum residual within tolerance at `t`.
    Found { t: f64 },
    /// The probe failed (its wind solve ran out of iterations).
    Failed,
    /// Out of wind solves, with the bracket reached.
    NotConverged { lo: f64, hi: f64 },
    /// `Lambda > 1` with the converged wind at `lo` (the last probe) while the
    /// bracket collapsed onto `hi`: no root (module docs).
    NoRoot { lo: f64, hi: f64 },
    /// `Lambda < 1` at every trial down to `hi` (below [`EDGE_RESOLUTION`]
    /// in `x`, under 1 % of the stress carried by grains) and, verified, in
    /// the clean wind `T = 0` (the last probe): this population does not
    /// replace itself at any bed stress (module docs).
    Subcritical { hi: f64 },
}

/// The search coordinate `x = ln(1 - T)`.
fn x(t: f64) -> f64 {
    (1.0 - t).ln()
}

/// `T` with `1 - T` the geometric mean of `1 - lo` and `1 - hi`.
fn geometric_mid(lo: f64, hi: f64) -> f64 {
    1.0 - ((1.0 - lo) * (1.0 - hi)).sqrt()
}

/// Find `T` in `[0, 1)` with `Lambda(T) = 1` (module docs). `probe(T, tol)`
/// solves the wind at `T` to the momentum tolerance `tol`; `guess` is the
/// first trial, `f_at_zero = Lambda(0) - 1 > 0` the clean value (the first
/// point of the secant unless `slope` is given); at most `max_solves`
/// probes. After [`Search::Found`] and [`Search::NoRoot`] the last probe was
/// at the `T` meant.
///
/// `slope`, if finite and positive, is `d(Lambda - 1)/dx` expected near the
/// guess (`x = ln(1 - T)`; the driver passes the previous generation's,
/// [`slope_of`]): the first step from the guess is then the Newton step
/// `x - f / slope` (still limited to [`MAX_SECANT_STEP`] and kept inside the
/// bracket) instead of the secant through the clean point `(0, f_at_zero)`,
/// whose chord slope overstates the local one several times when the root
/// is near `T = 1` (about 1.3 against 0.25-0.33 at u* = 0.5 m/s on the
/// shipped table), so that the first step fell short.
pub fn find_stress_fraction<E>(
    mut probe: impl FnMut(f64, f64) -> Result<Probe, E>,
    guess: f64,
    f_at_zero: f64,
    slope: Option<f64>,
    tol: Tolerances,
    max_solves: usize,
) -> Result<Search, E> {
    let mut slope = slope.filter(|s| s.is_finite() && *s > 0.0);
    // Bracket: Lambda > 1 at `lo`, < 1 (or no wind) at `hi`; T = 0 (clean wind) is the known lower end.
    let (mut lo, mut hi) = (0.0_f64, 1.0_f64);
    // `lo` has Lambda > 1 with the wind converged to `tol.verify`; `hi` is unattainable.
    let (mut lo_verified, mut hi_unattainable) = (true, false);
    // The lower ends `lo` had before, to fall back to if it proves false.
    let mut lower: Vec<(f64, bool)> = Vec::new();
    let mut previous = (0.0, f_at_zero);
    let mut t = guess;
    let mut loose = tol.loose.max(tol.momentum);
    let verify_tol = tol.verify.min(tol.momentum);
    let mut tol_wind = loose;
    let mut verify = false;
    // whether `Lambda(0)` of this population has been probed (module docs)
    let mut zero_verified = false;
    for _ in 0..max_solves {
        if verify {
            verify = false;
            match probe(lo, verify_tol)? {
                Probe::Value { f, .. } if f.abs() < tol.replacement => {
                    return Ok(Search::Found { t: lo });
                }
                Probe::Value { f, .. } if f > 0.0 => {
                    lo_verified = true;
                    let resolution = if hi_unattainable {
                        EDGE_RESOLUTION
                    } else {
                        COLLAPSED_BRACKET
                    };
                    if x(lo) - x(hi) < resolution {
                        return Ok(Search::NoRoot { lo, hi });
                    }
                    t = geometric_mid(lo, hi);
                    tol_wind = loose;
                    continue;
                }
                Probe::Value { f, .. } => {
                    previous = (lo, f);
                    hi_unattainable = false;
                }
                Probe::Unattainable | Probe::Failed => hi_unattainable = true,
            }
            // `lo` was false: it is an upper end; fall back to the previous
            // lower end. The loose winds misjudged the sign here: from now on
            // the winds of this search are solved ten times tighter.
            loose = (loose * LOOSE_REDUCTION).max(verify_tol);
            hi = lo;
            (lo, lo_verified) = lower.pop().unwrap_or((0.0, true));
            t = geometric_mid(lo, hi);
            tol_wind = loose;
            // towards an edge, every lower end is verified before it is bisected
            verify = hi_unattainable && !lo_verified;
            continue;
        }
        let used = tol_wind;
        let (f, momentum) = match probe(t, used)? {
            // Above an attained lower end, a wind that does not settle is
            // beyond the attainability edge too (module docs).
            Probe::Unattainable | Probe::Failed if !lower.is_empty() => {
                // No rate carries this stress: too much.
                hi = t;
                hi_unattainable = true;
                // Is `lo` carried (its wind may have been inexact), and is it the edge?
                verify = !lo_verified || x(lo) - x(hi) < EDGE_RESOLUTION;
                t = geometric_mid(lo, hi);
                continue;
            }
            Probe::Unattainable => {
                hi = t;
                hi_unattainable = true;
                t = geometric_mid(lo, hi);
                continue;
            }
            Probe::Failed => return Ok(Search::Failed),
            Probe::Value { f, momentum } => (f, momentum),
        };
        if f.abs() < tol.replacement {
            if momentum < tol.momentum {
                return Ok(Search::Found { t });
            }
            // T is found for this wind: converge the wind at the same T.
            tol_wind = tol.momentum.min(loose);
            continue;
        }
        tol_wind = (WIND_TOLERANCE_FRACTION * f.abs()).clamp(tol.momentum.min(loose), loose);
        if f.abs() <= used && used > tol.momentum {
            // The wind error could flip the sign of f: tighten it before stepping.
            continue;
        }
        if f > 0.0 {
            if t > lo {
                lower.push((lo, lo_verified));
                lo = t;
                lo_verified = used <= verify_tol;
            }
        } else if t < hi {
            hi = t;
            hi_unattainable = false;
        }
        if lower.is_empty() && !zero_verified && hi < 1.0 && -x(hi) < EDGE_RESOLUTION {
            // Lambda < 1 down to T_hi < 1 %, and the lower end T = 0 holds
            // the clean value of another population: verify it for this one.
            zero_verified = true;
            if let Probe::Value { f, .. } = probe(0.0, verify_tol)? {
                if f.abs() < tol.replacement {
                    return Ok(Search::Found { t: 0.0 });
                }
                if f < 0.0 {
                    return Ok(Search::Subcritical { hi });
                }
            }
        }
        if !lower.is_empty() && hi < 1.0 && x(lo) - x(hi) < COLLAPSED_BRACKET {
            // |Lambda - 1| above tolerance across a collapsed bracket: verify `lo`.
            verify = true;
            continue;
        }
        let (t0, f0) = previous;
        previous = (t, f);
        // the secant in x, its step limited to MAX_SECANT_STEP (a noisy
        // pair of close trials can point far away)
        let xs = match slope.take() {
            Some(s) => x(t) - f / s,
            None => x(t) - f * (x(t) - x(t0)) / (f - f0),
        };
        let xs = xs.clamp(x(t) - MAX_SECANT_STEP, x(t) + MAX_SECANT_STEP);
        let secant = 1.0 - xs.exp();
        t = if secant.is_finite() && secant > lo && secant < hi {
            secant
        } else if hi >= 1.0 {
            // No upper end yet: reduce the bed fluid stress fourfold.
            1.0 - (1.0 - lo) / 4.0
        } else {
            // Geometric bisection of 1 - T.
            geometric_mid(lo, hi)
        };
    }
    Ok(Search::NotConverged { lo, hi })
}

/// The least-squares slope `d(Lambda - 1)/dx`, `x = ln(1 - T)`, of a
/// search's converged probes `(T, Lambda - 1)` (one per trial `T`: the last
/// value there), the hint for the next generation's search
/// ([`find_stress_fraction`]); `None` unless at least two trials are apart
/// and the slope is positive (`Lambda` falling as `T` rises).
pub fn slope_of(probes: &[(f64, f64)]) -> Option<f64> {
    let mut last: Vec<(f64, f64)> = Vec::with_capacity(probes.len());
    for &(t, f) in probes {
        match last.iter_mut().find(|(tl, _)| *tl == t) {
            Some(p) => p.1 = f,
            None => last.push((t, f)),
        }
    }
    let n = last.len() as f64;
    if last.len() < 2 {
        return None;
    }
    let xm = last.iter().map(|&(t, _)| x(t)).sum::<f64>() / n;
    let fm = last.iter().map(|(_, f)| f).sum::<f64>() / n;
    let (mut sxf, mut sxx) = (0.0, 0.0);
    for &(t, f) in &last {
        let dx = x(t) - xm;
        sxf += dx * (f - fm);
        sxx += dx * dx;
    }
    let s = sxf / sxx;
    (sxx > 0.0 && s.is_finite() && s > 0.0).then_some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Final-generation tolerances of the default config.
    const TOL: Tolerances = Tolerances {
        replacement: 1e-4,
        momentum: 1e-4,
        loose: 1e-2,
        verify: 1e-4,
    };

    /// A probe whose wind is exact: `Lambda(T) - 1 = f(x(T))`, every wind
    /// solve reaching half its tolerance; the trials are recorded.
    fn exact<'a>(
        f: impl Fn(f64) -> f64 + 'a,
        trials: &'a mut Vec<f64>,
    ) -> impl FnMut(f64, f64) -> Result<Probe, ()> + 'a {
        move |t, tol| {
            trials.push(t);
            Ok(Probe::Value {
                f: f(x(t)),
                momentum: 0.5 * tol,
            })
        }
    }

    #[test]
    fn finds_the_root_of_a_decreasing_replacement() {
        // Lambda = Lambda_0 sqrt(1 - T) (the driver's first-guess model), Lambda_0 = 4.
        let f = |x: f64| 4.0 * (0.5 * x).exp() - 1.0;
        let mut trials = Vec::new();
        let s = find_stress_fraction(exact(f, &mut trials), 0.5, 3.0, None, TOL, 60).unwrap();
        let Search::Found { t } = s else {
            panic!("{s:?}")
        };
        assert!((t - 15.0 / 16.0).abs() < 1e-3, "T = {t}");
        assert!(f(x(t)).abs() < TOL.replacement);
        assert!(trials.len() < 20, "{} trials", trials.len());
    }

    /// With the local slope given, the first step from the guess is a Newton
    /// step: on a linear `Lambda(x)` it lands on the root, where the secant
    /// through the clean point (whose chord is four times steeper) falls short.
    #[test]
    fn a_slope_hint_makes_the_first_step_a_newton_step() {
        // Lambda - 1 = 0.3 (x + 4) near the root x = -4 (T = 0.98168), and
        // Lambda_0 - 1 = 5.6 at T = 0 (a chord slope of 1.4, as at u* = 0.5)
        let f = |x: f64| 0.3 * (x + 4.0);
        let guess = 1.0 - (-4.3_f64).exp();
        let mut hinted = Vec::new();
        let s =
            find_stress_fraction(exact(f, &mut hinted), guess, 5.6, Some(0.3), TOL, 60).unwrap();
        let Search::Found { t } = s else {
            panic!("{s:?}")
        };
        assert!((x(t) + 4.0).abs() < 1e-12, "x = {}", x(t));
        // the second trial is the root (the third converges the wind there)
        assert!((x(hinted[1]) + 4.0).abs() < 1e-12, "trials {hinted:?}");
        let mut chord = Vec::new();
        find_stress_fraction(exact(f, &mut chord), guess, 5.6, None, TOL, 60).unwrap();
        assert!(chord.len() > hinted.len(), "trials {chord:?}");
        // a hint that is not a falling Lambda is ignored
        for bad in [0.0, -0.3, f64::NAN] {
            let mut trials = Vec::new();
            find_stress_fraction(exact(f, &mut trials), guess, 5.6, Some(bad), TOL, 60).unwrap();
            assert_eq!(trials, chord, "hint {bad}");
        }
    }

    #[test]
    fn the_slope_of_probes_is_the_least_squares_line_of_their_last_values() {
        // on the line f = 0.25 x + 1 at three trials, the first trial's
        // earlier (loose-wind) value superseded by its last one
        let at = |x: f64| (1.0 - x.exp(), 0.25 * x + 1.0);
        let probes = [(at(-4.0).0, 0.7), at(-4.0), at(-3.5), at(-4.4)];
        let s = slope_of(&probes).unwrap();
        assert!((s - 0.25).abs() < 1e-12, "slope {s}");
        assert_eq!(slope_of(&probes[..2]), None, "one trial");
        let rising = [(at(-4.0).0, 0.1), (at(-3.5).0, 0.0)];
        assert_eq!(slope_of(&rising), None, "Lambda rising with T");
    }

    /// A population below the threshold: `Lambda < 1` at every `T`, `T = 0`
    /// included, while the clean value passed is another population's
    /// (`Lambda_0 = 1.04`; the 3D wide table at u* = 0.15 m/s, generation 1).
    /// The search ends `Subcritical` after a few trials, the last at `T = 0`,
    /// instead of bisecting onto `T = 0` until it runs out of wind solves.
    #[test]
    fn a_population_below_the_threshold_is_subcritical() {
        let f = |x: f64| -0.024 + 0.4 * x;
        let mut trials = Vec::new();
        let s =
            find_stress_fraction(exact(f, &mut trials), 0.08, 0.04, Some(0.3), TOL, 60).unwrap();
        assert!(
            matches!(s, Search::Subcritical { hi } if -x(hi) < EDGE_RESOLUTION),
            "{s:?}"
        );
        assert_eq!(trials.last(), Some(&0.0), "trials {trials:?}");
        assert!(trials.len() <= 8, "trials {trials:?}");
    }

    /// ... but a root within 1 % of `T = 0` above a verified `Lambda(0) > 1`
    /// is still found.
    #[test]
    fn a_root_near_zero_stress_is_found() {
        let x_root = -0.002;
        // a kink: Lambda barely above 1 from T = 0 to the root, steeper beyond
        let f = |x: f64| 0.4 * (x - x_root) * if x < x_root { 4.0 } else { 1.0 };
        for f_at_zero in [0.04, 1.0, 5.0] {
            let mut trials = Vec::new();
            let s = find_stress_fraction(exact(f, &mut trials), 0.08, f_at_zero, None, TOL, 60)
                .unwrap();
            let Search::Found { t } = s else {
                panic!("{s:?} after {trials:?}")
            };
            assert!(f(x(t)).abs() < TOL.replacement, "T = {t}");
            assert!(trials.len() < 20, "{trials:?}");
        }
    }

    /// `Lambda(T) = 1` at `x = ln(1 - T) = -1, -2.5, -4`: the layer grows from
    /// `T = 0` until Lambda first falls to 1, at `x = -1` (`T = 0.632`); the
    /// second root (Lambda rising through 1) is unstable, the third beyond it.
    #[test]
    fn returns_the_smallest_of_two_roots() {
        let f = |x: f64| 0.1 * (x + 1.0) * (x + 2.5) * (x + 4.0);
        for guess in [0.05, 0.3, 0.5] {
            let mut trials = Vec::new();
            let s =
                find_stress_fraction(exact(f, &mut trials), guess, f(0.0), None, TOL, 60).unwrap();
            let Search::Found { t } = s else {
                panic!("guess {guess}: {s:?}")
            };
            assert!(
                (x(t) + 1.0).abs() < 1e-3,
                "guess {guess}: T = {t}, x = {}",
                x(t)
            );
            // never beyond the first root by more than one bounded step
            let deepest = trials.iter().map(|&t| x(t)).fold(0.0, f64::min);
            assert!(deepest >= -1.0 - MAX_SECANT_STEP - 1e-12, "x = {deepest}");
        }
    }

    /// The wide-table failure (u* = 0.45 m/s, generation 0): near the largest
    /// stress the population can carry, `T_max`, a loose wind overstates
    /// `Lambda` by several times its momentum residual, so that a trial above
    /// the root looks like a lower end; above `T_max` no wind exists. Without
    /// the verification of the lower end the bracket collapsed onto the false
    /// end and the search ran out of wind solves.
    #[test]
    fn a_lower_end_from_an_inexact_wind_is_verified() {
        let (x_root, x_max) = (-5.60, -5.70);
        let truth = |x: f64| 0.4 * (x - x_root);
        let mut trials = Vec::new();
        let probe = |t: f64, tol: f64| -> Result<Probe, ()> {
            trials.push(t);
            if x(t) < x_max {
                return Ok(Probe::Unattainable);
            }
            // a residual just below tol; the sign test assumes |error of f| <= tol
            Ok(Probe::Value {
                f: truth(x(t)) + 5.0 * tol,
                momentum: 0.9 * tol,
            })
        };
        let s = find_stress_fraction(probe, 0.97, 5.0, None, TOL, 60).unwrap();
        let Search::Found { t } = s else {
            panic!("{s:?} after {} trials", trials.len())
        };
        assert!(
            truth(x(t)).abs() < 10.0 * TOL.replacement,
            "T = {t}: true Lambda - 1 = {}",
            truth(x(t))
        );
    }

    /// A population with `Lambda > 1` up to the largest stress it carries
    /// (the clean-stage population at u* = 0.6 m/s on the wide table with 8 or
    /// 16 impacts per cell: `Lambda = 1.10` to `1.16` at `T_max = 0.9976`):
    /// no root, reported at the edge.
    #[test]
    fn no_root_below_the_attainability_edge() {
        let x_max = -6.0;
        let truth = |x: f64| 0.1 + 0.2 * (x - x_max);
        let probe = |t: f64, tol: f64| -> Result<Probe, ()> {
            if x(t) < x_max {
                return Ok(Probe::Unattainable);
            }
            Ok(Probe::Value {
                f: truth(x(t)),
                momentum: 0.5 * tol,
            })
        };
        let s = find_stress_fraction(probe, 0.9, 5.0, None, TOL, 60).unwrap();
        let Search::NoRoot { lo, hi } = s else {
            panic!("{s:?}")
        };
        assert!(x(lo) >= x_max && x(hi) < x_max, "[{lo}, {hi}]");
        assert!(x(lo) - x(hi) < EDGE_RESOLUTION, "[{lo}, {hi}]");
    }
}
