//! The shipped splash table (`data/splash_table.h5`) against issue 7's floor
//! on slow impacts: the rebound probability falls towards 0 as the impact
//! speed goes to 0. On the table built with the contact placement and the
//! 1 D lift-off rise it is below 0.5 in every cell at and below 3 sqrt(gD)
//! (0.15 m/s for 250 um sand; docs/splash-validation.md), where the table
//! before it still rebounded half of the 10-deg impacts at 3 sqrt(gD).
//! Below `sqrt(2) sqrt(gD)`, the speed at which an impact's whole energy
//! lifts a grain by the 1 D of a lift-off, nothing rebounds or is ejected.
//! The same on the 3D alternative, `data/splash_table_3d_wide.h5`. (The
//! 6-layer and 32-impact tables these tests also read,
//! `data/splash_table_wide.h5`, `_wide2.h5`, `_deep.h5`, are no longer
//! shipped: data/README.md.)

use std::path::Path;

use splash::SplashTable;

/// Speed at and below which every cell's rebound probability is under 0.5
/// \[sqrt(gD)\].
const SLOW: f64 = 3.0;

/// Speed below which an impact's kinetic energy cannot lift a grain the 1 D
/// of a lift-off (`dem.impact.liftoff_rise = 1`): `sqrt(2)` \[sqrt(gD)\].
const DEAD: f64 = std::f64::consts::SQRT_2;

#[test]
fn rebound_probability_falls_towards_zero_for_slow_impacts() {
    slow_impacts_do_not_rebound("data/splash_table.h5");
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
                let cell = t.cell(i, j, k);
                let p = cell.rebound_probability;
                if v < DEAD {
                    assert!(
                        p == 0.0 && cell.ejecta_mean == 0.0,
                        "P_reb = {p}, N_ej = {} below sqrt(2) sqrt(gD): V = {v}, alpha = {}, tau* = {}",
                        cell.ejecta_mean,
                        ax.angles[j],
                        ax.shields[k]
                    );
                }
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

/// And on the 3D table of the extended grid (`configs/table_3d_wide.toml`).
#[test]
fn the_3d_wide_tables_rebound_probability_falls_towards_zero_too() {
    slow_impacts_do_not_rebound("data/splash_table_3d_wide.h5");
}
