//! The fitted splash law (issue 7): smooth functions of the impact speed
//! `V` \[sqrt(g D)\], angle `alpha` \[deg\] and Shields number `tau*`, fitted
//! across the cells of a [`SplashTable`] by weighted least squares, in forms
//! from the literature ([`forms`]: Anderson & Haff 1991, Beladjine et al.
//! 2007, Kok & Renno 2009, Lammel et al. 2017, Comola & Lehning 2017).
//!
//! * [`fit_table`] fits one [`Law`] per cell statistic ([`Quantity`], the
//!   eleven [`crate::Moments`]); each law has its parameters, their
//!   covariance (the Jacobian's, [`fitting`]), `chi^2` per degree of
//!   freedom, and how many cells entered it and were left out.
//! * Which cells enter: a probability or a mean count every cell (it has at
//!   least one impact); a mean of rebounds or ejecta the cells with at least
//!   one of them; a variance the cells with at least two (and, for a count's
//!   variance, a positive mean count). The others are counted in
//!   [`Law::cells_skipped`], never silently dropped. Weights: binomial
//!   errors at the fitted probability, `var / n` with the fitted variance
//!   law, errors of sample variances with the pooled kurtosis
//!   ([`uncertainty`]), refitted in [`ROUNDS`] rounds. The ejecta of one
//!   impact are not independent: the errors of the ejection speed's and
//!   angle's means and variances carry Kish's design effect
//!   `1 + (n_w - 1) rho` ([`uncertainty::design_effect`]) with the
//!   intra-impact correlation `rho` pooled over the cells.
//! * Fitted forms: the rebound probability in the rebound speed `e(alpha) V`
//!   (so the restitution is fitted first), the number of ejecta as a power
//!   law above an angle-dependent onset, a negative-binomial variance of the
//!   count, a mean ejection angle that is vertical for a normal impact, an
//!   ejection speed that falls with the impact angle, and Taylor's power
//!   law of the mean for the variances of the restitution, rebound angle
//!   and ejection angle ([`forms`]). A variance law may depend on the
//!   condition and on the fitted mean ([`Form::variance`]); it is fitted to
//!   the cells' sample variances at the fitted mean of each cell.
//! * [`SplashFit`] implements [`crate::SplashFunction`] (draws from the
//!   fitted laws, [`draw`]) and is stored in the table's HDF5 file, group
//!   `/fit` ([`hdf5`], docs/hdf5.md).

pub mod draw;
pub mod fitting;
pub mod forms;
pub mod hdf5;
pub mod uncertainty;

use nalgebra::DMatrix;

use crate::error::{Result, SplashError};
use crate::record::{ImpactRecord, lift_off_angle_deg, speed};
use crate::stats::CellStats;
use crate::table::SplashTable;
use fitting::Point;
use forms::{Base, Condition, Form};

/// Rounds of reweighting: weights from the previous round's fitted laws
/// (the first round weights with the cells' own means).
pub const ROUNDS: usize = 4;

/// A cell statistic the fit describes (the fields of [`crate::Moments`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    ReboundProbability,
    RestitutionMean,
    RestitutionVar,
    ReboundAngleMean,
    ReboundAngleVar,
    EjectaMean,
    EjectaVar,
    EjectionSpeedMean,
    EjectionSpeedVar,
    EjectionAngleMean,
    EjectionAngleVar,
}

/// Every quantity, in the order of [`crate::Moments`] and of the file.
pub const QUANTITIES: [Quantity; 11] = [
    Quantity::ReboundProbability,
    Quantity::RestitutionMean,
    Quantity::RestitutionVar,
    Quantity::ReboundAngleMean,
    Quantity::ReboundAngleVar,
    Quantity::EjectaMean,
    Quantity::EjectaVar,
    Quantity::EjectionSpeedMean,
    Quantity::EjectionSpeedVar,
    Quantity::EjectionAngleMean,
    Quantity::EjectionAngleVar,
];

