//! Per-cell statistics of impact records and the interpolable moments.

use crate::record::{ImpactRecord, lift_off_angle_deg, speed};

/// Statistics of the impacts of one cell (docs/model.md §1.3).
///
/// Means are sample means; variances are unbiased sample variances
/// (denominator `n - 1`). A statistic over an empty set (no rebound, no
/// ejecta) is NaN, a variance over fewer than two values is NaN: the table
/// never invents a value it has no data for.
#[derive(Debug, Clone, PartialEq)]
pub struct CellStats {
    /// Impacts simulated in the cell.
    pub n_impacts: u64,
    /// Impacts whose impactor rebounded.
    pub n_rebounds: u64,
    /// Ejected grains, summed over the cell's impacts.
    pub n_ejecta: u64,
    /// Rebound probability `n_rebounds / n_impacts` \[-\].
    pub rebound_probability: f64,
    /// Mean restitution `|v_out| / |v_in|` of rebounds \[-\].
    pub restitution_mean: f64,
    /// Variance of the restitution \[-\].
    pub restitution_var: f64,
    /// Mean rebound angle \[deg above horizontal\].
    pub rebound_angle_mean: f64,
    /// Variance of the rebound angle \[deg^2\].
    pub rebound_angle_var: f64,
    /// Mean number of ejecta per impact \[-\].
    pub ejecta_mean: f64,
    /// Variance of the number of ejecta per impact \[-\].
    pub ejecta_var: f64,
    /// `ejecta_histogram[k]` = impacts that ejected exactly `k` grains,
    /// `k = 0..=max`; sums to `n_impacts`.
    pub ejecta_histogram: Vec<u64>,
    /// Mean ejection speed \[sqrt(g D)\].
    pub ejection_speed_mean: f64,
    /// Variance of the ejection speed \[g D\].
    pub ejection_speed_var: f64,
    /// Mean ejection angle \[deg above horizontal\].
    pub ejection_angle_mean: f64,
    /// Variance of the ejection angle \[deg^2\].
    pub ejection_angle_var: f64,
}

/// Sample mean and unbiased sample variance (two-pass); NaN where undefined.
pub fn mean_var(values: impl Iterator<Item = f64> + Clone) -> (f64, f64) {
    let n = values.clone().count();
    if n == 0 {
        return (f64::NAN, f64::NAN);
    }
    let mean = values.clone().sum::<f64>() / n as f64;
    if n < 2 {
        return (mean, f64::NAN);
    }
    let ss: f64 = values.map(|v| (v - mean) * (v - mean)).sum();
    (mean, ss / (n - 1) as f64)
}

impl CellStats {
    /// Statistics of `records`, impacts at speed `impact_speed` \[sqrt(g D)\]
    /// (needed for the restitution `|v_out| / impact_speed`).
    pub fn from_records(records: &[ImpactRecord], impact_speed: f64) -> Self {
        let n = records.len() as u64;
        let rebounds = records.iter().filter_map(|r| r.rebound);
        let ejecta = records.iter().flat_map(|r| r.ejecta.iter().copied());
        let (restitution_mean, restitution_var) =
            mean_var(rebounds.clone().map(|v| speed(v) / impact_speed));
        let (rebound_angle_mean, rebound_angle_var) =
            mean_var(rebounds.clone().map(lift_off_angle_deg));
        let (ejecta_mean, ejecta_var) = mean_var(records.iter().map(|r| r.ejecta.len() as f64));
        let (ejection_speed_mean, ejection_speed_var) = mean_var(ejecta.clone().map(speed));
        let (ejection_angle_mean, ejection_angle_var) =
            mean_var(ejecta.clone().map(lift_off_angle_deg));
        let max = records.iter().map(|r| r.ejecta.len()).max().unwrap_or(0);
        let mut ejecta_histogram = vec![0u64; max + 1];
        for r in records {
            ejecta_histogram[r.ejecta.len()] += 1;
        }
        let n_rebounds = rebounds.count() as u64;
        Self {
            n_impacts: n,
            n_rebounds,
            n_ejecta: ejecta.count() as u64,
            rebound_probability: if n == 0 {
                f64::NAN
            } else {
                n_rebounds as f64 / n as f64
            },
            restitution_mean,
            restitution_var,
            rebound_angle_mean,
            rebound_angle_var,
            ejecta_mean,
            ejecta_var,
            ejecta_histogram,
            ejection_speed_mean,
            ejection_speed_var,
            ejection_angle_mean,
            ejection_angle_var,
        }
    }

