//! Analytic and bookkeeping tests of the trajectory crate (issue 3 floors).

use aeolian_core::Physics;
use trajectory::drag::{Drag, DragLawKind, drag_per_mass};
use trajectory::{
    FlyOptions, LiftoffSample, LogLaw, ModifiedWind, Sample, StillAir, TrajectoryConfig,
    TrajectoryError, TurbulenceModel, UniformWind, fly, fly_ensemble, fly_with, free_flight,
    liftoff_velocity, terminal_velocity,
};

fn typical() -> (Physics, TrajectoryConfig, LogLaw, [f64; 2]) {
    let p = Physics::default();
    let cfg = TrajectoryConfig::default();
    let wind = LogLaw::new(0.4, p.von_karman, cfg.roughness_length(p.diameter)).unwrap();
    (p, cfg, wind, liftoff_velocity(1.0, 40.0).unwrap())
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

#[test]
fn drag_free_hop_is_the_parabola() {
    let (p, _, wind, _) = typical();
    let cfg = TrajectoryConfig {
        drag_law: DragLawKind::Constant,
        drag_coefficient: 0.0,
        ..Default::default()
    };
    for (speed, angle) in [(1.0, 40.0), (3.0, 12.0), (0.2, 89.0), (2.0, 135.0)] {
        let v = liftoff_velocity(speed, angle).unwrap();
        let hop = fly(&p, &cfg, &wind, v, 0.0).unwrap();
        // (1 + C_M/s) dv/dt = -g' z_hat: a parabola with acceleration g'/(1 + C_M/s)
        let a = p.reduced_gravity() / p.added_mass_factor();
        let t = 2.0 * v[1] / a;
        assert!(
            rel(hop.flight_time, t) < 1e-9,
            "{angle}: {} vs {t}",
            hop.flight_time
        );
        assert!(
            rel(hop.length, v[0] * t) < 1e-9,
            "{angle}: {} vs {}",
            hop.length,
            v[0] * t
        );
        assert!(rel(hop.height, v[1] * v[1] / (2.0 * a)) < 1e-9, "{angle}");
        assert!(rel(hop.impact_speed, speed) < 1e-9);
        assert!(
            (hop.impact_angle_deg - angle).abs() < 1e-7,
            "{} vs {angle}",
            hop.impact_angle_deg
        );
        assert_eq!(hop.drag_impulse, [0.0, 0.0]);
    }
}

#[test]
fn fall_from_rest_reaches_terminal_velocity_for_every_law() {
    let p = Physics::default();
    for kind in [
        DragLawKind::Constant,
        DragLawKind::Cheng1997,
        DragLawKind::JimenezMadsen2003,
        DragLawKind::SchillerNaumann1933,
        DragLawKind::Stokes,
    ] {
        let cfg = TrajectoryConfig {
            drag_law: kind,
            ..Default::default()
        };
        let law = Drag::new(kind, cfg.drag_coefficient);
        let wt = terminal_velocity(&p, &law);
        // where a closed form exists, the root is held to it (independent
        // of the bisection); the integration must then reach it
        let closed = match kind {
            DragLawKind::Constant => Some(
                (4.0 * p.grain_density * p.diameter * p.reduced_gravity()
                    / (3.0 * p.fluid_density * cfg.drag_coefficient))
                    .sqrt(),
            ),
            DragLawKind::Stokes => Some(
                p.reduced_gravity() * p.diameter.powi(2) * p.grain_density
                    / (18.0 * p.fluid_density * p.viscosity),
            ),
            _ => None,
        };
        if let Some(w) = closed {
            assert!(rel(wt, w) < 1e-12, "{kind:?}: root {wt} vs closed form {w}");
        }
        // relaxation time of the approach <= w_t (1 + C_M/s) / g'; 60 of them
        let tau = wt * p.added_mass_factor() / p.reduced_gravity();
        let s = free_flight(&p, &cfg, &StillAir, [0.0, 1.0], [0.0, 0.0], 60.0 * tau).unwrap();
        assert!(rel(-s[3], wt) < 1e-6, "{kind:?}: {} vs {wt}", -s[3]);
        assert!(s[2].abs() < 1e-15);
    }
}

#[test]
fn linear_drag_matches_closed_form() {
    // Stokes drag in a uniform wind U: dv/dt = (U x_hat - v)/tau - a z_hat, with
    // tau = (1 + C_M/s) m / (3 pi rho_f nu D) and a = g'/(1 + C_M/s).
    let p = Physics::default();
    let cfg = TrajectoryConfig {
        drag_law: DragLawKind::Stokes,
        ..Default::default()
    };
    let big_u = 3.0;
    let tau = p.added_mass_factor() * p.grain_mass()
        / (3.0 * std::f64::consts::PI * p.fluid_density * p.viscosity * p.diameter);
    let a = p.reduced_gravity() / p.added_mass_factor();
    // at the default tolerance to 1e-7, and converging: at rtol 1e-11 to 1e-9
    let tight = TrajectoryConfig {
        rtol: 1e-11,
        atol: 1e-13,
        ..cfg.clone()
    };
    for ((speed, angle), (cfg, tol)) in [(1.0, 40.0), (2.5, 70.0), (0.5, 150.0)]
        .into_iter()
        .flat_map(|v| [(v, (&cfg, 1e-7)), (v, (&tight, 1e-9))])
    {
        let v0 = liftoff_velocity(speed, angle).unwrap();
        let z = |t: f64| -a * tau * t + (v0[1] + a * tau) * tau * (1.0 - (-t / tau).exp());
        let vz = |t: f64| -a * tau + (v0[1] + a * tau) * (-t / tau).exp();
        // landing: Newton from the drag-free estimate
        let mut t = 2.0 * v0[1] / a;
        for _ in 0..100 {
            t -= z(t) / vz(t);
        }
        let x = big_u * t + (v0[0] - big_u) * tau * (1.0 - (-t / tau).exp());
        let vx = big_u + (v0[0] - big_u) * (-t / tau).exp();
        let t_apex = tau * ((v0[1] + a * tau) / (a * tau)).ln();
        let hop = fly(&p, cfg, &UniformWind(big_u), v0, 0.0).unwrap();
        assert!(rel(hop.flight_time, t) < tol, "{} vs {t}", hop.flight_time);
        assert!(rel(hop.length, x) < tol, "{} vs {x}", hop.length);
        assert!(
            rel(hop.height, z(t_apex)) < tol,
            "{} vs {}: {}",
            hop.height,
            z(t_apex),
            rel(hop.height, z(t_apex))
        );
        assert!(rel(hop.impact_velocity[0], vx) < tol);
        assert!(rel(hop.impact_velocity[1], vz(t)) < tol);
    }
}

#[test]
fn halving_the_tolerance_changes_the_hop_by_less_than_1e_6() {
    let (p, cfg, wind, _) = typical();
    for (speed, angle) in [(0.3, 60.0), (3.0, 25.0), (0.5, 120.0)] {
        let v = liftoff_velocity(speed, angle).unwrap();
        let a = fly(&p, &cfg, &wind, v, 0.0).unwrap();
        let half = TrajectoryConfig {
            rtol: cfg.rtol / 2.0,
            atol: cfg.atol / 2.0,
            ..cfg.clone()
        };
        let b = fly(&p, &half, &wind, v, 0.0).unwrap();
        assert!(
            rel(a.length, b.length) < 1e-6,
            "{speed} {angle}: {} vs {}",
            a.length,
            b.length
        );
        assert!(
            rel(a.impact_speed, b.impact_speed) < 1e-6,
            "{speed} {angle}"
        );
    }
    let v = liftoff_velocity(1.0, 40.0).unwrap();
    let a = fly(&p, &cfg, &wind, v, 0.0).unwrap();
    let half = TrajectoryConfig {
        rtol: cfg.rtol / 2.0,
        atol: cfg.atol / 2.0,
        ..cfg.clone()
    };
    let b = fly(&p, &half, &wind, v, 0.0).unwrap();
    assert!(
        rel(a.length, b.length) < 1e-6,
        "{} vs {}",
        a.length,
        b.length
    );
    // and the default is in fact accurate: against a much tighter reference
    let tight = TrajectoryConfig {
        rtol: 1e-13,
        atol: 1e-15,
        ..cfg.clone()
    };
    let r = fly(&p, &tight, &wind, v, 0.0).unwrap();
    assert!(
        rel(a.length, r.length) < 1e-6,
        "{} vs {}",
        a.length,
        r.length
    );
    assert!(rel(a.flight_time, r.flight_time) < 1e-6);
    assert!(rel(a.impact_speed, r.impact_speed) < 1e-6);
    // a typical hop of 250 um sand: cm long, about a tenth of a second, impact faster than lift-off
    // (in the clean log law, no grain feedback: ~36 cm, ~5 m/s at ~5 deg)
    assert!(a.length > 0.05 && a.length < 1.0, "{a:?}");
    assert!(
        a.impact_speed > 1.0 && a.impact_angle_deg > 2.0 && a.impact_angle_deg < 40.0,
        "{a:?}"
    );
    eprintln!(
        "{a:?}\n{b:?}\n{r:?}\nrel half {} rel ref {}",
        rel(a.length, b.length),
        rel(a.length, r.length)
    );
}

/// Composite Simpson over each step's equally spaced trace points.
fn simpson_drag_impulse(p: &Physics, wind: &LogLaw, trace: &[Sample], per_step: usize) -> [f64; 2] {
    let law = Drag::Cheng1997;
    let f = |s: &Sample| {
        let w = [
            trajectory::WindProfile::speed(wind, s.position[1]) - s.velocity[0],
            -s.velocity[1],
        ];
        drag_per_mass(p, &law, w)
    };
    let mut j = [0.0, 0.0];
    for chunk in trace.windows(per_step + 1).step_by(per_step) {
        let dt = (chunk[per_step].t - chunk[0].t) / per_step as f64;
        for (i, s) in chunk.iter().enumerate() {
            let c = if i == 0 || i == per_step {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            };
            let a = f(s);
            j[0] += c * dt / 3.0 * a[0];
            j[1] += c * dt / 3.0 * a[1];
        }
    }
    [p.grain_mass() * j[0], p.grain_mass() * j[1]]
}

#[test]
fn momentum_gain_is_the_time_integral_of_the_drag() {
    let (p, cfg, wind, v) = typical();
    let per_step = 64;
    let mut trace = Vec::new();
    let opts = FlyOptions {
        trace: Some(&mut trace),
        trace_points_per_step: per_step,
        ..Default::default()
    };
    let hop = fly_with(&p, &cfg, &wind, v, 0.0, opts).unwrap();
    assert_eq!(trace.len(), 1 + per_step * hop.steps);
    let j = simpson_drag_impulse(&p, &wind, &trace, per_step);
    // the drag impulse integrated with the state equals an independent
    // quadrature, to the integrator's tolerance relative to |J| (the vertical
    // impulse is a small difference of the ascent's and the descent's)
    let norm = hop.drag_impulse[0].hypot(hop.drag_impulse[1]);
    for i in 0..2 {
        assert!(
            (hop.drag_impulse[i] - j[i]).abs() < 1e-6 * norm,
            "{i}: {:?} vs {j:?}",
            hop.drag_impulse
        );
    }
    assert!(rel(hop.drag_impulse[0], j[0]) < 1e-6);
    // Newton's second law between lift-off and impact, with the impulse of
    // the independent quadrature (the hop's own impulse states would satisfy
    // these to rounding by construction): m (1 + C_M/s) dv = J - m g' T z_hat.
    let amf = p.added_mass_factor();
    let dvx = hop.impact_velocity[0] - v[0];
    let dvz = hop.impact_velocity[1] - v[1];
    let m = p.grain_mass();
    assert!(
        (m * amf * dvx - j[0]).abs() < 1e-6 * norm,
        "x: {} vs {}",
        m * amf * dvx,
        j[0]
    );
    let rhs = j[1] - m * p.reduced_gravity() * hop.flight_time;
    assert!(
        (m * amf * dvz - rhs).abs() < 1e-6 * norm,
        "z: {} vs {rhs}",
        m * amf * dvz
    );
    assert!(rel(hop.momentum_gain_x, m * dvx) < 1e-6);
    assert!(hop.momentum_gain_x > 0.0);
    // the trace ends at the landing
    let last = trace.last().unwrap();
    assert!(last.position[1].abs() < 1e-15 && rel(last.position[0], hop.length) < 1e-15);
}

#[test]
fn profile_integrals_equal_the_hop_totals() {
    let (p, cfg, wind, _) = typical();
    let rate = 1.0e4; // grains per m^2 per s
    let m = p.grain_mass();
    for cfg in [
        cfg.clone(),
        TrajectoryConfig {
            profile_spacing: trajectory::Spacing::Uniform,
            profile_top: 0.02,
            profile_bins: 7,
            ..cfg
        },
    ] {
        for (speed, angle) in [(1.0, 40.0), (0.3, 60.0), (2.0, 20.0)] {
            let v = liftoff_velocity(speed, angle).unwrap();
            let e = fly_ensemble(&p, &cfg, &wind, &[LiftoffSample::new(v)], rate, 0).unwrap();
            let hop = e.hops[0];
            let pr = &e.profiles;
            assert!(
                rel(pr.transport_rate(), rate * m * hop.length) < 1e-12,
                "{} vs {}",
                pr.transport_rate(),
                hop.length
            );
            assert!(rel(pr.mass_in_flight(), rate * m * hop.flight_time) < 1e-12);
            let tau = pr.grain_stress();
            assert!(rel(tau[0], rate * hop.momentum_gain_x) < 1e-12);
            assert!(
                rel(pr.number_flux_up[0], rate) < 1e-15
                    && rel(pr.number_flux_down[0], rate) < 1e-15
            );
            // every edge below the apex is crossed once each way, none above
            for (k, &z) in pr.edges.iter().enumerate() {
                let n = if z < hop.height { rate } else { 0.0 };
                assert_eq!(pr.number_flux_up[k], n, "edge {k} at {z}");
                assert_eq!(pr.number_flux_down[k], n, "edge {k} at {z}");
            }
            // descending grains are faster: tau_g >= 0 at every edge, decreasing to 0 above the apex
            assert!(tau.iter().all(|&t| t >= 0.0), "{tau:?}");
            assert!(
                e.summary.transport_rate > 0.0
                    && rel(e.summary.transport_rate, pr.transport_rate()) < 1e-12
            );
        }
    }
}

#[test]
fn ensembles_are_bit_identical_for_any_thread_count() {
    let (p, cfg, wind, _) = typical();
    let samples = trajectory::sample_liftoffs(300, 0.8, 45.0, 30.0, 7).unwrap();
    let turb = TrajectoryConfig {
        turbulence: TurbulenceModel::RandomWalk,
        ..cfg.clone()
    };
    for cfg in [cfg, turb] {
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| fly_ensemble(&p, &cfg, &wind, &samples, 2.0e3, 11).unwrap())
        };
        let a = run(1);
        for threads in [2, 3] {
            let b = run(threads);
            let bits = |e: &trajectory::Ensemble| {
                let mut v: Vec<u64> = e
                    .hops
                    .iter()
                    .flat_map(|h| [h.length.to_bits(), h.impact_speed.to_bits()])
                    .collect();
                v.extend(e.profiles.concentration.iter().map(|x| x.to_bits()));
                v.extend(e.profiles.mass_flux.iter().map(|x| x.to_bits()));
                v.extend(e.profiles.grain_stress().iter().map(|x| x.to_bits()));
                v
            };
            assert_eq!(
                bits(&a),
                bits(&b),
                "{threads} threads, {:?}",
                cfg.turbulence
            );
            assert_eq!(a, b);
        }
    }
}

