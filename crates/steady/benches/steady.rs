//! The figures of issue 9's steady-state goals, on the default config and
//! the shipped DEM table (`data/splash_table.h5`), one thread unless named:
//!
//! * `steady/point u*=0.3` and `steady/point u*=0.5`: one steady state
//!   (clean stage, coupled stage, stationarity check), without the threshold;
//! * `steady/impact threshold`: the bisection for `u*_it`;
//! * `steady/20-point Q(u*) + thresholds, 2 threads`: what `aeolian run`
//!   does for a 20-point curve (the fluid threshold is closed-form).
//!
//! Run with `cargo bench -p steady`; the hop rate is `cargo bench -p
//! trajectory` (`ensemble/1000 hops + profiles, 1 thread`).

use std::hint::black_box;

use aeolian_core::Physics;
use criterion::{Criterion, criterion_group, criterion_main};
use steady::{Problem, SteadyConfig, impact_threshold};
use trajectory::TrajectoryConfig;

fn bench(c: &mut Criterion) {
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
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let (one, two) = (pool(1), pool(2));
    let mut g = c.benchmark_group("steady");
    g.sample_size(10);
    for u in [0.3, 0.5] {
        g.bench_function(format!("point u*={u}"), |b| {
            b.iter(|| one.install(|| p.steady_state(black_box(u)).unwrap()))
        });
    }
    g.bench_function("impact threshold", |b| {
        b.iter(|| one.install(|| impact_threshold(black_box(&p)).unwrap()))
    });
    let u_stars: Vec<f64> = (0..20).map(|i| 0.15 + 0.025 * i as f64).collect();
    g.bench_function("20-point Q(u*) + thresholds, 2 threads", |b| {
        b.iter(|| {
            two.install(|| {
                let th = impact_threshold(&p).unwrap();
                let ft = steady::fluid_threshold(&physics, cfg.critical_shields);
                let states = steady::sweep(&p, black_box(&u_stars)).unwrap();
                (th, ft, states)
            })
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
