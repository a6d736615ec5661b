//! Where one steady point's time goes (issue 9): the ensembles of each
//! stage, with T, Lambda and the momentum residual, and the hops flown, for
//! the default config on the shipped table (or the splash `steady.splash` names):
//! `cargo run --release -p steady --example point_history -- [u* ...]`
//! (`STEADY_SET=key=value,...` overrides any `[steady]` key, in TOML, e.g.
//! `generation_tolerance=0.03,generations=12`; `SEED=n` the seed, 1 by default; `QUIET=1`
//! prints the summary lines only).

use aeolian_core::Physics;
use steady::{Problem, SteadyConfig};
use trajectory::TrajectoryConfig;

fn main() {
    let u_stars: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse().expect("u*: a number"))
        .collect();
    let u_stars = if u_stars.is_empty() {
        vec![0.3, 0.5]
    } else {
        u_stars
    };
    let (physics, tcfg, mut cfg): (_, _, SteadyConfig) = (
        Physics::default(),
        TrajectoryConfig::default(),
        SteadyConfig::default(),
    );
    if let Ok(sets) = std::env::var("STEADY_SET") {
        // the `[steady]` section as TOML, one key per comma-separated item
        cfg = toml::from_str(&sets.replace(',', "\n")).expect("STEADY_SET: [steady] keys");
        cfg.validate().expect("STEADY_SET");
    }
    let quiet = std::env::var("QUIET").is_ok();
    // `steady.splash` picks the splash (the table by default; its relative
    // path is found in the source tree, `SteadyConfig::table_path`)
    let splash = steady::load_splash(&cfg, &physics).unwrap();
    let p = Problem {
        physics: &physics,
        trajectory: &tcfg,
        steady: &cfg,
        splash: splash.as_ref(),
        seed: std::env::var("SEED").map_or(1, |s| s.parse().expect("SEED: an integer")),
    };
    for u in u_stars {
        let s = p.steady_state(u).unwrap();
        println!(
            "u* = {u}: {} ensembles, {} hops, {:.3} s, {:?}",
            s.history.len(),
            s.hops,
            s.seconds,
            s.outcome
        );
        println!(
            "  Q {:.5} +- {:.5}, mean impact speed {:.4}, se(Lambda) {:.4}",
            s.transport_rate,
            s.transport_rate * s.transport_rate_error,
            s.mean_impact_speed,
            s.replacement_error
        );
        if quiet {
            continue;
        }
        for (k, it) in s.history.iter().enumerate() {
            println!(
                "  {k:3} {:?} T {:.6} Lambda {:.5} momentum {:.2e} Q {:.5}",
                it.stage,
                it.bed_stress_fraction,
                it.replacement,
                it.momentum_residual,
                it.transport_rate
            );
        }
    }
}