#[test]
fn ensembles_without_profiles_fly_the_same_hops() {
    // the tally only reads the dense output of each step: leaving it out
    // must not change a hop, its summary, or the random streams
    let (p, cfg, wind, _) = typical();
    let mut samples = trajectory::sample_liftoffs(150, 0.8, 45.0, 30.0, 5).unwrap();
    for (k, s) in samples.iter_mut().enumerate() {
        s.spin = 200.0 * (k % 7) as f64;
        s.weight = 1.0 + (k % 3) as f64;
    }
    let turb = TrajectoryConfig {
        turbulence: TurbulenceModel::RandomWalk,
        ..cfg.clone()
    };
    let magnus = TrajectoryConfig {
        magnus: true,
        ..cfg.clone()
    };
    for cfg in [cfg, turb, magnus] {
        let full = fly_ensemble(&p, &cfg, &wind, &samples, 3.0e3, 9).unwrap();
        let (hops, summary) =
            trajectory::fly_ensemble_hops(&p, &cfg, &wind, &samples, 3.0e3, 9).unwrap();
        assert_eq!(
            hops, full.hops,
            "{:?}, magnus {}",
            cfg.turbulence, cfg.magnus
        );
        assert_eq!(summary, full.summary);
        assert!(summary.transport_rate > 0.0);
    }
}

