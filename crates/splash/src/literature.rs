//! A published splash law in place of the DEM table: the splash of COMSALT,
//! Kok & Renno (2009), J. Geophys. Res. 114, D17204 (doi 10.1029/2009JD011702),
//! for the swap test of the steady-state driver (`steady.splash = "literature"`).
//!
//! The forms are the paper's (section 2.3); the constants are those of the
//! authors' released implementation, `github.com/jfkok/COMSALT`
//! (`load_parameters.m`, `bounce_trajectory.m`, `init_cond.m`,
//! `saltation_trajectory.m`), except the rebound probability, for which we use
//! Anderson & Haff (1991)'s constants `B = 0.95`, `gamma = 2 s/m` (the form
//! and values COMSALT cites; the released code sets `0.96` and `1 s/m`). We
//! could not read the published text itself; `docs/splash-validation.md`
//! ("Swap test: literature splash") lists each constant with its source.
//! Speeds below are in units of `sqrt(g D)` unless said otherwise; angles in
//! degrees above the downwind horizontal.
//!
//! * **Rebound probability** `P_reb = B (1 - exp(-gamma v_imp))`, `v_imp` in m/s.
//! * **Rebound velocity** `alpha_R v_imp` at angle `theta_R`: the fraction of
//!   the impact energy the rebound keeps, `alpha_R^2`, is normal with mean
//!   0.45 and standard deviation 0.22, limited to `[0.01, 0.998]` (the code:
//!   `alpha_R = min(0.999, sqrt(max(0.01, N(0.45, 0.22))))`); `theta_R` is
//!   exponential with mean 40 deg, limited to `[1, 179]` deg.
//! * **Number of ejecta** with mean `N = a v_imp / sqrt(g D)`, `a = 0.02`,
//!   rounded stochastically to `floor(N)` or `ceil(N)` (mean exactly `N`).
//! * **Ejection velocity**: speed exponential with mean
//!   `C = (alpha_ej / a) sqrt(g D)`, `alpha_ej = (1 - alpha_R) / 2.5` the
//!   fraction of the impact momentum spent on ejecta (`alpha_R = 0` when the
//!   impactor does not rebound), then lowered (each ejectum's uniform number
//!   multiplied by a further uniform number, in turn, as the code does) until
//!   the lift-offs carry no more momentum and energy than the impactor
//!   brought; angle exponential with mean 50 deg, limited to `[1, 179]` deg.
//!
//! The released code also drops the ejecta of a non-rebounding impact whose
//! `N < 1` (its impactor is replaced by a splashed grain in its particle
//! bookkeeping); that belongs to COMSALT's population scheme, not to the
//! splash law, and is not applied here: in this driver every impact's ejecta
//! count.
//!
//! [`KokRenno2009::moments`](SplashFunction::moments) is exact for the
//! rebound probability, the ejecta number and the rebound statistics; the
//! ejection-speed mean and variance are those *before* the momentum/energy
//! bound (which only lowers speeds, and acts mostly on slow impacts).

use aeolian_core::Physics;
use rand::{Rng, RngExt};

use crate::function::SplashFunction;
use crate::record::{SplashDraw, velocity_from_speed_angle};
use crate::stats::Moments;
use crate::synthetic::{ANDERSON_HAFF_REBOUND_MAX, ANDERSON_HAFF_REBOUND_RATE};

