//! One steady-state point (docs/model.md §3) with the default `[steady]` and
//! `[trajectory]` settings and the illustrative synthetic splash, at
//! u* = 0.5 m/s: the cost of one point of `aeolian run`. Run with
//! `cargo bench -p steady` (it replaces a wall-clock assertion that used to
//! sit in the test suite and failed on a loaded machine).

use std::hint::black_box;

use aeolian_core::Physics;
use criterion::{Criterion, criterion_group, criterion_main};
use splash::SyntheticSplash;
use steady::{Problem, SplashSource, SteadyConfig};
use trajectory::TrajectoryConfig;

fn bench(c: &mut Criterion) {
    let physics = Physics::default();
    let tcfg = TrajectoryConfig::default();
    let scfg = SteadyConfig {
        splash: SplashSource::Synthetic,
        ..SteadyConfig::default()
    };
    let splash = SyntheticSplash::illustrative(&physics);
    let p = Problem {
        physics: &physics,
        trajectory: &tcfg,
        steady: &scfg,
        splash: &splash,
        seed: 1,
    };
    let mut g = c.benchmark_group("steady");
    g.sample_size(10);
    g.bench_function("one point, u* = 0.5 m/s, synthetic splash", |b| {
        b.iter(|| p.steady_state(black_box(0.5)).unwrap())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
