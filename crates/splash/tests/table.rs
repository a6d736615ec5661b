//! Interpolation, clamping and sampling of the splash table.

mod common;

use aeolian_core::rng;
use common::*;
use splash::{
    Axes, CellStats, ImpactRecord, SplashFunction, SplashTable, velocity_from_speed_angle,
};

fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

#[test]
fn interpolation_is_exact_at_nodes() {
    let axes = small_axes();
    let t = synthetic_table(&axes, 50);
    for c in 0..axes.len() {
        let (v, a, s) = axes.node(c);
        let m = t.moments(v, a, s).to_array();
        let want = t.cells()[c].moments().to_array();
        for (x, y) in m.iter().zip(&want) {
            assert!(same(*x, *y), "cell {c}: {x} vs {y}");
        }
    }
    assert_eq!(t.clamp_counts().clamped, 0);
}

/// A table whose mean restitution is a multilinear function of the node,
/// `e = e0 + cV V + ca alpha + ct tau + cx V alpha tau`: multilinear
/// interpolation must reproduce it everywhere inside the grid.
#[test]
fn interpolation_is_linear_between_nodes() {
    let axes = Axes::new(
        vec![10.0, 15.0, 40.0, 41.0],
        vec![5.0, 12.0, 30.0],
        vec![0.0, 0.02, 0.05],
    );
    let e = |v: f64, a: f64, t: f64| 0.2 + 0.003 * v + 0.001 * a + 0.4 * t + 1e-5 * v * a * t;
    let records: Vec<Vec<ImpactRecord>> = (0..axes.len())
        .map(|c| {
            let (v, a, t) = axes.node(c);
            vec![
                ImpactRecord {
                    rebound: Some(velocity_from_speed_angle(e(v, a, t) * v, 30.0)),
                    ejecta: vec![]
                };
                2
            ]
        })
        .collect();
    let table = SplashTable::from_records(axes, &records, provenance("x")).unwrap();
    let mut r = rng::stream(5, &[]);
    use rand::RngExt;
    for _ in 0..200 {
        let (v, a, t) = (
            r.random_range(10.0..41.0),
            r.random_range(5.0..30.0),
            r.random_range(0.0..0.05),
        );
        let got = table.moments(v, a, t).restitution_mean;
        assert!(
            (got - e(v, a, t)).abs() < 1e-12,
            "({v}, {a}, {t}): {got} vs {}",
            e(v, a, t)
        );
    }
    // Half-way along an edge: the average of the two nodes.
    let m0 = table.moments(15.0, 12.0, 0.02).restitution_mean;
    let m1 = table.moments(40.0, 12.0, 0.02).restitution_mean;
    let mid = table.moments(27.5, 12.0, 0.02).restitution_mean;
    assert!((mid - 0.5 * (m0 + m1)).abs() < 1e-14);
}

#[test]
fn outside_the_grid_is_clamped_and_counted() {
    let axes = small_axes();
    let t = synthetic_table(&axes, 20);
    let inside = t.moments(40.0, 10.0, 0.03);
    assert_eq!(t.clamp_counts().clamped, 0);
    let outside = t.moments(90.0, 3.0, 0.2);
    assert_eq!(
        inside, outside,
        "clamped onto the corner node, not extrapolated"
    );
    let mut r = rng::stream(1, &[]);
    t.draw(5.0, 10.0, 0.01, &mut r);
    let c = t.clamp_counts();
    assert_eq!((c.queries, c.clamped), (3, 2));
    assert_eq!((c.speed, c.angle, c.shields), ([1, 1], [1, 0], [0, 1]));
    t.reset_clamp_counts();
    assert_eq!(t.clamp_counts().queries, 0);
}

/// A table whose lowest speed row (every angle and Shields number) saw no
/// lift-off, or saw one, for the dead-row rule.
fn table_with_lowest_row(one_lift_off: bool) -> SplashTable {
    let axes = Axes::new(vec![0.75, 10.0], vec![10.0, 40.0], vec![0.0, 0.05]);
    let records: Vec<Vec<ImpactRecord>> = (0..axes.len())
        .map(|c| {
            let (v, _, _) = axes.node(c);
            let rebound = (v > 1.0 || (one_lift_off && c == 3))
                .then(|| velocity_from_speed_angle(0.5 * v, 30.0));
            vec![
                ImpactRecord {
                    rebound,
                    ejecta: vec![]
                };
                3
            ]
        })
        .collect();
    SplashTable::from_records(axes, &records, provenance("x")).unwrap()
}

/// Below a dead lowest speed row the answer is that row's (nothing lifts
/// off), exactly: the speed is not counted as clamped; the other axes still
/// are. One lift-off anywhere in the row makes it a clamp again.
#[test]
fn below_a_dead_lowest_row_is_exact_not_clamped() {
    let dead = table_with_lowest_row(false);
    assert!(dead.lowest_speed_row_is_dead());
    assert_eq!(dead.moments(0.3, 20.0, 0.02).rebound_probability, 0.0);
    assert_eq!(dead.clamp_counts().clamped, 0);
    dead.moments(0.3, 60.0, 0.02);
    let c = dead.clamp_counts();
    assert_eq!(
        (c.queries, c.clamped, c.speed, c.angle),
        (2, 1, [0, 0], [0, 1])
    );

    let alive = table_with_lowest_row(true);
    assert!(!alive.lowest_speed_row_is_dead());
    alive.moments(0.3, 20.0, 0.02);
    let c = alive.clamp_counts();
    assert_eq!((c.clamped, c.speed), (1, [1, 0]));
}

/// `z`-score bound used by the sampler tests: with ~10 independent checks a
/// true 5-sigma excursion has probability ~6e-6.
const Z: f64 = 5.0;

