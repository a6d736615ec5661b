//! A closed-form splash function with known moments, for tests of everything
//! downstream of the table (the steady-state driver) and for comparisons.
//!
//! Laws (all speeds in units of `sqrt(g D)`, angles in degrees):
//!
//! * rebound probability `P_reb(V) = B (1 - exp(-V / V_r))`, the form of
//!   Anderson & Haff (1991), as used e.g. by Kok & Renno (2009);
//! * rebound velocity: either `e V` at angle `theta_r` with `e` and `theta_r`
//!   uniform on `[mean - h, mean + h]` ([`ReboundLaw::Restitution`]), or one
//!   fixed velocity independent of the impact ([`ReboundLaw::Fixed`]);
//! * number of ejecta: Poisson with mean
//!   `N(V, tau*) = a max(V - V_0, 0) (1 + b tau*)`, linear in `V / sqrt(g D)`
//!   as in Kok & Renno (2009) (after Rice et al. 1995), growing with `tau*` as
//!   the seed paper finds;
//! * ejection velocity: speed exponential with mean `v_ej` and angle uniform
//!   on `[theta_e - h, theta_e + h]` ([`EjectionLaw::Exponential`], the
//!   seed paper's shapes at tau* = 0.03, alpha = 10 deg), or one fixed velocity
//!   ([`EjectionLaw::Fixed`]).
//!
//! The numerical parameters of [`SyntheticSplash::illustrative`] are of the
//! order reported in the saltation literature but are not fitted to anything:
//! they are test inputs, not physical claims.

use aeolian_core::Physics;
use rand::{Rng, RngExt};
use rand_distr::{Distribution, Exp, Poisson};

use crate::function::SplashFunction;
use crate::record::{SplashDraw, lift_off_angle_deg, speed as speed_of, velocity_from_speed_angle};
use crate::stats::Moments;

/// Anderson & Haff (1991) asymptotic rebound probability `B = 0.95`.
pub const ANDERSON_HAFF_REBOUND_MAX: f64 = 0.95;
/// Anderson & Haff (1991) decay rate of the rebound probability with impact
/// speed, `gamma = 2 s/m` in `P_reb = B (1 - exp(-gamma V))`.
pub const ANDERSON_HAFF_REBOUND_RATE: f64 = 2.0;

/// Variance of the uniform distribution on `[m - h, m + h]`: `h^2 / 3`.
fn uniform_var(half_width: f64) -> f64 {
    half_width * half_width / 3.0
}

/// What happens to a rebounding impactor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ReboundLaw {
    /// Rebound speed `e V`, `e ~ U[mean - half_width, mean + half_width]`;
    /// angle `~ U[angle_deg - angle_half_width_deg, angle_deg + angle_half_width_deg]`
    /// above horizontal.
    Restitution {
        mean: f64,
        half_width: f64,
        angle_deg: f64,
        angle_half_width_deg: f64,
    },
    /// Always the same lift-off velocity `[vx, vz]` \[sqrt(g D)\].
    Fixed { velocity: [f64; 2] },
}

/// How ejected grains leave the bed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum EjectionLaw {
    /// Speed exponential with mean `mean_speed` \[sqrt(g D)\]; angle uniform on
    /// `[angle_deg - angle_half_width_deg, angle_deg + angle_half_width_deg]`.
    Exponential {
        mean_speed: f64,
        angle_deg: f64,
        angle_half_width_deg: f64,
    },
    /// Always the same lift-off velocity `[vx, vz]` \[sqrt(g D)\].
    Fixed { velocity: [f64; 2] },
}

/// The synthetic splash function (module docs give the laws).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticSplash {
    /// `B` of `P_reb = B (1 - exp(-V / V_r))` \[-\].
    pub rebound_probability_max: f64,
    /// `V_r` \[sqrt(g D)\].
    pub rebound_probability_speed: f64,
    pub rebound: ReboundLaw,
    /// `a` of `N = a max(V - V_0, 0) (1 + b tau*)` \[per sqrt(g D)\].
    pub ejecta_per_speed: f64,
    /// `V_0` \[sqrt(g D)\].
    pub ejecta_onset_speed: f64,
    /// `b` \[-\].
    pub ejecta_per_shields: f64,
    pub ejection: EjectionLaw,
}

impl SyntheticSplash {
    /// Illustrative parameters for grains of `physics`: Anderson & Haff's
    /// rebound probability converted to `sqrt(g D)` units
    /// (`V_r = 1 / (gamma sqrt(g D))`), restitution 0.55 +- 0.2 at 35 +- 15 deg,
    /// `a = 0.02`, `V_0 = 0`, `b = 10`, ejection speed exponential with mean
    /// 6 `sqrt(g D)` at 60 +- 30 deg.
    pub fn illustrative(physics: &Physics) -> Self {
        Self {
            rebound_probability_max: ANDERSON_HAFF_REBOUND_MAX,
            rebound_probability_speed: 1.0 / (ANDERSON_HAFF_REBOUND_RATE * physics.speed_scale()),
            rebound: ReboundLaw::Restitution {
                mean: 0.55,
                half_width: 0.2,
                angle_deg: 35.0,
                angle_half_width_deg: 15.0,
            },
            ejecta_per_speed: 0.02,
            ejecta_onset_speed: 0.0,
            ejecta_per_shields: 10.0,
            ejection: EjectionLaw::Exponential {
                mean_speed: 6.0,
                angle_deg: 60.0,
                angle_half_width_deg: 30.0,
            },
        }
    }

    /// Rebound probability `P_reb(V) = B (1 - exp(-V / V_r))` \[-\].
    pub fn rebound_probability(&self, speed: f64) -> f64 {
        self.rebound_probability_max
            * (1.0 - (-speed.max(0.0) / self.rebound_probability_speed).exp())
    }

