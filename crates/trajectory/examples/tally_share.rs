//! What an ensemble hop costs, split into its parts: the issue-9 ensemble
//! (250 um quartz, u* = 0.4 m/s, lift-off speed exponential with mean 1 m/s,
//! angle 40 +- 15 deg, 100000 hops, one thread) flown with and without the
//! profile tally, at three integrator tolerances:
//! `RAYON_NUM_THREADS=1 taskset -c 1 cargo run --release -p trajectory --example tally_share`.
//!
//! A least-squares line through the three hops-only times against the
//! attempted steps per hop gives the cost of a step and the fixed cost of a
//! hop; the difference between the two ensembles is the tally's cost, which
//! does not depend on the tolerance (the number of bin edges a hop crosses
//! does not). docs/performance.md, "The hop rate, 2026-12-23 (second stop)",
//! reads the figures.

use aeolian_core::Physics;
use trajectory::{LogLaw, TrajectoryConfig, fly_ensemble, fly_ensemble_hops, sample_liftoffs};

/// Hops in each ensemble.
const HOPS: usize = 100_000;
/// Tolerances `(rtol, atol)`: the default, and two looser ones.
const TOLERANCES: [(f64, f64); 3] = [(1e-6, 1e-9), (1e-4, 1e-8), (1e-2, 1e-6)];

fn main() {
    let p = Physics::default();
    let base = TrajectoryConfig::default();
    let wind = LogLaw::new(0.4, p.von_karman, base.roughness_length(p.diameter)).unwrap();
    let samples = sample_liftoffs(HOPS, 1.0, 40.0, base.ensemble_angle_half_width_deg, 1).unwrap();
    println!(
        "{:>6} {:>6} {:>9} {:>14} {:>14} {:>11} {:>11}",
        "rtol", "atol", "attempts", "with [hops/s]", "hops only", "us/hop", "tally [us]"
    );
    // (attempts per hop, microseconds per hop without the tally)
    let mut points = vec![];
    for (rtol, atol) in TOLERANCES {
        let cfg = TrajectoryConfig {
            rtol,
            atol,
            ..base.clone()
        };
        let t = std::time::Instant::now();
        let e = fly_ensemble(&p, &cfg, &wind, &samples, 1.0, 1).unwrap();
        let with = t.elapsed().as_secs_f64() / HOPS as f64 * 1e6;
        let attempts = e
            .hops
            .iter()
            .map(|h| (h.steps + h.rejected_steps) as f64)
            .sum::<f64>()
            / HOPS as f64;
        let t = std::time::Instant::now();
        let (hops, _) = fly_ensemble_hops(&p, &cfg, &wind, &samples, 1.0, 1).unwrap();
        let without = t.elapsed().as_secs_f64() / HOPS as f64 * 1e6;
        assert_eq!(hops, e.hops, "the same hops with and without the tally");
        println!(
            "{rtol:>6.0e} {atol:>6.0e} {attempts:>9.1} {:>14.0} {:>14.0} {without:>11.2} {:>11.2}",
            1e6 / with,
            1e6 / without,
            with - without
        );
        points.push((attempts, without));
    }
    let n = points.len() as f64;
    let (mx, my) = (
        points.iter().map(|p| p.0).sum::<f64>() / n,
        points.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let slope = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>()
        / points.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
    println!(
        "hops only: {:.3} us per attempted step + {:.2} us per hop (least squares over the rows)",
        slope,
        my - slope * mx
    );
}
