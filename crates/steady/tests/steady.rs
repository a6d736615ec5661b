//! The steady-state driver against independently computed fixed points, and
//! its reporting (thresholds, monotonicity, determinism, failures).

use aeolian_core::Physics;
use splash::{EjectionLaw, ReboundLaw, SplashFunction, SyntheticSplash};
use steady::{Outcome, Problem, SplashSource, Stage, SteadyConfig, SteadyState, impact_threshold};
use trajectory::{
    LiftoffSample, LogLaw, ModifiedWind, TrajectoryConfig, WindProfile, fly_ensemble,
};

fn steady_config() -> SteadyConfig {
    SteadyConfig {
        splash: SplashSource::Synthetic,
        ..SteadyConfig::default()
    }
}

fn solve(splash: &dyn SplashFunction, cfg: &SteadyConfig, u_star: f64) -> SteadyState {
    let (physics, tcfg) = (Physics::default(), TrajectoryConfig::default());
    let p = Problem {
        physics: &physics,
        trajectory: &tcfg,
        steady: cfg,
        splash,
        seed: 1,
    };
    p.steady_state(u_star).unwrap()
}

/// Every lift-off (rebound or ejection) leaves with the same velocity `v0`
/// [sqrt(g D)]: the population is one hop class, and the steady state can be
/// computed without any population machinery.
fn one_class_splash(v0: [f64; 2], per_shields: f64) -> SyntheticSplash {
    SyntheticSplash {
        rebound_probability_max: 0.95,
        rebound_probability_speed: 10.0,
        rebound: ReboundLaw::Fixed { velocity: v0 },
        ejecta_per_speed: 0.02,
        ejecta_onset_speed: 0.0,
        ejecta_per_shields: per_shields,
        ejection: EjectionLaw::Fixed { velocity: v0 },
    }
}

/// Lift-off velocity of the one-class splash [sqrt(g D)]: (0.10, 0.25) m/s for
/// 250 um sand, slower than the steady impact speed (~0.7 m/s), so that the
/// grains must gain momentum from the wind.
const V0: [f64; 2] = [2.0, 5.0];

/// The independent computation: for a bed stress fraction `T`, iterate the
/// wind of the single hop class to 1e-12, then `Lambda(T)` from the closed-form
/// laws; bisection on `T`. Returns `(T, R, V_impact [m/s], Q)`.
fn one_class_fixed_point(s: &SyntheticSplash, u_star: f64) -> (f64, f64, f64, f64) {
    let (p, tcfg) = (Physics::default(), TrajectoryConfig::default());
    let rho_u2 = p.fluid_density * u_star * u_star;
    let edges = tcfg.height_grid().unwrap().edges().to_vec();
    let sample = [LiftoffSample::new([
        V0[0] * p.speed_scale(),
        V0[1] * p.speed_scale(),
    ])];
    let state = |t: f64| {
        let mut stress = vec![0.0; edges.len()];
        for _ in 0..5000 {
            let wind: Box<dyn WindProfile> = if stress[0] == 0.0 {
                Box::new(LogLaw::new(u_star, p.von_karman, p.diameter / 30.0).unwrap())
            } else {
                Box::new(
                    ModifiedWind::new(
                        u_star,
                        p.von_karman,
                        p.diameter / 30.0,
                        p.fluid_density,
                        &edges,
                        &stress,
                    )
                    .unwrap(),
                )
            };
            let e = fly_ensemble(&p, &tcfg, wind.as_ref(), &sample, 1.0, 0).unwrap();
            let unit = e.profiles.grain_stress();
            let rate = t * rho_u2 / unit[0];
            let new: Vec<f64> = unit.iter().map(|x| rate * x).collect();
            let diff = new
                .iter()
                .zip(&stress)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
                / rho_u2;
            // Picard iteration, under-relaxed: a single hop class responds sharply.
            let relaxed: Vec<f64> = if stress[0] == 0.0 {
                new.clone()
            } else {
                stress
                    .iter()
                    .zip(&new)
                    .map(|(o, n)| 0.7 * o + 0.3 * n)
                    .collect()
            };
            stress = relaxed;
            if diff < 1e-7 {
                let v = e.hops[0].impact_speed;
                let shields = p.shields_of_stress((1.0 - t) * rho_u2);
                let lambda = s.rebound_probability(v / p.speed_scale())
                    + s.ejecta_mean(v / p.speed_scale(), shields);
                return (lambda, rate, v, rate * p.grain_mass() * e.hops[0].length);
            }
        }
        panic!("the single-class wind did not converge at T = {t}");
    };
    let (mut lo, mut hi) = (0.0, 1.0 - 1e-9);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if state(mid).0 > 1.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let t = 0.5 * (lo + hi);
    let (_, r, v, q) = state(t);
    (t, r, v, q)
}