impl Quantity {
    /// The name of the statistic (as in `/stats` and `/fit`).
    pub fn name(self) -> &'static str {
        match self {
            Quantity::ReboundProbability => "rebound_probability",
            Quantity::RestitutionMean => "restitution_mean",
            Quantity::RestitutionVar => "restitution_var",
            Quantity::ReboundAngleMean => "rebound_angle_mean",
            Quantity::ReboundAngleVar => "rebound_angle_var",
            Quantity::EjectaMean => "ejecta_mean",
            Quantity::EjectaVar => "ejecta_var",
            Quantity::EjectionSpeedMean => "ejection_speed_mean",
            Quantity::EjectionSpeedVar => "ejection_speed_var",
            Quantity::EjectionAngleMean => "ejection_angle_mean",
            Quantity::EjectionAngleVar => "ejection_angle_var",
        }
    }

    /// Units of the statistic.
    pub fn units(self) -> &'static str {
        match self {
            Quantity::ReboundProbability
            | Quantity::RestitutionMean
            | Quantity::RestitutionVar
            | Quantity::EjectaMean
            | Quantity::EjectaVar => "1",
            Quantity::ReboundAngleMean | Quantity::EjectionAngleMean => "deg",
            Quantity::ReboundAngleVar | Quantity::EjectionAngleVar => "deg^2",
            Quantity::EjectionSpeedMean => "sqrt(g D)",
            Quantity::EjectionSpeedVar => "g D",
        }
    }

    /// The cell's value of the statistic.
    pub fn of(self, s: &CellStats) -> f64 {
        crate::stats::Moments::to_array(s.moments())[self as usize]
    }

    /// The samples behind the cell's value: impacts, rebounds or ejecta.
    pub fn count(self, s: &CellStats) -> u64 {
        match self {
            Quantity::ReboundProbability | Quantity::EjectaMean | Quantity::EjectaVar => {
                s.n_impacts
            }
            Quantity::RestitutionMean
            | Quantity::RestitutionVar
            | Quantity::ReboundAngleMean
            | Quantity::ReboundAngleVar => s.n_rebounds,
            _ => s.n_ejecta,
        }
    }

    /// For a variance, the quantity whose variance it is.
    pub fn mean_of_variance(self) -> Option<Quantity> {
        Some(match self {
            Quantity::RestitutionVar => Quantity::RestitutionMean,
            Quantity::ReboundAngleVar => Quantity::ReboundAngleMean,
            Quantity::EjectaVar => Quantity::EjectaMean,
            Quantity::EjectionSpeedVar => Quantity::EjectionSpeedMean,
            Quantity::EjectionAngleVar => Quantity::EjectionAngleMean,
            _ => return None,
        })
    }

    /// For a mean, the quantity of its variance.
    pub fn variance(self) -> Option<Quantity> {
        QUANTITIES
            .into_iter()
            .find(|v| v.mean_of_variance() == Some(self))
    }

    /// The quantity of `name` ([`Self::name`]).
    pub fn from_name(name: &str) -> Option<Quantity> {
        QUANTITIES.into_iter().find(|q| q.name() == name)
    }
}

/// One fitted law.
#[derive(Debug, Clone, PartialEq)]
pub struct Law {
    pub quantity: Quantity,
    pub form: Form,
    /// Parameters, in the order of [`Form::parameter_names`].
    pub params: Vec<f64>,
    /// Their covariance (zero rows and columns for fixed parameters).
    pub covariance: DMatrix<f64>,
    /// Which parameters were fitted; the others are fixed at 0 because the
    /// grid cannot determine them (a single angle or Shields number).
    pub free: Vec<bool>,
    /// `chi^2 / dof` at the minimum.
    pub chi2_per_dof: f64,
    /// Degrees of freedom (cells used minus free parameters).
    pub dof: u64,
    /// Cells that entered the fit, and cells left out (too few samples).
    pub cells_used: u64,
    pub cells_skipped: u64,
}

impl Law {
    /// Standard errors of the parameters (square roots of the covariance's diagonal).
    pub fn errors(&self) -> Vec<f64> {
        (0..self.params.len())
            .map(|i| self.covariance[(i, i)].max(0.0).sqrt())
            .collect()
    }
}

/// One cell of a law's fit, as it entered the last round: the cell's value,
/// the law's, and the standard error the cell was weighted with (for a
/// variance, in the variance's units). A diagnostic
/// ([`fit_table_with_residuals`], examples/fit_errors.rs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Residual {
    pub x: Condition,
    pub cell: f64,
    pub law: f64,
    pub sigma: f64,
    /// The error is a floor (not counted as a degree of freedom, [`Point::floored`]).
    pub floored: bool,
}

