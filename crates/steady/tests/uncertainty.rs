//! The reported uncertainties against the actual spread over independent
//! random seeds (independent trajectory sampling and splash draws).

use aeolian_core::Physics;
use splash::KokRenno2009;
use steady::{Problem, SplashSource, SteadyConfig, impact_threshold};
use trajectory::TrajectoryConfig;

const SEEDS: u64 = 8;

fn cfg() -> SteadyConfig {
    SteadyConfig {
        splash: SplashSource::Literature,
        samples: 300,
        ..SteadyConfig::default()
    }
}

/// Sample mean and standard deviation.
fn mean_sd(v: &[f64]) -> (f64, f64) {
    let (m, var) = splash::mean_var(v.iter().copied());
    (m, var.sqrt())
}

/// The threshold's stated standard error against the spread of `u*_it` over
/// 8 seeds. The stated error treats the population's impacts as independent;
/// the systematic resampling of the population makes its mean less noisy
/// than that, so the stated error can be conservative (measured 2026-12-22:
/// 0.0089 m/s stated, 0.0096 m/s spread at 300 samples; an earlier version
/// of the driver: 0.0094 and 0.0049). Asserted: not under-stated
/// (spread < 1.5 x stated, allowing for the ~25 % uncertainty of a standard
/// deviation from 8 values) and not more than 4 times over-stated.
#[test]
fn threshold_error_matches_the_spread_over_seeds() {
    let (p, t, c) = (Physics::default(), TrajectoryConfig::default(), cfg());
    let law = KokRenno2009::new(&p);
    let (mut u, mut e) = (vec![], vec![]);
    for seed in 0..SEEDS {
        let th = impact_threshold(&Problem {
            physics: &p,
            trajectory: &t,
            steady: &c,
            splash: &law,
            seed,
        })
        .unwrap();
        println!(
            "seed {seed}: u*_it = {:.4} +- {:.4} (slope {:.2}, se {:.4})",
            th.u_star, th.u_star_error, th.replacement_slope, th.replacement_error
        );
        u.push(th.u_star);
        e.push(th.u_star_error);
    }
    let (m, sd) = mean_sd(&u);
    let stated = e.iter().sum::<f64>() / e.len() as f64;
    println!("u*_it = {m:.4} m/s, sd over seeds {sd:.4}, stated error {stated:.4}");
    assert!(
        sd > 0.25 * stated && sd < 1.5 * stated,
        "sd {sd} vs stated {stated}"
    );
}

/// The spread over the seeds within a factor of 2 of the stated error (the
/// sampling uncertainty of a standard deviation from 8 values).
fn assert_within_factor_two(sd: f64, stated: f64) {
    assert!(
        sd > 0.5 * stated && sd < 2.0 * stated,
        "sd {sd} vs stated {stated}"
    );
}

/// Mean of `Q` over the seeds, its standard deviation over them, and the
/// mean stated error `Q x transport_rate_error`, at `u_star`.
fn q_spread(u_star: f64) -> (f64, f64, f64) {
    q_spread_with(u_star, cfg())
}

/// [`q_spread`] under the steady config `c`.
fn q_spread_with(u_star: f64, c: SteadyConfig) -> (f64, f64, f64) {
    let (p, t) = (Physics::default(), TrajectoryConfig::default());
    let law = KokRenno2009::new(&p);
    let (mut q, mut e) = (vec![], vec![]);
    for seed in 0..SEEDS {
        let st = Problem {
            physics: &p,
            trajectory: &t,
            steady: &c,
            splash: &law,
            seed,
        }
        .steady_state(u_star)
        .unwrap();
        q.push(st.transport_rate);
        e.push(st.transport_rate * st.transport_rate_error);
    }
    let (m, sd) = mean_sd(&q);
    let stated = e.iter().sum::<f64>() / e.len() as f64;
    println!("Q({u_star}) = {m:.4e} kg/m/s, sd over seeds {sd:.3e}, stated error {stated:.3e}");
    (m, sd, stated)
}

/// The same for `Q` at `u* = 0.4 m/s`, within the factor 0.5-2 that covers
/// the sampling uncertainty of a standard deviation from 8 values (measured:
/// 2.90e-3 kg/m/s stated, 2.74e-3 spread; the delta method alone at the
/// solved bed stress fraction states 2.57e-3).
#[test]
fn transport_rate_error_matches_the_spread_over_seeds() {
    let (_, sd, stated) = q_spread(0.4);
    assert_within_factor_two(sd, stated);
}

/// Near the impact threshold (0.17 m/s for this splash) the Monte Carlo
/// error of the solved bed stress fraction `T` dominates that of `Q`: the
/// delta method at fixed `T` alone stated 1.72e-4 kg/m/s at `u* = 0.2`
/// against a spread of 8.04e-4 over the 8 seeds (a fifth); with the spread
/// over the coupled generations (`steady::driver::generation_errors`) the
/// stated error is 9.26e-4. Same bounds as above.
#[test]
fn transport_rate_error_near_the_threshold_matches_the_spread_over_seeds() {
    let (_, sd, stated) = q_spread(0.2);
    assert_within_factor_two(sd, stated);
}

/// `steady.average_generations` with 8 generations: the means over
/// generations 4-7, independent draws, have about half the error of one
/// generation; the stated error must say so and still match the spread over
/// the seeds (same bounds).
#[test]
fn averaged_transport_rate_error_matches_the_spread_over_seeds() {
    let (_, _, single) = q_spread(0.4);
    let (_, sd, stated) = q_spread_with(
        0.4,
        SteadyConfig {
            average_generations: true,
            generations: 8,
            ..cfg()
        },
    );
    assert_within_factor_two(sd, stated);
    assert!(
        stated < 0.75 * single,
        "averaged stated error {stated} vs one generation's {single}"
    );
}