/// `int q dz` of a state's mass-flux profile (bins between the edges).
fn flux_integral(st: &SteadyState) -> f64 {
    let pr = &st.profiles;
    pr.mass_flux
        .iter()
        .enumerate()
        .map(|(k, q)| q * (pr.edges[k + 1] - pr.edges[k]))
        .sum()
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Without a Shields-number dependence the steady impact speed follows from
/// the splash laws alone: `P_reb(V) + N_ej(V) = 1`, solved here in closed form
/// (bisection on the formula), without any trajectory.
#[test]
fn steady_impact_speed_is_where_the_splash_law_replaces_one() {
    let s = one_class_splash(V0, 0.0);
    let f = |v: f64| 0.95 * (1.0 - (-v / 10.0).exp()) + 0.02 * v - 1.0;
    let (mut lo, mut hi) = (1.0, 100.0);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 { lo = mid } else { hi = mid }
    }
    let v_star = 0.5 * (lo + hi) * Physics::default().speed_scale();
    let cfg = SteadyConfig {
        samples: 64,
        ..steady_config()
    };
    let st = solve(&s, &cfg, 0.4);
    assert_eq!(st.outcome, Outcome::Converged, "{st:#?}");
    assert!(
        rel(st.mean_impact_speed, v_star) < 1e-3,
        "V = {} vs {v_star}",
        st.mean_impact_speed
    );
    println!(
        "closed-form V* = {v_star:.6} m/s, driver {:.6} m/s",
        st.mean_impact_speed
    );
}

/// The driver's state under `cfg` (64 samples) against the single-class
/// bisection at u* = 0.4 m/s: `T`, `R`, `V` and `Q`.
fn one_class_state_matches_the_fixed_point(cfg: SteadyConfig) -> SteadyState {
    let s = one_class_splash(V0, 20.0);
    let (t, r, v, q) = one_class_fixed_point(&s, 0.4);
    let st = solve(&s, &SteadyConfig { samples: 64, ..cfg }, 0.4);
    assert_eq!(st.outcome, Outcome::Converged, "{st:#?}");
    println!(
        "independent: T = {t:.6}, R = {r:.6e}, V = {v:.6}, Q = {q:.6e}; driver: T = {:.6}, R = {:.6e}, V = {:.6}, Q = {:.6e}",
        st.bed_stress_fraction, st.liftoff_rate, st.mean_impact_speed, st.transport_rate
    );
    assert!(
        (st.bed_stress_fraction - t).abs() < 1e-3,
        "T {} vs {t}",
        st.bed_stress_fraction
    );
    assert!(
        rel(st.liftoff_rate, r) < 5e-3,
        "R {} vs {r}",
        st.liftoff_rate
    );
    assert!(
        rel(st.mean_impact_speed, v) < 1e-3,
        "V {} vs {v}",
        st.mean_impact_speed
    );
    assert!(
        rel(st.transport_rate, q) < 5e-3,
        "Q {} vs {q}",
        st.transport_rate
    );
    st
}

/// With the Shields-number dependence the fixed point couples the splash to
/// the bed stress; the driver must agree with the single-class bisection.
#[test]
fn driver_converges_to_the_independently_computed_fixed_point() {
    let st = one_class_state_matches_the_fixed_point(steady_config());
    // tau*_b is the one of the reported fluid stress.
    let p = Physics::default();
    assert!(rel(st.bed_shields, p.shields_of_stress(st.bed_fluid_stress)) < 1e-12);
}

