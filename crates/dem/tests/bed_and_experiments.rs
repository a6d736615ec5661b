//! Beds and experiments on small systems: settled beds are static and pack
//! like random disk / sphere packings; shielding factors inside a real run;
//! mobility rises with the Shields number; results do not depend on the
//! thread count; unstable runs stop with a diagnostic; bad config values are
//! rejected by name; the fixed-bed calibration meets its target and the
//! analytic head-on bounce off a fixed grain.
//!
//! Beds are small (tens of grains) so the whole file runs in well under a
//! minute in release on two cores.

use aeolian_core::Physics;
use dem::bed::{Bed, prepare_many};
use dem::config::DemConfig;
use dem::contact::{damping_ratio_of_restitution_clamped, restitution_clamped};
use dem::experiments::calibrate::{calibrate, fixed_bed_bounce};
use dem::experiments::impact::{ImpactSpec, run_impact, sim_from_bed};
use dem::experiments::mobility::{critical_shields, mobility};
use dem::fluid::bed_drag_to_weight;
use dem::setup::{empty_sim, run_params, wind};
use dem::shielding::uncovered_interval_fraction;
use dem::sim::{Sim, Unstable};
use dem::space::Vect;

/// Seed of every bed of this file.
const SEED: u64 = 2024;

/// Bounds of the packing fraction of a settled monodisperse frictional
/// (`mu = 0.5`) bed. 2D: random disk packings lie between random loose
/// packing of frictional disks (~0.77-0.78) and random close packing of
/// frictionless disks (~0.84); a partly crystallised bed would exceed 0.86.
/// 3D: random loose packing of frictional spheres (~0.55) to random close
/// packing (~0.64).
const PACKING_2D: (f64, f64) = (0.76, 0.85);
const PACKING_3D: (f64, f64) = (0.55, 0.64);

/// A small 2D config: a bed `width` D long with `layers` layers.
fn small(width: f64, layers: usize) -> DemConfig {
    let mut c = DemConfig::default();
    c.bed.width = width;
    c.bed.layers = layers;
    c.impact.duration = 0.5;
    c
}

/// Restart `bed` in a still fluid, run it for `time` sqrt(D/g), and return
/// the largest speed at the end [sqrt(gD)] and the largest displacement [D].
fn rerun_still<const D: usize>(
    bed: &Bed<D>,
    cfg: &DemConfig,
    p: &Physics,
    time: f64,
) -> (f64, f64) {
    let rp = run_params(cfg, p).unwrap();
    let mut sim = sim_from_bed(bed, cfg, p, &rp, false);
    sim.init_forces();
    let steps = (time * p.time_scale() / rp.dt).round() as u64;
    sim.run(steps).unwrap();
    let mut dmax: f64 = 0.0;
    for i in 0..bed.pos.len() {
        let mut dx = sim.pos(i) - bed.pos[i];
        for a in 0..D - 1 {
            dx[a] -= (dx[a] / bed.period[a]).round() * bed.period[a];
        }
        dmax = dmax.max(dx.norm());
    }
    (sim.max_speed() / p.speed_scale(), dmax / p.diameter)
}

#[test]
fn settled_2d_bed_is_static_and_packs_like_random_disks() {
    let p = Physics::default();
    let cfg = small(20.0, 6);
    let beds = prepare_many::<2>(&cfg, &p, SEED, 2).unwrap();
    for (b, bed) in beds.iter().enumerate() {
        let s = bed.summary(&p);
        eprintln!("2D bed {b}: {s:?}");
        assert_eq!(s.grains, 120);
        assert!(s.max_speed < cfg.bed.settle_speed, "bed {b}: {s:?}");
        assert!(
            s.packing_fraction > PACKING_2D.0 && s.packing_fraction < PACKING_2D.1,
            "bed {b}: packing fraction {}",
            s.packing_fraction
        );
        // the surface lies about `layers` mean layer heights above the floor
        assert!(s.surface_height > 5.0 && s.surface_height < 9.0, "{s:?}");
        // restarted with its contact history, it stays put
        let (v, moved) = rerun_still(bed, &cfg, &p, 0.1);
        assert!(v < cfg.bed.settle_speed, "bed {b}: speed {v} after restart");
        assert!(
            moved < 1e-3,
            "bed {b}: a grain moved {moved} D after restart"
        );
    }
}

