//! The shipped splash table (`data/splash_table.h5`) against issue 7's floor
//! on slow impacts: the rebound probability falls towards 0 as the impact
//! speed goes to 0. On the table built with the contact placement and the
//! 1 D lift-off rise it is below 0.5 in every cell at and below 3 sqrt(gD)
//! (0.15 m/s for 250 um sand; docs/splash-validation.md), where the table
//! before it still rebounded half of the 10-deg impacts at 3 sqrt(gD).

use std::path::Path;

use splash::SplashTable;

/// Speed at and below which every cell's rebound probability is under 0.5
/// \[sqrt(gD)\].
const SLOW: f64 = 3.0;

#[test]
fn rebound_probability_falls_towards_zero_for_slow_impacts() {
    slow_impacts_do_not_rebound("data/splash_table.h5");
}

/// The same on the wide table (`configs/table_wide.toml`, 32 impacts per
/// cell down to 0.75 sqrt(gD)).
#[test]
fn the_wide_tables_rebound_probability_falls_towards_zero_too() {
    slow_impacts_do_not_rebound("data/splash_table_wide.h5");
}

/// And on the wide table's extension (`configs/table_wide2.toml`: a 2 deg
/// angle node and a 160 sqrt(gD) speed node).
#[test]
fn the_extended_wide_tables_rebound_probability_falls_towards_zero_too() {
    slow_impacts_do_not_rebound("data/splash_table_wide2.h5");
}

fn slow_impacts_do_not_rebound(table: &str) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(table);
    let t = SplashTable::read_hdf5(&path).expect("the shipped table reads");
    let ax = t.axes().clone();
    let mut slow_cells = 0;
    for (i, &v) in ax.speeds.iter().enumerate() {
        for j in 0..ax.angles.len() {
            for k in 0..ax.shields.len() {
                let p = t.cell(i, j, k).rebound_probability;
                if v <= SLOW {
                    slow_cells += 1;
                    assert!(p < 0.5, "P_reb = {p} at V = {v}, alpha = {}", ax.angles[j]);
                }
            }
        }
    }
    assert!(
        slow_cells > 0,
        "the table has no node at or below {SLOW} sqrt(gD)"
    );
    // and it grows from there: the mean over the fastest speed's cells is
    // above the mean over the slowest speed's
    let mean_at = |i: usize| {
        let mut s = 0.0;
        for j in 0..ax.angles.len() {
            for k in 0..ax.shields.len() {
                s += t.cell(i, j, k).rebound_probability;
            }
        }
        s / (ax.angles.len() * ax.shields.len()) as f64
    };
    assert!(mean_at(ax.speeds.len() - 1) > mean_at(0) + 0.3);
}

/// And on the deep-bed table (`configs/table_deep.toml`: the wide2 grid on
/// a 12-layer bed).
#[test]
fn the_deep_tables_rebound_probability_falls_towards_zero_too() {
    slow_impacts_do_not_rebound("data/splash_table_deep.h5");
}

/// And on the 3D table of the extended grid (`configs/table_3d_wide.toml`).
#[test]
fn the_3d_wide_tables_rebound_probability_falls_towards_zero_too() {
    slow_impacts_do_not_rebound("data/splash_table_3d_wide.h5");
}