#[test]
fn turbulence_needs_a_stream_and_changes_the_hops() {
    let (p, cfg, wind, v) = typical();
    let turb = TrajectoryConfig {
        turbulence: TurbulenceModel::RandomWalk,
        ..cfg.clone()
    };
    assert_eq!(
        fly(&p, &turb, &wind, v, 0.0).unwrap_err(),
        TrajectoryError::TurbulenceNeedsRng
    );
    let samples = vec![LiftoffSample::new(v); 200];
    let calm = fly_ensemble(&p, &cfg, &wind, &samples, 1.0, 3).unwrap();
    let gusty = fly_ensemble(&p, &turb, &wind, &samples, 1.0, 3).unwrap();
    let lengths: Vec<f64> = gusty.hops.iter().map(|h| h.length).collect();
    let spread = lengths.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
        - lengths.iter().cloned().fold(f64::INFINITY, f64::min);
    assert!(spread > 0.1 * calm.summary.length, "{spread}");
    assert!(calm.hops.iter().all(|h| h.length == calm.hops[0].length));
    // bookkeeping holds with turbulence too
    let m = p.grain_mass();
    assert!(rel(gusty.profiles.transport_rate(), m * gusty.summary.length) < 1e-12);
}

#[test]
fn magnus_lift_raises_a_forward_spinning_grain() {
    let (p, cfg, wind, v) = typical();
    let plain = fly(&p, &cfg, &wind, v, 500.0).unwrap();
    let still = fly(&p, &cfg, &wind, v, 0.0).unwrap();
    assert_eq!(
        (plain.length, plain.height),
        (still.length, still.height),
        "spin ignored without magnus"
    );
    let magnus = TrajectoryConfig {
        magnus: true,
        ..cfg
    };
    let up = fly(&p, &magnus, &wind, v, 500.0).unwrap();
    let down = fly(&p, &magnus, &wind, v, -500.0).unwrap();
    assert!(
        up.height > plain.height && down.height < plain.height,
        "{} {} {}",
        up.height,
        plain.height,
        down.height
    );
    assert_eq!(
        fly(&p, &magnus, &wind, v, 0.0).unwrap().length,
        plain.length
    );
}