    /// The interpolable moments of this cell.
    pub fn moments(&self) -> Moments {
        Moments {
            rebound_probability: self.rebound_probability,
            restitution_mean: self.restitution_mean,
            restitution_var: self.restitution_var,
            rebound_angle_mean: self.rebound_angle_mean,
            rebound_angle_var: self.rebound_angle_var,
            ejecta_mean: self.ejecta_mean,
            ejecta_var: self.ejecta_var,
            ejection_speed_mean: self.ejection_speed_mean,
            ejection_speed_var: self.ejection_speed_var,
            ejection_angle_mean: self.ejection_angle_mean,
            ejection_angle_var: self.ejection_angle_var,
        }
    }
}

impl CellStats {
    /// How far the means of these statistics (e.g. of many draws of a
    /// splash function at one condition) are from the expectations `m`, in
    /// standard errors `sqrt(var / count)` with the variances of `m`:
    /// `(name, z)` for the rebound probability, restitution, rebound angle,
    /// number of ejecta, ejection speed and ejection angle. The check that
    /// a sampler's draws have its moments.
    pub fn z_scores(&self, m: &Moments) -> [(&'static str, f64); 6] {
        let z =
            |got: f64, want: f64, var: f64, count: u64| (got - want) / (var / count as f64).sqrt();
        let p = m.rebound_probability;
        [
            (
                "rebound_probability",
                z(self.rebound_probability, p, p * (1.0 - p), self.n_impacts),
            ),
            (
                "restitution_mean",
                z(
                    self.restitution_mean,
                    m.restitution_mean,
                    m.restitution_var,
                    self.n_rebounds,
                ),
            ),
            (
                "rebound_angle_mean",
                z(
                    self.rebound_angle_mean,
                    m.rebound_angle_mean,
                    m.rebound_angle_var,
                    self.n_rebounds,
                ),
            ),
            (
                "ejecta_mean",
                z(
                    self.ejecta_mean,
                    m.ejecta_mean,
                    m.ejecta_var,
                    self.n_impacts,
                ),
            ),
            (
                "ejection_speed_mean",
                z(
                    self.ejection_speed_mean,
                    m.ejection_speed_mean,
                    m.ejection_speed_var,
                    self.n_ejecta,
                ),
            ),
            (
                "ejection_angle_mean",
                z(
                    self.ejection_angle_mean,
                    m.ejection_angle_mean,
                    m.ejection_angle_var,
                    self.n_ejecta,
                ),
            ),
        ]
    }
}

/// The moments of a splash function at one impact condition, in the units of
/// [`CellStats`] (speeds in `sqrt(g D)`, angles in degrees above horizontal).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Moments {
    /// Probability that the impactor rebounds \[-\].
    pub rebound_probability: f64,
    /// Mean restitution `|v_out| / |v_in|` of rebounds \[-\].
    pub restitution_mean: f64,
    /// Variance of the restitution \[-\].
    pub restitution_var: f64,
    /// Mean rebound angle \[deg\].
    pub rebound_angle_mean: f64,
    /// Variance of the rebound angle \[deg^2\].
    pub rebound_angle_var: f64,
    /// Mean number of ejecta per impact \[-\].
    pub ejecta_mean: f64,
    /// Variance of the number of ejecta \[-\].
    pub ejecta_var: f64,
    /// Mean ejection speed \[sqrt(g D)\].
    pub ejection_speed_mean: f64,
    /// Variance of the ejection speed \[g D\].
    pub ejection_speed_var: f64,
    /// Mean ejection angle \[deg\].
    pub ejection_angle_mean: f64,
    /// Variance of the ejection angle \[deg^2\].
    pub ejection_angle_var: f64,
}

/// Number of fields of [`Moments`] (for the field-wise arithmetic below).
pub const N_MOMENTS: usize = 11;

impl Moments {
    /// Replacement capacity of one impact: expected grains leaving the bed,
    /// `P_reb + <N_ej>` \[-\]. At steady saltation its impact average is 1
    /// (docs/model.md §3.2).
    pub fn replacement(&self) -> f64 {
        self.rebound_probability + self.ejecta_mean
    }

