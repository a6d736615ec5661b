//! The cost of splash-table impacts, in impacts per CPU-second and in
//! particle-steps per CPU-second:
//!
//! * the wide table's kind of impact: `configs/table_wide.toml`'s `[dem]`
//!   (the default 40 D x 6-layer 2D bed, `k_n = 4e6 m g'/D`, impacts
//!   ending 2 sqrt(D/g) after the release at the latest; only the config is
//!   read, its table `data/splash_table_wide.h5` is no longer shipped:
//!   data/README.md), on the table
//!   build's first bed (`dem::bed::prepare_many` with seed 1, settled as the
//!   table's beds are), with the wind's control run of that bed done once
//!   beforehand (the table shares it among a bed's impacts);
//! * one iteration = [`AIMS`] impacts at `V = 20 sqrt(gD)`, `alpha = 12
//!   deg`, `tau* = 0.02`, aimed at evenly spaced points of the bed (an
//!   impact's cost depends strongly on where it lands: a trapped impactor
//!   the wind keeps rolling runs to the time cap);
//! * `impact_table/v20_a12_s002`: throughput 1 element = 1 impact, so the
//!   reported `elem/s` are impacts per CPU-second;
//! * `impact_table/v20_a12_s002_particle_steps`: the same impacts with
//!   throughput = their mobile grains x steps, so `elem/s` are particle-steps
//!   per CPU-second.
//!
//! Times are the benchmark thread's CPU time (`/proc/thread-self/schedstat`,
//! `iter_custom`): robust on a shared machine.
//!
//! ```text
//! taskset -c 1 cargo bench -p dem --bench impact
//! ```

#[path = "common/mod.rs"]
mod common;

use std::hint::black_box;
use std::time::Duration;

use aeolian_core::Physics;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use dem::experiments::impact::{ImpactSpec, control_run, run_impact};

/// Impacts per iteration, aimed at `(k + 0.5) / AIMS` of the bed length.
const AIMS: usize = 8;

fn impact(c: &mut Criterion) {
    let p = Physics::default();
    let cfg = common::wide_table_config();
    cfg.validate(&p).expect("valid table config");
    let bed = dem::bed::prepare_many::<2>(&cfg, &p, 1, 1)
        .expect("the table's first bed")
        .remove(0);
    let specs: Vec<ImpactSpec> = (0..AIMS)
        .map(|k| ImpactSpec {
            speed: 20.0,
            angle: 12.0,
            shields: 0.02,
            aim_x: (k as f64 + 0.5) / AIMS as f64,
            aim_y: 0.5,
        })
        .collect();
    let control = control_run(&bed, 0.02, &cfg, &p).expect("control run");
    let run_all = || {
        specs
            .iter()
            .map(|s| {
                run_impact(&bed, s, &cfg, &p, Some(&control), None)
                    .expect("impact")
                    .0
            })
            .collect::<Vec<_>>()
    };
    let outs = run_all();
    let particle_steps: u64 = outs.iter().map(|o| o.particle_steps).sum();
    eprintln!(
        "{AIMS} impacts: {} steps, {particle_steps} particle-steps, {} at the time cap, {} rebounds, {} ejecta",
        outs.iter().map(|o| o.steps).sum::<u64>(),
        outs.iter().filter(|o| !o.came_to_rest).count(),
        outs.iter().filter(|o| o.rebound.is_some()).count(),
        outs.iter().map(|o| o.ejecta.len()).sum::<usize>(),
    );
    let mut g = c.benchmark_group("impact_table");
    g.sample_size(10);
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(30));
    for (name, elements) in [
        ("v20_a12_s002", AIMS as u64),
        ("v20_a12_s002_particle_steps", particle_steps),
    ] {
        g.throughput(Throughput::Elements(elements));
        g.bench_function(name, |b| {
            b.iter_custom(|iters| {
                let c0 = common::thread_cpu_time();
                for _ in 0..iters {
                    black_box(run_all());
                }
                Duration::from_secs_f64(common::thread_cpu_time() - c0)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, impact);
criterion_main!(benches);
