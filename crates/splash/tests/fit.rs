//! The fitted splash law (`splash::fit`): recovery of known laws from cells
//! drawn by an independent sampler, the fit of the shipped table (and the
//! fit stored in it), draws
//! against moments, the HDF5 round trip and bad input.

mod common;

use std::path::Path;

use aeolian_core::rng;
use rand::RngExt;
use rand_distr::{Distribution, Gamma, LogNormal, Normal, Poisson};
use splash::fit::forms::Condition;
use splash::{
    Axes, CellStats, ImpactRecord, Quantity, SplashFit, SplashFunction, SplashTable, fit_table,
};

/// The laws the synthetic cells are drawn from, written out here by hand
/// (not through `splash::fit::forms`), with their true parameters.
struct Truth;

impl Truth {
    const P: [f64; 3] = [0.9, 2.5, 1.2]; // P_inf, u_r, u_c (in the rebound speed e V)
    const E: [f64; 2] = [0.85, 0.45]; // a, b (e > 4 sd above 0 at every angle)
    const E_SD: f64 = 0.1;
    const TH: [f64; 2] = [0.3, 0.1]; // c, d
    const TH_SD: f64 = 12.0;
    const N: [f64; 6] = [0.015, 5.0, 0.5, 10.0, 1.3, 0.6]; // a, V_0, c, k, q, w
    const N_THETA: f64 = 0.1; // negative binomial: var = N + theta N^2
    const V: [f64; 3] = [3.0, 0.2, -0.3]; // v_0, p, c: v_ej = v_0 V^p (1 + c sin alpha)
    const V_CV2: f64 = 0.25;
    const A: [f64; 2] = [60.0, 0.3]; // d, r: theta_ej = 90 - d V^-r cos(alpha)
    const A_SD: f64 = 20.0;

    fn p(v: f64, s: f64) -> f64 {
        let [pi, ur, uc] = Self::P;
        let u = Self::e(s) * v;
        if u > uc {
            pi * (1.0 - (-(u - uc) / ur).exp())
        } else {
            0.0
        }
    }
    fn e(s: f64) -> f64 {
        Self::E[0] - Self::E[1] * s
    }
    fn theta(s: f64) -> f64 {
        ((Self::TH[0] - Self::TH[1] * s) / Self::e(s))
            .asin()
            .to_degrees()
    }
    fn n(v: f64, s: f64, t: f64) -> f64 {
        let [a, v0, c, k, q, w] = Self::N;
        a * (v - v0 * (1.0 + w * s)).max(0.0).powf(q) * (1.0 + c * s) * (1.0 + k * t)
    }
    fn v_ej(v: f64, s: f64) -> f64 {
        Self::V[0] * v.powf(Self::V[1]) * (1.0 + Self::V[2] * s)
    }

    /// One impact at `(v, alpha, tau*)`.
    fn impact(v: f64, alpha: f64, t: f64, r: &mut impl rand::Rng) -> ImpactRecord {
        let s = alpha.to_radians().sin();
        let at = |speed: f64, deg: f64| {
            let a = deg.to_radians();
            [speed * a.cos(), speed * a.sin()]
        };
        let rebound = (r.random::<f64>() < Self::p(v, s)).then(|| {
            let e = Normal::new(Self::e(s), Self::E_SD).unwrap().sample(r);
            let th = Normal::new(Self::theta(s), Self::TH_SD).unwrap().sample(r);
            at(e * v, th)
        });
        let mean = Self::n(v, s, t);
        let k = if mean > 0.0 {
            // Gamma-Poisson: a Gamma mean of shape 1 / theta
            let lambda = Gamma::new(1.0 / Self::N_THETA, Self::N_THETA * mean)
                .unwrap()
                .sample(r);
            Poisson::new(lambda).unwrap().sample(r) as usize
        } else {
            0
        };
        let m = Self::v_ej(v, s);
        let s2 = (1.0 + Self::V_CV2).ln();
        let ln = LogNormal::new(m.ln() - 0.5 * s2, s2.sqrt()).unwrap();
        let theta_ej = 90.0 - Self::A[0] * v.powf(-Self::A[1]) * alpha.to_radians().cos();
        let ejecta = (0..k)
            .map(|_| {
                let sp = ln.sample(r);
                at(sp, Normal::new(theta_ej, Self::A_SD).unwrap().sample(r))
            })
            .collect();
        ImpactRecord { rebound, ejecta }
    }
}