/// `B` of the rebound probability in the released COMSALT code (`P_reb = 0.96`).
pub const COMSALT_CODE_REBOUND_MAX: f64 = 0.96;
/// `gamma` \[s/m\] of the rebound probability in the released COMSALT code (`gamma = 1`).
pub const COMSALT_CODE_REBOUND_RATE: f64 = 1.0;
/// Mean fraction of the impact kinetic energy a rebounding grain keeps,
/// `<alpha_R^2> = 0.45` (COMSALT `mu_alpha_R = sqrt(0.45)`).
pub const KOK_RENNO_REBOUND_ENERGY_MEAN: f64 = 0.45;
/// Standard deviation of `alpha_R^2`, 0.22 (COMSALT `sigma_alpha_R = sqrt(0.22)`).
pub const KOK_RENNO_REBOUND_ENERGY_SD: f64 = 0.22;
/// Limits of `alpha_R^2` (COMSALT `max(0.01, ..)`) and of `alpha_R` (`min(0.999, ..)`).
pub const KOK_RENNO_REBOUND_ENERGY_MIN: f64 = 0.01;
pub const KOK_RENNO_RESTITUTION_MAX: f64 = 0.999;
/// Mean of the exponential rebound angle \[deg\] (COMSALT `mu_angle = 40`).
pub const KOK_RENNO_REBOUND_ANGLE_DEG: f64 = 40.0;
/// Mean of the exponential ejection angle \[deg\] (COMSALT `init_mu_angle = 50`).
pub const KOK_RENNO_EJECTION_ANGLE_DEG: f64 = 50.0;
/// Limits of the exponential rebound and ejection angles \[deg\] (COMSALT: 1 and 179).
pub const KOK_RENNO_ANGLE_LIMITS_DEG: (f64, f64) = (1.0, 179.0);
/// Ejecta per unit impact speed `a` in `N = a v_imp / sqrt(g D)` (COMSALT `a_splash = 0.020`).
pub const KOK_RENNO_EJECTA_PER_SPEED: f64 = 0.02;
/// Of the impact momentum the rebound does not keep, `1 / 2.5` goes to the
/// ejecta: `alpha_ej = (1 - alpha_R) / 2.5` (COMSALT `alpha_ej_fract = 2.5`).
pub const KOK_RENNO_EJECTA_MOMENTUM_DIVISOR: f64 = 2.5;
/// Rounds of lowering the ejection speeds before they are scaled down to
/// meet the momentum/energy bound exactly (COMSALT stops with an error after 1000).
pub const MAX_BOUND_ROUNDS: usize = 1000;

/// Points of the quadrature of the restitution moments over the normal law of `alpha_R^2`.
const QUADRATURE_POINTS: usize = 20_000;
/// Half-width of that quadrature, in standard deviations.
const QUADRATURE_HALF_WIDTH_SD: f64 = 10.0;

/// The Kok & Renno (2009) splash law (module docs give the laws and sources).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KokRenno2009 {
    /// `B` of `P_reb = B (1 - exp(-gamma v_imp))` \[-\].
    pub rebound_probability_max: f64,
    /// `gamma` \[s/m\].
    pub rebound_probability_rate: f64,
    /// `sqrt(g D)` of the grains \[m/s\].
    pub speed_scale: f64,
    /// Mean and standard deviation of `alpha_R^2` \[-\].
    pub rebound_energy_mean: f64,
    pub rebound_energy_sd: f64,
    /// Mean of the exponential rebound angle \[deg\].
    pub rebound_angle_deg: f64,
    /// `a` of `N = a v_imp / sqrt(g D)` \[-\].
    pub ejecta_per_speed: f64,
    /// `alpha_ej = (1 - alpha_R) / this` \[-\].
    pub ejecta_momentum_divisor: f64,
    /// Mean of the exponential ejection angle \[deg\].
    pub ejection_angle_deg: f64,
    /// Degenerate variant for closed-form tests: if set, every rebound and
    /// every ejectum leaves with this velocity `[vx, vz]` \[sqrt(g D)\]
    /// (probabilities and numbers unchanged).
    pub fixed_liftoff: Option<[f64; 2]>,
    /// `(E[alpha_R], E[alpha_R^2])` under the limited normal law (precomputed).
    restitution_moments: (f64, f64),
}

impl KokRenno2009 {
    /// The law for grains of `physics`, with the constants of the module docs.
    pub fn new(physics: &Physics) -> Self {
        let mut s = Self {
            rebound_probability_max: ANDERSON_HAFF_REBOUND_MAX,
            rebound_probability_rate: ANDERSON_HAFF_REBOUND_RATE,
            speed_scale: physics.speed_scale(),
            rebound_energy_mean: KOK_RENNO_REBOUND_ENERGY_MEAN,
            rebound_energy_sd: KOK_RENNO_REBOUND_ENERGY_SD,
            rebound_angle_deg: KOK_RENNO_REBOUND_ANGLE_DEG,
            ejecta_per_speed: KOK_RENNO_EJECTA_PER_SPEED,
            ejecta_momentum_divisor: KOK_RENNO_EJECTA_MOMENTUM_DIVISOR,
            ejection_angle_deg: KOK_RENNO_EJECTION_ANGLE_DEG,
            fixed_liftoff: None,
            restitution_moments: (0.0, 0.0),
        };
        s.restitution_moments = s.restitution_quadrature();
        s
    }

    /// The law with the rebound-probability constants of the released COMSALT
    /// code (`load_parameters.m`: `P_reb = 0.96`, `gamma = 1 s/m`) instead of
    /// Anderson & Haff's; for the sensitivity study of the swap test.
    pub fn with_released_code_rebound(physics: &Physics) -> Self {
        Self {
            rebound_probability_max: COMSALT_CODE_REBOUND_MAX,
            rebound_probability_rate: COMSALT_CODE_REBOUND_RATE,
            ..Self::new(physics)
        }
    }