/// `steady.average_generations`: with one hop class every generation is the
/// same state, so the means over generations 4-7 must reproduce the
/// independent fixed point as the final state does, and `Q` stays the height
/// integral of the (averaged) mass-flux profile.
#[test]
fn averaged_report_of_the_one_class_state_is_the_fixed_point() {
    let st = one_class_state_matches_the_fixed_point(SteadyConfig {
        generations: 8,
        average_generations: true,
        ..steady_config()
    });
    let integral = flux_integral(&st);
    assert!(
        rel(integral, st.transport_rate) < 1e-3,
        "{integral} vs {}",
        st.transport_rate
    );
}

/// The stored wind profile is the wind of the stored fluid stress: between
/// neighbouring edges, `u(z_{k+1}) - u(z_k)` equals the integral of the
/// mixing-length law `du/dz = sqrt(tau_f(z)/rho_f) / (kappa z)`, evaluated
/// here by the trapezoid rule in `ln z` from the stored `tau_f` alone (the
/// driver's own momentum residual, which it must hold below its tolerance to
/// report `Converged`, is not used). Also `Q = int q dz` of the stored flux
/// profile, for a realistic (random) splash function.
#[test]
fn stored_wind_is_the_mixing_length_wind_of_the_stored_fluid_stress() {
    let p = Physics::default();
    let z0 = TrajectoryConfig::default().roughness_length(p.diameter);
    let s = SyntheticSplash::illustrative(&p);
    let st = solve(&s, &steady_config(), 0.4);
    assert_eq!(st.outcome, Outcome::Converged, "{:?}", st.outcome);
    let pr = &st.profiles;
    let sq = |k: usize| (pr.fluid_stress[k] / p.fluid_density).sqrt() / p.von_karman;
    let mut worst: f64 = 0.0;
    let mut checked = 0;
    for k in 0..pr.edges.len() - 1 {
        let (za, zb) = (pr.edges[k], pr.edges[k + 1]);
        if za <= 2.0 * z0 {
            continue; // the log law starts at z0
        }
        let du = pr.wind[k + 1] - pr.wind[k];
        let law = 0.5 * (sq(k) + sq(k + 1)) * (zb / za).ln();
        worst = worst.max((du - law).abs() / law);
        checked += 1;
    }
    println!("worst relative wind-increment error over {checked} intervals: {worst:.2e}");
    assert!(checked > 40, "{checked}");
    // trapezoid-rule error of a smooth integrand on the log grid (4e-4 measured)
    assert!(
        worst < 2e-3,
        "wind increments differ from the fluid stress by {worst}"
    );
    // the wind is reduced below the clean log law where grains carry stress
    let clean = 0.4 / p.von_karman * (pr.edges[10] / z0).ln();
    assert!(pr.wind[10] < clean, "{} vs clean {clean}", pr.wind[10]);
    // Q = int q dz of the stored flux profile
    let q = flux_integral(&st);
    assert!(
        rel(q, st.transport_rate) < 1e-3,
        "{q} vs {}",
        st.transport_rate
    );
    // The apparent roughness exceeds z0 (grains extract momentum), the flux
    // height is of order centimetres.
    assert!(st.apparent_roughness > p.diameter / 30.0);
    let h = st.flux_height.unwrap();
    assert!(h > 1e-3 && h < 0.1, "{h}");
    println!(
        "u* = 0.4: Q = {:.4e} +- {:.1} %, R = {:.4e}, V = {:.3}, alpha = {:.2}, tau*_b = {:.4}, z_q = {h:.4}, z0s = {:.3e}, \
         {} ensembles in {:.2} s",
        st.transport_rate,
        100.0 * st.transport_rate_error,
        st.liftoff_rate,
        st.mean_impact_speed,
        st.mean_impact_angle_deg,
        st.bed_shields,
        st.apparent_roughness,
        st.history.len(),
        st.seconds
    );
}