#[test]
fn settled_3d_bed_is_static_and_packs_like_random_spheres() {
    let p = Physics::default();
    let mut cfg = DemConfig {
        dimension: 3,
        ..DemConfig::default()
    };
    cfg.bed.width = 6.0;
    cfg.bed.span = 6.0;
    cfg.bed.layers = 4;
    let bed = &prepare_many::<3>(&cfg, &p, SEED, 1).unwrap()[0];
    let s = bed.summary(&p);
    eprintln!("3D bed: {s:?}");
    assert_eq!(s.grains, 144);
    assert!(s.max_speed < cfg.bed.settle_speed, "{s:?}");
    assert!(
        s.packing_fraction > PACKING_3D.0 && s.packing_fraction < PACKING_3D.1,
        "packing fraction {}",
        s.packing_fraction
    );
}

/// A still-fluid 2D run on a 20 D periodic box with a wind of `shields`
/// (surface at z = 1 D).
fn box_sim(cfg: &DemConfig, p: &Physics, shields: f64) -> Sim<2> {
    let rp = run_params(cfg, p).unwrap();
    let mut sim: Sim<2> = empty_sim(cfg, p, &rp, [20.0 * p.diameter, 0.0]);
    sim.set_wind(Some(wind(cfg, p, shields, p.diameter)));
    sim
}

fn add(sim: &mut Sim<2>, p: &Physics, x: f64, z: f64, fixed: bool) -> usize {
    let d = p.diameter;
    sim.add_grain(
        Vect::<2>::new(x * d, z * d),
        0.5 * d,
        p.grain_density,
        p.added_mass_factor(),
        fixed,
    )
}

/// Overlap of a resting contact in the configurations below [D].
const REST_OVERLAP: f64 = 1e-4;

/// Windless builds skip the shielding search; a wind on the bed set after
/// them rebuilds the list, and its factors are those of a run that had the
/// wind from the start.
#[test]
fn a_wind_set_after_a_windless_build_gets_its_shielding() {
    let p = Physics::default();
    let cfg = small(20.0, 6);
    let bed = &prepare_many::<2>(&cfg, &p, SEED, 1).unwrap()[0];
    let rp = run_params(&cfg, &p).unwrap();
    let w = wind(&cfg, &p, 0.05, bed.surface);
    let mut late = sim_from_bed(bed, &cfg, &p, &rp, false);
    late.init_forces();
    let rebuilds = late.rebuilds();
    late.set_wind(Some(w));
    late.init_forces();
    assert_eq!(late.rebuilds(), rebuilds + 1, "the wind forces a rebuild");
    let mut early = sim_from_bed(bed, &cfg, &p, &rp, false);
    early.set_wind(Some(w));
    early.init_forces();
    let mut exposed = 0;
    for i in 0..early.len() {
        assert_eq!(late.shielding(i), early.shielding(i), "grain {i}");
        exposed += usize::from(early.shielding(i).0 > 0.0);
    }
    assert!(exposed > 0, "some grains feel the wind");
}