impl Residual {
    /// `(cell - law) / sigma`.
    pub fn z(&self) -> f64 {
        (self.cell - self.law) / self.sigma
    }
}

/// The fitted splash law: one [`Law`] per [`Quantity`], in [`QUANTITIES`] order.
#[derive(Debug, Clone, PartialEq)]
pub struct SplashFit {
    laws: Vec<Law>,
}

impl SplashFit {
    /// From laws in [`QUANTITIES`] order, checked: every quantity once, its
    /// known form, the right number of parameters, a square covariance, all
    /// finite. Errors name the quantity.
    pub fn new(laws: Vec<Law>) -> Result<Self> {
        let bad =
            |q: Quantity, m: String| Err(SplashError::Invalid(format!("fit/{}: {m}", q.name())));
        if laws.len() != QUANTITIES.len() {
            return Err(SplashError::Invalid(format!(
                "fit: {} laws, expected {} ({:?})",
                laws.len(),
                QUANTITIES.len(),
                QUANTITIES.map(Quantity::name)
            )));
        }
        for (law, q) in laws.iter().zip(QUANTITIES) {
            if law.quantity != q {
                return bad(
                    q,
                    format!("found the law of {} in its place", law.quantity.name()),
                );
            }
            let n = law.form.len();
            if law.params.len() != n || law.free.len() != n || law.covariance.shape() != (n, n) {
                return bad(
                    q,
                    format!(
                        "{} parameters for the form {}",
                        law.params.len(),
                        law.form.name()
                    ),
                );
            }
            if let Some(i) = law.params.iter().position(|x| !x.is_finite()) {
                return bad(
                    q,
                    format!(
                        "parameter {} is {}: parameters must be finite",
                        law.form.parameter_names()[i],
                        law.params[i]
                    ),
                );
            }
            if law.covariance.iter().any(|x| !x.is_finite()) {
                return bad(q, "the covariance holds a non-finite value".into());
            }
        }
        Ok(Self { laws })
    }

    /// Every law, in [`QUANTITIES`] order.
    pub fn laws(&self) -> &[Law] {
        &self.laws
    }

    /// The law of `q`.
    pub fn law(&self, q: Quantity) -> &Law {
        &self.laws[q as usize]
    }

    /// The value of the law of `q` at `x` (a variance law at the fitted
    /// mean, [`Form::variance`]).
    pub fn value(&self, q: Quantity, x: &Condition) -> f64 {
        let law = self.law(q);
        match q.mean_of_variance() {
            Some(m) => law.form.variance(&law.params, x, self.value(m, x)),
            None => law.form.value(&law.params, x),
        }
    }

    /// The variance law `q` at `x` for the mean `mean` (e.g. a mean floored
    /// at half a count); [`Self::value`] of a mean for other quantities.
    pub fn variance_at_mean(&self, q: Quantity, x: &Condition, mean: f64) -> f64 {
        let law = self.law(q);
        match q.mean_of_variance() {
            Some(_) => law.form.variance(&law.params, x, mean),
            None => self.value(q, x),
        }
    }
}

/// A cell as the fit sees it.
struct Cell<'a> {
    x: Condition,
    s: &'a CellStats,
    /// The cell's impacts (for the samples behind each statistic).
    records: Vec<ImpactRecord>,
}

/// The values behind the mean `q` of a cell: restitutions and rebound
/// angles of the rebounds, counts of ejecta per impact, ejection speeds and
/// angles.
fn values(q: Quantity, c: &Cell) -> Vec<f64> {
    let rebounds = c.records.iter().filter_map(|r| r.rebound);
    let ejecta = c.records.iter().flat_map(|r| r.ejecta.iter().copied());
    match q {
        Quantity::RestitutionMean => rebounds.map(|v| speed(v) / c.x.speed).collect(),
        Quantity::ReboundAngleMean => rebounds.map(lift_off_angle_deg).collect(),
        Quantity::EjectaMean => c.records.iter().map(|r| r.ejecta.len() as f64).collect(),
        Quantity::EjectionSpeedMean => ejecta.map(speed).collect(),
        Quantity::EjectionAngleMean => ejecta.map(lift_off_angle_deg).collect(),
        _ => Vec::new(),
    }
}