    /// The degenerate variant: every lift-off at `velocity` \[sqrt(g D)\].
    pub fn with_fixed_liftoff(mut self, velocity: [f64; 2]) -> Self {
        self.fixed_liftoff = Some(velocity);
        self
    }

    /// `P_reb` at impact speed `speed` \[sqrt(g D)\].
    pub fn rebound_probability(&self, speed: f64) -> f64 {
        self.rebound_probability_max
            * (1.0 - (-self.rebound_probability_rate * speed.max(0.0) * self.speed_scale).exp())
    }

    /// Mean number of ejecta `N = a v_imp / sqrt(g D)` at `speed` \[sqrt(g D)\].
    pub fn ejecta_mean(&self, speed: f64) -> f64 {
        self.ejecta_per_speed * speed.max(0.0)
    }

    /// `alpha_R` of a draw `x` of `alpha_R^2` (the code's limits).
    fn restitution_of(x: f64) -> f64 {
        x.max(KOK_RENNO_REBOUND_ENERGY_MIN)
            .sqrt()
            .min(KOK_RENNO_RESTITUTION_MAX)
    }

    /// `(E[alpha_R], E[alpha_R^2])` by the composite Simpson rule over
    /// `mean +- 10 sd` of the normal law of `alpha_R^2` (the tails beyond carry
    /// a probability below 1e-22).
    fn restitution_quadrature(&self) -> (f64, f64) {
        let (m, sd) = (self.rebound_energy_mean, self.rebound_energy_sd);
        let n = QUADRATURE_POINTS;
        let (a, b) = (
            m - QUADRATURE_HALF_WIDTH_SD * sd,
            m + QUADRATURE_HALF_WIDTH_SD * sd,
        );
        let h = (b - a) / n as f64;
        let (mut e1, mut e2) = (0.0, 0.0);
        for k in 0..=n {
            let x = a + k as f64 * h;
            let w = if k == 0 || k == n {
                1.0
            } else if k % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let pdf =
                (-0.5 * ((x - m) / sd).powi(2)).exp() / (sd * (2.0 * std::f64::consts::PI).sqrt());
            let r = Self::restitution_of(x);
            e1 += w * pdf * r;
            e2 += w * pdf * r * r;
        }
        (e1 * h / 3.0, e2 * h / 3.0)
    }

    /// Mean and variance of an exponential law of mean `mu` limited to `[lo, hi]`:
    /// `E = lo + mu (e^{-lo/mu} - e^{-hi/mu})`, `E[Y^2]` likewise by parts.
    fn limited_exponential_moments(mu: f64, lo: f64, hi: f64) -> (f64, f64) {
        let (el, eh) = ((-lo / mu).exp(), (-hi / mu).exp());
        let mean = lo + mu * (el - eh);
        // E[Y^2] = lo^2 P(X<lo) + int_lo^hi x^2 f(x) dx + hi^2 P(X>hi),
        // int x^2 e^{-x/mu}/mu dx = -e^{-x/mu} (x^2 + 2 mu x + 2 mu^2).
        let part = |x: f64, e: f64| e * (x * x + 2.0 * mu * x + 2.0 * mu * mu);
        let second = lo * lo * (1.0 - el) + part(lo, el) - part(hi, eh) + hi * hi * eh;
        (mean, second - mean * mean)
    }

    /// An exponential angle of mean `mu` limited to the code's `[1, 179]` deg.
    fn limited_exponential_angle(rng: &mut dyn Rng, mu: f64) -> f64 {
        let (lo, hi) = KOK_RENNO_ANGLE_LIMITS_DEG;
        let u: f64 = rng.random();
        (-(1.0 - u).ln() * mu).clamp(lo, hi)
    }

