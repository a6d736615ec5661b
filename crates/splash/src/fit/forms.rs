//! The functional forms of the fitted splash law, each from the literature
//! (or, where none exists, from a stated physical argument).
//!
//! A form maps parameters `p` and an impact condition `(V, alpha, tau*)`
//! (`V` in `sqrt(g D)`, `alpha` in degrees below horizontal) to the value of
//! one cell statistic. A variance law is evaluated at the fitted mean law
//! `m` of its statistic at the same condition ([`Form::variance`]): most
//! variance forms multiply a **base** (1, the mean, or the mean squared),
//! `form(p, x) * base(x)`; the negative binomial adds the mean, `mean +
//! form(p, x) * mean^2`; Taylor's power law is `c m^k`
//! ([`Form::PowerOfMean`]).
//!
//! Forms are kept loadable once stored (a fit written by an older version
//! reads back with its forms): [`Form::AndersonHaffOnset`],
//! [`Form::LinearOnsetEjecta`], [`Form::ProportionalToMean`] and
//! [`Form::Constant`] as an ejection-angle mean were the first forms;
//! [`super::fit_table`] now fits [`Form::AndersonHaffReboundSpeed`],
//! [`Form::PowerOnsetEjecta`], [`Form::NegativeBinomialVariance`] and
//! [`Form::NormalSymmetricAngle`] in their place, [`Form::PowerLawAngle`]
//! for the ejection speed in place of [`Form::PowerLaw`], and
//! [`Form::PowerOfMean`] for the restitution, rebound-angle and
//! ejection-angle variances in place of [`Form::Constant`]
//! (docs/splash-validation.md, "The fitted splash law").

/// One impact condition of the table: speed `V / sqrt(g D)`, angle below
/// horizontal \[deg\], bed Shields number \[-\].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Condition {
    pub speed: f64,
    pub angle_deg: f64,
    pub shields: f64,
}

impl Condition {
    fn sin_alpha(&self) -> f64 {
        self.angle_deg.to_radians().sin()
    }
}

/// Smallest speed scale the rebound-probability form accepts \[sqrt(g D)\]
/// (keeps `exp(-(V - V_c)/V_r)` finite while the fit explores).
const MIN_SPEED_SCALE: f64 = 1e-6;

/// Smallest mean a power-of-the-mean variance is evaluated at (a mean law
/// at or below 0 far outside the grid gives a small positive variance,
/// never a NaN).
const MIN_MEAN: f64 = 1e-6;