#[test]
fn shielding_factors_inside_a_run() {
    let p = Physics::default();
    // the analytic configurations below are laid out for a shielding radius
    // of 1.5 D between centres; the prepared bed further down uses the default
    let mut cfg = DemConfig::default();
    cfg.fluid.shielding_radius = 1.5;
    let tau = 0.05;
    let bed_drag = bed_drag_to_weight(0.4, 8.5, tau) * p.grain_mass() * p.reduced_gravity();

    // isolated: a grain resting on one fixed floor grain; the floor grains
    // are 1.6 D apart, so no other grain lies within the shielding radius
    let mut sim = box_sim(&cfg, &p, tau);
    for k in 0..12 {
        add(&mut sim, &p, 0.8 + 1.6 * k as f64, 0.5, true);
    }
    let i = add(&mut sim, &p, 0.8 + 1.6 * 5.0, 1.5 - REST_OVERLAP, false);
    sim.init_forces();
    assert_eq!(sim.contacts(i), 1);
    assert_eq!((sim.shielding(i).0, sim.shielding(i).1), (1.0, 1.0));
    // the engine applies the full seed-paper drag (the resting contact is
    // vertical, so it adds nothing along x)
    assert!((sim.force(i)[0] - bed_drag).abs() < 1e-12 * bed_drag);

    // the same grain in the pocket of two touching floor grains: the upwind
    // floor grain hides the bottom of its chord up to the floor top (z = D),
    // and the centre sits sqrt(3)/2 D above the floor centres, so
    // eps_D = (z_c + D/2 - D) / D = sqrt(3)/2
    let mut sim = box_sim(&cfg, &p, tau);
    for k in 0..20 {
        add(&mut sim, &p, 0.5 + k as f64, 0.5, true);
    }
    let h = 0.5 + 0.75f64.sqrt();
    let i = add(&mut sim, &p, 10.0, h, false);
    sim.init_forces();
    assert!(
        (sim.shielding(i).0 - 0.75f64.sqrt()).abs() < 1e-12,
        "{}",
        sim.shielding(i).0
    );
    assert_eq!(sim.shielding(i).1, 1.0);

    // half hidden: an upwind neighbour 1.2 D upstream and 0.5 D higher
    // covers the upper half of the chord (and is too far aside to hide it
    // from above)
    let mut sim = box_sim(&cfg, &p, tau);
    let i = add(&mut sim, &p, 10.0, 1.5 - REST_OVERLAP, false);
    add(&mut sim, &p, 10.0, 0.5, true);
    add(&mut sim, &p, 8.8, 2.0 - REST_OVERLAP, true);
    sim.init_forces();
    assert!(
        (sim.shielding(i).0 - 0.5).abs() < 1e-12,
        "{}",
        sim.shielding(i).0
    );
    assert_eq!(sim.shielding(i).1, 1.0);
    assert!((sim.force(i)[0] - 0.5 * bed_drag).abs() < 1e-9 * bed_drag);

    // buried: neighbours upwind at the same height and straight above
    let mut sim = box_sim(&cfg, &p, tau);
    let i = add(&mut sim, &p, 10.0, 1.5, false);
    add(&mut sim, &p, 9.0, 1.5, true);
    add(&mut sim, &p, 10.0, 2.5, true);
    add(&mut sim, &p, 10.0, 0.5, true);
    sim.init_forces();
    assert_eq!((sim.shielding(i).0, sim.shielding(i).1), (0.0, 0.0));

    // in a prepared bed (periodic, 120 grains) the engine's factors are the
    // definition evaluated by brute force over minimum images, and the
    // surface grains are the exposed ones
    let bcfg = small(20.0, 6);
    let bed = &prepare_many::<2>(&bcfg, &p, SEED, 1).unwrap()[0];
    let rp = run_params(&bcfg, &p).unwrap();
    let mut sim = sim_from_bed(bed, &bcfg, &p, &rp, false);
    sim.set_wind(Some(wind(&bcfg, &p, tau, bed.surface)));
    sim.init_forces();
    let (d, l) = (p.diameter, bed.period[0]);
    let radius = bcfg.fluid.shielding_radius * d;
    let (mut surface_sum, mut surface_n, mut deep_sum, mut deep_n) = (0.0, 0, 0.0, 0);
    for i in 0..sim.len() {
        if bed.fixed[i] {
            continue;
        }
        let (mut upwind, mut above) = (vec![], vec![]);
        for j in 0..sim.len() {
            let mut dx = sim.pos(j)[0] - sim.pos(i)[0];
            dx -= (dx / l).round() * l;
            let dz = sim.pos(j)[1] - sim.pos(i)[1];
            if j == i || dx * dx + dz * dz >= radius * radius {
                continue;
            }
            if dx < 0.0 {
                upwind.push((sim.pos(j)[1], sim.radius(j)));
            }
            if dz > 0.0 {
                above.push((sim.pos(i)[0] + dx, sim.radius(j)));
            }
        }
        let ed = uncovered_interval_fraction(sim.pos(i)[1], sim.radius(i), &mut upwind);
        let el = uncovered_interval_fraction(sim.pos(i)[0], sim.radius(i), &mut above);
        assert!(
            (sim.shielding(i).0 - ed).abs() < 1e-12,
            "grain {i}: {} vs {ed}",
            sim.shielding(i).0
        );
        assert!(
            (sim.shielding(i).1 - el).abs() < 1e-12,
            "grain {i}: {} vs {el}",
            sim.shielding(i).1
        );
        let depth = (bed.surface - sim.pos(i)[1]) / d;
        if depth < SURFACE_LAYER {
            surface_sum += ed;
            surface_n += 1;
        } else if depth > DEEP {
            deep_sum += ed;
            deep_n += 1;
        }
    }
    let (surface_mean, deep_mean) = (surface_sum / surface_n as f64, deep_sum / deep_n as f64);
    eprintln!(
        "mean eps_D: surface {surface_mean:.3} ({surface_n}), deep {deep_mean:.3} ({deep_n})"
    );
    assert!(surface_mean > 2.0 * deep_mean);
    // with the default shielding radius (1.5 D between surfaces) the buried
    // grains are shielded: the deep grains carry < 2% of the surface grains'
    // mean exposure (docs/model.md §1.6: "buried grains get zero automatically")
    assert!(surface_mean > 0.1, "surface grains exposed: {surface_mean}");
    assert!(
        deep_mean < 0.02 * surface_mean,
        "deep grains exposed: {deep_mean} vs {surface_mean}"
    );
}