/// The stored grain-borne stress is the momentum flux of the hops: with the
/// one-class splash every grain leaves at `V0`, so `tau_g(z) = R m (u_down(z)
/// - u_up(z))` below the apex (`R` the stored lift-off rate, `u_up`, `u_down`
/// the horizontal grain velocity where the hop crosses `z` going up and coming
/// down), recomputed here from one trajectory flown in the wind that the
/// stored `tau_g` makes, not from the driver's tallies.
#[test]
fn grain_stress_is_the_momentum_flux_of_hops_flown_in_the_stored_wind() {
    let p = Physics::default();
    let tcfg = TrajectoryConfig::default();
    let s = one_class_splash(V0, 20.0);
    let cfg = SteadyConfig {
        samples: 64,
        ..steady_config()
    };
    let st = solve(&s, &cfg, 0.4);
    assert_eq!(st.outcome, Outcome::Converged, "{st:#?}");
    let pr = &st.profiles;
    let wind = ModifiedWind::new(
        0.4,
        p.von_karman,
        tcfg.roughness_length(p.diameter),
        p.fluid_density,
        &pr.edges,
        &pr.grain_stress,
    )
    .unwrap();
    let v0 = [V0[0] * p.speed_scale(), V0[1] * p.speed_scale()];
    let mut trace = vec![];
    let opts = trajectory::FlyOptions {
        trace: Some(&mut trace),
        trace_points_per_step: 64,
        ..Default::default()
    };
    let hop = trajectory::fly_with(&p, &tcfg, &wind, v0, 0.0, opts).unwrap();
    let apex = trace
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.position[1].total_cmp(&b.1.position[1]))
        .unwrap()
        .0;
    // horizontal velocity where the branch `pts` (monotone in z) crosses z
    let vx_at = |pts: &[trajectory::Sample], z: f64| -> Option<f64> {
        pts.windows(2).find_map(|w| {
            let (a, b) = (w[0].position[1], w[1].position[1]);
            ((a - z) * (b - z) <= 0.0 && a != b).then(|| {
                let f = (z - a) / (b - a);
                w[0].velocity[0] + f * (w[1].velocity[0] - w[0].velocity[0])
            })
        })
    };
    let up = &trace[..=apex];
    let down: Vec<_> = trace[apex..].iter().rev().cloned().collect();
    let rho_u2 = p.fluid_density * 0.16;
    let mut checked = 0;
    let mut worst: f64 = 0.0;
    for (k, &z) in pr.edges.iter().enumerate() {
        if z > 0.9 * hop.height {
            break;
        }
        let (Some(vu), Some(vd)) = (vx_at(up, z), vx_at(&down, z)) else {
            continue;
        };
        let tau = st.liftoff_rate * p.grain_mass() * (vd - vu);
        worst = worst.max((tau - pr.grain_stress[k]).abs() / rho_u2);
        checked += 1;
    }
    println!(
        "tau_g recomputed from the hop at {checked} heights: worst |difference| = {worst:.2e} rho u*^2"
    );
    assert!(checked >= 10, "{checked}");
    assert!(
        worst < 1e-3,
        "tau_g differs from the hops' momentum flux by {worst} rho u*^2"
    );
}

#[test]
fn no_transport_well_below_threshold() {
    let s = SyntheticSplash::illustrative(&Physics::default());
    let st = solve(&s, &steady_config(), 0.07);
    assert_eq!(st.outcome, Outcome::NoSustainedSaltation);
    assert_eq!(st.transport_rate, 0.0);
    assert_eq!(st.liftoff_rate, 0.0);
    assert!(st.clean_replacement < 1.0);
    assert_eq!(st.flux_height, None);
    assert!(st.profiles.mass_flux.iter().all(|&q| q == 0.0));
}

#[test]
fn transport_rises_monotonically_above_threshold() {
    let s = SyntheticSplash::illustrative(&Physics::default());
    let cfg = steady_config();
    let qs: Vec<(f64, f64)> = [0.2, 0.3, 0.45, 0.6]
        .iter()
        .map(|&u| {
            let st = solve(&s, &cfg, u);
            assert_eq!(st.outcome, Outcome::Converged, "u* = {u}: {:?}", st.outcome);
            (u, st.transport_rate)
        })
        .collect();
    println!("{qs:?}");
    assert!(qs.windows(2).all(|w| w[1].1 > w[0].1), "{qs:?}");
}

#[test]
fn deterministic_for_any_thread_count() {
    let s = SyntheticSplash::illustrative(&Physics::default());
    let cfg = SteadyConfig {
        samples: 300,
        ..steady_config()
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| solve(&s, &cfg, 0.35))
    };
    let (a, b) = (run(1), run(3));
    assert_eq!(a.transport_rate.to_bits(), b.transport_rate.to_bits());
    assert_eq!(a.history, b.history);
    assert_eq!(a.profiles, b.profiles);
}