fn synthetic_cells(axes: &Axes, per_cell: usize, seed: u64) -> SplashTable {
    let records: Vec<Vec<ImpactRecord>> = (0..axes.len())
        .map(|c| {
            let (v, a, t) = axes.node(c);
            (0..per_cell)
                .map(|k| Truth::impact(v, a, t, &mut rng::stream(seed, &[c as u64, k as u64])))
                .collect()
        })
        .collect();
    SplashTable::from_records(
        axes.clone(),
        &records,
        common::provenance("2026-01-01T00:00:00Z"),
    )
    .unwrap()
}

fn wide_axes() -> Axes {
    Axes::new(
        vec![2.0, 4.0, 7.0, 12.0, 20.0, 35.0, 60.0],
        vec![8.0, 15.0, 30.0, 50.0, 70.0],
        vec![0.0, 0.02, 0.04],
    )
}

/// Every free parameter within 4 standard errors of its true value, and
/// `chi^2 / dof` within [0.6, 1.5] for every law (about 3 standard
/// deviations of `chi^2 / dof` at the ~30-100 degrees of freedom here).
#[test]
fn fit_recovers_known_laws_from_independent_synthetic_cells() {
    let table = synthetic_cells(&wide_axes(), 200, 7);
    let fit = fit_table(&table).unwrap();
    let truth: [(Quantity, Vec<f64>); 11] = [
        (Quantity::ReboundProbability, Truth::P.to_vec()),
        (Quantity::RestitutionMean, Truth::E.to_vec()),
        // Taylor's law c m^k with k = 0: the constant variance
        (Quantity::RestitutionVar, vec![Truth::E_SD.powi(2), 0.0]),
        (Quantity::ReboundAngleMean, Truth::TH.to_vec()),
        (Quantity::ReboundAngleVar, vec![Truth::TH_SD.powi(2), 0.0]),
        (Quantity::EjectaMean, Truth::N.to_vec()),
        (Quantity::EjectaVar, vec![Truth::N_THETA]),
        (Quantity::EjectionSpeedMean, Truth::V.to_vec()),
        (Quantity::EjectionSpeedVar, vec![Truth::V_CV2]),
        (Quantity::EjectionAngleMean, Truth::A.to_vec()),
        (Quantity::EjectionAngleVar, vec![Truth::A_SD.powi(2), 0.0]),
    ];
    for (q, want) in truth {
        let law = fit.law(q);
        let err = law.errors();
        for (i, w) in want.iter().enumerate() {
            assert!(law.free[i], "{} parameter {i} fixed", q.name());
            let pull = (law.params[i] - w) / err[i];
            assert!(
                pull.abs() < 4.0,
                "{} {}: fitted {} +- {}, true {w} (pull {pull:.2})",
                q.name(),
                law.form.parameter_names()[i],
                law.params[i],
                err[i]
            );
        }
        assert!(
            (0.6..1.5).contains(&law.chi2_per_dof),
            "{}: chi2/dof {} over {} dof",
            q.name(),
            law.chi2_per_dof,
            law.dof
        );
    }
}

/// A grid with one Shields number and one angle cannot determine the
/// Shields and angle factors: they are fixed at 0 (not fitted), and said so.
#[test]
fn parameters_the_grid_cannot_determine_are_fixed() {
    let axes = Axes::new(
        vec![2.0, 4.0, 7.0, 12.0, 20.0, 35.0, 60.0],
        vec![15.0],
        vec![0.0],
    );
    let fit = fit_table(&synthetic_cells(&axes, 200, 3)).unwrap();
    let n = fit.law(Quantity::EjectaMean);
    assert_eq!(n.free, vec![true, true, false, false, true, false]);
    assert_eq!((n.params[2], n.params[3]), (0.0, 0.0));
    assert_eq!(n.errors()[3], 0.0);
    assert!(!fit.law(Quantity::RestitutionMean).free[1]);
}