/// Pooled kurtosis `beta_2 = 3 + G_2` of the values of the mean `q` over
/// the cells with at least [`MIN_KURTOSIS_SAMPLES`] values (and a spread),
/// weighted by their numbers; `G_2` is the sample excess kurtosis with the
/// small-sample correction `G_2 = (n - 1) ((n + 1) g_2 + 6) / ((n - 2) (n - 3))`,
/// `g_2 = m_4 / m_2^2 - 3` (Joanes & Gill 1998, The Statistician 47, 183;
/// `g_2` alone is strongly biased low for a few values). 3 (normal) if no
/// cell has enough values.
fn pooled_kurtosis(q: Quantity, cells: &[&Cell]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for c in cells {
        let v = values(q, c);
        if v.len() < MIN_KURTOSIS_SAMPLES {
            continue;
        }
        let n = v.len() as f64;
        let m = v.iter().sum::<f64>() / n;
        let m2 = v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n;
        let m4 = v.iter().map(|x| (x - m).powi(4)).sum::<f64>() / n;
        if m2 > 0.0 {
            let g2 = m4 / (m2 * m2) - NORMAL_KURTOSIS;
            let big_g2 = (n - 1.0) * ((n + 1.0) * g2 + 6.0) / ((n - 2.0) * (n - 3.0));
            num += n * big_g2;
            den += n;
        }
    }
    NORMAL_KURTOSIS + if den > 0.0 { num / den } else { 0.0 }
}

/// The values behind the mean `q` of a cell over ejecta (ejection speed or
/// angle), one vector per impact with ejecta; `None` for the other
/// quantities (one value per impact: no clusters).
fn ejecta_clusters(q: Quantity, c: &Cell) -> Option<Vec<Vec<f64>>> {
    let f: fn([f64; 2]) -> f64 = match q {
        Quantity::EjectionSpeedMean => speed,
        Quantity::EjectionAngleMean => lift_off_angle_deg,
        _ => return None,
    };
    Some(
        c.records
            .iter()
            .filter(|r| !r.ejecta.is_empty())
            .map(|r| r.ejecta.iter().map(|&u| f(u)).collect())
            .collect(),
    )
}

/// Pooled intra-impact correlation `rho` of the ejecta values of the mean
/// `q` over `cells` (of the values themselves, or with `squared` of their
/// squared deviations from the cell mean, for the sample variance): the
/// pairwise estimator `rho = sum_cells sum_i sum_{j != k} d_ij d_ik /
/// sum_cells s^2 sum_i n_i (n_i - 1)`, `d` the deviation from the cell's mean
/// and `s^2` the cell's variance (e.g. Donner & Koval 1980, Biometrics 36,
/// 19; the ANOVA intra-class correlation). 0 for a quantity without
/// clusters and where no impact has two ejecta. A negative estimate counts
/// as 0: the ejecta of one impact share its energy, and the lower bound of
/// `rho`, `-1 / (n_w - 1)`, is within the noise of 0 for impacts of tens of
/// ejecta (on the 32-impact table of configs/table_wide2.toml, no longer
/// shipped, the squared deviations of the heavy-tailed speeds gave -0.009,
/// which would have shrunk the errors of the fastest cells twofold).
fn pooled_correlation(q: Quantity, cells: &[&Cell], squared: bool) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for c in cells {
        let Some(cl) = ejecta_clusters(q, c) else {
            return 0.0;
        };
        let x: Vec<f64> = cl.iter().flatten().copied().collect();
        let n = x.len() as f64;
        if n < 2.0 {
            continue;
        }
        let m = x.iter().sum::<f64>() / n;
        let z = |v: f64| if squared { (v - m).powi(2) } else { v };
        let mz = x.iter().map(|&v| z(v)).sum::<f64>() / n;
        let s2 = x.iter().map(|&v| (z(v) - mz).powi(2)).sum::<f64>() / (n - 1.0);
        if s2 <= 0.0 {
            continue;
        }
        for k in &cl {
            let d: Vec<f64> = k.iter().map(|&v| z(v) - mz).collect();
            let sum: f64 = d.iter().sum();
            let sum2: f64 = d.iter().map(|v| v * v).sum();
            num += sum * sum - sum2;
            den += s2 * (k.len() * (k.len() - 1)) as f64;
        }
    }
    if den > 0.0 { (num / den).max(0.0) } else { 0.0 }
}