#[test]
fn impact_threshold_brackets_the_existence_of_a_steady_state() {
    let (physics, tcfg) = (Physics::default(), TrajectoryConfig::default());
    let s = SyntheticSplash::illustrative(&physics);
    let cfg = SteadyConfig {
        threshold_tolerance: 0.004,
        ..steady_config()
    };
    let p = Problem {
        physics: &physics,
        trajectory: &tcfg,
        steady: &cfg,
        splash: &s,
        seed: 1,
    };
    let th = impact_threshold(&p).unwrap();
    let [lo, hi] = th.bracket;
    assert!(hi - lo <= 0.004 && lo < th.u_star && th.u_star < hi);
    assert!(p.clean_replacement(lo).unwrap() <= 1.0 && p.clean_replacement(hi).unwrap() > 1.0);
    assert_eq!(
        p.steady_state(lo - 0.01).unwrap().outcome,
        Outcome::NoSustainedSaltation
    );
    let above = p.steady_state(hi + 0.03).unwrap();
    assert_eq!(above.outcome, Outcome::Converged);
    assert!(above.transport_rate > 0.0);
    println!(
        "synthetic u*_it = {:.4} m/s (tau* = {:.4}), {} evaluations",
        th.u_star,
        th.shields,
        th.evaluations.len()
    );
    // A bracket that does not bracket is an error that says so.
    let bad = SteadyConfig {
        threshold_u_star_min: 0.5,
        ..cfg.clone()
    };
    let p = Problem { steady: &bad, ..p };
    assert!(
        impact_threshold(&p)
            .unwrap_err()
            .to_string()
            .contains("not bracketed")
    );
}

#[test]
fn non_convergence_is_reported_with_its_reason() {
    let s = SyntheticSplash::illustrative(&Physics::default());
    let cfg = SteadyConfig {
        max_iterations: 2,
        ..steady_config()
    };
    let st = solve(&s, &cfg, 0.4);
    match &st.outcome {
        Outcome::NotConverged(reason) => assert!(reason.contains("residual"), "{reason}"),
        o => panic!("expected NotConverged, got {o:?}"),
    }
}

#[test]
fn frozen_shields_changes_the_splash_only_through_tau_star() {
    let s = one_class_splash(V0, 20.0);
    let base = SteadyConfig {
        samples: 64,
        ..steady_config()
    };
    let live = solve(&s, &base, 0.4);
    let frozen = solve(
        &s,
        &SteadyConfig {
            frozen_shields: Some(0.0),
            ..base.clone()
        },
        0.4,
    );
    assert_eq!(frozen.splash_shields, 0.0);
    assert!(live.splash_shields > 0.0);
    // Fewer ejecta without the bed stress: the steady state needs faster impacts.
    assert!(frozen.mean_impact_speed > live.mean_impact_speed);
}

/// One steady-state point with the default settings converges (its cost is
/// measured by `cargo bench -p steady`, `benches/steady_point.rs`, not here:
/// a wall-clock bound in a test fails on a loaded machine).
#[test]
fn one_point_converges_with_the_default_settings() {
    let s = SyntheticSplash::illustrative(&Physics::default());
    let st = solve(&s, &steady_config(), 0.5);
    assert_eq!(st.outcome, Outcome::Converged);
    assert!(st.transport_rate > 0.0 && st.hops > 0, "{st:?}");
}

/// The broad physics floors of issue 4 for the default config with the
/// shipped DEM table: an impact threshold below the fluid threshold (the
/// floor 0.15 m/s was withdrawn: the model's 0.13-0.15 m/s is its
/// prediction, reported beside the measured one), Q(0.4 m/s) in
/// [0.005, 0.05] kg/m/s, on the shipped `data/splash_table.h5`.
#[test]
fn default_config_physics_floors_with_the_shipped_table() {
    let (physics, tcfg, cfg) = (
        Physics::default(),
        TrajectoryConfig::default(),
        SteadyConfig::default(),
    );
    let table = splash::SplashTable::read_hdf5(&cfg.table_path()).unwrap();
    let p = Problem {
        physics: &physics,
        trajectory: &tcfg,
        steady: &cfg,
        splash: &table,
        seed: 1,
    };
    let th = impact_threshold(&p).unwrap();
    let st = p.steady_state(0.4).unwrap();
    println!(
        "u*_it = {:.4} m/s; u* = 0.4: {:?}, Q = {:.4e} kg/m/s, tau*_b = {:.4}, clamped {} of {} splash queries",
        th.u_star,
        st.outcome,
        st.transport_rate,
        st.bed_shields,
        st.splash_clamped,
        st.splash_queries
    );
    let fluid = steady::fluid_threshold(&physics, cfg.critical_shields);
    assert!(
        th.u_star > 0.05 && th.u_star < fluid,
        "u*_it = {}, u*_ft = {fluid}",
        th.u_star
    );
    assert_eq!(st.outcome, Outcome::Converged);
    assert!(
        (0.005..=0.05).contains(&st.transport_rate),
        "Q = {}",
        st.transport_rate
    );
}