/// Draws from the fitted law reproduce its moments (40 000 draws, within 5
/// standard errors; variances within 10 %).
#[test]
fn draws_match_the_fitted_moments() {
    let fit = fit_table(&synthetic_cells(&wide_axes(), 60, 5)).unwrap();
    let (v, a, t) = (30.0, 12.0, 0.02);
    let m = fit.moments(v, a, t);
    let mut r = rng::stream(9, &[1]);
    let n = 40_000;
    let recs: Vec<_> = (0..n).map(|_| fit.draw(v, a, t, &mut r)).collect();
    let st = CellStats::from_records(&recs, v);
    for (name, z) in st.z_scores(&m) {
        assert!(
            z.abs() < 5.0,
            "{name}: {z} standard errors from the moments"
        );
    }
    for (name, got, want) in [
        ("e var", st.restitution_var, m.restitution_var),
        ("theta var", st.rebound_angle_var, m.rebound_angle_var),
        ("N var", st.ejecta_var, m.ejecta_var),
        ("v_ej var", st.ejection_speed_var, m.ejection_speed_var),
        ("theta_ej var", st.ejection_angle_var, m.ejection_angle_var),
    ] {
        assert!((got / want - 1.0).abs() < 0.1, "{name}: {got} vs {want}");
    }
    // the same stream gives the same draws
    let mut r2 = rng::stream(9, &[1]);
    assert_eq!(fit.draw(v, a, t, &mut r2), recs[0]);
}

fn shipped_path() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/splash_table.h5")
}

/// Upper bounds on `chi^2 / dof` of the fit of the shipped table, per law:
/// what the fit gives there (148-176 degrees of freedom) with a margin of
/// about 30 %, so that a change of the forms or of the error model that
/// makes a law describe the cells worse fails. All laws but five are below
/// 3 (1.5-2.4); the stated exceptions, with the 64 impacts per cell
/// resolving what 32 did not: the rebound probability (3.66), the
/// restitution's and the rebound angle's variances (3.27 each), the count's
/// variance (6.83) and the ejection speed's variance (8.40), as on the
/// 32-impact tables before it (docs/splash-validation.md, "`chi^2/dof` on
/// the tables": the count's over-dispersion at grazing impacts, the
/// ejection speed's coefficient of variation growing with `V`).
const SHIPPED_CHI2_PER_DOF_BOUNDS: [(Quantity, f64); 11] = [
    (Quantity::ReboundProbability, 4.8),
    (Quantity::RestitutionMean, 3.0),
    (Quantity::RestitutionVar, 4.3),
    (Quantity::ReboundAngleMean, 3.0),
    (Quantity::ReboundAngleVar, 4.3),
    (Quantity::EjectaMean, 3.0),
    (Quantity::EjectaVar, 8.9),
    (Quantity::EjectionSpeedMean, 3.0),
    (Quantity::EjectionSpeedVar, 10.9),
    (Quantity::EjectionAngleMean, 3.0),
    (Quantity::EjectionAngleVar, 3.0),
];

/// The shipped table's cells (`data/splash_table.h5`, the default: 9 speeds
/// x 7 angles x 4 Shields numbers, 64 impacts per cell on a 12-layer bed)
/// are reproduced by the fitted law: `chi^2 / dof` finite and below its
/// bound ([`SHIPPED_CHI2_PER_DOF_BOUNDS`]) for every quantity, every
/// parameter determined by the grid, and the laws are physical: the rebound
/// probability rises with `V` to below 1 and falls with the impact angle,
/// the restitution falls with the impact angle and its spread too, the
/// rebound angle's spread grows with it, the number of ejecta rises with
/// `V`, a normal impact ejects vertically on average and an oblique one
/// downwind (less so at higher speed), and the ejecta of steep impacts are
/// slower. No parameter value is hard-coded. (These were asserted on the
/// 32-impact tables `data/splash_table_wide2.h5` and `_deep.h5`, no longer
/// shipped: data/README.md.)
#[test]
fn fit_of_the_shipped_table_reproduces_its_cells() {
    let table = SplashTable::read_hdf5(&shipped_path()).unwrap();
    let fit = fit_table(&table).unwrap();
    for (q, bound) in SHIPPED_CHI2_PER_DOF_BOUNDS {
        let law = fit.law(q);
        println!(
            "{:22} chi2/dof {:.2} ({} dof, {} cells, {} skipped) bound {bound} {:?} +- {:?}",
            q.name(),
            law.chi2_per_dof,
            law.dof,
            law.cells_used,
            law.cells_skipped,
            law.params,
            law.errors()
        );
        assert!(
            law.chi2_per_dof.is_finite() && law.chi2_per_dof < bound,
            "{}: chi2/dof {} above its bound {bound}",
            q.name(),
            law.chi2_per_dof
        );
        assert!(
            law.free.iter().all(|&f| f),
            "{}: a parameter fixed",
            q.name()
        );
    }
    let ax = table.axes();
    let (vmin, vmax) = (ax.speeds[0], *ax.speeds.last().unwrap());
    let (amin, amax) = (ax.angles[0], *ax.angles.last().unwrap());
    let at = |speed, angle_deg| Condition {
        speed,
        angle_deg,
        shields: ax.shields[0],
    };
    let p = |v| fit.value(Quantity::ReboundProbability, &at(v, amin));
    let steps: Vec<f64> = (0..=20)
        .map(|k| vmin + (vmax - vmin) * k as f64 / 20.0)
        .collect();
    assert!(
        steps.windows(2).all(|w| p(w[1]) >= p(w[0])),
        "P_reb not rising with V"
    );
    assert!(
        p(vmax) > p(vmin) && p(vmax) < 1.0,
        "P_reb {} .. {}",
        p(vmin),
        p(vmax)
    );
    let p = |a| fit.value(Quantity::ReboundProbability, &at(10.0, a));
    assert!(
        p(6.0) > p(90.0),
        "P_reb {} at 6 deg, {} at 90",
        p(6.0),
        p(90.0)
    );
    let e = |a| fit.value(Quantity::RestitutionMean, &at(20.0, a));
    assert!(
        e(amax) < e(amin),
        "e({amax}) = {} >= e({amin}) = {}",
        e(amax),
        e(amin)
    );
    let n = |v| fit.value(Quantity::EjectaMean, &at(v, amin));
    assert!(
        n(vmax) > n(vmin) && n(vmax) > 0.0,
        "N_ej {} .. {}",
        n(vmin),
        n(vmax)
    );
    let th = |v, a| fit.value(Quantity::EjectionAngleMean, &at(v, a));
    assert!((th(40.0, 90.0) - 90.0).abs() < 1e-9);
    assert!(th(10.0, 6.0) < th(80.0, 6.0) && th(80.0, 6.0) < 90.0);
    let v = |q, a| fit.value(q, &at(40.0, a));
    assert!(v(Quantity::RestitutionVar, 90.0) < v(Quantity::RestitutionVar, 6.0));
    assert!(v(Quantity::ReboundAngleVar, 90.0) > v(Quantity::ReboundAngleVar, 6.0));
    assert!(v(Quantity::EjectionSpeedMean, 90.0) < v(Quantity::EjectionSpeedMean, 6.0));
}