/// A functional form (module docs). The names are stored in the HDF5 `fit`
/// group (`form` attribute) and must stay stable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Form {
    /// `P_reb = P_inf (1 - exp(-(V - V_c) / V_r))` for `V > V_c`, else 0;
    /// parameters `[P_inf, V_r, V_c]`. Anderson & Haff (1991), Acta Mech.
    /// Suppl. 1, `P_reb = P_inf (1 - exp(-gamma V))` (`V_r = 1 / gamma`), with
    /// an onset speed `V_c` below which no impactor rebounds (our addition:
    /// the DEM's rebound probability vanishes below a few `sqrt(g D)`,
    /// docs/splash-validation.md; `V_c = 0` is Anderson & Haff's law).
    AndersonHaffOnset,
    /// `P_reb = P_inf (1 - exp(-(u - u_c) / u_r))` for `u > u_c`, else 0, in
    /// the **mean rebound speed** `u = (a - b sin alpha) V` \[sqrt(g D)\];
    /// parameters `[P_inf, u_r, u_c]` (`u_r`, `u_c` in sqrt(g D)), with `a`,
    /// `b` those of the fitted [`Form::BeladjineRestitution`]. Anderson &
    /// Haff (1991)'s law with the onset of [`Form::AndersonHaffOnset`],
    /// written in the speed the impactor leaves with rather than the one it
    /// arrives with (physical: the impactor escapes its pocket in the bed
    /// if it rebounds fast enough; the steep impacts, which lose more of
    /// their speed (Beladjine et al. 2007), rebound less often at the same
    /// `V`). No parameter more than [`Form::AndersonHaffOnset`]: the angle
    /// dependence comes from the fitted restitution.
    AndersonHaffReboundSpeed { a: f64, b: f64 },
    /// `e = a - b sin(alpha)`; parameters `[a, b]`. Beladjine, Ammi, Oger &
    /// Valance (2007), Phys. Rev. E 75, 061305 (their fit: `a = 0.87`,
    /// `b = 0.72`).
    BeladjineRestitution,
    /// `sin(theta_re) = (c - d sin alpha) / (a - b sin alpha)`, `theta_re` in
    /// degrees above horizontal (the ratio limited to `[-1, 1]`);
    /// parameters `[c, d]`, with `a`, `b` those of the fitted
    /// [`Form::BeladjineRestitution`]. Beladjine et al. (2007): mean vertical
    /// restitution `e_z = c / sin(alpha) - d` (their fit `c = 0.30`,
    /// `d = 0.15`) and `sin(theta_re) = e_z sin(alpha) / e`.
    BeladjineReboundAngle { a: f64, b: f64 },
    /// `N = a (V - V_0)^+ (1 + c sin alpha) (1 + k tau*)`; parameters
    /// `[a, V_0, c, k]`. Linear in the impact speed as in Kok & Renno (2009,
    /// J. Geophys. Res. 114, D17204, after Rice et al. 1995), with the onset
    /// of Lammel et al. (2017, Phys. Rev. E 95, 052904) and Comola & Lehning
    /// (2017, Geophys. Res. Lett. 44), `N = n_0 (V / V_0 - 1)` for `V > V_0`
    /// (`n_0 = a V_0`); an angle factor linear in `sin alpha` (Beladjine et
    /// al. 2007 find more ejecta at steeper impacts) and a Shields factor
    /// linear in `tau*` (the seed paper, Mishima et al., finds more ejecta
    /// on a sheared bed; as in [`crate::SyntheticSplash`]).
    LinearOnsetEjecta,
    /// `N = a ((V - V_0 (1 + w sin alpha))^+)^q (1 + c sin alpha) (1 + k tau*)`;
    /// parameters `[a, V_0, c, k, q, w]` (`a` in `(sqrt(g D))^-q`, `V_0` in
    /// sqrt(g D)).
    /// [`Form::LinearOnsetEjecta`] (`q = 1`: Kok & Renno 2009, Lammel et al.
    /// 2017) with the exponent free: the energy balance of Comola & Lehning
    /// (2017, their eq. for the number of ejecta, `N` = the impact energy
    /// left after the rebound and the bed's losses over the mean energy of
    /// one ejectum) gives `N ~ V^2 / <v_ej^2> ~ V^(2 - 2p)` for ejection
    /// speeds `v_ej ~ V^p` ([`Form::PowerLaw`]), between the linear law
    /// (`p = 1/2`) and `V^2` (`p = 0`). The onset speed rises with the
    /// impact angle (`w`; physical, seen in the DEM cells: a grazing impact
    /// ploughs the surface grains out at a few `sqrt(g D)`, a steep one must
    /// first push into the packing and ejects nothing below about
    /// `10 sqrt(g D)`), while above the onset steep impacts eject more
    /// (`c`, Beladjine et al. 2007).
    PowerOnsetEjecta,
    /// `theta_ej = 90 deg - d V^(-r) cos(alpha)` \[deg\]; parameters `[d, r]`
    /// (`d` in deg (sqrt(g D))^r). Physical: a normal impact on a level bed
    /// is mirror-symmetric, so the ejecta leave on average vertically (90
    /// deg); an oblique impact tilts them downwind by the horizontal share
    /// `cos alpha` of its momentum, the less the faster it is (`r > 0`: the
    /// fast impacts' ejecta come from a wider, deeper splash and leave more
    /// vertically; a power law as for the ejection speed, [`Form::PowerLaw`];
    /// `r = 0` is a tilt independent of `V`, as Kok & Renno (2009)'s
    /// constant mean angle).
    NormalSymmetricAngle,
    /// `v_ej = v_0 V^p`; parameters `[v_0, p]`. A power law in the impact
    /// speed: `p = 0` is the ejection speed independent of the impact speed
    /// of Kok & Renno (2009) (mean `(1 - alpha_R) / (2.5 a) sqrt(g D)`) and
    /// of Beladjine et al. (2007)'s weak dependence; `p > 0` the growth
    /// Ammi et al. (2009, Granular Matter 11) report at higher speeds.
    PowerLaw,
    /// `v_ej = v_0 V^p (1 + c sin alpha)`; parameters `[v_0, p, c]`.
    /// [`Form::PowerLaw`] with the angle factor of [`Form::LinearOnsetEjecta`]
    /// (`c = 0` is the power law). Physical: a grazing impact hands its
    /// horizontal momentum to the surface grains it ploughs out, which leave
    /// faster; a steep one pushes into the packing and spends more of its
    /// energy there, so that the ejecta of steep impacts are slower at the
    /// same `V` (`c < 0`). Comola & Lehning (2017) derive the ejection speed
    /// from the balance of the impact's energy and momentum, which is where
    /// its angle enters.
    PowerLawAngle,
    /// A constant `[c]` (a mean: Kok & Renno (2009)'s ejection angle, an
    /// exponential law of mean 50 deg independent of the impact; a variance:
    /// no published form, the simplest one).
    Constant,
    /// `var = phi * mean`; parameter `[phi]`: a count whose variance is
    /// proportional to its mean (quasi-Poisson; `phi = 1` is the Poisson
    /// number of ejecta of Kok & Renno (2009) and of the seed paper's
    /// histograms).
    ProportionalToMean,
    /// `var = mean + theta mean^2`; parameter `[theta]` (`1 / kappa`): the
    /// variance of a negative-binomial count (NB2, a Gamma-Poisson mixture
    /// of shape `kappa`; e.g. Cameron & Trivedi 2013, Regression Analysis
    /// of Count Data, sec. 3.3): Poisson (Kok & Renno 2009) at few ejecta,
    /// over-dispersed in proportion to the mean at many (`var / mean = 1 +
    /// theta mean`, the trend of the DEM cells, which [`Form::ProportionalToMean`]
    /// misses). One parameter, as the quasi-Poisson `phi`.
    NegativeBinomialVariance,
    /// `var = k * mean^2`; parameter `[k]`: a constant coefficient of
    /// variation `sqrt(k)`, as for the log-normal ejection speeds of
    /// Beladjine et al. (2007) and Ho et al. (2012, Phys. Rev. E 85).
    ProportionalToMeanSquared,
    /// `var = c m^k`; parameters `[c, k]` (`c` in the variance's units over
    /// the mean's to the `k`), `m` the fitted mean law at the condition:
    /// Taylor's power law of the variance (Taylor 1961, Nature 189, 732;
    /// the power variance function of generalised linear models, McCullagh
    /// & Nelder 1989, Generalized Linear Models, sec. 9.2.4). `k = 0` is
    /// [`Form::Constant`], `k = 1` [`Form::ProportionalToMean`], `k = 2` a
    /// constant coefficient of variation
    /// ([`Form::ProportionalToMeanSquared`]). Physical reading, for the
    /// statistics it is fitted to: the spread of the restitution shrinks
    /// with the mean restitution (a steep impact loses most of its speed,
    /// and what is left varies less), the rebound and ejection angles'
    /// spreads grow with their means (a grazing impact sends the rebound
    /// and the ejecta forward, in a narrow fan; a normal one splashes
    /// symmetrically about the vertical, over a wide one). One parameter
    /// more than the constant variance.
    PowerOfMean,
}