/// Grains whose centre lies less than this below the surface form the
/// surface layer \[D\].
const SURFACE_LAYER: f64 = 0.8;
/// Grains whose centre lies more than this below the surface are deep \[D\].
const DEEP: f64 = 2.0;

#[test]
fn mobility_is_zero_without_wind_and_rises_with_shields() {
    let p = Physics::default();
    let mut cfg = small(12.0, 3);
    cfg.mobility.duration = 1.5;
    let bed = &prepare_many::<2>(&cfg, &p, SEED, 1).unwrap()[0];
    let sweep = [0.0, 0.1];
    let m: Vec<_> = sweep
        .iter()
        .map(|&s| mobility(bed, s, &cfg, &p).unwrap())
        .collect();
    eprintln!("mobility: {m:?}");
    assert_eq!(m[0].moved, 0);
    assert_eq!(m[0].probability, 0.0);
    assert!(m[1].moved > 0, "nothing moved at tau* = 0.1");
    // P = N / (T L), L in D and T in sqrt(D/g)
    let expected = m[1].moved as f64 / (cfg.mobility.duration * cfg.bed.width);
    assert!((m[1].probability - expected).abs() < 1e-15);
    let prob: Vec<f64> = m.iter().map(|r| r.probability).collect();
    assert_eq!(critical_shields(&sweep, &prob), Some(0.1));
}

/// Beds and a few impacts (with wind, on two beds) under a pool of `threads`.
fn beds_and_impacts(
    threads: usize,
) -> (Vec<Bed<2>>, Vec<dem::experiments::impact::ImpactOutcome<2>>) {
    use rayon::prelude::*;
    let p = Physics::default();
    let mut cfg = small(12.0, 3);
    cfg.impact.prerelax = 0.1;
    cfg.impact.duration = 0.4;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let beds = prepare_many::<2>(&cfg, &p, SEED, 2).unwrap();
        let outs = (0..3)
            .into_par_iter()
            .map(|r| {
                let spec = ImpactSpec {
                    speed: 15.0,
                    angle: 20.0,
                    shields: 0.02,
                    aim_x: 0.2 + 0.25 * r as f64,
                    aim_y: 0.5,
                };
                run_impact(&beds[r % 2], &spec, &cfg, &p, None, None)
                    .unwrap()
                    .0
            })
            .collect();
        (beds, outs)
    })
}

fn bits<const D: usize>(v: &[Vect<D>]) -> Vec<u64> {
    v.iter()
        .flat_map(|x| x.iter().map(|c| c.to_bits()))
        .collect()
}

#[test]
fn results_are_bit_identical_for_one_and_two_threads() {
    let (b1, o1) = beds_and_impacts(1);
    let (b2, o2) = beds_and_impacts(2);
    assert_ne!(
        bits(&b1[0].pos),
        bits(&b1[1].pos),
        "beds 0 and 1 are the same"
    );
    for (x, y) in b1.iter().zip(&b2) {
        assert_eq!(bits(&x.pos), bits(&y.pos));
        assert_eq!(x.surface.to_bits(), y.surface.to_bits());
        assert_eq!(x.history, y.history);
    }
    let mut any_liftoff = false;
    for (x, y) in o1.iter().zip(&o2) {
        assert_eq!(x.steps, y.steps);
        assert_eq!(x.ejecta.len(), y.ejecta.len());
        assert_eq!(x.rebound.is_some(), y.rebound.is_some());
        let lift = |o: &dem::experiments::impact::ImpactOutcome<2>| -> Vec<Vect<2>> {
            o.rebound
                .iter()
                .chain(&o.ejecta)
                .map(|l| l.velocity)
                .collect()
        };
        assert_eq!(bits(&lift(x)), bits(&lift(y)));
        any_liftoff |= x.rebound.is_some() || !x.ejecta.is_empty();
    }
    assert!(any_liftoff, "no impact produced a lift-off: {o1:?}");
}