/// The fit stored in the shipped table (its `/fit` group, written by
/// `aeolian table fit --in-place`) is the fit of its cells by the current
/// forms: the same forms, parameters and `chi^2 / dof` (to 1e-9 relative).
/// If a change of the forms or of the fit makes this fail, refit the
/// shipped table (`aeolian table fit --table data/splash_table.h5
/// --in-place`).
#[test]
fn the_shipped_tables_stored_fit_is_its_fit() {
    let path = shipped_path();
    let stored = SplashFit::read_hdf5(&path)
        .unwrap()
        .expect("a /fit group in data/splash_table.h5 (aeolian table fit --in-place)");
    let fit = fit_table(&SplashTable::read_hdf5(&path).unwrap()).unwrap();
    let close = |a: f64, b: f64| (a - b).abs() <= 1e-9 * a.abs().max(b.abs()).max(1e-300);
    for (s, f) in stored.laws().iter().zip(fit.laws()) {
        let q = f.quantity.name();
        assert_eq!((s.quantity, s.form), (f.quantity, f.form), "{q}");
        assert_eq!(s.free, f.free, "{q}");
        assert!(
            s.params.iter().zip(&f.params).all(|(&a, &b)| close(a, b)),
            "{q}: stored {:?}, fitted {:?}: refit with `aeolian table fit --in-place`",
            s.params,
            f.params
        );
        assert!(close(s.chi2_per_dof, f.chi2_per_dof), "{q}");
    }
    assert_eq!(stored.laws().len(), fit.laws().len());
}

/// The fit written with the table reads back equal; the table part is
/// unchanged; a table without a fit reads as "no fit" and `load` says how
/// to make one.
#[test]
fn fit_round_trips_through_the_table_file() {
    let dir = tempfile::tempdir().unwrap();
    let table = synthetic_cells(&wide_axes(), 20, 2);
    let fit = fit_table(&table).unwrap();
    let with = dir.path().join("with.h5");
    let without = dir.path().join("without.h5");
    table.write_hdf5_with_fit(&with, Some(&fit)).unwrap();
    table.write_hdf5(&without).unwrap();
    assert_eq!(SplashFit::read_hdf5(&with).unwrap(), Some(fit.clone()));
    assert_eq!(SplashTable::read_hdf5(&with).unwrap(), table);
    assert_eq!(SplashFit::read_hdf5(&without).unwrap(), None);
    let e = SplashFit::load(&without).unwrap_err().to_string();
    assert!(
        e.contains("run `aeolian table fit") && e.contains("without.h5"),
        "{e}"
    );
    // the same fit gives the same bytes
    let again = dir.path().join("again.h5");
    table
        .write_hdf5_with_fit(&again, Some(&fit_table(&table).unwrap()))
        .unwrap();
    assert_eq!(
        std::fs::read(&with).unwrap(),
        std::fs::read(&again).unwrap()
    );
    // and a table without a fit is the file of write_hdf5
    let none = dir.path().join("none.h5");
    table.write_hdf5_with_fit(&none, None).unwrap();
    assert_eq!(
        std::fs::read(&none).unwrap(),
        std::fs::read(&without).unwrap()
    );
}