/// What a form's value is multiplied by.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Base {
    /// Nothing (the form is the law).
    One,
    /// The fitted mean law at the condition.
    Mean,
    /// Its square.
    MeanSquared,
    /// The mean plus the value times its square (the value is `theta` of
    /// [`Form::NegativeBinomialVariance`]).
    MeanPlusMeanSquared,
}

impl Base {
    /// A count's variance law (its mean is floored at half a count).
    pub fn is_count(self) -> bool {
        matches!(self, Base::Mean | Base::MeanPlusMeanSquared)
    }

    /// `(offset, scale)` of a variance law at the mean `m`: the variance is
    /// `offset + value * scale`.
    pub fn offset_scale(self, m: f64) -> (f64, f64) {
        match self {
            Base::One => (0.0, 1.0),
            Base::Mean => (0.0, m),
            Base::MeanSquared => (0.0, m * m),
            Base::MeanPlusMeanSquared => (m, m * m),
        }
    }
}

impl Form {
    /// Stable name (HDF5 attribute `form`).
    pub fn name(&self) -> &'static str {
        match self {
            Form::AndersonHaffOnset => "anderson_haff_onset",
            Form::AndersonHaffReboundSpeed { .. } => "anderson_haff_rebound_speed",
            Form::BeladjineRestitution => "beladjine_restitution",
            Form::BeladjineReboundAngle { .. } => "beladjine_rebound_angle",
            Form::LinearOnsetEjecta => "linear_onset_ejecta",
            Form::PowerOnsetEjecta => "power_onset_ejecta",
            Form::NormalSymmetricAngle => "normal_symmetric_angle",
            Form::PowerLaw => "power_law",
            Form::PowerLawAngle => "power_law_angle",
            Form::Constant => "constant",
            Form::ProportionalToMean => "proportional_to_mean",
            Form::ProportionalToMeanSquared => "proportional_to_mean_squared",
            Form::NegativeBinomialVariance => "negative_binomial_variance",
            Form::PowerOfMean => "power_of_mean",
        }
    }

    /// The formula, for printing and the HDF5 attribute `formula`.
    pub fn formula(&self) -> &'static str {
        match self {
            Form::AndersonHaffOnset => "P_inf (1 - exp(-(V - V_c) / V_r)) for V > V_c, else 0",
            Form::AndersonHaffReboundSpeed { .. } => {
                "P_inf (1 - exp(-(u - u_c) / u_r)) for u > u_c, else 0; u = (a - b sin alpha) V, a, b of restitution_mean"
            }
            Form::BeladjineRestitution => "a - b sin(alpha)",
            Form::BeladjineReboundAngle { .. } => {
                "asin((c - d sin alpha) / (a - b sin alpha)) [deg], a, b of restitution_mean"
            }
            Form::LinearOnsetEjecta => "a max(V - V_0, 0) (1 + c sin alpha) (1 + k tau*)",
            Form::PowerOnsetEjecta => {
                "a max(V - V_0 (1 + w sin alpha), 0)^q (1 + c sin alpha) (1 + k tau*)"
            }
            Form::NormalSymmetricAngle => "90 - d V^(-r) cos(alpha) [deg]",
            Form::PowerLaw => "v_0 V^p",
            Form::PowerLawAngle => "v_0 V^p (1 + c sin alpha)",
            Form::Constant => "c",
            Form::ProportionalToMean => "phi * mean",
            Form::ProportionalToMeanSquared => "k * mean^2",
            Form::NegativeBinomialVariance => "mean + theta * mean^2",
            Form::PowerOfMean => "c * mean^k",
        }
    }

    /// The source of the form (HDF5 attribute `citation`).
    pub fn citation(&self) -> &'static str {
        match self {
            Form::AndersonHaffOnset => {
                "Anderson & Haff (1991), Acta Mech. Suppl. 1; onset speed V_c added"
            }
            Form::AndersonHaffReboundSpeed { .. } => {
                "Anderson & Haff (1991), Acta Mech. Suppl. 1, in the mean rebound speed (e of Beladjine et al. 2007); onset u_c added"
            }
            Form::BeladjineRestitution | Form::BeladjineReboundAngle { .. } => {
                "Beladjine, Ammi, Oger & Valance (2007), Phys. Rev. E 75, 061305"
            }
            Form::LinearOnsetEjecta => {
                "Kok & Renno (2009), JGR 114, D17204 (linear in V); onset as Lammel et al. (2017), PRE 95, 052904, and Comola & Lehning (2017), GRL 44"
            }
            Form::PowerOnsetEjecta => {
                "onset as Lammel et al. (2017), PRE 95, 052904 (q = 1: Kok & Renno 2009); q from the energy balance of Comola & Lehning (2017), GRL 44 (N ~ V^(2 - 2p))"
            }
            Form::NormalSymmetricAngle => {
                "physical: a normal impact ejects vertically on average (mirror symmetry); tilt with cos(alpha)"
            }
            Form::PowerLaw => {
                "Kok & Renno (2009) and Beladjine et al. (2007): p = 0 (independent of V)"
            }
            Form::PowerLawAngle => {
                "power law in V (Kok & Renno 2009: p = 0); angle factor: physical (a grazing impact ploughs faster grains out), Comola & Lehning (2017) momentum balance"
            }
            Form::Constant => "Kok & Renno (2009) for the ejection angle; a variance: none",
            Form::ProportionalToMean => "quasi-Poisson count (Kok & Renno 2009: Poisson)",
            Form::NegativeBinomialVariance => {
                "negative binomial (NB2, Gamma-Poisson; Cameron & Trivedi 2013); theta = 0: Poisson (Kok & Renno 2009)"
            }
            Form::ProportionalToMeanSquared => {
                "constant coefficient of variation (log-normal speeds, Beladjine et al. 2007)"
            }
            Form::PowerOfMean => {
                "Taylor's power law of the variance (Taylor 1961, Nature 189; McCullagh & Nelder 1989, sec. 9.2.4)"
            }
        }
    }

    /// Parameter names, in order.
    pub fn parameter_names(&self) -> &'static [&'static str] {
        match self {
            Form::AndersonHaffOnset => &["P_inf", "V_r", "V_c"],
            Form::AndersonHaffReboundSpeed { .. } => &["P_inf", "u_r", "u_c"],
            Form::PowerOnsetEjecta => &["a", "V_0", "c", "k", "q", "w"],
            Form::NormalSymmetricAngle => &["d", "r"],
            Form::BeladjineRestitution => &["a", "b"],
            Form::BeladjineReboundAngle { .. } => &["c", "d"],
            Form::LinearOnsetEjecta => &["a", "V_0", "c", "k"],
            Form::PowerLaw => &["v_0", "p"],
            Form::PowerLawAngle => &["v_0", "p", "c"],
            Form::Constant => &["c"],
            Form::ProportionalToMean => &["phi"],
            Form::ProportionalToMeanSquared => &["k"],
            Form::NegativeBinomialVariance => &["theta"],
            Form::PowerOfMean => &["c", "k"],
        }
    }

    /// Number of parameters.
    pub fn len(&self) -> usize {
        self.parameter_names().len()
    }

    /// Never empty (clippy's `len` companion).
    pub fn is_empty(&self) -> bool {
        false
    }

    /// A variance law's value at the mean `m`: `offset + value * scale`
    /// ([`Base::offset_scale`]).
    pub fn variance(&self, p: &[f64], x: &Condition, m: f64) -> f64 {
        match *self {
            Form::PowerOfMean => p[0] * m.max(MIN_MEAN).powf(p[1]),
            _ => {
                let (offset, scale) = self.base().offset_scale(m);
                offset + self.value(p, x) * scale
            }
        }
    }

    /// What the value is multiplied by.
    pub fn base(&self) -> Base {
        match self {
            Form::ProportionalToMean => Base::Mean,
            Form::ProportionalToMeanSquared => Base::MeanSquared,
            Form::NegativeBinomialVariance => Base::MeanPlusMeanSquared,
            _ => Base::One,
        }
    }

    /// The form's value at `x` for parameters `p` (`p.len() == self.len()`),
    /// before the base.
    pub fn value(&self, p: &[f64], x: &Condition) -> f64 {
        debug_assert_eq!(p.len(), self.len());
        match *self {
            Form::AndersonHaffOnset => {
                let (p_inf, v_r, v_c) = (p[0], p[1].abs().max(MIN_SPEED_SCALE), p[2]);
                if x.speed > v_c {
                    p_inf * (1.0 - (-(x.speed - v_c) / v_r).exp())
                } else {
                    0.0
                }
            }
            Form::AndersonHaffReboundSpeed { a, b } => {
                let (p_inf, u_r, u_c) = (p[0], p[1].abs().max(MIN_SPEED_SCALE), p[2]);
                let u = (a - b * x.sin_alpha()) * x.speed;
                if u > u_c {
                    p_inf * (1.0 - (-(u - u_c) / u_r).exp())
                } else {
                    0.0
                }
            }
            Form::PowerOnsetEjecta => {
                let s = x.sin_alpha();
                p[0] * (x.speed - p[1] * (1.0 + p[5] * s)).max(0.0).powf(p[4])
                    * (1.0 + p[2] * s)
                    * (1.0 + p[3] * x.shields)
            }
            Form::NormalSymmetricAngle => {
                90.0 - p[0]
                    * x.speed.max(MIN_SPEED_SCALE).powf(-p[1])
                    * x.angle_deg.to_radians().cos()
            }
            Form::BeladjineRestitution => p[0] - p[1] * x.sin_alpha(),
            Form::BeladjineReboundAngle { a, b } => {
                let s = x.sin_alpha();
                ((p[0] - p[1] * s) / (a - b * s))
                    .clamp(-1.0, 1.0)
                    .asin()
                    .to_degrees()
            }
            Form::LinearOnsetEjecta => {
                p[0] * (x.speed - p[1]).max(0.0)
                    * (1.0 + p[2] * x.sin_alpha())
                    * (1.0 + p[3] * x.shields)
            }
            Form::PowerLaw => p[0] * x.speed.max(0.0).powf(p[1]),
            Form::PowerLawAngle => {
                p[0] * x.speed.max(0.0).powf(p[1]) * (1.0 + p[2] * x.sin_alpha())
            }
            Form::Constant
            | Form::ProportionalToMean
            | Form::ProportionalToMeanSquared
            | Form::NegativeBinomialVariance
            | Form::PowerOfMean => p[0],
        }
    }

    /// Does the form take the `[a, b]` of the restitution law?
    pub fn needs_restitution(name: &str) -> bool {
        matches!(
            name,
            "beladjine_rebound_angle" | "anderson_haff_rebound_speed"
        )
    }

    /// The form of `name` (as [`Self::name`] gives it); the rebound-angle
    /// and rebound-speed forms take `restitution`, the `[a, b]` of the
    /// restitution law ([`Self::needs_restitution`]).
    pub fn from_name(name: &str, restitution: Option<[f64; 2]>) -> Option<Form> {
        Some(match name {
            "anderson_haff_onset" => Form::AndersonHaffOnset,
            "anderson_haff_rebound_speed" => {
                let [a, b] = restitution?;
                Form::AndersonHaffReboundSpeed { a, b }
            }
            "power_onset_ejecta" => Form::PowerOnsetEjecta,
            "normal_symmetric_angle" => Form::NormalSymmetricAngle,
            "beladjine_restitution" => Form::BeladjineRestitution,
            "beladjine_rebound_angle" => {
                let [a, b] = restitution?;
                Form::BeladjineReboundAngle { a, b }
            }
            "linear_onset_ejecta" => Form::LinearOnsetEjecta,
            "power_law" => Form::PowerLaw,
            "power_law_angle" => Form::PowerLawAngle,
            "constant" => Form::Constant,
            "proportional_to_mean" => Form::ProportionalToMean,
            "proportional_to_mean_squared" => Form::ProportionalToMeanSquared,
            "negative_binomial_variance" => Form::NegativeBinomialVariance,
            "power_of_mean" => Form::PowerOfMean,
            _ => return None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(speed: f64, angle_deg: f64, shields: f64) -> Condition {
        Condition {
            speed,
            angle_deg,
            shields,
        }
    }

    /// Hand-computed values of each form.
    #[test]
    fn forms_have_their_hand_values() {
        // P_inf 0.9, V_r 4, V_c 2 at V = 6: 0.9 (1 - e^-1) = 0.568908
        let p = Form::AndersonHaffOnset.value(&[0.9, 4.0, 2.0], &at(6.0, 10.0, 0.0));
        assert!((p - 0.568_908).abs() < 1e-6, "{p}");
        assert_eq!(
            Form::AndersonHaffOnset.value(&[0.9, 4.0, 2.0], &at(1.0, 10.0, 0.0)),
            0.0
        );
        // Beladjine at 10 deg: e = 0.744973, theta_re = 21.577 deg (measured.rs)
        let e = Form::BeladjineRestitution.value(&[0.87, 0.72], &at(26.0, 10.0, 0.0));
        assert!((e - crate::measured::beladjine2007_restitution(10.0)).abs() < 1e-12);
        let th = Form::BeladjineReboundAngle { a: 0.87, b: 0.72 }
            .value(&[0.30, 0.15], &at(26.0, 10.0, 0.0));
        assert!((th - crate::measured::beladjine2007_rebound_angle(10.0)).abs() < 1e-9);
        // N = 0.05 (30 - 10) (1 + 0.5 sin 30) (1 + 10 0.02) = 1 * 1.25 * 1.2 = 1.5
        let n = Form::LinearOnsetEjecta.value(&[0.05, 10.0, 0.5, 10.0], &at(30.0, 30.0, 0.02));
        assert!((n - 1.5).abs() < 1e-12, "{n}");
        assert_eq!(
            Form::LinearOnsetEjecta.value(&[0.05, 10.0, 0.5, 10.0], &at(5.0, 30.0, 0.02)),
            0.0
        );
        // u = (0.8 - 0.6 sin 30) 12 = 6; P_inf 0.9, u_r 4, u_c 2: 0.568908
        let p = Form::AndersonHaffReboundSpeed { a: 0.8, b: 0.6 }
            .value(&[0.9, 4.0, 2.0], &at(12.0, 30.0, 0.0));
        assert!((p - 0.568_908).abs() < 1e-6, "{p}");
        // u = 0.2 * 8 = 1.6 < u_c
        assert_eq!(
            Form::AndersonHaffReboundSpeed { a: 0.8, b: 0.6 }
                .value(&[0.9, 4.0, 2.0], &at(8.0, 90.0, 0.0)),
            0.0
        );
        // onset 8 (1 + 0.5 sin 30) = 10: N = 0.05 (30 - 10)^1.5 (1 + 0.5 sin 30)
        // (1 + 10 0.02) = 0.05 * 89.4427 * 1.5
        let n =
            Form::PowerOnsetEjecta.value(&[0.05, 8.0, 0.5, 10.0, 1.5, 0.5], &at(30.0, 30.0, 0.02));
        assert!((n - 0.05 * 20f64.powf(1.5) * 1.5).abs() < 1e-12, "{n}");
        // q = 1, w = 0 is the linear form
        assert_eq!(
            Form::PowerOnsetEjecta.value(&[0.05, 10.0, 0.5, 10.0, 1.0, 0.0], &at(30.0, 30.0, 0.02)),
            Form::LinearOnsetEjecta.value(&[0.05, 10.0, 0.5, 10.0], &at(30.0, 30.0, 0.02))
        );
        // 90 - 40 16^-0.25 cos 60 = 90 - 20 * 0.5 = 80; a normal impact: 90
        let t = Form::NormalSymmetricAngle.value(&[40.0, 0.25], &at(16.0, 60.0, 0.0));
        assert!((t - 80.0).abs() < 1e-12, "{t}");
        let t = Form::NormalSymmetricAngle.value(&[40.0, 0.25], &at(16.0, 90.0, 0.0));
        assert!((t - 90.0).abs() < 1e-12, "{t}");
        // 2 * 16^0.25 = 4
        assert!((Form::PowerLaw.value(&[2.0, 0.25], &at(16.0, 0.0, 0.0)) - 4.0).abs() < 1e-12);
        // 2 * 16^0.25 (1 - 0.2 sin 30) = 4 * 0.9 = 3.6; c = 0 is the power law
        let v = Form::PowerLawAngle.value(&[2.0, 0.25, -0.2], &at(16.0, 30.0, 0.0));
        assert!((v - 3.6).abs() < 1e-12, "{v}");
        assert_eq!(
            Form::PowerLawAngle.value(&[2.0, 0.25, 0.0], &at(16.0, 30.0, 0.0)),
            Form::PowerLaw.value(&[2.0, 0.25], &at(16.0, 30.0, 0.0))
        );
        // Taylor's law 0.5 * 4^1.5 = 4 at the mean 4; k = 0 the constant,
        // k = 2 the constant coefficient of variation; a mean at or below 0
        // gives a small positive variance
        let x = at(10.0, 30.0, 0.0);
        assert!((Form::PowerOfMean.variance(&[0.5, 1.5], &x, 4.0) - 4.0).abs() < 1e-12);
        assert_eq!(Form::PowerOfMean.variance(&[0.5, 0.0], &x, 4.0), 0.5);
        assert!(
            (Form::PowerOfMean.variance(&[0.5, 2.0], &x, 4.0)
                - Form::ProportionalToMeanSquared.variance(&[0.5], &x, 4.0))
            .abs()
                < 1e-12
        );
        let v = Form::PowerOfMean.variance(&[0.5, 1.5], &x, -1.0);
        assert!(v > 0.0 && v < 1e-8, "{v}");
    }

    #[test]
    fn names_round_trip() {
        for f in [
            Form::AndersonHaffOnset,
            Form::AndersonHaffReboundSpeed { a: 0.8, b: 0.5 },
            Form::BeladjineRestitution,
            Form::BeladjineReboundAngle { a: 0.8, b: 0.5 },
            Form::LinearOnsetEjecta,
            Form::PowerOnsetEjecta,
            Form::NormalSymmetricAngle,
            Form::PowerLaw,
            Form::PowerLawAngle,
            Form::Constant,
            Form::ProportionalToMean,
            Form::ProportionalToMeanSquared,
            Form::NegativeBinomialVariance,
            Form::PowerOfMean,
        ] {
            assert_eq!(Form::from_name(f.name(), Some([0.8, 0.5])), Some(f));
        }
        assert_eq!(Form::from_name("beladjine_rebound_angle", None), None);
        assert_eq!(Form::from_name("anderson_haff_rebound_speed", None), None);
        assert_eq!(Form::from_name("spline", None), None);
    }
}