/// The design effect of the mean `q` in cell `c` ([`uncertainty::design_effect`]):
/// 1 for a quantity with one value per impact.
fn design_effect(q: Quantity, c: &Cell, rho: f64) -> f64 {
    match q {
        Quantity::EjectionSpeedMean | Quantity::EjectionAngleMean => {
            uncertainty::design_effect(rho, c.records.iter().map(|r| r.ejecta.len()))
        }
        _ => 1.0,
    }
}

/// Cells with fewer values do not enter the pooled kurtosis.
pub const MIN_KURTOSIS_SAMPLES: usize = 4;
/// Kurtosis of a normal law.
pub const NORMAL_KURTOSIS: f64 = 3.0;

/// The cells of `q` with at least `min` samples and a finite value (and
/// those passing `keep`), and the number left out.
fn select<'a>(
    cells: &'a [Cell<'a>],
    q: Quantity,
    min: u64,
    keep: impl Fn(&Cell) -> bool,
) -> (Vec<&'a Cell<'a>>, u64) {
    let used: Vec<&Cell> = cells
        .iter()
        .filter(|c| q.count(c.s) >= min && q.of(c.s).is_finite() && keep(c))
        .collect();
    let skipped = (cells.len() - used.len()) as u64;
    (used, skipped)
}

/// At least two distinct values of `f` among `cells`.
fn varies(cells: &[&Cell], f: impl Fn(&Condition) -> f64) -> bool {
    cells.windows(2).any(|w| f(&w[0].x) != f(&w[1].x))
}

fn law_of(
    q: Quantity,
    form: Form,
    free: Vec<bool>,
    f: fitting::LsqFit,
    used: usize,
    skipped: u64,
) -> Law {
    Law {
        quantity: q,
        form,
        params: f.params,
        covariance: f.covariance,
        free,
        chi2_per_dof: f.chi2 / f.dof as f64,
        dof: f.dof as u64,
        cells_used: used as u64,
        cells_skipped: skipped,
    }
}

fn fit_err(q: Quantity, e: String) -> SplashError {
    SplashError::Invalid(format!("fit of {}: {e}", q.name()))
}

/// The rebound probability (binomial errors at the fitted probability),
/// in the rebound speed `(a - b sin alpha) V` of the fitted restitution
/// `[a, b]` ([`Form::AndersonHaffReboundSpeed`]).
fn fit_probability(cells: &[Cell], restitution: [f64; 2]) -> Result<(Law, Vec<Residual>)> {
    let q = Quantity::ReboundProbability;
    let [a, b] = restitution;
    let form = Form::AndersonHaffReboundSpeed { a, b };
    let (used, skipped) = select(cells, q, 1, |_| true);
    let first = used
        .iter()
        .filter(|c| c.s.rebound_probability > 0.0)
        .map(|c| (a - b * c.x.angle_deg.to_radians().sin()) * c.x.speed)
        .fold(f64::INFINITY, f64::min);
    if !first.is_finite() {
        return Err(fit_err(q, "no cell has a rebound".into()));
    }
    let p_hi = used
        .iter()
        .map(|c| c.s.rebound_probability)
        .fold(0.05, f64::max);
    let mut starts = Vec::new();
    for vc in [0.0, 0.5 * first, 0.9 * first] {
        for vr in [0.5 * first, 2.0 * first, 8.0 * first] {
            starts.push(vec![p_hi, vr, vc]);
        }
    }
    let free = vec![true; 3];
    let model = |p: &[f64], x: &Condition| form.value(p, x);
    let mut result: Option<fitting::LsqFit> = None;
    let mut last = Vec::new();
    for _ in 0..ROUNDS {
        let pts: Vec<Point> = used
            .iter()
            .map(|c| {
                let (n, k) = (c.s.n_impacts, c.s.n_rebounds);
                let p = match &result {
                    None => (k as f64 + 0.5) / (n as f64 + 1.0),
                    Some(f) => model(&f.params, &c.x),
                };
                Point {
                    x: c.x,
                    y: c.s.rebound_probability,
                    sigma: uncertainty::binomial(p, n),
                    floored: uncertainty::binomial_floored(p, n)
                        && uncertainty::binomial_floored(c.s.rebound_probability, n),
                }
            })
            .collect();
        let st = match &result {
            None => starts.clone(),
            Some(f) => vec![f.params.clone()],
        };
        result = Some(
            fitting::fit(&model, &pts, &st, &free, form.parameter_names())
                .map_err(|e| fit_err(q, e))?,
        );
        last = pts;
    }
    let mut f = result.expect("ROUNDS > 0");
    let residuals = residuals_of(&last, |x| model(&f.params, x));
    // The form takes |V_r|: report the positive one (the covariance's
    // row and column of V_r change sign with it).
    if f.params[1] < 0.0 {
        f.params[1] = -f.params[1];
        for k in 0..3 {
            if k != 1 {
                f.covariance[(1, k)] = -f.covariance[(1, k)];
                f.covariance[(k, 1)] = -f.covariance[(k, 1)];
            }
        }
    }
    Ok((law_of(q, form, free, f, used.len(), skipped), residuals))
}