/// A fit stored with the first forms (Anderson & Haff in the impact speed,
/// the linear ejecta onset, the quasi-Poisson count, a constant ejection
/// angle) still reads back and draws: their names stay loadable.
#[test]
fn a_fit_with_the_first_forms_still_loads_and_draws() {
    use splash::fit::forms::Form;
    let dir = tempfile::tempdir().unwrap();
    let table = synthetic_cells(&wide_axes(), 20, 2);
    let mut laws = fit_table(&table).unwrap().laws().to_vec();
    let old = |law: &mut splash::fit::Law, form: Form, params: Vec<f64>| {
        let n = params.len();
        law.form = form;
        law.params = params;
        law.free = vec![true; n];
        law.covariance = nalgebra::DMatrix::zeros(n, n);
    };
    old(&mut laws[0], Form::AndersonHaffOnset, vec![0.9, 4.0, 1.5]);
    old(
        &mut laws[5],
        Form::LinearOnsetEjecta,
        vec![0.04, 5.0, 0.5, 10.0],
    );
    old(&mut laws[6], Form::ProportionalToMean, vec![2.0]);
    old(&mut laws[9], Form::Constant, vec![70.0]);
    let fit = SplashFit::new(laws).unwrap();
    let path = dir.path().join("old.h5");
    table.write_hdf5_with_fit(&path, Some(&fit)).unwrap();
    let back = SplashFit::read_hdf5(&path).unwrap().unwrap();
    assert_eq!(back, fit);
    // N = 0.04 (30 - 5) (1 + 0.5 sin 12) (1 + 10 0.02), variance 2 N
    let m = back.moments(30.0, 12.0, 0.02);
    let n = 0.04 * 25.0 * (1.0 + 0.5 * 12f64.to_radians().sin()) * 1.2;
    assert!((m.ejecta_mean - n).abs() < 1e-12, "{}", m.ejecta_mean);
    assert!((m.ejecta_var - 2.0 * n).abs() < 1e-12, "{}", m.ejecta_var);
    assert!((m.rebound_probability - 0.9 * (1.0 - (-28.5f64 / 4.0).exp())).abs() < 1e-12);
    let mut r = rng::stream(3, &[]);
    let _ = back.draw(30.0, 12.0, 0.02, &mut r);
}

/// A NaN parameter or an unknown form in the file is refused, naming the
/// file, the law and the parameter.
#[test]
fn a_corrupt_fit_group_is_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let table = synthetic_cells(&wide_axes(), 20, 2);
    let path = dir.path().join("t.h5");
    table
        .write_hdf5_with_fit(&path, Some(&fit_table(&table).unwrap()))
        .unwrap();
    {
        let f = hdf5::File::open_rw(&path).unwrap();
        let ds = f.dataset("fit/restitution_mean/value").unwrap();
        ds.write_raw(&[f64::NAN, 0.5]).unwrap();
    }
    let e = SplashFit::read_hdf5(&path).unwrap_err().to_string();
    assert!(
        e.contains("t.h5")
            && e.contains("fit/restitution_mean")
            && e.contains("NaN")
            && e.contains("parameter a"),
        "{e}"
    );
    {
        let f = hdf5::File::open_rw(&path).unwrap();
        f.dataset("fit/restitution_mean/value")
            .unwrap()
            .write_raw(&[0.8, 0.5])
            .unwrap();
        let g = f.group("fit/ejecta_mean").unwrap();
        g.delete_attr("form").unwrap();
        aeolian_core::output::write_str_attr(&g, "form", "spline").unwrap();
    }
    let e = SplashFit::read_hdf5(&path).unwrap_err().to_string();
    assert!(
        e.contains("fit/ejecta_mean") && e.contains("unknown form \"spline\""),
        "{e}"
    );
}