    /// Mean number of ejecta `N(V, tau*) = a max(V - V_0, 0) (1 + b tau*)` \[-\].
    pub fn ejecta_mean(&self, speed: f64, shields: f64) -> f64 {
        self.ejecta_per_speed
            * (speed - self.ejecta_onset_speed).max(0.0)
            * (1.0 + self.ejecta_per_shields * shields)
    }
}

/// Uniform draw on `[m - h, m + h]`.
fn uniform(rng: &mut dyn Rng, m: f64, h: f64) -> f64 {
    m + h * (2.0 * rng.random::<f64>() - 1.0)
}

impl SplashFunction for SyntheticSplash {
    fn draw(&self, speed: f64, _angle_deg: f64, shields: f64, rng: &mut dyn Rng) -> SplashDraw {
        let rebounds = rng.random::<f64>() < self.rebound_probability(speed);
        let rebound = rebounds.then(|| match self.rebound {
            ReboundLaw::Restitution {
                mean,
                half_width,
                angle_deg,
                angle_half_width_deg,
            } => {
                let e = uniform(rng, mean, half_width);
                velocity_from_speed_angle(e * speed, uniform(rng, angle_deg, angle_half_width_deg))
            }
            ReboundLaw::Fixed { velocity } => velocity,
        });
        let mean = self.ejecta_mean(speed, shields);
        let n = if mean > 0.0 {
            Poisson::new(mean)
                .expect("finite positive mean")
                .sample(rng) as usize
        } else {
            0
        };
        let ejecta = (0..n)
            .map(|_| match self.ejection {
                EjectionLaw::Exponential {
                    mean_speed,
                    angle_deg,
                    angle_half_width_deg,
                } => {
                    let v = Exp::new(1.0 / mean_speed)
                        .expect("positive mean speed")
                        .sample(rng);
                    velocity_from_speed_angle(v, uniform(rng, angle_deg, angle_half_width_deg))
                }
                EjectionLaw::Fixed { velocity } => velocity,
            })
            .collect();
        SplashDraw { rebound, ejecta }
    }

    fn moments(&self, speed: f64, _angle_deg: f64, shields: f64) -> Moments {
        let (restitution_mean, restitution_var, rebound_angle_mean, rebound_angle_var) =
            match self.rebound {
                ReboundLaw::Restitution {
                    mean,
                    half_width,
                    angle_deg,
                    angle_half_width_deg,
                } => (
                    mean,
                    uniform_var(half_width),
                    angle_deg,
                    uniform_var(angle_half_width_deg),
                ),
                ReboundLaw::Fixed { velocity } => (
                    speed_of(velocity) / speed,
                    0.0,
                    lift_off_angle_deg(velocity),
                    0.0,
                ),
            };
        let (ejection_speed_mean, ejection_speed_var, ejection_angle_mean, ejection_angle_var) =
            match self.ejection {
                EjectionLaw::Exponential {
                    mean_speed,
                    angle_deg,
                    angle_half_width_deg,
                } => (
                    mean_speed,
                    mean_speed * mean_speed,
                    angle_deg,
                    uniform_var(angle_half_width_deg),
                ),
                EjectionLaw::Fixed { velocity } => {
                    (speed_of(velocity), 0.0, lift_off_angle_deg(velocity), 0.0)
                }
            };
        let ejecta_mean = self.ejecta_mean(speed, shields);
        Moments {
            rebound_probability: self.rebound_probability(speed),
            restitution_mean,
            restitution_var,
            rebound_angle_mean,
            rebound_angle_var,
            ejecta_mean,
            // Poisson: variance = mean.
            ejecta_var: ejecta_mean,
            ejection_speed_mean,
            ejection_speed_var,
            ejection_angle_mean,
            ejection_angle_var,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stats::CellStats;

    /// Draws reproduce the closed-form moments within 5 standard errors.
    #[test]
    fn draws_match_closed_form_moments() {
        let s = SyntheticSplash::illustrative(&Physics::default());
        let (v, a, t) = (40.0, 12.0, 0.02);
        let mut rng = aeolian_core::rng::stream(3, &[0]);
        let n = 20_000;
        let recs: Vec<_> = (0..n).map(|_| s.draw(v, a, t, &mut rng)).collect();
        let st = CellStats::from_records(&recs, v);
        let m = s.moments(v, a, t);
        for (name, z) in st.z_scores(&m) {
            assert!(
                z.abs() < 5.0,
                "{name}: {z} standard errors from the moments"
            );
        }
        // Variances within 10 % (all are well above the sample-size noise here).
        for (got, want) in [
            (st.restitution_var, m.restitution_var),
            (st.ejecta_var, m.ejecta_var),
            (st.ejection_speed_var, m.ejection_speed_var),
            (st.ejection_angle_var, m.ejection_angle_var),
        ] {
            assert!((got / want - 1.0).abs() < 0.1, "{got} vs {want}");
        }
    }

    #[test]
    fn laws_have_their_limits() {
        let s = SyntheticSplash::illustrative(&Physics::default());
        assert_eq!(s.rebound_probability(0.0), 0.0);
        assert!((s.rebound_probability(1e6) - ANDERSON_HAFF_REBOUND_MAX).abs() < 1e-12);
        // Anderson & Haff in SI: P(1 m/s) = 0.95 (1 - e^-2).
        let v = 1.0 / Physics::default().speed_scale();
        assert!((s.rebound_probability(v) - 0.95 * (1.0 - (-2f64).exp())).abs() < 1e-12);
        assert!(s.ejecta_mean(40.0, 0.03) > s.ejecta_mean(40.0, 0.0));
        assert_eq!(s.ejecta_mean(0.0, 0.03), 0.0);
    }
}