/// The residuals of `pts` against `law`.
fn residuals_of(pts: &[Point], law: impl Fn(&Condition) -> f64) -> Vec<Residual> {
    pts.iter()
        .map(|p| Residual {
            x: p.x,
            cell: p.y,
            law: law(&p.x),
            sigma: p.sigma,
            floored: p.floored,
        })
        .collect()
}

/// What a mean-variance pair needs: the forms, the mean law's starts and
/// which of its parameters the grid determines, and which of the variance
/// law's (its first parameter, the scale, always; the others start at 0).
struct Pair {
    mean: Quantity,
    var: Quantity,
    mean_form: Form,
    var_form: Form,
    starts: Vec<Vec<f64>>,
    free: Vec<bool>,
    var_free: Vec<bool>,
}

/// The pooled starting value of a variance law's parameter over `cells`
/// (weights `n - 1`; the cells' own means as base).
fn pooled(q: Quantity, m: Quantity, form: Form, cells: &[&Cell]) -> f64 {
    let (mut num, mut den) = (0.0, 0.0);
    for c in cells {
        let w = q.count(c.s) as f64 - 1.0;
        let (offset, scale) = form.base().offset_scale(m.of(c.s));
        if form.base() == Base::MeanPlusMeanSquared {
            // the ratio of sums: the cells of many ejecta, which resolve
            // theta, dominate (the few-ejecta cells' (s2 - N) / N^2 is noise)
            num += w * (q.of(c.s) - offset);
            den += w * scale;
        } else {
            num += w * (q.of(c.s) - offset) / scale;
            den += w;
        }
    }
    num / den
}

/// The mean a variance law is evaluated at: the fitted mean `mean`,
/// floored at half a count for a count's variance.
fn floored_mean(form: Form, mean: f64, n: u64) -> f64 {
    if form.base().is_count() {
        mean.max(uncertainty::HALF_COUNT / n as f64)
    } else {
        mean
    }
}

/// A law and the residuals of its last round.
type FittedLaw = (Law, Vec<Residual>);