    /// A standard normal number (Box-Muller, from two uniforms of `rng`).
    fn standard_normal(rng: &mut dyn Rng) -> f64 {
        let u1: f64 = 1.0 - rng.random::<f64>();
        let u2: f64 = rng.random();
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

impl SplashFunction for KokRenno2009 {
    fn draw(&self, speed: f64, _angle_deg: f64, _shields: f64, rng: &mut dyn Rng) -> SplashDraw {
        let rebounds = rng.random::<f64>() < self.rebound_probability(speed);
        let mut alpha_r = 0.0;
        let rebound = rebounds.then(|| {
            let x = self.rebound_energy_mean + self.rebound_energy_sd * Self::standard_normal(rng);
            alpha_r = Self::restitution_of(x);
            let theta = Self::limited_exponential_angle(rng, self.rebound_angle_deg);
            self.fixed_liftoff
                .unwrap_or_else(|| velocity_from_speed_angle(alpha_r * speed, theta))
        });
        // Stochastic rounding of the mean number of ejecta.
        let mean = self.ejecta_mean(speed);
        let n = mean.floor() as usize + usize::from(rng.random::<f64>() < mean.fract());
        if let Some(v) = self.fixed_liftoff {
            return SplashDraw {
                rebound,
                ejecta: vec![v; n],
            };
        }
        let scale = (1.0 - alpha_r) / self.ejecta_momentum_divisor / self.ejecta_per_speed;
        let mut p: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        let speeds =
            |p: &[f64]| -> Vec<f64> { p.iter().map(|&u| -(1.0 - u).ln() * scale).collect() };
        let bound_ok = |v: &[f64]| {
            let rebound_speed = alpha_r * speed;
            let momentum = rebound_speed + v.iter().sum::<f64>();
            let energy = rebound_speed * rebound_speed + v.iter().map(|x| x * x).sum::<f64>();
            momentum <= speed && energy <= speed * speed
        };
        let mut v = speeds(&p);
        let mut rounds = 0;
        'lower: while !bound_ok(&v) {
            rounds += 1;
            if rounds > MAX_BOUND_ROUNDS {
                // Scale to meet the bound exactly (never reached in practice).
                let rebound_speed = alpha_r * speed;
                let m = v.iter().sum::<f64>().max(f64::MIN_POSITIVE);
                let e = v.iter().map(|x| x * x).sum::<f64>().max(f64::MIN_POSITIVE);
                let f = ((speed - rebound_speed) / m)
                    .min(((speed * speed - rebound_speed * rebound_speed) / e).sqrt())
                    .clamp(0.0, 1.0);
                v.iter_mut().for_each(|x| *x *= f);
                break;
            }
            for s in 0..n {
                p[s] *= rng.random::<f64>();
                v[s] = -(1.0 - p[s]).ln() * scale;
                if bound_ok(&v) {
                    break 'lower;
                }
            }
        }
        let ejecta = v
            .iter()
            .map(|&u| {
                let theta = Self::limited_exponential_angle(rng, self.ejection_angle_deg);
                velocity_from_speed_angle(u, theta)
            })
            .collect();
        SplashDraw { rebound, ejecta }
    }

    fn moments(&self, speed: f64, _angle_deg: f64, _shields: f64) -> Moments {
        let p = self.rebound_probability(speed);
        let (lo, hi) = KOK_RENNO_ANGLE_LIMITS_DEG;
        let (e1, e2) = self.restitution_moments;
        let (rebound_angle_mean, rebound_angle_var) =
            Self::limited_exponential_moments(self.rebound_angle_deg, lo, hi);
        let (ejection_angle_mean, ejection_angle_var) =
            Self::limited_exponential_moments(self.ejection_angle_deg, lo, hi);
        let n = self.ejecta_mean(speed);
        let f = n.fract();
        // Mean ejection speed C = (1 - alpha_R) / (divisor a): a mixture over
        // rebound (alpha_R random) and no rebound (alpha_R = 0); an exponential
        // of mean C has E[v^2] = 2 C^2.
        let k = 1.0 / (self.ejecta_momentum_divisor * self.ejecta_per_speed);
        let c1 = k * (p * (1.0 - e1) + (1.0 - p));
        let c2 = k * k * (p * (1.0 - 2.0 * e1 + e2) + (1.0 - p));
        let (restitution_mean, restitution_var, ejection) = match self.fixed_liftoff {
            Some(v) => {
                let s = crate::record::speed(v);
                (
                    s / speed,
                    0.0,
                    (s, 0.0, crate::record::lift_off_angle_deg(v), 0.0),
                )
            }
            None => (
                e1,
                e2 - e1 * e1,
                (
                    c1,
                    2.0 * c2 - c1 * c1,
                    ejection_angle_mean,
                    ejection_angle_var,
                ),
            ),
        };
        let (rebound_angle_mean, rebound_angle_var) = match self.fixed_liftoff {
            Some(v) => (crate::record::lift_off_angle_deg(v), 0.0),
            None => (rebound_angle_mean, rebound_angle_var),
        };
        Moments {
            rebound_probability: p,
            restitution_mean,
            restitution_var,
            rebound_angle_mean,
            rebound_angle_var,
            ejecta_mean: n,
            // Stochastic rounding: variance f (1 - f), f the fractional part.
            ejecta_var: f * (1.0 - f),
            ejection_speed_mean: ejection.0,
            ejection_speed_var: ejection.1,
            ejection_angle_mean: ejection.2,
            ejection_angle_var: ejection.3,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::CellStats;

    fn law() -> KokRenno2009 {
        KokRenno2009::new(&Physics::default())
    }

    /// Hand values of the laws (independent of the sampler).
    #[test]
    fn laws_have_their_published_values() {
        let k = law();
        let ss = Physics::default().speed_scale();
        // 1 m/s: P_reb = 0.95 (1 - e^-2), N = 0.02 / sqrt(g D).
        let v = 1.0 / ss;
        assert!((k.rebound_probability(v) - 0.95 * (1.0 - (-2f64).exp())).abs() < 1e-12);
        assert!((k.ejecta_mean(v) - 0.02 / ss).abs() < 1e-12);
        assert_eq!(k.rebound_probability(0.0), 0.0);
        // Limited exponential of mean 40 deg on [1, 179]: about 40.4 deg (the
        // lower limit adds ~1 - 40 (1 - e^-1/40) ~ 0.49 deg, the upper removes ~0.5).
        let (m, var) = KokRenno2009::limited_exponential_moments(40.0, 1.0, 179.0);
        assert!(
            (m - 40.0).abs() < 1.0 && var > 0.0 && var < 1600.0,
            "{m} {var}"
        );
        // Without limits the moments are the exponential's.
        let (m, var) = KokRenno2009::limited_exponential_moments(40.0, 0.0, 1e9);
        assert!(
            (m - 40.0).abs() < 1e-9 && (var - 1600.0).abs() < 1e-6,
            "{m} {var}"
        );
        // <alpha_R^2> is near 0.45 (the limits move it slightly), <alpha_R> below sqrt(0.45).
        let (e1, e2) = k.restitution_moments;
        assert!((e2 - 0.45).abs() < 0.02, "{e2}");
        assert!(e1 < e2.sqrt() && e1 > 0.55, "{e1}");
    }

    /// Draws reproduce the moments within 5 standard errors at a fast impact
    /// (10 m/s, where the momentum/energy bound on the ejecta hardly acts).
    #[test]
    fn draws_match_moments() {
        let k = law();
        let v = 10.0 / Physics::default().speed_scale();
        let m = k.moments(v, 12.0, 0.0);
        let mut rng = aeolian_core::rng::stream(11, &[0]);
        let n = 40_000;
        let recs: Vec<_> = (0..n).map(|_| k.draw(v, 12.0, 0.0, &mut rng)).collect();
        let st = CellStats::from_records(&recs, v);
        for (name, z) in st.z_scores(&m) {
            assert!(
                z.abs() < 5.0,
                "{name}: {z} standard errors from the moments"
            );
        }
    }

    /// Every draw respects the momentum and energy bound, also for slow impacts.
    #[test]
    fn ejecta_never_carry_more_than_the_impact() {
        let k = law();
        let mut rng = aeolian_core::rng::stream(5, &[1]);
        for &v in &[2.0, 10.0, 20.0, 60.0] {
            for _ in 0..5000 {
                let d = k.draw(v, 15.0, 0.0, &mut rng);
                let all: Vec<f64> = d
                    .rebound
                    .iter()
                    .chain(d.ejecta.iter())
                    .map(|&u| crate::record::speed(u))
                    .collect();
                let momentum: f64 = all.iter().sum();
                let energy: f64 = all.iter().map(|x| x * x).sum();
                assert!(momentum <= v * (1.0 + 1e-12), "{momentum} > {v}");
                assert!(energy <= v * v * (1.0 + 1e-12), "{energy} > {}", v * v);
            }
        }
    }

    #[test]
    fn fixed_liftoff_variant_keeps_the_numbers() {
        let k = law().with_fixed_liftoff([10.0, 10.0]);
        let mut rng = aeolian_core::rng::stream(2, &[]);
        let d = k.draw(60.0, 10.0, 0.0, &mut rng);
        assert!(d.ejecta.iter().all(|&e| e == [10.0, 10.0]));
        assert!(
            d.ejecta.len() == 1 || d.ejecta.len() == 2,
            "{}",
            d.ejecta.len()
        );
        let m = k.moments(60.0, 10.0, 0.0);
        assert!((m.replacement() - (k.rebound_probability(60.0) + 1.2)).abs() < 1e-12);
    }
}