    /// The fields as an array, in declaration order.
    pub fn to_array(self) -> [f64; N_MOMENTS] {
        [
            self.rebound_probability,
            self.restitution_mean,
            self.restitution_var,
            self.rebound_angle_mean,
            self.rebound_angle_var,
            self.ejecta_mean,
            self.ejecta_var,
            self.ejection_speed_mean,
            self.ejection_speed_var,
            self.ejection_angle_mean,
            self.ejection_angle_var,
        ]
    }

    /// Inverse of [`Self::to_array`].
    pub fn from_array(a: [f64; N_MOMENTS]) -> Self {
        Self {
            rebound_probability: a[0],
            restitution_mean: a[1],
            restitution_var: a[2],
            rebound_angle_mean: a[3],
            rebound_angle_var: a[4],
            ejecta_mean: a[5],
            ejecta_var: a[6],
            ejection_speed_mean: a[7],
            ejection_speed_var: a[8],
            ejection_angle_mean: a[9],
            ejection_angle_var: a[10],
        }
    }

    /// `sum_i w_i m_i` over the corners with `w_i > 0` (a zero-weight corner,
    /// even one holding NaN, does not contribute: interpolation is exact at
    /// nodes).
    pub(crate) fn weighted_sum<'a>(terms: impl Iterator<Item = (f64, &'a Moments)>) -> Moments {
        let mut acc = [0.0; N_MOMENTS];
        for (w, m) in terms {
            if w > 0.0 {
                for (a, v) in acc.iter_mut().zip(m.to_array()) {
                    *a += w * v;
                }
            }
        }
        Moments::from_array(acc)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stats_of_hand_made_records() {
        let recs = vec![
            ImpactRecord {
                rebound: Some([3.0, 4.0]),
                ejecta: vec![[0.0, 2.0]],
            },
            ImpactRecord {
                rebound: Some([0.0, 5.0]),
                ejecta: vec![[1.0, 1.0], [0.0, 4.0]],
            },
            ImpactRecord {
                rebound: None,
                ejecta: vec![],
            },
            ImpactRecord {
                rebound: None,
                ejecta: vec![],
            },
        ];
        let s = CellStats::from_records(&recs, 10.0);
        assert_eq!((s.n_impacts, s.n_rebounds, s.n_ejecta), (4, 2, 3));
        assert_eq!(s.rebound_probability, 0.5);
        assert!((s.restitution_mean - 0.5).abs() < 1e-15);
        assert_eq!(s.restitution_var, 0.0);
        let a1 = 4f64.atan2(3.0).to_degrees();
        assert!((s.rebound_angle_mean - (a1 + 90.0) / 2.0).abs() < 1e-12);
        assert!((s.rebound_angle_var - (90.0 - a1).powi(2) / 2.0).abs() < 1e-9);
        assert_eq!(s.ejecta_mean, 0.75);
        // counts 1, 2, 0, 0: mean 0.75, sum sq dev = 0.0625+1.5625+0.5625*2 = 2.75
        assert!((s.ejecta_var - 2.75 / 3.0).abs() < 1e-15);
        assert_eq!(s.ejecta_histogram, vec![2, 1, 1]);
        let sp = [2.0, 2f64.sqrt(), 4.0];
        assert!((s.ejection_speed_mean - sp.iter().sum::<f64>() / 3.0).abs() < 1e-14);
        assert!((s.ejection_angle_mean - (90.0 + 45.0 + 90.0) / 3.0).abs() < 1e-12);
        assert!((s.moments().replacement() - 1.25).abs() < 1e-15);
    }

    #[test]
    fn undefined_statistics_are_nan_not_zero() {
        let s = CellStats::from_records(&[ImpactRecord::default()], 10.0);
        assert_eq!(s.rebound_probability, 0.0);
        assert!(s.restitution_mean.is_nan() && s.ejection_speed_mean.is_nan());
        assert!(s.ejecta_var.is_nan(), "one impact: no variance");
        assert_eq!(s.ejecta_histogram, vec![1]);
    }

    #[test]
    fn zero_weight_nan_corner_is_ignored() {
        let a = Moments {
            ejecta_mean: 2.0,
            ..Default::default()
        };
        let b = Moments {
            ejecta_mean: f64::NAN,
            ..Default::default()
        };
        let m = Moments::weighted_sum([(1.0, &a), (0.0, &b)].into_iter());
        assert_eq!(m.ejecta_mean, 2.0);
    }
}