fn within(name: &str, got: f64, want: f64, var: f64, n: usize) {
    let se = (var / n as f64).sqrt();
    assert!(
        (got - want).abs() <= Z * se,
        "{name}: {got} vs {want}, {Z} se = {}",
        Z * se
    );
}

/// At a node the sampler is a bootstrap of the cell's impacts: the draws'
/// statistics must match the stored ones within the sampling error of the
/// number of draws.
#[test]
fn sampler_reproduces_stored_moments_at_a_node() {
    let axes = small_axes();
    let t = synthetic_table(&axes, 400);
    let cell = axes.index(1, 0, 2);
    let (v, a, s) = axes.node(cell);
    let mut r = rng::stream(9, &[]);
    let n = 40_000;
    let draws: Vec<ImpactRecord> = (0..n).map(|_| t.draw(v, a, s, &mut r)).collect();
    let st = CellStats::from_records(&draws, v);
    let c = &t.cells()[cell];
    let p = c.rebound_probability;
    within("P_reb", st.rebound_probability, p, p * (1.0 - p), n);
    within("N_ej", st.ejecta_mean, c.ejecta_mean, c.ejecta_var, n);
    within(
        "e",
        st.restitution_mean,
        c.restitution_mean,
        c.restitution_var,
        st.n_rebounds as usize,
    );
    within(
        "theta_r",
        st.rebound_angle_mean,
        c.rebound_angle_mean,
        c.rebound_angle_var,
        st.n_rebounds as usize,
    );
    // Ejecta of one impact are correlated (drawn together): use the number of
    // impacts with ejecta as a conservative effective sample size.
    let eff = draws.iter().filter(|d| !d.ejecta.is_empty()).count();
    within(
        "v_ej",
        st.ejection_speed_mean,
        c.ejection_speed_mean,
        c.ejection_speed_var,
        eff,
    );
    within(
        "theta_e",
        st.ejection_angle_mean,
        c.ejection_angle_mean,
        c.ejection_angle_var,
        eff,
    );
    assert!((st.ejecta_var / c.ejecta_var - 1.0).abs() < 0.1);
}

/// Between nodes the expectation of every per-impact quantity under `draw`
/// is the multilinear interpolation of the cell means (`moments`).
#[test]
fn sampler_reproduces_interpolated_moments_between_nodes() {
    let axes = small_axes();
    let t = synthetic_table(&axes, 400);
    let (v, a, s) = (27.0, 14.0, 0.017);
    let m = t.moments(v, a, s);
    let mut r = rng::stream(10, &[]);
    let n = 40_000;
    let draws: Vec<ImpactRecord> = (0..n).map(|_| t.draw(v, a, s, &mut r)).collect();
    let p = draws.iter().filter(|d| d.rebound.is_some()).count() as f64 / n as f64;
    let ne = draws.iter().map(|d| d.ejecta.len() as f64).sum::<f64>() / n as f64;
    within(
        "P_reb",
        p,
        m.rebound_probability,
        m.rebound_probability * (1.0 - m.rebound_probability),
        n,
    );
    // Variance of the mixture >= interpolated within-cell variance; bound it by
    // the largest corner variance plus the spread of corner means.
    let var_bound = t
        .cells()
        .iter()
        .map(|c| c.ejecta_var + c.ejecta_mean * c.ejecta_mean)
        .fold(0.0, f64::max);
    within("N_ej", ne, m.ejecta_mean, var_bound, n);
    // Every drawn velocity is one of the stored samples (no invented values).
    let stored: std::collections::HashSet<u64> = t
        .samples()
        .ejecta
        .iter()
        .map(|e| e[0].to_bits() ^ e[1].to_bits().rotate_left(1))
        .collect();
    assert!(
        draws
            .iter()
            .flat_map(|d| d.ejecta.iter())
            .all(|e| stored.contains(&(e[0].to_bits() ^ e[1].to_bits().rotate_left(1))))
    );
}

#[test]
fn bad_records_are_rejected() {
    let axes = Axes::new(vec![10.0], vec![10.0], vec![0.0, 0.01]);
    let ok = vec![ImpactRecord::default()];
    assert!(
        SplashTable::from_records(axes.clone(), std::slice::from_ref(&ok), provenance("x"))
            .is_err(),
        "too few cells"
    );
    assert!(
        SplashTable::from_records(axes.clone(), &[ok.clone(), vec![]], provenance("x")).is_err(),
        "empty cell"
    );
    let nan = vec![ImpactRecord {
        rebound: None,
        ejecta: vec![[f64::NAN, 1.0]],
    }];
    let e =
        SplashTable::from_records(axes.clone(), &[ok.clone(), nan], provenance("x")).unwrap_err();
    assert!(e.to_string().contains("non-finite"), "{e}");
    let bad_axes = Axes::new(vec![10.0, 5.0], vec![10.0], vec![0.0]);
    assert!(SplashTable::from_records(bad_axes, &[ok.clone(), ok], provenance("x")).is_err());
}

#[test]
fn the_first_impacts_of_a_bigger_table_are_the_smaller_table() {
    // realization r of a cell comes from its own stream (cell, r), in the DEM
    // build as in this synthetic one: the first k of 2k impacts per cell are
    // the table of k impacts per cell, statistics included
    let axes = small_axes();
    let big = synthetic_table(&axes, 6);
    let small = synthetic_table(&axes, 3);
    let thinned = big.first_impacts(3).unwrap();
    assert_eq!(thinned, small);
    assert_eq!(thinned.n_impacts(), 3 * axes.len());
    // keeping more than there are keeps them all; none is refused
    assert_eq!(big.first_impacts(100).unwrap(), big);
    let e = big.first_impacts(0).unwrap_err().to_string();
    assert!(e.contains("at least 1"), "{e}");
}