/// A mean law and its variance law, fitted in turn ([`ROUNDS`] rounds),
/// with the residuals of their last round.
fn fit_pair(cells: &[Cell], pair: Pair) -> Result<(FittedLaw, FittedLaw)> {
    let Pair {
        mean,
        var,
        mean_form,
        var_form,
        starts,
        free,
        var_free,
    } = pair;
    let (mcells, mskip) = select(cells, mean, 1, |_| true);
    let count_law = var_form.base().is_count();
    let (vcells, vskip) = select(cells, var, 2, |c| !count_law || mean.of(c.s) > 0.0);
    if vcells.is_empty() {
        return Err(fit_err(var, "no cell has two samples".into()));
    }
    let kurtosis = pooled_kurtosis(mean, &vcells);
    // the ejecta of one impact are correlated: the errors of their means
    // and variances carry the design effect
    let rho_mean = pooled_correlation(mean, &vcells, false);
    let rho_var = pooled_correlation(mean, &vcells, true);
    let mean_model = |p: &[f64], x: &Condition| mean_form.value(p, x);
    let mut pv = vec![0.0; var_form.len()];
    pv[0] = pooled(var, mean, var_form, &vcells);
    let mut pm: Option<Vec<f64>> = None;
    let (mut mfit, mut vfit) = (None, None);
    let (mut mres, mut vres) = (Vec::new(), Vec::new());
    for _ in 0..ROUNDS {
        let pts: Vec<Point> = mcells
            .iter()
            .map(|c| {
                let n = mean.count(c.s);
                let m = pm.as_ref().map_or(mean.of(c.s), |p| mean_model(p, &c.x));
                // (a law below 0 at a cell, while the fit explores, weighs it
                // with a tiny error, never a NaN)
                let v = var_form
                    .variance(&pv, &c.x, floored_mean(var_form, m, n))
                    .max(f64::MIN_POSITIVE);
                Point {
                    x: c.x,
                    y: mean.of(c.s),
                    sigma: uncertainty::mean(v * design_effect(mean, c, rho_mean), n),
                    floored: count_law
                        && m < uncertainty::HALF_COUNT / n as f64
                        && mean.of(c.s) < uncertainty::HALF_COUNT / n as f64,
                }
            })
            .collect();
        let st = pm.clone().map_or(starts.clone(), |p| vec![p]);
        let f = fitting::fit(&mean_model, &pts, &st, &free, mean_form.parameter_names())
            .map_err(|e| fit_err(mean, e))?;
        let p = f.params.clone();
        mres = residuals_of(&pts, |x| mean_model(&p, x));
        mfit = Some(f);
        // The variance law at the fitted mean of each cell (floored at half
        // a count for a count), against the cells' sample variances.
        let means: Vec<(Condition, f64)> = vcells
            .iter()
            .map(|c| {
                (
                    c.x,
                    floored_mean(var_form, mean_model(&p, &c.x), mean.count(c.s)),
                )
            })
            .collect();
        let mean_at = |x: &Condition| {
            means
                .iter()
                .find(|(y, _)| y == x)
                .map_or(f64::NAN, |&(_, m)| m)
        };
        let var_at = |pp: &[f64], x: &Condition| var_form.variance(pp, x, mean_at(x));
        let vpts: Vec<Point> = vcells
            .iter()
            .zip(&means)
            .map(|(c, &(_, m))| {
                let n = var.count(c.s);
                // a negative-binomial count's kurtosis from its law at the
                // cell, else the pooled one
                let kurtosis = if var_form == Form::NegativeBinomialVariance {
                    uncertainty::negative_binomial_kurtosis(m, pv[0])
                } else {
                    kurtosis
                };
                Point::new(
                    c.x,
                    var.of(c.s),
                    uncertainty::variance(
                        var_form.variance(&pv, &c.x, m).max(f64::MIN_POSITIVE),
                        n,
                        kurtosis,
                    ) * design_effect(mean, c, rho_var).sqrt(),
                )
            })
            .collect();
        let g = fitting::fit(
            &var_at,
            &vpts,
            &[pv.clone()],
            &var_free,
            var_form.parameter_names(),
        )
        .map_err(|e| fit_err(var, e))?;
        pv = g.params.clone();
        vres = residuals_of(&vpts, |x| var_at(&pv, x));
        vfit = Some(g);
        pm = Some(p);
    }
    Ok((
        (
            law_of(
                mean,
                mean_form,
                free,
                mfit.expect("ROUNDS > 0"),
                mcells.len(),
                mskip,
            ),
            mres,
        ),
        (
            law_of(
                var,
                var_form,
                var_free,
                vfit.expect("ROUNDS > 0"),
                vcells.len(),
                vskip,
            ),
            vres,
        ),
    ))
}

