//! Accuracy and cost of a typical hop (250 um quartz, u* = 0.4 m/s, 1 m/s at
//! 40 deg) against the integrator tolerance: `cargo run --release -p
//! trajectory --example tolerance_scan`. Errors are relative to rtol = 1e-13.

use aeolian_core::Physics;
use trajectory::{LogLaw, TrajectoryConfig, fly, liftoff_velocity};

fn main() {
    let p = Physics::default();
    let base = TrajectoryConfig::default();
    let wind = LogLaw::new(0.4, p.von_karman, base.roughness_length(p.diameter)).unwrap();
    for (speed, angle) in [(1.0, 40.0), (0.3, 60.0), (3.0, 25.0)] {
        let v = liftoff_velocity(speed, angle).unwrap();
        println!("lift-off {speed} m/s at {angle} deg");
        let reference = fly(
            &p,
            &TrajectoryConfig {
                rtol: 1e-13,
                atol: 1e-15,
                ..base.clone()
            },
            &wind,
            v,
            0.0,
        )
        .unwrap();
        println!(
            "reference: L = {} m, T = {} s, |v| = {} m/s",
            reference.length, reference.flight_time, reference.impact_speed
        );
        println!(
            "{:>8} {:>8} {:>6} {:>6} {:>10} {:>10} {:>10} {:>10} {:>9}",
            "rtol", "atol", "steps", "rej", "err L", "err T", "err |v|", "err dpx", "us/hop"
        );
        for (rtol, atol) in [
            (1e-4, 1e-8),
            (1e-4, 1e-9),
            (3e-5, 1e-9),
            (1e-5, 1e-9),
            (1e-6, 1e-9),
            (1e-6, 1e-8),
            (1e-6, 1e-7),
            (3e-7, 1e-8),
            (3e-7, 1e-9),
            (3e-7, 3e-10),
            (1e-7, 1e-9),
            (1e-8, 1e-10),
        ] {
            let cfg = TrajectoryConfig {
                rtol,
                atol,
                ..base.clone()
            };
            let h = fly(&p, &cfg, &wind, v, 0.0).unwrap();
            let n = 20_000;
            let t0 = std::time::Instant::now();
            let mut acc = 0.0;
            for _ in 0..n {
                acc += fly(&p, &cfg, &wind, std::hint::black_box(v), 0.0)
                    .unwrap()
                    .length;
            }
            let us = t0.elapsed().as_secs_f64() / n as f64 * 1e6;
            std::hint::black_box(acc);
            let r = |a: f64, b: f64| (a - b).abs() / b.abs();
            println!(
                "{rtol:>8.0e} {atol:>8.0e} {:>6} {:>6} {:>10.2e} {:>10.2e} {:>10.2e} {:>10.2e} {us:>9.2}",
                h.steps,
                h.rejected_steps,
                r(h.length, reference.length),
                r(h.flight_time, reference.flight_time),
                r(h.impact_speed, reference.impact_speed),
                r(h.momentum_gain_x, reference.momentum_gain_x)
            );
        }
    }
}
