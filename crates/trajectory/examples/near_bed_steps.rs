//! Where a hop's integrator steps go: the accepted steps that end below
//! 1 mm, against all (250 um quartz, log-law wind, default tolerances):
//! `cargo run --release -p trajectory --example near_bed_steps`.
//! docs/performance.md, "Where a hop's steps go", reads the figures.

use aeolian_core::Physics;
use trajectory::{FlyOptions, LogLaw, TrajectoryConfig, fly_with, liftoff_velocity};

/// Height below which a step counts as near the bed \[m\].
const NEAR_BED: f64 = 1e-3;

fn main() {
    let p = Physics::default();
    let cfg = TrajectoryConfig::default();
    for u_star in [0.3, 0.5] {
        let wind = LogLaw::new(u_star, p.von_karman, cfg.roughness_length(p.diameter)).unwrap();
        for (speed, angle) in [(0.2, 50.0), (0.5, 45.0), (1.0, 40.0), (2.0, 30.0)] {
            let v = liftoff_velocity(speed, angle).unwrap();
            let mut trace = vec![];
            let opts = FlyOptions {
                trace: Some(&mut trace),
                trace_points_per_step: 1,
                ..Default::default()
            };
            let hop = fly_with(&p, &cfg, &wind, v, 0.0, opts).unwrap();
            // trace[0] is the lift-off; every later point ends an accepted step
            let below = |h: f64| trace[1..].iter().filter(|s| s.position[1] < h).count();
            println!(
                "u* {u_star}, lift-off {speed} m/s at {angle} deg: apex {:.2} mm, {} accepted steps ({} rejected), \
                 ending below 1 mm: {}, below 0.1 mm: {}, below 10 z0: {}",
                hop.height * 1e3,
                hop.steps,
                hop.rejected_steps,
                below(NEAR_BED),
                below(0.1 * NEAR_BED),
                below(10.0 * cfg.roughness_length(p.diameter))
            );
        }
    }
}