/// The mean of `q` over `cells` (for starting values).
fn average(q: Quantity, cells: &[Cell]) -> f64 {
    let v: Vec<f64> = cells
        .iter()
        .map(|c| q.of(c.s))
        .filter(|x| x.is_finite())
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Fit the splash law to every cell of `table` (module docs). Errors name
/// the quantity that could not be fitted and why (e.g. no cell with a
/// rebound, fewer cells than parameters).
pub fn fit_table(table: &SplashTable) -> Result<SplashFit> {
    fit_table_with_residuals(table).map(|(fit, _)| fit)
}

/// [`fit_table`], with each law's [`Residual`]s (in [`QUANTITIES`] order):
/// the cells as they entered its last round.
pub fn fit_table_with_residuals(table: &SplashTable) -> Result<(SplashFit, Vec<Vec<Residual>>)> {
    let ax = table.axes();
    let cells: Vec<Cell> = table
        .cells()
        .iter()
        .enumerate()
        .map(|(c, s)| {
            let (speed, angle_deg, shields) = ax.node(c);
            Cell {
                x: Condition {
                    speed,
                    angle_deg,
                    shields,
                },
                s,
                records: table.samples().records(c),
            }
        })
        .collect();
    let all: Vec<&Cell> = cells.iter().collect();
    let (angles, speeds) = (varies(&all, |x| x.angle_deg), varies(&all, |x| x.speed));
    let shields = varies(&all, |x| x.shields);

    let (e, e_var) = fit_pair(
        &cells,
        Pair {
            mean: Quantity::RestitutionMean,
            var: Quantity::RestitutionVar,
            mean_form: Form::BeladjineRestitution,
            var_form: Form::PowerOfMean,
            starts: vec![vec![average(Quantity::RestitutionMean, &cells), 0.0]],
            free: vec![true, angles],
            var_free: vec![true, angles],
        },
    )?;
    let (a, b) = (e.0.params[0], e.0.params[1]);
    let p = fit_probability(&cells, [a, b])?;
    let theta = average(Quantity::ReboundAngleMean, &cells)
        .to_radians()
        .sin();
    let (th, th_var) = fit_pair(
        &cells,
        Pair {
            mean: Quantity::ReboundAngleMean,
            var: Quantity::ReboundAngleVar,
            mean_form: Form::BeladjineReboundAngle { a, b },
            var_form: Form::PowerOfMean,
            starts: vec![
                vec![a * theta, 0.0],
                vec![0.3, 0.15],
                vec![0.5 * a * theta, -0.5 * b * theta],
            ],
            free: vec![true, angles],
            var_free: vec![true, angles],
        },
    )?;
    let first = cells
        .iter()
        .filter(|c| c.s.ejecta_mean > 0.0)
        .map(|c| c.x.speed)
        .fold(f64::INFINITY, f64::min);
    if !first.is_finite() {
        return Err(fit_err(
            Quantity::EjectaMean,
            "no cell has an ejectum".into(),
        ));
    }
    let starts_n = [0.0, 0.5 * first, 0.9 * first]
        .into_iter()
        .flat_map(|v0| {
            let a = cells
                .iter()
                .filter(|c| c.x.speed > v0)
                .map(|c| c.s.ejecta_mean / (c.x.speed - v0))
                .fold(0.0, f64::max);
            [1.0, 1.5]
                .into_iter()
                .map(move |q| vec![a / (1.0 + v0).powf(q - 1.0), v0, 0.0, 0.0, q, 0.0])
        })
        .collect();
    let (n, n_var) = fit_pair(
        &cells,
        Pair {
            mean: Quantity::EjectaMean,
            var: Quantity::EjectaVar,
            mean_form: Form::PowerOnsetEjecta,
            var_form: Form::NegativeBinomialVariance,
            starts: starts_n,
            free: vec![true, true, angles, shields, speeds, angles],
            var_free: vec![true],
        },
    )?;
    let vm = average(Quantity::EjectionSpeedMean, &cells);
    let (v, v_var) = fit_pair(
        &cells,
        Pair {
            mean: Quantity::EjectionSpeedMean,
            var: Quantity::EjectionSpeedVar,
            mean_form: Form::PowerLawAngle,
            var_form: Form::ProportionalToMeanSquared,
            starts: vec![vec![vm, 0.0, 0.0], vec![0.5 * vm, 0.3, 0.0]],
            free: vec![true, speeds, angles],
            var_free: vec![true],
        },
    )?;
    let (t, t_var) = fit_pair(
        &cells,
        Pair {
            mean: Quantity::EjectionAngleMean,
            var: Quantity::EjectionAngleVar,
            mean_form: Form::NormalSymmetricAngle,
            var_form: Form::PowerOfMean,
            starts: vec![
                vec![90.0 - average(Quantity::EjectionAngleMean, &cells), 0.0],
                vec![
                    3.0 * (90.0 - average(Quantity::EjectionAngleMean, &cells)),
                    0.5,
                ],
            ],
            free: vec![true, speeds],
            var_free: vec![true, angles || speeds],
        },
    )?;
    let pairs = vec![p, e, e_var, th, th_var, n, n_var, v, v_var, t, t_var];
    let (laws, residuals) = pairs.into_iter().unzip();
    Ok((SplashFit::new(laws)?, residuals))
}
