//! The secant for the bed stress fraction takes bounded steps (issue 9):
//! at u* = 0.5 m/s on the default config and the shipped DEM table, two
//! close trials with nearly equal `Lambda - 1` used to send the secant from
//! `T = 0.980` to `0.998`, a stress no rate of that population carries,
//! whose wind solve ran away over 28 ensembles before it was declared
//! unattainable (98 ensembles for the point). With the step limited to
//! `driver::MAX_SECANT_STEP` no trial's lift-off rate runs away and the
//! point takes 61.

use aeolian_core::Physics;
use steady::{Outcome, Problem, SteadyConfig};
use trajectory::TrajectoryConfig;

#[test]
fn no_wind_solve_runs_away_at_u_star_half() {
    let (physics, tcfg, cfg) = (
        Physics::default(),
        TrajectoryConfig::default(),
        SteadyConfig::default(),
    );
    let path = format!("{}/../../{}", env!("CARGO_MANIFEST_DIR"), cfg.table);
    let table = splash::SplashTable::read_hdf5(std::path::Path::new(&path)).unwrap();
    let p = Problem {
        physics: &physics,
        trajectory: &tcfg,
        steady: &cfg,
        splash: &table,
        seed: 1,
    };
    let s = p.steady_state(0.5).unwrap();
    assert_eq!(s.outcome, Outcome::Converged);
    let worst = s.history.iter().map(|h| h.liftoff_rate).fold(0.0, f64::max);
    assert!(
        worst < 3.0 * s.liftoff_rate,
        "a trial flew at {worst:e} /m^2/s, {:.1} times the steady rate",
        worst / s.liftoff_rate
    );
    assert!(s.history.len() <= 70, "{} ensembles", s.history.len());
}