#[test]
fn soft_springs_overlap_and_the_run_stops_with_a_diagnostic() {
    let p = Physics::default();
    // head-on at 2 x 10 sqrt(gD) on springs 4e4 times softer than the paper's:
    // the largest overlap v_rel sqrt(m_eff / k_n) = 20 sqrt(0.5 / 1e4) D = 0.14 D
    let cfg = DemConfig {
        stiffness: 1e4,
        ..DemConfig::default()
    };
    let rp = run_params(&cfg, &p).unwrap();
    let mut sim: Sim<2> = empty_sim(&cfg, &p, &rp, [50.0 * p.diameter, 0.0]);
    sim.set_reduced_gravity(0.0);
    let a = add(&mut sim, &p, 10.0, 10.0, false);
    let b = add(&mut sim, &p, 11.2, 10.0, false);
    let v = 10.0 * p.speed_scale();
    sim.set_vel(a, dem::space::unit(0) * v);
    sim.set_vel(b, dem::space::unit(0) * -v);
    sim.init_forces();
    let err = sim.run(1_000_000).unwrap_err();
    match err {
        Unstable::Overlap {
            step,
            i,
            j,
            overlap,
            limit,
            ..
        } => {
            assert!(step > 0, "the grains started apart");
            assert_eq!((i, j), (a, b));
            assert!(overlap > limit && limit == cfg.max_overlap);
            // caught within a step: the overlap grows by v_rel dt per step
            let per_step = 2.0 * v * rp.dt / p.diameter;
            assert!(overlap < limit + per_step, "detected late: {overlap} D");
        }
        other => panic!("expected an overlap, got {other:?}"),
    }
    assert!(err.to_string().contains("dem.steps_per_contact"), "{err}");

    // two grains placed 10% D into each other at speed: stopped at once
    let mut sim: Sim<2> = empty_sim(&cfg, &p, &rp, [50.0 * p.diameter, 0.0]);
    let a = add(&mut sim, &p, 10.0, 10.0, false);
    add(&mut sim, &p, 10.9, 10.0, false);
    sim.set_vel(a, dem::space::unit(0) * v);
    sim.init_forces();
    assert!(matches!(sim.step(), Err(Unstable::Overlap { step: 0, .. })));
}

#[test]
fn non_finite_states_stop_the_run() {
    let p = Physics::default();
    let cfg = small(12.0, 3);
    let bed = &prepare_many::<2>(&cfg, &p, SEED, 1).unwrap()[0];
    let rp = run_params(&cfg, &p).unwrap();
    let k = bed.fixed.iter().position(|f| !f).unwrap() + 3;
    for bad in [f64::NAN, f64::INFINITY] {
        let mut sim = sim_from_bed(bed, &cfg, &p, &rp, false);
        sim.init_forces();
        sim.run(10).unwrap();
        {
            let mut u = sim.vel(k);
            u[1] = bad;
            sim.set_vel(k, u);
        }
        match sim.run(10) {
            Err(Unstable::NotFinite { i, step, .. }) => {
                assert_eq!((i, step), (k, 10), "{bad}");
            }
            other => panic!("{bad}: expected NotFinite, got {other:?}"),
        }
    }
}

#[test]
fn bad_config_values_are_rejected_by_name() {
    let p = Physics::default();
    let field = |c: &DemConfig| c.validate(&p).unwrap_err().field;
    let d = DemConfig::default();
    assert!(d.validate(&p).is_ok());
    for (e, ok) in [(0.1, false), (0.2, true), (1.0, true), (1.01, false)] {
        let c = DemConfig {
            restitution: e,
            ..d.clone()
        };
        assert_eq!(c.validate(&p).is_ok(), ok, "restitution {e}");
        if !ok {
            assert_eq!(field(&c), "dem.restitution");
        }
    }
    let c = DemConfig {
        friction: -0.1,
        ..d.clone()
    };
    assert_eq!(field(&c), "dem.friction");
    let c = DemConfig {
        friction: f64::NAN,
        ..d.clone()
    };
    assert_eq!(field(&c), "dem.friction");
    let c = DemConfig {
        steps_per_contact: 10.0,
        ..d.clone()
    };
    assert_eq!(field(&c), "dem.steps_per_contact");
    let mut c = d.clone();
    c.mobility.shields = vec![0.02, 0.01];
    assert!(
        field(&c).starts_with("dem.mobility.shields"),
        "{}",
        field(&c)
    );
    let mut c = d.clone();
    c.bed.layers = 0;
    assert_eq!(field(&c), "dem.bed.layers");

    // a time step above 1/20 of the contact duration
    let rp = run_params(&d, &p).unwrap();
    let limit = rp.contact_time / 20.0;
    let ok = DemConfig {
        time_step: 0.99 * limit,
        ..d.clone()
    };
    assert_eq!(run_params(&ok, &p).unwrap().dt, 0.99 * limit);
    let bad = DemConfig {
        time_step: 1.01 * limit,
        ..d.clone()
    };
    assert_eq!(run_params(&bad, &p).unwrap_err().field, "dem.time_step");
    assert_eq!(field(&bad), "dem.time_step");
    assert!(ok.validate(&p).is_ok());

    // the physics section names its fields too
    let bad = Physics {
        diameter: -2.5e-4,
        ..Physics::default()
    };
    assert_eq!(bad.validate().unwrap_err().field, "physics.diameter");
}

