//! `steady.splash = "fit"`: the steady state on the splash law fitted to the
//! shipped table (`splash::SplashFit`), loaded from the table file.

use std::path::Path;

use aeolian_core::Physics;
use splash::{SplashFunction, SplashTable, fit_table};
use steady::{Outcome, Problem, SplashSource, SteadyConfig, load_splash};
use trajectory::TrajectoryConfig;

fn shipped() -> SplashTable {
    SplashTable::read_hdf5(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/splash_table.h5"),
    )
    .unwrap()
}

/// The fitted law of the shipped table, written into a copy of the table and
/// loaded by `load_splash`, gives a converged steady state with transport at
/// u* = 0.4 m/s.
#[test]
fn fitted_law_gives_a_converged_steady_state() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fitted.h5");
    let table = shipped();
    table
        .write_hdf5_with_fit(&path, Some(&fit_table(&table).unwrap()))
        .unwrap();
    let cfg = SteadyConfig {
        splash: SplashSource::Fit,
        table: path.display().to_string(),
        samples: 400,
        ..SteadyConfig::default()
    };
    let (physics, tcfg) = (Physics::default(), TrajectoryConfig::default());
    let splash = load_splash(&cfg, &physics).unwrap();
    let p = Problem {
        physics: &physics,
        trajectory: &tcfg,
        steady: &cfg,
        splash: splash.as_ref(),
        seed: 1,
    };
    let st = p.steady_state(0.4).unwrap();
    assert_eq!(st.outcome, Outcome::Converged, "{:?}", st.outcome);
    assert!(st.transport_rate > 0.0);
    assert!(st.replacement_residual.abs() < cfg.replacement_tolerance);
    assert_eq!(st.splash_clamped, 0, "an analytic law has no grid");
    println!(
        "fit at u* = 0.4: Q = {:.4e} kg/m/s, V = {:.3} m/s at {:.1} deg",
        st.transport_rate, st.mean_impact_speed, st.mean_impact_angle_deg
    );
    assert_eq!(
        cfg.splash.describe(&cfg.table),
        format!("fit:{}", path.display())
    );
}

/// A table without a fit is refused before any work, saying what to run.
#[test]
fn a_table_without_a_fit_is_refused_with_the_command_to_run() {
    // the shipped table carries its fit: a copy without it
    let dir = tempfile::tempdir().unwrap();
    let bare = dir.path().join("splash_table.h5");
    shipped().write_hdf5(&bare).unwrap();
    let cfg = SteadyConfig {
        splash: SplashSource::Fit,
        table: bare.display().to_string(),
        ..SteadyConfig::default()
    };
    let e = load_splash(&cfg, &Physics::default())
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("splash_table.h5") && e.contains("aeolian table fit"),
        "{e}"
    );
}

/// With `steady.table_impacts` the fit is made afresh on the cut table
/// (the stored fit belongs to the whole table): no fit group is needed, and
/// the law differs from the whole table's.
#[test]
fn a_cut_table_is_fitted_afresh() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/splash_table.h5");
    let cfg = SteadyConfig {
        splash: SplashSource::Fit,
        table: path.display().to_string(),
        table_impacts: 4,
        ..SteadyConfig::default()
    };
    let f = load_splash(&cfg, &Physics::default()).unwrap();
    let whole = fit_table(&shipped()).unwrap();
    let x = (20.0, 12.0, 0.0);
    assert_ne!(f.moments(x.0, x.1, x.2), whole.moments(x.0, x.1, x.2));
}