#[test]
fn the_grains_slow_the_wind_they_fly_in() {
    let (p, cfg, wind, _) = typical();
    let samples = trajectory::sample_liftoffs(200, 0.8, 45.0, 30.0, 1).unwrap();
    let e = fly_ensemble(&p, &cfg, &wind, &samples, 5.0e3, 0).unwrap();
    let tau = e.profiles.grain_stress();
    let w = ModifiedWind::new(
        0.4,
        p.von_karman,
        wind.z0,
        p.fluid_density,
        &e.profiles.edges,
        &tau,
    )
    .unwrap();
    use trajectory::WindProfile;
    for z in [1e-4, 1e-3, 1e-2, 0.1] {
        assert!(w.speed(z) < wind.speed(z), "z = {z}");
    }
    // far above the grains the shear is u* again: the profiles are parallel
    let (a, b) = (
        w.speed(0.5) - w.speed(0.25),
        wind.speed(0.5) - wind.speed(0.25),
    );
    assert!(rel(a, b) < 1e-9, "{a} vs {b}");
    let slow = fly(&p, &cfg, &w, liftoff_velocity(1.0, 40.0).unwrap(), 0.0).unwrap();
    let fast = fly(&p, &cfg, &wind, liftoff_velocity(1.0, 40.0).unwrap(), 0.0).unwrap();
    assert!(slow.length < fast.length);
}