#[test]
fn head_on_bounce_off_a_fixed_grain_matches_the_oscillator() {
    // a grain dropped straight onto one fixed grain: a pair of effective
    // mass m (1 + C_M/s) (the fixed grain does not move), twice the binary
    // pair's, so with the binary pair's dashpot the damping ratio is
    // zeta_b / sqrt(2) and e_fixed = e_clamped(zeta_b / sqrt(2))
    let p = Physics::default();
    let d = p.diameter;
    let cfg = DemConfig::default();
    let bed = Bed::<2> {
        pos: vec![Vect::<2>::new(5.0 * d, 0.5 * d)],
        radius: vec![0.5 * d],
        fixed: vec![true],
        period: [10.0 * d, 0.0],
        surface: d,
        max_speed: 0.0,
        history: vec![],
    };
    // velocity Verlet evaluates the dashpot with the half-step velocity: a
    // first-order error in dt, 0.15% at e_b = 0.8 with the default 32 steps
    // per contact, 1.2% at e_b = 0.5, shrinking with the step
    let mut err_at = vec![];
    for (e_b, speed, steps, tol) in [
        (0.8, 10.0, 32.0, 3e-3),
        (0.8, 3.0, 32.0, 3e-3),
        (0.95, 20.0, 32.0, 3e-3),
        (0.5, 10.0, 32.0, 1.5e-2),
        (0.5, 10.0, 128.0, 3e-3),
    ] {
        let c = DemConfig {
            restitution: e_b,
            steps_per_contact: steps,
            ..cfg.clone()
        };
        let rp = run_params(&c, &p).unwrap();
        let spec = ImpactSpec {
            speed,
            angle: 90.0,
            shields: 0.0,
            aim_x: 0.5,
            aim_y: 0.5,
        };
        let e = fixed_bed_bounce(&bed, &spec, &c, &p, &rp).unwrap().unwrap();
        let zeta_b = damping_ratio_of_restitution_clamped(e_b);
        let exact = restitution_clamped(zeta_b / 2f64.sqrt());
        let err = (e - exact).abs() / exact;
        eprintln!(
            "fixed grain: e_b = {e_b}, V = {speed}, {steps} steps/contact: {e:.5} vs {exact:.5}"
        );
        assert!(err < tol, "e_b = {e_b}, V = {speed}: {e} vs {exact}");
        assert!(e > e_b);
        if e_b == 0.5 {
            err_at.push(err);
        }
    }
    assert!(
        err_at[1] < 0.5 * err_at[0],
        "no convergence in dt: {err_at:?}"
    );
}

#[test]
fn calibration_meets_the_fixed_bed_target() {
    let p = Physics::default();
    let cfg = small(12.0, 3);
    let bed = &prepare_many::<2>(&cfg, &p, SEED, 1).unwrap()[0];
    let c = calibrate(bed, &cfg, &p).unwrap();
    eprintln!("calibration: {c:?}");
    let k = &cfg.calibrate;
    assert!(
        (c.fixed_bed_restitution - k.target).abs() <= k.tolerance,
        "{c:?}"
    );
    assert!(c.binary_restitution > 0.2 && c.binary_restitution < 1.0);
    // gamma_n is the binary pair's dashpot for that restitution
    let law = dem::setup::contact_law(
        &DemConfig {
            restitution: c.binary_restitution,
            ..cfg.clone()
        },
        &p,
    );
    assert_eq!(c.gamma_n, law.gamma_n);
    // and the fixed-bed restitution it reports is reproduced
    let (e, n) = dem::experiments::calibrate::fixed_bed_restitution(
        bed,
        &DemConfig {
            restitution: c.binary_restitution,
            ..cfg.clone()
        },
        &p,
    )
    .unwrap();
    assert_eq!(e, c.fixed_bed_restitution);
    assert_eq!(n, k.impacts);
}
