//! Axis ranges from the data.

/// Factor by which a logarithmic axis extends beyond the data at each end.
pub const LOG_PAD: f64 = 1.5;
/// Decades a logarithmic axis spans on each side of a single value.
pub const LOG_SINGLE_DECADES: f64 = 1.0;

/// Smallest and largest finite value, `None` if there is none.
pub fn finite_extent(vals: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    vals.into_iter()
        .filter(|v| v.is_finite())
        .fold(None, |acc, v| match acc {
            None => Some((v, v)),
            Some((lo, hi)) => Some((f64::min(lo, v), f64::max(hi, v))),
        })
}

/// A linear axis over the finite `vals`, padded by `pad` times its span at
/// both ends; with `from_zero` it includes 0 and, when the data are all
/// `>= 0`, starts exactly at 0. No finite value: `[0, 1]`. All values
/// equal: a unit span around them (from 0 to the value + 1 with
/// `from_zero`).
pub fn linear(vals: impl IntoIterator<Item = f64>, pad: f64, from_zero: bool) -> (f64, f64) {
    let Some((mut lo, mut hi)) = finite_extent(vals) else {
        return (0.0, 1.0);
    };
    if from_zero {
        lo = lo.min(0.0);
    }
    if hi <= lo {
        if from_zero && lo >= 0.0 {
            hi = lo + 1.0;
        } else {
            lo -= 0.5;
            hi += 0.5;
        }
    }
    let d = pad * (hi - lo);
    let lo = if from_zero && lo >= 0.0 { 0.0 } else { lo - d };
    (lo, hi + d)
}

/// A logarithmic axis over the finite values `> 0` of `vals`, a factor
/// [`LOG_PAD`] beyond them (a decade either side of a single value); `None`
/// if there is no such value.
pub fn logarithmic(vals: impl IntoIterator<Item = f64>) -> Option<(f64, f64)> {
    let (lo, hi) = finite_extent(vals.into_iter().filter(|v| *v > 0.0))?;
    Some(if hi > lo {
        (lo / LOG_PAD, hi * LOG_PAD)
    } else {
        let f = 10f64.powf(LOG_SINGLE_DECADES);
        (lo / f, lo * f)
    })
}

/// The maximal runs of consecutive `Some` items (a `None` breaks the run;
/// empty runs are dropped): the pieces of a polyline with gaps.
pub fn runs<T>(items: impl IntoIterator<Item = Option<T>>) -> Vec<Vec<T>> {
    let mut out = vec![vec![]];
    for q in items {
        match q {
            Some(p) => out.last_mut().expect("never empty").push(p),
            None => {
                if !out.last().expect("never empty").is_empty() {
                    out.push(vec![]);
                }
            }
        }
    }
    out.retain(|r| !r.is_empty());
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_split_at_gaps() {
        let r = runs([None, Some(1), Some(2), None, None, Some(3), None]);
        assert_eq!(r, vec![vec![1, 2], vec![3]]);
        assert!(runs::<i32>([None, None]).is_empty());
        assert_eq!(runs([Some(1)]), vec![vec![1]]);
    }

    #[test]
    fn linear_ranges_pad_and_start_from_zero() {
        assert_eq!(linear([1.0, 3.0], 0.0, false), (1.0, 3.0));
        let (lo, hi) = linear([1.0, 3.0, f64::NAN], 0.25, false);
        assert_eq!((lo, hi), (0.5, 3.5));
        // from zero: starts at exactly 0, pads the top only
        assert_eq!(linear([1.0, 3.0], 0.25, true), (0.0, 3.75));
        // negative data from zero: padded below too
        assert_eq!(linear([-1.0, 3.0], 0.25, true), (-2.0, 4.0));
        assert_eq!(linear([f64::NAN], 0.1, false), (0.0, 1.0));
        assert_eq!(linear([2.0, 2.0], 0.0, false), (1.5, 2.5));
        assert_eq!(linear([0.0], 0.0, true), (0.0, 1.0));
    }

    #[test]
    fn log_ranges_skip_non_positive_values() {
        assert_eq!(logarithmic([0.0, -1.0, 1.0, 4.0]), Some((1.0 / 1.5, 6.0)));
        assert_eq!(logarithmic([0.0, -1.0, f64::NAN]), None);
        let (lo, hi) = logarithmic([2.0]).unwrap();
        assert!((lo - 0.2).abs() < 1e-15 && (hi - 20.0).abs() < 1e-12);
    }
}