#[test]
fn bad_input_gives_a_clear_error() {
    let (p, cfg, wind, v) = typical();
    let msg = |e: TrajectoryError| e.to_string();
    assert!(msg(LogLaw::new(-0.4, 0.4, 1e-5).unwrap_err()).contains("u_star"));
    assert!(msg(liftoff_velocity(f64::NAN, 40.0).unwrap_err()).contains("liftoff speed"));
    assert!(msg(liftoff_velocity(f64::INFINITY, 40.0).unwrap_err()).contains("liftoff speed"));
    assert!(msg(liftoff_velocity(-1.0, 40.0).unwrap_err()).contains("liftoff speed"));
    for angle in [0.0, 180.0, -10.0, 200.0, f64::NAN] {
        assert!(
            msg(liftoff_velocity(1.0, angle).unwrap_err()).contains("liftoff angle"),
            "{angle}"
        );
    }
    assert!(msg(fly(&p, &cfg, &wind, [1.0, -0.1], 0.0).unwrap_err()).contains("liftoff angle"));
    assert!(
        msg(fly(&p, &cfg, &wind, [f64::NAN, 1.0], 0.0).unwrap_err()).contains("liftoff velocity x")
    );
    let bad = TrajectoryConfig {
        rtol: -1.0,
        ..cfg.clone()
    };
    assert!(msg(fly(&p, &bad, &wind, v, 0.0).unwrap_err()).contains("trajectory.rtol"));
    let e = fly_ensemble(&p, &cfg, &wind, &[LiftoffSample::new(v)], -1.0, 0).unwrap_err();
    assert!(msg(e).contains("liftoff_rate"));
    let e = fly_ensemble(
        &p,
        &cfg,
        &wind,
        &[LiftoffSample::new(v), LiftoffSample::new([1.0, -1.0])],
        1.0,
        0,
    )
    .unwrap_err();
    assert!(msg(e).contains("sample 1"));
}