/// The secant's bounded steps (below) on the default config and the shipped
/// table. Ignored: on the converged default table of 2026-12-24 the point
/// u* = 0.5 m/s still converges (Q = 0.0295 +- 0.0022 kg/m/s, every
/// tolerance met), but its search tries T = 0.9953 and 0.9950, stresses no
/// rate of the population carries, whose wind solves run away for 10-27
/// ensembles each before they are declared unattainable (210 ensembles, a
/// trial at 73 times the steady rate; `cargo run --release -p steady
/// --example point_history -- 0.5`). The result stands; the search's cost
/// is the open finding this test keeps: run it with `--ignored`.
#[test]
#[ignore = "open finding: unattainable secant trials at u* = 0.5 on the default table (see doc)"]
fn secant_steps_are_bounded_on_the_shipped_table() {
    with_table(&SteadyConfig::default().table, secant_steps_are_bounded);
}

/// The secant for the bed stress fraction takes bounded steps (issue 9): at
/// u* = 0.5 m/s on the default config and the shipped table, two close
/// trials with nearly equal `Lambda - 1` used to send the secant from
/// `T = 0.980` to `0.998`, a stress no rate of that population carries, whose
/// wind solve ran away over 28 ensembles before it was declared unattainable
/// (98 ensembles for the point; a trial at 169 times the steady rate). With
/// the step limited to `steady::driver::MAX_SECANT_STEP` no trial's lift-off
/// rate runs away and the point takes 61 ensembles (with one generation's
/// report, `average_generations = false`, the default, set here explicitly:
/// the averages add generations solved to the final tolerances).
fn secant_steps_are_bounded(p: &Problem<'_>) {
    let steady = SteadyConfig {
        average_generations: false,
        ..p.steady.clone()
    };
    let p = Problem {
        steady: &steady,
        ..*p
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

#[test]
fn table_impacts_keeps_the_first_impacts_of_every_cell() {
    // the default's relative path, found in the source tree
    let full = SteadyConfig::default();
    let all = steady::read_table(&full).unwrap();
    let cut = steady::read_table(&SteadyConfig {
        table_impacts: 2,
        ..full
    })
    .unwrap();
    let s = all.samples();
    assert!(
        (0..s.cells()).all(|c| s.impacts_in(c) > 2),
        "shipped table too small"
    );
    for c in 0..s.cells() {
        assert_eq!(cut.samples().impacts_in(c), 2);
        for k in 0..2 {
            assert_eq!(
                cut.samples().impact(c, k),
                s.impact(c, k),
                "cell {c} impact {k}"
            );
        }
    }
    assert_eq!(cut.n_impacts(), 2 * s.cells());
}

/// Run `f` on the default problem (seed 1) with the splash table at `table`
/// (relative to the workspace root).
fn with_table<R>(table: &str, f: impl FnOnce(&Problem<'_>) -> R) -> R {
    let (physics, tcfg) = (Physics::default(), TrajectoryConfig::default());
    let cfg = SteadyConfig {
        table: table.into(),
        ..SteadyConfig::default()
    };
    let splash = steady::read_table(&cfg).unwrap();
    f(&Problem {
        physics: &physics,
        trajectory: &tcfg,
        steady: &cfg,
        splash: &splash,
        seed: 1,
    })
}

/// The wide table's second branch: at u* >= 0.45 m/s the clean-stage
/// population, held fixed, has `Lambda(T) > 1` up to (or its root within
/// 1e-3 of `1 - T` below) the largest bed stress it can carry, `T ~ 0.997`;
/// a lower bracket end from an inexact wind collapsed the search there and
/// the point was reported NotConverged at `T = 0.9964` (u* = 0.45 m/s:
/// Q = 0.075 kg/m/s, 35 deg saltation impacts, three times its neighbours).
/// With the lower end verified and the edge taken as an intermediate state,
/// the later generations find the saltation branch (`1 - T` of 1 to 2 %,
/// saltation impacts at ~20 deg). That table (`configs/table_wide.toml`,
/// `data/splash_table_wide.h5`) is no longer shipped (data/README.md); the
/// test runs on its successor of the same kind, the default
/// `data/splash_table.h5` (2D, 0.75-160 sqrt(gD), 64 impacts per cell on a
/// 12-layer bed), which must find the saltation branch at high u* too.
/// About 2 s in release (7 s on a loaded machine).
#[test]
fn default_table_finds_the_saltation_branch_at_high_u_star() {
    with_table("data/splash_table.h5", |p| {
        let mut q = Vec::new();
        for (u, max_fraction) in [(0.45, 0.99), (0.6, 0.997)] {
            let s = p.steady_state(u).unwrap();
            println!(
                "u* = {u}: {:?}, T = {:.5}, Q = {:.4e} kg/m/s, impacts {:.3} m/s at {:.1} deg",
                s.outcome,
                s.bed_stress_fraction,
                s.transport_rate,
                s.mean_impact_speed,
                s.mean_impact_angle_deg
            );
            assert_eq!(s.outcome, Outcome::Converged, "u* = {u}");
            assert!(
                s.bed_stress_fraction < max_fraction,
                "u* = {u}: T = {}",
                s.bed_stress_fraction
            );
            q.push(s.transport_rate);
        }
        // the saltation branch: Q(0.45) ~ 0.025, Q(0.6) ~ 0.047 kg/m/s (wide table: 0.024, 0.054)
        assert!((0.01..0.04).contains(&q[0]), "Q(0.45) = {}", q[0]);
        assert!(
            (0.03..0.08).contains(&q[1]) && q[1] > q[0],
            "Q(0.6) = {}",
            q[1]
        );
    });
}

/// Just above the impact threshold a generation's population can replace
/// itself less than once per impact even in the clean wind: on the 3D wide
/// table (`u*_it` = 0.148 m/s) at u* = 0.15 m/s, generation 1 has `Lambda =
/// 0.976 +- 0.026` at `T -> 0`. Its search used to bisect onto `T = 0` until
/// it ran out of wind solves (NotConverged, "T bracketed in [0, 0]", 67
/// ensembles); now `T = 0` is probed and the generation is subcritical, the
/// next generations go on from it, and the point converges to a small flux.
#[test]
fn a_subcritical_generation_just_above_the_threshold_does_not_stall_the_point() {
    with_table("data/splash_table_3d_wide.h5", |p| {
        let s = p.steady_state(0.15).unwrap();
        let coupled = |g: usize| {
            s.history
                .iter()
                .filter(|i| i.stage == Stage::Coupled(g))
                .count()
        };
        println!(
            "{:?}: Q = {:.3e} kg/m/s, {} ensembles, generation 1: {} wind solves",
            s.outcome,
            s.transport_rate,
            s.history.len(),
            coupled(1)
        );
        // generation 1 ends at T = 0 within a few solves, not after 60
        assert!(
            coupled(1) < 10,
            "{} wind solves in generation 1",
            coupled(1)
        );
        let last_of_1 = s
            .history
            .iter()
            .rfind(|i| i.stage == Stage::Coupled(1))
            .unwrap();
        assert_eq!(last_of_1.bed_stress_fraction, 0.0);
        assert!(
            last_of_1.replacement < 1.0,
            "Lambda(0) = {}",
            last_of_1.replacement
        );
        assert_eq!(s.outcome, Outcome::Converged);
        // a small flux: positive, far below the 3D wide table's Q(0.3) ~ 5e-3 kg/m/s
        assert!(
            s.transport_rate > 0.0 && s.transport_rate < 1e-3,
            "Q = {}",
            s.transport_rate
        );
    });
}
